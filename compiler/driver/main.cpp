// sdfc: the command line. Parses arguments, reads files, renders diagnostics
// and chooses the exit status: 0 success, 1 errors in the inputs (the scene
// or a points file), 2 usage errors.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "builtins.h"
#include "compile.h"
#include "interp.h"
#include "points.h"
#include "tape.h"

namespace {

using namespace sdf;

constexpr int kOk = 0, kInputError = 1, kUsage = 2;

struct UsageError {
  std::string message;
};

bool colour_stderr() { return isatty(2) && !std::getenv("NO_COLOR"); }

bool read_file(const std::string& path, std::string& out, std::string& why) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    out = ss.str();
    return true;
  }
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    why = std::strerror(errno);
    return false;
  }
  // Read straight into the string: the size is a hint (the file may change
  // under us, or be a pipe), so keep reading until the end either way.
  std::error_code ec;
  auto hint = std::filesystem::file_size(path, ec);
  out.assign(ec ? 0 : static_cast<size_t>(hint), '\0');
  size_t got = std::fread(out.data(), 1, out.size(), f);
  out.resize(got);
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  bool failed = std::ferror(f);
  if (failed) why = std::strerror(errno);
  std::fclose(f);
  return !failed;
}

// Compiles a scene file and prints its diagnostics; nullopt on any error.
std::optional<Compilation> load(const std::string& path, bool need_scene = true) {
  std::string text, why;
  if (!read_file(path, text, why)) {
    std::fprintf(stderr, "sdfc: error: cannot read '%s': %s\n", path.c_str(), why.c_str());
    return std::nullopt;
  }
  Compilation c = compile(path == "-" ? "<stdin>" : path, std::move(text));
  bool colour = colour_stderr();
  for (const Diagnostic& d : c.diags.all()) std::fputs(render(*c.source, d, colour).c_str(), stderr);
  if (c.diags.has_errors()) {
    int n = c.diags.error_count();
    std::fprintf(stderr, "%d error%s\n", n, n == 1 ? "" : "s");
    if (need_scene || !c.parsed) return std::nullopt;
  }
  return c;
}

struct EvalArgs {
  std::string scene;
  double time = 0;
  std::vector<std::string> sets;
  bool use_double = false;
  std::vector<std::string> at;
  std::string points;
};

// Applies --set NAME=V; unknown names and out-of-range values are usage errors.
std::vector<double> param_values(const Scene& scene, const std::vector<std::string>& sets) {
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
    double v = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v))
      throw UsageError{"--set " + name + ": '" + text + "' is not a finite number"};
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

template <class T>
int eval_points(const Scene& scene, const EvalArgs& args) {
  std::vector<double> params = param_values(scene, args.sets);
  Points<T> pts;
  if (!args.at.empty()) {
    for (const std::string& a : args.at) {
      T x, y, z;
      if (!parse_point(a, x, y, z)) throw UsageError{"--at expects X,Y,Z, got '" + a + "'"};
      pts.x.push_back(x);
      pts.y.push_back(y);
      pts.z.push_back(z);
    }
  } else {
    std::string text, why, err;
    if (!read_file(args.points, text, why)) {
      std::fprintf(stderr, "sdfc: error: cannot read '%s': %s\n", args.points.c_str(), why.c_str());
      return kInputError;
    }
    auto parsed = parse_points<T>(text, err);
    if (!parsed) {
      std::fprintf(stderr, "%s:%s\n", args.points == "-" ? "<stdin>" : args.points.c_str(), (" error: line " + err).c_str());
      return kInputError;
    }
    pts = std::move(*parsed);
  }
  Tape tape = make_tape(scene.ir, scene.root);
  Evaluator<T> ev(tape);
  ev.set_time(args.time);
  for (size_t i = 0; i < params.size(); ++i) ev.set_param(i, params[i]);
  std::vector<T> d(pts.size());
  ev.eval(pts.x.data(), pts.y.data(), pts.z.data(), pts.size(), d.data());
  std::string out;
  out.reserve(d.size() * 16);
  for (T v : d) format_distance(v, out);
  std::fwrite(out.data(), 1, out.size(), stdout);
  return kOk;
}

int cmd_check(const std::string& path) {
  auto c = load(path);
  return c ? kOk : kInputError;
}

int cmd_dump(const std::string& path, const std::string& stage) {
  auto c = load(path, stage != "ast");
  if (!c) return kInputError;
  if (stage == "ast") {
    std::fputs(ast::dump(c->program, *c->source).c_str(), stdout);
    return c->diags.has_errors() ? kInputError : kOk;
  }
  const Scene& s = *c->scene;
  if (stage == "ir") std::fputs(dump_ir(s.ir, s.root, s.param_names()).c_str(), stdout);
  else std::fputs(dump_tape(make_tape(s.ir, s.root), s.param_names()).c_str(), stdout);
  return kOk;
}

int cmd_eval(const EvalArgs& args) {
  if (args.at.empty() == args.points.empty()) throw UsageError{"eval needs exactly one of --at X,Y,Z... or --points FILE"};
  auto c = load(args.scene);
  if (!c) return kInputError;
  return args.use_double ? eval_points<double>(*c->scene, args) : eval_points<float>(*c->scene, args);
}

int cmd_builtins() {
  std::string group;
  for (const BuiltinDecl& d : builtins()) {
    if (group != d.group) {
      group = d.group;
      std::printf("%s%s:\n", group == "math" ? "" : "\n", group.c_str());
    }
    std::printf("  %s\n      %s\n", signature(d).c_str(), d.doc);
  }
  return kOk;
}

int run(int argc, char** argv) {
  CLI::App app{"sdfc: a compiler for signed distance field scenes"};
  app.set_version_flag("--version", std::string("sdfc ") + SDFC_VERSION);
  app.require_subcommand(1);

  std::string check_path;
  auto* check = app.add_subcommand("check", "Parse and check a scene; diagnostics on stderr");
  check->add_option("SCENE", check_path, "the .sdf file ('-' for standard input)")->required();

  std::string dump_path, stage = "ir";
  auto* dump = app.add_subcommand("dump", "Print a stage of the compilation as text");
  dump->add_option("--stage", stage, "ast, ir or tape")->check(CLI::IsMember({"ast", "ir", "tape"}))->capture_default_str();
  dump->add_option("SCENE", dump_path, "the .sdf file ('-' for standard input)")->required();

  EvalArgs ea;
  auto* eval = app.add_subcommand("eval", "Evaluate the scene's distance at points on the CPU");
  eval->add_option("SCENE", ea.scene, "the .sdf file ('-' for standard input)")->required();
  eval->add_option("--time", ea.time, "the time t")->capture_default_str();
  eval->add_option("--set", ea.sets, "set a param: NAME=VALUE (repeatable)");
  eval->add_flag("--double", ea.use_double, "evaluate in double precision (the reference)");
  eval->add_option("--at", ea.at, "points X,Y,Z (one or more)")->expected(1, -1);
  eval->add_option("--points", ea.points, "a file of points, three numbers per line ('-' for standard input)");

  auto* list = app.add_subcommand("builtins", "List the built-in functions with their parameters");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  try {
    if (*check) return cmd_check(check_path);
    if (*dump) return cmd_dump(dump_path, stage);
    if (*eval) return cmd_eval(ea);
    if (*list) return cmd_builtins();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sdfc: error: %s\n", e.message.c_str());
    return kUsage;
  }
  return kUsage;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sdfc: internal error: %s\n", e.what());
    return 70;
  }
}
