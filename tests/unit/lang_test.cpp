// The annotated scene suite: every tests/lang/**/*.sdf states what it expects
// in comments, and this one runner checks it.
//
//   // expect: X, Y, Z -> D [~ TOL]   distance at a point, float and double
//   ... // error: E0301 [E0405...]  the diagnostics reported on this line
//   ... // warning: W0002
//   // set: NAME=VALUE              a param value for the expectations
//   // time: T                      the time t for the expectations
//   // root: NAME [at X, Y, Z] -> V[, V, V] [~ TOL]
//                                   a root's components (scene.h) at the
//                                   point (default 0, 0, 0), float and double
//   // no root: NAME                the scene has no such root
//   // glsl-contains: TEXT          the scene's part of the gl330 shader (what
//                                   `sdfc render` draws: its uniforms, helpers,
//                                   map() and other functions, before the
//                                   main's marker) holds TEXT
//   // ir-contains: TEXT            the IR dump (`sdfc dump --stage ir`)
//                                   holds TEXT
//
// TEXT runs to the end of the line; `\n` in it is a line break, so a case
// can pin a function's first lines (SSA names are local to each function:
// glsl.h). These pin what a whole-output golden would, one fact at a time.
//
// A file may import others; files in a folder named lib are such libraries,
// not cases (they need no scene).
//
// A file's diagnostics must be exactly the ones it annotates (by id and
// line), and a file that expects distances must compile cleanly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>

#include "input.h"
#include "ir_dump.h"
#include "tape.h"
#include "targets.h"
#include "test_util.h"

namespace sdf::test {
namespace {

struct PointExpect {
  int line;
  double x, y, z, d, tol;
};

struct RootExpect {
  int line;
  std::string name;
  double x, y, z;
  std::vector<double> values;
  double tol;
};

// A string the shader or the IR dump must contain.
struct TextExpect {
  int line;
  std::string text;
};

struct Expectations {
  std::vector<PointExpect> points;
  std::vector<TextExpect> glsl, ir;
  std::vector<RootExpect> roots;
  std::vector<std::string> no_roots;
  std::multiset<std::pair<int, std::string>> diags;  // (line, id)
  std::vector<std::pair<std::string, double>> sets;
  double time = 0;
};

// TEXT with each `\n` a line break.
std::string unescape_newlines(std::string text) {
  for (size_t at = 0; (at = text.find("\\n", at)) != std::string::npos; ++at) text.replace(at, 2, "\n");
  return text;
}

Expectations parse_expectations(const std::string& text) {
  Expectations e;
  static const std::regex expect_re(
      R"(//\s*expect:\s*([-+.\deE]+|[-+]?inf)\s*,\s*([-+.\deE]+)\s*,\s*([-+.\deE]+)\s*->\s*([-+.\deEinfa]+)(\s*~\s*([-+.\deE]+))?)");
  static const std::regex diag_re(R"(//\s*(error|warning):\s*((?:[EW]\d{4}\s*)+))");
  static const std::regex set_re(R"(//\s*set:\s*(\w+)\s*=\s*([-+.\deE]+))");
  static const std::regex time_re(R"(//\s*time:\s*([-+.\deE]+))");
  static const std::regex root_re(
      R"(//\s*root:\s*([\w.]+)(?:\s+at\s+([-+.\deE]+)\s*,\s*([-+.\deE]+)\s*,\s*([-+.\deE]+))?\s*->\s*([-+.\deE]+(?:\s*,\s*[-+.\deE]+)*)(\s*~\s*([-+.\deE]+))?)");
  static const std::regex no_root_re(R"(//\s*no root:\s*([\w.]+))");
  static const std::regex contains_re(R"(//\s*(glsl|ir)-contains:\s*(.*\S))");
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (std::regex_search(line, m, expect_re))
      e.points.push_back({n, std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4]),
                          m[6].matched ? std::stod(m[6]) : 1e-5});
    for (std::sregex_iterator it(line.begin(), line.end(), diag_re), end; it != end; ++it) {
      std::istringstream ids((*it)[2]);
      std::string id;
      while (ids >> id) e.diags.insert({n, id});
    }
    if (std::regex_search(line, m, set_re)) e.sets.push_back({m[1], std::stod(m[2])});
    if (std::regex_search(line, m, time_re)) e.time = std::stod(m[1]);
    if (std::regex_search(line, m, root_re)) {
      RootExpect r{n, m[1], 0, 0, 0, {}, m[7].matched ? std::stod(m[7]) : 1e-5};
      if (m[2].matched) r = {n, m[1], std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), {}, r.tol};
      std::string vals = m[5];
      std::replace(vals.begin(), vals.end(), ',', ' ');
      std::istringstream vs(vals);
      for (double v; vs >> v;) r.values.push_back(v);
      e.roots.push_back(r);
    }
    if (std::regex_search(line, m, no_root_re)) e.no_roots.push_back(m[1]);
    if (std::regex_search(line, m, contains_re))
      (m[1] == "glsl" ? e.glsl : e.ir).push_back({n, unescape_newlines(m[2])});
  }
  return e;
}

// Params at their defaults or as the file sets them, and the file's time.
template <class T>
void configure(Evaluator<T>& ev, const Scene& s, const Expectations& want) {
  for (size_t i = 0; i < s.params.size(); ++i) {
    double v = s.params[i].value;
    for (auto& [name, value] : want.sets)
      if (name == s.params[i].name) v = value;
    ev.set_param(i, v);
  }
  ev.set_time(want.time);
}

// One root's components at a point, float and double, params and time as
// the file sets them.
void check_root(const Scene& s, const Expectations& want, const RootExpect& re, const std::string& path) {
  const Root* root = s.find_root(re.name);
  ASSERT_NE(root, nullptr) << path << ":" << re.line << ": no root " << re.name;
  ASSERT_EQ(static_cast<size_t>(root->size()), re.values.size()) << path << ":" << re.line << ": " << re.name;
  std::vector<NodeId> nodes(root->nodes.begin(), root->nodes.begin() + root->size());
  Tape tape = make_tape(s.ir, nodes);
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  configure(ef, s, want);
  configure(ed, s, want);
  std::vector<float> xf{static_cast<float>(re.x)}, yf{static_cast<float>(re.y)}, zf{static_cast<float>(re.z)};
  std::vector<double> xd{re.x}, yd{re.y}, zd{re.z};
  std::vector<float> of(3);
  std::vector<double> od(3);
  float* fo[3] = {&of[0], &of[1], &of[2]};
  double* dout[3] = {&od[0], &od[1], &od[2]};
  ef.eval_all(xf.data(), yf.data(), zf.data(), 1, fo);
  ed.eval_all(xd.data(), yd.data(), zd.data(), 1, dout);
  for (size_t k = 0; k < re.values.size(); ++k) {
    double tol = re.tol + 1e-6 * std::fabs(re.values[k]);
    EXPECT_NEAR(of[k], re.values[k], tol) << path << ":" << re.line << " " << re.name << "[" << k << "] (float)";
    EXPECT_NEAR(od[k], re.values[k], tol) << path << ":" << re.line << " " << re.name << "[" << k << "] (double)";
  }
}

// The glsl-contains and ir-contains lines against the gl330 shader's scene
// part and the IR dump.
void check_texts(const Scene& s, const Expectations& want, const std::string& path) {
  if (!want.glsl.empty()) {
    std::string source = render::emit_target(s, render::scene_settings(s), render::Target::Gl330).source;
    std::string part = source.substr(0, source.find(main_marker("render")));
    for (const TextExpect& t : want.glsl)
      EXPECT_NE(part.find(t.text), std::string::npos) << path << ":" << t.line << ": the gl330 shader has no\n"
                                                      << t.text << "\nin\n" << part;
  }
  if (want.ir.empty()) return;
  std::string ir = dump_ir(s);
  for (const TextExpect& t : want.ir)
    EXPECT_NE(ir.find(t.text), std::string::npos) << path << ":" << t.line << ": the IR dump has no\n"
                                                  << t.text << "\nin\n" << ir;
}

class LangTest : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(LangTest, MeetsItsAnnotations) {
  const auto& path = GetParam();
  std::string text = read_file(path);
  Expectations want = parse_expectations(text);
  // imports are read as the driver reads them, beside the file
  CompileOptions options;
  options.imports = {.search_dirs = {}, .reader = read_import, .main_identity = file_identity(path.string())};
  Compilation c = compile(path.string(), text, options);

  std::multiset<std::pair<int, std::string>> got;
  std::string rendered;
  for (const Diagnostic& d : c.diags.all()) {
    got.insert({static_cast<int>(c.source->line_col(d.span.begin).line), diag_info(d.id).code});
    rendered += render_diagnostic(*c.source, d, false);
  }
  EXPECT_EQ(got, want.diags) << "diagnostics of " << path << ":\n" << rendered;
  bool compiles = !want.points.empty() || !want.roots.empty() || !want.no_roots.empty() || !want.glsl.empty() ||
                  !want.ir.empty();
  if (!compiles) return;
  ASSERT_TRUE(c.scene) << path << " expects distances but does not compile:\n" << rendered;

  const Scene& s = *c.scene;
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  configure(ef, s, want);
  configure(ed, s, want);
  for (const PointExpect& pe : want.points) {
    double df = ef.eval_one(static_cast<float>(pe.x), static_cast<float>(pe.y), static_cast<float>(pe.z));
    double dd = ed.eval_one(pe.x, pe.y, pe.z);
    double tol = pe.tol + 1e-6 * std::fabs(pe.d);
    if (std::isinf(pe.d)) {
      EXPECT_EQ(df, pe.d) << path << ":" << pe.line;
      EXPECT_EQ(dd, pe.d) << path << ":" << pe.line;
      continue;
    }
    EXPECT_NEAR(df, pe.d, tol) << path << ":" << pe.line << " (float)";
    EXPECT_NEAR(dd, pe.d, tol) << path << ":" << pe.line << " (double)";
  }
  for (const std::string& name : want.no_roots) EXPECT_EQ(s.find_root(name), nullptr) << path << ": root " << name;
  for (const RootExpect& re : want.roots) check_root(s, want, re, path.string());
  check_texts(s, want, path.string());
}

// files_under leaves out the libraries (in folders named lib) that cases import.
std::vector<std::filesystem::path> lang_files() { return files_under(source_dir() + "/tests/lang", ".sdf"); }

std::string test_name(const testing::TestParamInfo<std::filesystem::path>& info) {
  std::string rel = std::filesystem::relative(info.param, source_dir() + "/tests/lang").replace_extension().string();
  for (char& ch : rel)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return rel;
}

INSTANTIATE_TEST_SUITE_P(Lang, LangTest, testing::ValuesIn(lang_files()), test_name);

TEST(LangSuite, HasFilesForEveryFeatureFolder) {
  // tests/README.md lists the folders; each must hold at least one case.
  for (const char* dir : {"syntax", "names", "types", "values", "shapes", "combine", "instance", "repeat",
                          "distort", "detail", "functions", "loops", "params", "errors", "blocks", "materials", "import",
                          "emit"})
    EXPECT_FALSE(files_under(source_dir() + "/tests/lang/" + dir, ".sdf").empty()) << dir;
}

}  // namespace
}  // namespace sdf::test
