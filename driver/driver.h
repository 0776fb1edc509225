// What the driver's commands share: exit statuses, the two errors a command
// throws before any work, loading a scene with its diagnostics, --set and
// --time, points from --at or --points, the shader checks every drawn or
// written shader passes, and writing through output.h. Defined in
// driver.cpp; every command's file (commands.h) uses them.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "compile.h"
#include "escape.h"
#include "glsl.h"
#include "glsl_validate.h"
#include "output.h"
#include "points.h"

namespace sdf::driver {

inline constexpr int kOk = 0, kInputError = 1, kUsage = 2, kNoGl = 3, kInternal = 70;

// A bad command line: exit 2 with the message.
struct UsageError {
  std::string message;
};
// An output that cannot be written, found before any work: exit 1.
struct OutputError {
  std::string message;
};

// Whether standard error takes ANSI escape sequences (colour, and the
// erase-line of a progress line redrawn in place): it is a terminal, NO_COLOR
// is not set (to any value, empty included: no-color.org) and TERM is not
// "dumb". Otherwise sdfc writes plain text, a progress line per update.
bool escapes_on_stderr();
// Whether diagnostics are coloured: escapes_on_stderr().
bool colour_stderr();

// Reads and compiles a scene file ('-' is standard input), its imports found
// beside it and then in the folders of -I; nullopt after a message when the
// file cannot be read. The diagnostics are left in the compilation.
std::optional<Compilation> compile_file(const std::string& path);
// Compiles a scene file and prints its diagnostics; nullopt on any error
// (with need_scene false, a scene that parsed is returned despite errors).
std::optional<Compilation> load(const std::string& path, bool need_scene = true);

// The scene's param values with --set NAME=V applied; unknown names,
// out-of-range values and a name set twice are usage errors.
std::vector<double> param_values(const Scene& scene, const std::vector<std::string>& sets);
// A NAME given twice among --set NAME=V (params or render knobs) is a usage
// error naming both: the last one winning would hide a typo in a script.
void refuse_repeated_sets(const std::vector<std::string>& sets);

// A whole number written as plain decimal digits, as sizes, pixels and counts
// on the command line are: no sign, no space, no exponent, no hexadecimal,
// read by read_number (source.h) as a T (int or long). nullopt for any other
// text and for a number beyond a T (so nothing wraps around), with what is
// wrong in *why when given: read_number's message ("'1.5' is not a whole
// number", "... is beyond the range of a long") or "'+1' is not in plain
// decimal digits ...".
template <class T>
std::optional<T> plain_count(std::string_view text, std::string* why = nullptr);

// --time, like --set, is a finite number that fits a float (the shader's
// time); otherwise a usage error naming what.
void check_time(double time, const char* what = "--time");

struct EvalArgs {
  std::string scene;
  double time = 0;
  std::vector<std::string> sets;
  bool use_double = false;
  std::vector<std::string> at;
  std::string points;
};

// eval and probe take their points from exactly one place; checked before
// any input is read.
void check_point_source(const EvalArgs& args);
// The points of --at or --points; nullopt (after a message) for a bad file.
// Instantiated for float and double.
template <class T>
std::optional<Points<T>> gather_points(const EvalArgs& args);

// "standard output" for "-", else the path in quotes, as a terminal may
// show it (escape.h terminal_text).
std::string shown(const std::string& path);
std::string shown_input(const std::string& path);  // "-" is standard input
std::string base_name(const std::string& path);
// sdfc never writes over its input scene: a usage error.
void refuse_input_as_output(const std::string& scene, const std::string& out);
// The output at path, opened by output.h's rules; nullptr after a message.
std::unique_ptr<Output> open_or_say(const std::string& path);
// Writes text to path ("-" or "" is standard output) by output.h's rules.
bool write_output(const std::string& path, std::string_view text);

// Every shader sdfc writes or draws has passed glslang first; one it rejects
// is an internal compiler error (printed here).
bool validated(const std::string& text, ShaderStage stage);
// What a command does with its shader, for the budget: glsl writes it for
// whoever compiles it (Written), html writes it into a page that compiles it
// in a browser (Page), render and probe compile it here (Compiled).
enum class ShaderUse { Written, Page, Compiled };
// The shader budget (compiler/shader_budget.h), before any GL work: over the
// hard limit html, render and probe refuse the scene (false, after an
// error); glsl only warns. Above the soft limit a warning; for a compile
// here expected to take more than a second, a progress line.
bool within_budget(const Scene& s, const GlslShader& frag, size_t budget, ShaderUse use);

}  // namespace sdf::driver
