// sdfc: the command line. Parses arguments, reads files, renders diagnostics
// and chooses the exit status: 0 success, 1 errors in the inputs (the scene
// or a points file) or an output that cannot be written, 2 usage errors, 3 no
// GL context, 70 a generated shader that glslang or the driver rejects, and
// 128 + N after signal N (SIGINT, SIGTERM, SIGHUP). Outputs go through
// output.h.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <limits>
#include <thread>

#include "blocks.h"
#include "builtins.h"
#include "commands.h"
#include "driver.h"
#include "glsl.h"
#include "input.h"
#include "instancing.h"
#include "ir_dump.h"
#include "knobs.h"
#include "parallel.h"
#include "interp.h"
#include "audit_cmd.h"
#include "render_cmd.h"
#include "scene_settings.h"
#include "shader.h"
#include "shader_budget.h"
#include "source.h"
#include "tape.h"
#include "tradeoff_cmd.h"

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

bool colour_stderr() { return isatty(2) && !std::getenv("NO_COLOR"); }

// Compiles a scene file and prints its diagnostics; nullopt on any error.
std::optional<Compilation> load(const std::string& path, bool need_scene) {
  std::string text, why;
  if (!read_file(path, text, why)) {
    std::fprintf(stderr, "sdfc: error: cannot read %s: %s\n", shown_input(path).c_str(), why.c_str());
    return std::nullopt;
  }
  CompileOptions options;
  options.imports = {.search_dirs = import_dirs(), .reader = read_import, .main_identity = file_identity(path)};
  Compilation c = compile(path == "-" ? "<stdin>" : path, std::move(text), options);
  bool colour = colour_stderr();
  std::fputs(render_all(*c.source, c.diags, colour).c_str(), stderr);
  if (c.diags.has_errors()) {
    int n = c.diags.error_count();
    std::fprintf(stderr, "%d error%s\n", n, n == 1 ? "" : "s");
    if (need_scene || !c.parsed) return std::nullopt;
  }
  return c;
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
  std::vector<double> values;
  for (const ParamInfo& p : scene.params) values.push_back(p.value);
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

namespace {

using namespace sdf;
using namespace sdf::driver;

// ---- eval: points streamed a chunk at a time, each chunk shared by the threads

// The eval command's own flags, beside the EvalArgs it shares with probe.
struct EvalIo {
  std::string format, input_format, output_format, output = "-";
  unsigned threads = 0;  // 0: every core
};

// At most this many threads for eval (each holds an evaluator and its share
// of a chunk).
constexpr unsigned kMaxEvalThreads = 256;
// The input bytes read at a time, shared by the threads: memory stays a few
// times this whatever the input's size.
constexpr size_t kEvalChunkBytes = size_t{4} << 20;

std::optional<PointFormat> format_flag(const std::string& value, const char* flag) {
  if (value.empty()) return std::nullopt;
  std::optional<PointFormat> f = point_format_named(value);
  if (!f) throw UsageError{std::string(flag) + " expects text, f32, f64 or npy, got '" + value + "'"};
  return f;
}

// The output format: --output-format, else --format, else npy for a name
// ending in .npy, else text.
PointFormat output_format(const EvalIo& io) {
  if (auto f = format_flag(io.output_format, "--output-format")) return *f;
  if (auto f = format_flag(io.format, "--format")) return *f;
  return io.output.size() > 4 && io.output.ends_with(".npy") ? PointFormat::Npy : PointFormat::Text;
}

unsigned eval_threads(const EvalIo& io) {
  if (io.threads > kMaxEvalThreads)
    throw UsageError{"--threads " + std::to_string(io.threads) + " is over the limit of " + std::to_string(kMaxEvalThreads)};
  if (io.threads) return io.threads;
  return std::clamp(std::thread::hardware_concurrency(), 1u, kMaxEvalThreads);
}

// One thread's share of a chunk: its bytes in, its encoded distances out.
template <class T>
struct EvalPiece {
  std::string_view in;
  size_t first_byte = 0, lines = 0;
  Points<T> pts;
  std::vector<T> d;
  std::string out;
  std::optional<PointsError> error;
};

template <class T>
void eval_piece(EvalPiece<T>& p, Evaluator<T>& ev, const PointReader& in, PointFormat out) {
  p.pts.clear();
  p.out.clear();
  p.error.reset();
  PointsError e;
  bool ok = in.format() == PointFormat::Text ? parse_points_into(p.in, p.pts, p.lines, e)
                                             : decode_points(p.in, point_stride(in.format(), in.npy_f64()) == 24, p.pts, e);
  if (!ok) {
    e.byte += p.first_byte;
    p.error = e;
    return;
  }
  p.d.resize(p.pts.size());
  ev.eval(p.pts.x.data(), p.pts.y.data(), p.pts.z.data(), p.pts.size(), p.d.data());
  encode_distances(p.d.data(), p.d.size(), out, p.out);
}

// Splits a chunk into pieces of about equal size at line ends (text) or
// point boundaries (binary: stride bytes a point).
template <class T>
void split_chunk(std::string_view chunk, size_t first_byte, size_t stride, std::vector<EvalPiece<T>>& pieces) {
  size_t n = pieces.size(), at = 0;
  for (size_t i = 0; i < n; ++i) {
    size_t end = i + 1 == n ? chunk.size() : std::max(at, chunk.size() * (i + 1) / n);
    if (stride) {
      end -= (end - at) % stride;
    } else if (end < chunk.size()) {
      size_t nl = chunk.find('\n', end);
      end = nl == std::string_view::npos ? chunk.size() : nl + 1;
    }
    pieces[i].in = chunk.substr(at, end - at);
    pieces[i].first_byte = first_byte + at;
    pieces[i].lines = 0;
    at = end;
  }
}

template <class T>
struct EvalRun {
  std::vector<std::unique_ptr<Evaluator<T>>> evs;
  std::vector<EvalPiece<T>> pieces;

  EvalRun(const Tape& tape, unsigned threads, const EvalArgs& args, const std::vector<double>& params) : pieces(threads) {
    for (unsigned i = 0; i < threads; ++i) {
      evs.push_back(std::make_unique<Evaluator<T>>(tape));
      evs.back()->set_time(args.time);
      for (size_t k = 0; k < params.size(); ++k) evs.back()->set_param(k, params[k]);
    }
  }
};

// Streams the points file through the threads into out; kInputError after a
// message on a bad input.
template <class T>
int stream_points(EvalRun<T>& run, PointReader& in, const std::string& name, PointFormat format, Output& out) {
  std::string_view chunk;
  size_t first_byte = 0, line_base = 0;
  size_t stride = point_stride(in.format(), in.npy_f64());
  while (in.next(kEvalChunkBytes, chunk, first_byte)) {
    split_chunk(chunk, first_byte, stride, run.pieces);
    run_parallel(run.pieces.size(), [&](size_t i) { eval_piece(run.pieces[i], *run.evs[i], in, format); });
    for (EvalPiece<T>& p : run.pieces) {  // a chunk with an error writes nothing
      if (p.error) {
        if (p.error->line) p.error->line += line_base;
        std::fprintf(stderr, "%s\n", terminal_text(points_error_text(name, *p.error)).c_str());
        return kInputError;
      }
      line_base += p.lines;
    }
    for (EvalPiece<T>& p : run.pieces)
      if (!out.write(p.out)) return kInputError;
  }
  if (in.error()) {
    std::fprintf(stderr, "%s\n", terminal_text(points_error_text(name, *in.error())).c_str());
    return kInputError;
  }
  return kOk;
}

template <class T>
int eval_points(const Scene& scene, const EvalArgs& args, const EvalIo& io) {
  std::vector<double> params = param_values(scene, args.sets);
  PointFormat format = output_format(io);
  std::optional<PointFormat> in_format = format_flag(io.input_format, "--input-format");
  if (!in_format) in_format = format_flag(io.format, "--format");
  unsigned threads = eval_threads(io);
  refuse_input_as_output(args.scene, io.output);
  if (!args.points.empty()) refuse_input_as_output(args.points, io.output);
  std::unique_ptr<PointReader> in;
  std::string name = args.points == "-" ? "<stdin>" : args.points, why;
  if (!args.points.empty() && !(in = PointReader::open(args.points, in_format, why))) {
    std::fprintf(stderr, "sdfc: error: cannot read %s: %s\n", shown_input(args.points).c_str(), why.c_str());
    return kInputError;
  }
  std::optional<size_t> count = in ? in->count() : std::optional<size_t>(args.at.size());
  if (format == PointFormat::Npy && !count)
    throw UsageError{"npy output needs the number of points before they are read: give them as .npy, as raw f32/f64 "
                     "in a file, or with --at (or write f32/f64 and reshape)"};
  std::optional<Points<T>> at = in ? std::nullopt : gather_points<T>(args);
  Tape tape = make_tape(scene.ir, scene.distance());
  EvalRun<T> run(tape, threads, args, params);
  auto out = open_or_say(io.output);
  if (!out) return kInputError;
  if (format == PointFormat::Npy && !out->write(npy_header(sizeof(T) == 8, *count))) return kInputError;
  int rc = kOk;
  if (in) {
    rc = stream_points(run, *in, name, format, *out);
  } else {
    EvalPiece<T>& p = run.pieces[0];
    p.d.resize(at->size());
    run.evs[0]->eval(at->x.data(), at->y.data(), at->z.data(), at->size(), p.d.data());
    encode_distances(p.d.data(), p.d.size(), format, p.out);
    if (!out->write(p.out)) rc = kInputError;
  }
  if (rc == kOk && out->commit()) return kOk;
  if (!out->why().empty()) std::fprintf(stderr, "sdfc: error: cannot write %s: %s\n", shown(io.output).c_str(), out->why().c_str());
  return kInputError;
}

// --format json writes the diagnostics as JSON lines (diagnostics.h) on
// standard output, where a tool reading them finds nothing else: stderr keeps
// what is said to a person (a file that cannot be read, how many warnings
// were not listed). The exit status is the text form's.
int cmd_check(const std::string& path, const std::string& format) {
  if (format == "text") return load(path) ? kOk : kInputError;
  std::string text, why;
  if (!read_file(path, text, why)) {
    std::fprintf(stderr, "sdfc: error: cannot read %s: %s\n", shown_input(path).c_str(), why.c_str());
    return kInputError;
  }
  CompileOptions options;
  options.imports = {.search_dirs = import_dirs(), .reader = read_import, .main_identity = file_identity(path)};
  Compilation c = compile(path == "-" ? "<stdin>" : path, std::move(text), options);
  std::fputs(render_all_json(*c.source, c.diags).c_str(), stdout);
  if (int n = c.diags.dropped_warnings(); n > 0)
    std::fprintf(stderr, "sdfc: %d more warning%s not listed\n", n, n == 1 ? "" : "s");
  return c.diags.has_errors() ? kInputError : kOk;
}

int cmd_dump(const std::string& path, const std::string& stage, double half) {
  if (stage == "lipschitz") return cmd_dump_lipschitz(path, half);
  if (stage == "bounds") return cmd_dump_bounds(path);
  auto c = load(path, stage != "ast");
  if (!c) return kInputError;
  if (stage == "ast") {
    std::fputs(ast::dump(c->program, *c->source).c_str(), stdout);
    return c->diags.has_errors() ? kInputError : kOk;
  }
  const Scene& s = *c->scene;
  if (stage == "ir") std::fputs(dump_ir(s).c_str(), stdout);
  else if (stage == "ranges") std::fputs(dump_ranges(s).c_str(), stdout);
  else std::fputs(dump_tape(make_tape(s.ir, s.distance()), s.param_names()).c_str(), stdout);
  return kOk;
}

int cmd_eval(const EvalArgs& args, const EvalIo& io) {
  check_point_source(args);
  check_time(args.time);
  auto c = load(args.scene);
  if (!c) return kInputError;
  return args.use_double ? eval_points<double>(*c->scene, args, io) : eval_points<float>(*c->scene, args, io);
}

// Grouped in the order each group first appears in the table (a group's
// rows need not be adjacent there).
int cmd_builtins() {
  std::vector<std::string_view> groups;
  for (const BuiltinDecl& d : builtins())
    if (std::find(groups.begin(), groups.end(), d.group) == groups.end()) groups.push_back(d.group);
  for (std::string_view group : groups) {
    std::printf("%s%.*s:\n", group == groups.front() ? "" : "\n", static_cast<int>(group.size()), group.data());
    for (const BuiltinDecl& d : builtins())
      if (group == d.group) std::printf("  %s\n      %s\n", signature(d).c_str(), d.doc);
  }
  // The render blocks' entries, from the checker's table (compiler/blocks.h).
  std::printf("\nblocks (every entry optional; its default after '='):\n%s", describe_blocks().c_str());
  return kOk;
}

// --set and --quality of render and trace (runtime/render/knobs.h).
constexpr const char* kSetHelp = "set a param: NAME=VALUE, or a render knob: render.NAME=VALUE (sdfc knobs lists them; repeatable)";
constexpr const char* kQualityHelp =
    "a preset of the render knobs: draft, default, high or reference (the CPU renderer in double; the scene's render "
    "block beats every preset but reference, --set render.NAME beats all)";

// --shader-budget LINES of render and probe (compiler/shader_budget.h).
void add_shader_budget(CLI::App* cmd, size_t& budget) {
  cmd->add_option("--shader-budget", budget,
                  "the most lines of map() (helpers inlined) to compile: about a minute on llvmpipe; 0 for no limit")
      ->transform(count_flag())
      ->check(CLI::Range(size_t{0}, size_t{1000000000}))
      ->capture_default_str();
}

// --eye, --target, --up and --fov of render and trace.
void add_camera_flags(CLI::App* cmd, CameraArgs& c) {
  cmd->add_option("--eye", c.eye, "X,Y,Z: the camera's position (overrides the scene's camera; no automatic framing)");
  cmd->add_option("--target", c.target, "X,Y,Z: the point the camera looks at (no automatic framing)");
  cmd->add_option("--up", c.up, "X,Y,Z: the camera's up direction (default 0,1,0)");
  cmd->add_option("--fov", c.fov, "the vertical field of view in degrees (default 58.1: a focal length of 1.8)");
}

// An option given an empty value (`--bounds ""`, `--eye ""`, `-o ""`) is a
// usage error naming it: empty would otherwise read as "not given".
void refuse_empty_values(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands())
    for (const CLI::Option* opt : sub->get_options())
      for (const std::string& value : opt->results())
        if (value.empty() && opt->count() > 0)
          throw UsageError{(opt->get_lnames().empty() ? opt->get_name(true) : "--" + opt->get_lnames()[0]) +
                           " needs a value, got ''"};
}

int run(int argc, char** argv) {
  catch_signals();
  CLI::App app{"sdfc: a compiler for signed distance field scenes"};
  app.set_version_flag("--version", std::string("sdfc ") + SDFC_VERSION);
  app.require_subcommand(1);

  std::string check_path, check_format = "text";
  auto* check = app.add_subcommand("check", "Parse and check a scene; diagnostics on stderr, or as JSON lines on stdout");
  check->add_option("SCENE", check_path, "the .sdf file ('-' for standard input)")->required();
  check->add_option("--format", check_format,
                    "text (for people, on stderr) or json (one object per diagnostic and line, on stdout, for editors and CI)")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();

  std::string dump_path, stage = "ir";
  auto* dump = app.add_subcommand("dump", "Print a stage of the compilation as text");
  dump->add_option("--stage", stage, "ast, ir, ranges, lipschitz, bounds or tape")
      ->check(CLI::IsMember({"ast", "ir", "ranges", "lipschitz", "bounds", "tape"}))
      ->capture_default_str();
  double dump_half = 0;
  dump->add_option("--half", dump_half, "lipschitz: bounds over the cube [-H, H]^3 (default: the scene's finite part, widened by a quarter)")
      ->transform(number_flag(true));
  dump->add_option("SCENE", dump_path, "the .sdf file ('-' for standard input)")->required();

  EvalArgs ea;
  auto* eval = app.add_subcommand("eval", "Evaluate the scene's distance at points on the CPU");
  eval->add_option("SCENE", ea.scene, "the .sdf file ('-' for standard input)")->required();
  eval->add_option("--time", ea.time, "the time t")->transform(number_flag())->capture_default_str();
  eval->add_option("--set", ea.sets, "set a param: NAME=VALUE (repeatable)");
  eval->add_flag("--double", ea.use_double, "evaluate in double precision (the reference)");
  eval->add_option("--at", ea.at, "points X,Y,Z (one or more)")->expected(1, -1);
  eval->add_option("--points", ea.points, "a file of points ('-' for standard input): text (three numbers a line), raw f32/f64 x,y,z triples or .npy (N, 3)");
  EvalIo eio;
  eval->add_option("--format", eio.format, "text, f32, f64 or npy: the points' format and the output's (default text; npy found by its name or magic)");
  eval->add_option("--input-format", eio.input_format, "the points' format, over --format");
  eval->add_option("--output-format", eio.output_format, "the output's format, over --format (npy writes an (N,) array of the evaluation's type)");
  eval->add_option("-o,--output", eio.output, "the output file (default: standard output; a name ending .npy writes npy)");
  eval->add_option("--threads", eio.threads, "threads evaluating (default: every core)")
      ->transform(count_flag())
      ->check(CLI::PositiveNumber);

  AuditArgs aa;
  auto* aud = app.add_subcommand("audit", "Sample the distance's gradient over the scene's bounds against its derived Lipschitz bound");
  aud->add_option("SCENE", aa.scene, "the .sdf file ('-' for standard input)")->required();
  aud->add_option("--time", aa.time, "the time t")->transform(number_flag())->capture_default_str();
  aud->add_option("--set", aa.sets, "set a param: NAME=VALUE (repeatable)");
  aud->add_option("--samples", aa.samples, "how many points to sample")->transform(count_flag())->capture_default_str();
  aud->add_option("--half", aa.half, "sample the cube [-H, H]^3 (default: the scene's finite part, widened by a quarter)")
      ->transform(number_flag(true));

  auto* list = app.add_subcommand("builtins", "List the built-in functions with their parameters, and the render blocks' entries");
  auto* knobs = app.add_subcommand("knobs", "List every render knob: its range, default and each --quality preset's value");

  RenderArgs ra;
  auto* rend = app.add_subcommand("render", "Render the scene to a PNG with the headless GL runtime");
  rend->add_option("SCENE", ra.scene, "the .sdf file ('-' for standard input)")->required();
  rend->add_option("-o,--output", ra.out, "the PNG to write ('-' for standard output)")->required();
  rend->add_option("--size", ra.size, "WIDTHxHEIGHT")->capture_default_str();
  rend->add_option("--time", ra.time, "the time t (of the first frame)")->transform(number_flag())->capture_default_str();
  rend->add_option("--frames", ra.frames, "render an animation of this many frames (-o holds a %04d)")
      ->transform(count_flag())
      ->capture_default_str();
  rend->add_option("--fps", ra.fps, "frames per second of the animation: frame i is at t = time + i / fps")
      ->transform(number_flag())
      ->capture_default_str();
  rend->add_option("--set", ra.sets, kSetHelp);
  rend->add_option("--quality", ra.quality, kQualityHelp);
  rend->add_option("--backend", ra.backend, "auto, egl-device, egl-surfaceless, osmesa or cpu")->capture_default_str();
  rend->add_option("--precision", ra.precision, "float, or double (the CPU renderer's reference arithmetic; --backend cpu)")
      ->capture_default_str();
  rend->add_flag("-v,--verbose", ra.verbose,
                 "the render report: GL backend, where the camera is and why, the share of pixels that hit, ran out of "
                 "steps, overshot or are not finite, and the time");
  add_shader_budget(rend, ra.shader_budget);
  add_camera_flags(rend, ra.camera);
  rend->add_option("--aa", ra.aa, "anti-aliasing: N x N samples per pixel, 1 to 8 (default: the scene's render { aa }, else 1)")
      ->transform(count_flag());
  rend->add_option("--view", ra.view, view_help())->capture_default_str();
  rend->add_option("--shard", ra.shard, "I/N: render only the frames f with f % N == I (0 <= I < N), names unchanged");

  TraceArgs ta;
  auto* trace = app.add_subcommand("trace", "Replay one pixel's march on the CPU: each step, then the lighting terms");
  trace->add_option("SCENE", ta.scene, "the .sdf file ('-' for standard input)")->required();
  trace->add_option("--pixel", ta.pixel, "X,Y: the pixel, x from the left and y from the top, from 0")->required();
  trace->add_option("--size", ta.size, "WIDTHxHEIGHT of the image the pixel belongs to")->capture_default_str();
  trace->add_option("--time", ta.time, "the time t")->transform(number_flag())->capture_default_str();
  trace->add_option("--set", ta.sets, kSetHelp);
  trace->add_option("--quality", ta.quality, kQualityHelp);
  add_camera_flags(trace, ta.camera);

  ProbeArgs pa;
  auto* prob = app.add_subcommand("probe", "Evaluate the scene's distance at points with the GPU shader");
  prob->add_option("SCENE", pa.points.scene, "the .sdf file ('-' for standard input)")->required();
  prob->add_option("--time", pa.points.time, "the time t")->transform(number_flag())->capture_default_str();
  prob->add_option("--set", pa.points.sets, "set a param: NAME=VALUE (repeatable)");
  prob->add_option("--at", pa.points.at, "points X,Y,Z (one or more)")->expected(1, -1);
  prob->add_option("--points", pa.points.points, "a file of points, three numbers per line ('-' for standard input)");
  prob->add_flag("--gradient", pa.gradient, "also print the central-difference gradient: D GX GY GZ per line");
  prob->add_option("--backend", pa.backend, "auto, egl-device, egl-surfaceless or osmesa")->capture_default_str();
  prob->add_flag("-v,--verbose", pa.verbose, "say which GL backend and renderer were used");
  add_shader_budget(prob, pa.shader_budget);

  TradeoffArgs xa;
  auto* trade = app.add_subcommand("tradeoff", "Measure speed against accuracy: the presets or knob values against the reference");
  trade->add_option("SCENE", xa.scene, "the .sdf file ('-' for standard input)")->required();
  trade->add_option("--knob", xa.knobs, "NAME=V1,V2,...: each value on the default preset instead of the presets (repeatable: one sweep each)");
  trade->add_option("--size", xa.size, "WIDTHxHEIGHT")->capture_default_str();
  trade->add_option("--backend", xa.backend, "gl or cpu: the renderer measured (the reference is always the CPU's, in double)")->capture_default_str();
  trade->add_option("-o,--output", xa.out, "the folder of the outputs (default: ./tradeoff-SCENE)");
  trade->add_option("--runs", xa.runs, "draws timed per config; the median is reported")
      ->transform(count_flag())
      ->capture_default_str();
  trade->add_option("--time", xa.time, "the time t")->transform(number_flag())->capture_default_str();
  trade->add_option("--set", xa.sets, "set a param: NAME=VALUE (repeatable)");
  add_shader_budget(trade, xa.shader_budget);

  std::vector<Command> commands = {add_glsl_command(app), add_html_command(app), add_mesh_command(app)};
  commands.push_back(add_man_command(app));

  for (CLI::App* cmd : {check, dump, eval, aud, rend, trace, prob, trade}) add_import_flag(cmd);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  try {
    refuse_empty_values(app);
    if (*check) return cmd_check(check_path, check_format);
    if (*dump) return cmd_dump(dump_path, stage, dump_half);
    if (*aud) return cmd_audit(aa);
    if (*eval) return cmd_eval(ea, eio);
    if (*list) return cmd_builtins();
    if (*knobs) return std::fputs(render::knob_table().c_str(), stdout) < 0 ? kInputError : kOk;
    if (*rend) return cmd_render(ra);
    if (*prob) return cmd_probe(pa);
    if (*trace) return cmd_trace(ta);
    if (*trade) return cmd_tradeoff(xa);
    for (const Command& c : commands)
      if (c.sub && *c.sub) return c.run();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sdfc: error: %s\n", terminal_text(e.message).c_str());
    return kUsage;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "sdfc: error: %s\n", terminal_text(e.message).c_str());
    return kInputError;
  }
  return kUsage;
}

}  // namespace

namespace {

// Every command's standard output, CLI11's --help and --version included
// (std::cout writes through stdio's buffer), is checked once at the end: a
// write that failed on the way (the stream's error flag), the last buffered
// bytes and the close. A failed write is an error however well the rest went:
// exit 1, unless the command had already failed. A close that fails with
// EBADF after no failed write is a standard output that was never open and
// never written to: not an error.
int finish_stdout(int rc) {
  bool failed = std::ferror(stdout) || !std::cout.good();
  int why = failed ? errno : 0;
  if (std::fflush(stdout) != 0) failed = true, why = errno;
  if (std::fclose(stdout) != 0 && !failed && errno != EBADF) failed = true, why = errno;
  if (!failed) return rc;
  std::fprintf(stderr, "sdfc: error: cannot write standard output: %s\n", why ? std::strerror(why) : "a write failed");
  return rc == kOk ? kInputError : rc;
}

}  // namespace

// Exit 70 is only for a generated shader that glslang or the driver rejects
// (and for a bug that throws); running out of memory on an input is an input
// error, and so is an output that cannot take the last buffered bytes.
int main(int argc, char** argv) {
  int rc = kOk;
  try {
    rc = run(argc, argv);
  } catch (const std::length_error&) {
    std::fprintf(stderr, "sdfc: error: the input asks for more memory than a string or array can hold\n");
    return kInputError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "sdfc: error: out of memory: the input needs more than this machine can give\n");
    return kInputError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sdfc: internal error: %s\n", e.what());
    return kInternal;
  }
  return finish_stdout(rc);
}
