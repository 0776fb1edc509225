// The commands of sdfc, one table. Each command is a file of its own,
// driver/NAME_cmd.cpp,
// that exposes one registration function: it adds its subcommand and options
// (-I last, where the command reads a scene) to the app and gives back what
// main.cpp runs when that subcommand was given. The run function throws
// driver::UsageError and driver::OutputError before any work and returns an
// exit status of main.cpp's header.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace sdf::driver {

struct Command {
  CLI::App* sub = nullptr;  // null: this build has no such command
  std::function<int()> run = {};
};

Command add_check_command(CLI::App& app);     // check_cmd.cpp
Command add_dump_command(CLI::App& app);      // dump_cmd.cpp
Command add_eval_command(CLI::App& app);      // eval_cmd.cpp
Command add_audit_command(CLI::App& app);     // audit_cmd.cpp
Command add_builtins_command(CLI::App& app);  // builtins_cmd.cpp
Command add_knobs_command(CLI::App& app);     // knobs_cmd.cpp
Command add_render_command(CLI::App& app);    // render_cmd.cpp
Command add_trace_command(CLI::App& app);     // render_cmd.cpp
Command add_probe_command(CLI::App& app);     // render_cmd.cpp
Command add_crosscheck_command(CLI::App& app);  // crosscheck_cmd.cpp
Command add_tradeoff_command(CLI::App& app);  // tradeoff_cmd.cpp
Command add_glsl_command(CLI::App& app);      // glsl_cmd.cpp
Command add_html_command(CLI::App& app);      // html_cmd.cpp
Command add_mesh_command(CLI::App& app);      // mesh_cmd.cpp
// The man page reads the app's option tables as they stand when it runs
// (man_cmd.cpp).
Command add_man_command(CLI::App& app);
// Completion scripts read the same tables when they run (completions_cmd.cpp).
Command add_completions_command(CLI::App& app);

struct CommandRow {
  const char* name;  // the subcommand its registration adds (main.cpp checks)
  Command (*add)(CLI::App& app);
};

// Every command, in the order --help and the man page list them. main.cpp
// registers them in this order and runs the one given.
inline constexpr CommandRow kCommands[] = {
    {"check", add_check_command},   {"dump", add_dump_command},     {"eval", add_eval_command},
    {"audit", add_audit_command},   {"builtins", add_builtins_command}, {"knobs", add_knobs_command},
    {"render", add_render_command}, {"trace", add_trace_command},   {"probe", add_probe_command},
    {"crosscheck", add_crosscheck_command},
    {"tradeoff", add_tradeoff_command}, {"glsl", add_glsl_command}, {"html", add_html_command},
    {"mesh", add_mesh_command},     {"man", add_man_command},     {"completions", add_completions_command},
};

// The scene-reading commands take -I (driver.cpp).
void add_import_flag(CLI::App* cmd);

// The check of a floating-point flag (--time, --cell...): read as sdfc reads
// every number (driver.cpp). With positive, the number must also be above 0
// (a size such as --half).
CLI::Validator number_flag(bool positive = false);
// The check of a whole-number flag (--threads, --frames, --samples...): plain
// decimal digits (plain_count in driver.h), so CLI11 never sees a sign, a
// space, hexadecimal or a number that would wrap around.
CLI::Validator count_flag();
// --shader-budget LINES of render, probe and tradeoff (compiler/shader_budget.h),
// with their shared help text (driver.cpp).
void add_shader_budget(CLI::App* cmd, size_t& budget);

}  // namespace sdf::driver
