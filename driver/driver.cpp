// What the driver's commands share (driver.h): loading a scene with its
// diagnostics and -I, --set and --time, points from --at or --points, the
// checks of number flags, the shader checks and writing through output.h.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "commands.h"
#include "driver.h"
#include "input.h"
#include "shader_budget.h"
#include "source.h"

namespace sdf::driver {
namespace {

// Reads at most limit + 1 bytes (see input.h): a scene over the source limit
// reaches compile(), which reports E0002.
bool read_file(const std::string& path, std::string& out, std::string& why,
               size_t limit = CompileOptions{}.max_source_bytes) {
  return read_input(path, limit, out, why);
}

// The folders of -I, in order: every command that reads a scene takes the flag.
std::vector<std::string>& import_dirs() {
  static std::vector<std::string> dirs;
  return dirs;
}

}  // namespace

void add_import_flag(CLI::App* cmd) {
  cmd->add_option("-I,--import-dir", import_dirs(),
                  "DIR: a folder to look for imported files in, after the importing file's own (repeatable, in order)")
      ->allow_extra_args(false)
      ->check(CLI::ExistingDirectory);
}

bool escapes_on_stderr() {
  const char* term = std::getenv("TERM");
  return isatty(2) && !std::getenv("NO_COLOR") && !(term && std::strcmp(term, "dumb") == 0);
}

bool colour_stderr() { return escapes_on_stderr(); }

std::optional<Compilation> compile_file(const std::string& path) {
  std::string text, why;
  if (!read_file(path, text, why)) {
    std::fprintf(stderr, "sdfc: error: cannot read %s: %s\n", shown_input(path).c_str(), why.c_str());
    return std::nullopt;
  }
  CompileOptions options;
  options.imports = {.search_dirs = import_dirs(), .reader = read_import, .main_identity = file_identity(path)};
  return compile(path == "-" ? "<stdin>" : path, std::move(text), options);
}

// Compiles a scene file and prints its diagnostics; nullopt on any error.
std::optional<Compilation> load(const std::string& path, bool need_scene) {
  std::optional<Compilation> compiled = compile_file(path);
  if (!compiled) return std::nullopt;
  Compilation& c = *compiled;
  bool colour = colour_stderr();
  std::fputs(render_all(*c.source, c.diags, colour).c_str(), stderr);
  if (c.diags.has_errors()) {
    int n = c.diags.error_count();
    std::fprintf(stderr, "%d error%s\n", n, n == 1 ? "" : "s");
    if (need_scene || !c.parsed) return std::nullopt;
  }
  return compiled;
}

void refuse_repeated_sets(const std::vector<std::string>& sets) {
  for (size_t i = 0; i < sets.size(); ++i) {
    std::string_view name = std::string_view(sets[i]).substr(0, sets[i].find('='));
    for (size_t j = 0; j < i; ++j)
      if (std::string_view(sets[j]).substr(0, sets[j].find('=')) == name)
        throw UsageError{"--set " + sets[j] + " and --set " + sets[i] + " both set '" + std::string(name) +
                         "': give each name once"};
  }
}

template <class T>
std::optional<T> plain_count(std::string_view text, std::string* why) {
  NumberRead<T> r = read_number<T>(text);
  std::string wrong;
  if (r.fault != NumberFault::None) wrong = number_fault_text<T>(text, r.fault);
  else if (text.find_first_not_of("0123456789") != std::string_view::npos)
    wrong = "'" + std::string(text) + "' is not in plain decimal digits (no sign, space or exponent)";
  if (why) *why = wrong;
  if (!wrong.empty()) return std::nullopt;
  return r.value;
}

template std::optional<int> plain_count<int>(std::string_view, std::string*);
template std::optional<long> plain_count<long>(std::string_view, std::string*);

// Applies --set NAME=V; unknown names, out-of-range values and a name set
// twice are usage errors.
std::vector<double> param_values(const Scene& scene, const std::vector<std::string>& sets) {
  refuse_repeated_sets(sets);
  std::vector<double> values = scene.param_defaults();
  for (const std::string& s : sets) {
    size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw UsageError{"--set expects NAME=VALUE, got '" + s + "'"};
    std::string name = s.substr(0, eq), text = s.substr(eq + 1);
    size_t i = 0;
    while (i < scene.params.size() && scene.params[i].name != name) ++i;
    if (i == scene.params.size()) {
      std::vector<std::string_view> names;
      for (const ParamInfo& p : scene.params) names.push_back(p.name);
      std::string msg = "--set: the scene has no param '" + name + "'";
      std::string_view guess = closest_name(name, names);
      if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
      else if (names.empty()) msg += " (it declares no params)";
      throw UsageError{msg};
    }
    // Params are doubles on the host (the float paths round them): the value
    // is read as a double, and the param's range, whose ends are literals
    // that fit a float, keeps it inside the float range too.
    NumberRead<double> r = read_number<double>(text);
    if (r.fault != NumberFault::None) throw UsageError{"--set " + name + ": " + number_fault_text<double>(text, r.fault)};
    double v = r.value;
    const ParamInfo& p = scene.params[i];
    if (v < p.lo || v > p.hi) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "--set %s=%s: out of the param's range [%.9g, %.9g]", name.c_str(), text.c_str(),
                    p.lo, p.hi);
      throw UsageError{buf};
    }
    values[i] = v;
  }
  return values;
}

void check_point_source(const EvalArgs& args) {
  if (args.at.empty() == args.points.empty()) throw UsageError{"give exactly one of --at X,Y,Z... or --points FILE"};
  if (args.points == "-" && args.scene == "-") throw UsageError{"the scene and the points cannot both come from standard input"};
}

template <class T>
std::optional<Points<T>> gather_points(const EvalArgs& args) {
  Points<T> pts;
  if (!args.at.empty()) {
    for (const std::string& a : args.at) {
      T x, y, z;
      std::string why;
      if (!parse_point(a, x, y, z, &why)) throw UsageError{"--at expects X,Y,Z, got '" + a + "': " + why};
      pts.x.push_back(x);
      pts.y.push_back(y);
      pts.z.push_back(z);
    }
    return pts;
  }
  std::string text, why;
  if (read_file(args.points, text, why, kMaxPointsBytes) && text.size() > kMaxPointsBytes)
    why = "it is larger than the limit of " + std::to_string(kMaxPointsBytes >> 20) + " MiB for a points file";
  if (!why.empty()) {
    std::fprintf(stderr, "sdfc: error: cannot read %s: %s\n", shown_input(args.points).c_str(), why.c_str());
    return std::nullopt;
  }
  PointsError err;
  auto parsed = parse_points<T>(text, err);
  if (!parsed)
    std::fprintf(stderr, "%s\n", terminal_text(points_error_text(args.points == "-" ? "<stdin>" : args.points, err)).c_str());
  return parsed;
}

std::string shown(const std::string& path) { return path == "-" ? "standard output" : "'" + terminal_text(path) + "'"; }
std::string shown_input(const std::string& path) { return path == "-" ? "standard input" : "'" + terminal_text(path) + "'"; }

// The output at path, opened by output.h's rules; nullptr after a message.
std::unique_ptr<Output> open_or_say(const std::string& path) {
  std::string why;
  auto out = open_output(path, why);
  if (!out) std::fprintf(stderr, "sdfc: error: cannot write %s: %s\n", shown(path).c_str(), why.c_str());
  return out;
}

// Writes text to path ("-" or "" is standard output) by output.h's rules.
bool write_output(const std::string& path, std::string_view text) {
  std::string p = path.empty() ? "-" : path;
  auto out = open_or_say(p);
  if (!out) return false;
  bool ok = out->write(text) && out->commit();
  if (!ok) std::fprintf(stderr, "sdfc: error: cannot write %s: %s\n", shown(p).c_str(), out->why().c_str());
  return ok;
}

// The floating-point flags parsed by CLI11 (--time, --fps) are read by
// read_number as doubles, like every number sdfc reads: the check turns an
// underflow into 0 and rejects the rest with read_number's message. It
// hands CLI11, which reads with strtold, the value in hexadecimal, which
// strtold reads exactly.
CLI::Validator number_flag(bool positive) {
  return CLI::Validator(
      [positive](std::string& text) {
        NumberRead<double> r = read_number<double>(text);
        if (r.fault != NumberFault::None) return number_fault_text<double>(text, r.fault);
        if (positive && !(r.value > 0)) return "'" + text + "' is not a positive number";
        char buf[40];
        std::snprintf(buf, sizeof buf, "%a", r.value);
        text = buf;
        return std::string();
      },
      "");  // no name of its own in --help: the flag is still FLOAT
}

void add_shader_budget(CLI::App* cmd, size_t& budget) {
  cmd->add_option("--shader-budget", budget,
                  "the most lines of map() (helpers inlined) to compile: about a minute on llvmpipe; 0 for no limit")
      ->transform(count_flag())
      ->check(CLI::Range(size_t{0}, size_t{1000000000}))
      ->capture_default_str();
}

// The digits are left as they are: CLI11 reads plain decimal exactly.
CLI::Validator count_flag() {
  return CLI::Validator(
      [](std::string& text) {
        std::string why;
        plain_count<long>(text, &why);
        return why;
      },
      "");  // the flag stays UINT or INT in --help
}

// --time, like --set, is a finite number; the shader's time is a float, so
// it must fit one too.
void check_time(double time, const char* what) {
  if (!std::isfinite(time)) throw UsageError{std::string(what) + " must be a finite number, got '" + std::to_string(time) + "'"};
  if (std::fabs(time) > std::numeric_limits<float>::max()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", time);
    throw UsageError{std::string(what) + " " + buf + " is beyond the range of a float (about 3.4e38), the shader's time"};
  }
}

// sdfc never writes over its input scene.
void refuse_input_as_output(const std::string& scene, const std::string& out) {
  if (names_same_file(scene, out))
    throw UsageError{"refusing to write the output '" + out + "' over the input scene '" + scene + "'"};
}

std::string base_name(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Every shader sdfc writes or draws has passed glslang first; one it rejects
// is an internal compiler error.
bool validated(const std::string& text, ShaderStage stage) {
  GlslCheck check = validate_glsl(text, stage);
  if (!check.ok)
    std::fprintf(stderr, "sdfc: internal compiler error: glslang rejected the generated shader:\n%s", check.log.c_str());
  return check.ok;
}

// The shader budget: over the hard limit a refusal or, for glsl, a warning
// that names the commands that refuse it.
bool within_budget(const Scene& s, const GlslShader& frag, size_t budget, ShaderUse use) {
  BudgetCheck b = check_shader_budget(measure_shader(s, frag), budget);
  if (b.verdict == BudgetVerdict::OverHard && use != ShaderUse::Written) {
    std::fprintf(stderr, "sdfc: error: %s\n", budget_error(b).c_str());
    return false;
  }
  if (b.verdict == BudgetVerdict::OverHard)
    std::fprintf(stderr, "sdfc: warning: %s; render and html refuse shaders over %zu lines, probe those it expects to take as long (--shader-budget)\n",
                 budget_warning(b).c_str(), budget);
  else if (b.verdict == BudgetVerdict::OverSoft)
    std::fprintf(stderr, "sdfc: warning: %s\n", budget_warning(b).c_str());
  if (use == ShaderUse::Compiled && b.estimate_s > kProgressSeconds) std::fprintf(stderr, "sdfc: %s\n", compile_progress(b).c_str());
  return true;
}

template std::optional<Points<float>> gather_points<float>(const EvalArgs&);
template std::optional<Points<double>> gather_points<double>(const EvalArgs&);

}  // namespace sdf::driver
