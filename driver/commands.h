// Commands defined in files of their own (glsl_cmd.cpp, mesh_cmd.cpp,
// html_cmd.cpp, man_cmd.cpp): each adds its subcommand and options to the
// app and gives back what main.cpp runs when that subcommand was given. The
// run function throws driver::UsageError and driver::OutputError before any
// work and returns an exit status of main.cpp's header.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace sdf::driver {

struct Command {
  CLI::App* sub = nullptr;  // null: this build has no such command
  std::function<int()> run = {};
};

Command add_glsl_command(CLI::App& app);  // sdfc glsl: a shader target's source (glsl_cmd.cpp)
Command add_html_command(CLI::App& app);  // sdfc html: the browser viewer (html_cmd.cpp)
Command add_mesh_command(CLI::App& app);  // sdfc mesh: a triangle mesh of the surface (mesh_cmd.cpp)
// sdfc man: the man page, from the app's option tables as complete when run
// (man_cmd.cpp); added last.
Command add_man_command(CLI::App& app);

// The scene-reading commands take -I (main.cpp).
void add_import_flag(CLI::App* cmd);

// The check of a floating-point flag (--time, --cell...): read as sdfc reads
// every number (main.cpp). With positive, the number must also be above 0
// (a size such as --half).
CLI::Validator number_flag(bool positive = false);
// The check of a whole-number flag (--threads, --frames, --samples...): plain
// decimal digits (plain_count in driver.h), so CLI11 never sees a sign, a
// space, hexadecimal or a number that would wrap around.
CLI::Validator count_flag();

}  // namespace sdf::driver
