// The documented limits are the program's: every row of docs/limits.md's
// table is checked against the constants the code enforces (a changed or renamed
// constant fails here, and so does a row the test does not know), and the
// statements the issue found untrue are checked against what the program
// does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <regex>
#include <sstream>

#include "blocks.h"
#include "compile.h"
#include "input.h"
#include "points.h"
#include "render_cmd.h"
#include "shader.h"
#include "shader_budget.h"
#include "test_util.h"

namespace sdf::test {
namespace {

struct LimitRow {
  std::string limit, value, id;
};

// The rows of the table of docs/limits.md, cells trimmed.
std::vector<LimitRow> limits_table() {
  std::string page = read_file(source_dir() + "/docs/limits.md");
  EXPECT_TRUE(page.starts_with("# Limits\n")) << "docs/limits.md is not the Limits page";
  std::vector<LimitRow> rows;
  std::istringstream in(page);
  std::string line;
  std::regex row(R"(^\|\s*(.*?)\s*\|\s*(.*?)\s*\|\s*(.*?)\s*\|$)");
  bool seen = false;
  while (std::getline(in, line)) {
    std::smatch m;
    if (line.starts_with("|---")) continue;  // the header's rule
    if (!std::regex_match(line, m, row)) {
      if (seen) break;  // the table ended
      continue;
    }
    seen = true;
    if (m[1] != "limit") rows.push_back({m[1], m[2], m[3]});
  }
  return rows;
}

// Whether text quotes n as a whole number: "65536" or "65,536", not as a
// part of a longer number.
bool quotes(const std::string& text, long long n) {
  std::string plain = std::to_string(n), grouped;
  for (size_t i = 0; i < plain.size(); ++i) {
    if (i > 0 && (plain.size() - i) % 3 == 0) grouped += ',';
    grouped += plain[i];
  }
  for (const std::string& form : {plain, grouped}) {
    std::regex whole("(^|[^0-9.,])" + form + "($|[^0-9.,]|[.,]([^0-9]|$))");
    if (std::regex_search(text, whole)) return true;
  }
  return false;
}

struct Expected {
  std::string limit;  // the start of the row's first cell
  std::vector<long long> numbers;
  std::string id;
};

long long mib(size_t bytes) { return static_cast<long long>(bytes >> 20); }

std::vector<Expected> expected_rows() {
  CompileOptions o;
  const EntryDecl* steps = find_entry(BlockKind::Render, "steps");
  EXPECT_NE(steps, nullptr);
  Compilation sphere = compile_ok("scene = sphere(1)\n");
  return {
      {"source size", {mib(o.max_source_bytes)}, "E0002"},
      {"name or number length", {static_cast<long long>(o.lex.max_token_length)}, "E0105"},
      {"nesting of expressions and blocks", {o.parse.max_depth}, "E0202"},
      {"operators in one chain", {o.parse.max_depth - 1, o.parse.max_depth - 2}, "E0202"},
      {"definitions referring to each other", {o.check.max_eval_depth, o.parse.max_depth - 1}, "E0506"},
      {"parameters of a function", {o.check.max_fn_params}, "E0509"},
      {"trips of one `for` loop", {o.check.max_loop_trips}, "E0502"},
      {"trips of all loops together", {o.check.max_total_trips}, "E0507"},
      {"work of the checker", {o.check.max_eval_steps}, "E0508"},
      {"IR nodes after unrolling", {static_cast<long long>(o.ir.max_nodes)}, "E0503"},
      {"errors reported", {DiagSink::max_errors}, "E0204"},
      {"warnings printed", {DiagSink::max_warnings}, ""},
      {"points file", {mib(kMaxPointsLine), mib(kMaxPointsBytes)}, "exit 1"},
      {"shader size for `render`, `probe` and `html`", {static_cast<long long>(kHardInlinedLines)}, "exit 1"},
      {"image size", {driver::kMaxImageSide, driver::kMaxImagePixels >> 20}, "exit 2"},
      {"frames of an animation", {driver::kMaxFrames}, "exit 2"},
      {"raymarch steps per pixel",
       {static_cast<long long>(steps ? steps->range.lo : 0), static_cast<long long>(steps ? steps->range.hi : 0),
        static_cast<long long>(steps ? steps->def[0] : 0)},
       "E0501"},
      {"loop iterations per pixel",
       {static_cast<long long>(render::loop_iterations({}, &*sphere.scene)), static_cast<long long>(render::kLlvmpipeLoopLimit)},
       "warning"},
      {"lights", {kMaxLights}, "E0510"},
      {"imported files", {o.imports.max_files, o.imports.max_depth, mib(o.imports.max_total_bytes)}, "E0006, E0002"},
  };
}

TEST(Readme, LimitsTableQuotesTheProgramsConstants) {
  std::vector<LimitRow> rows = limits_table();
  std::vector<Expected> want = expected_rows();
  ASSERT_FALSE(rows.empty());
  for (const LimitRow& r : rows) {
    auto e = std::find_if(want.begin(), want.end(), [&](const Expected& w) { return r.limit.starts_with(w.limit); });
    if (e == want.end()) {
      ADD_FAILURE() << "a row this test does not check (add its constants here): " << r.limit;
      continue;
    }
    for (long long n : e->numbers) EXPECT_TRUE(quotes(r.value, n)) << r.limit << ": does not quote " << n << " in '" << r.value << "'";
    EXPECT_EQ(r.id, e->id) << r.limit;
  }
  for (const Expected& e : want)
    EXPECT_TRUE(std::any_of(rows.begin(), rows.end(), [&](const LimitRow& r) { return r.limit.starts_with(e.limit); }))
        << "no row for " << e.limit;
}

TEST(Readme, QuotesAreWholeNumbers) {
  EXPECT_TRUE(quotes("1 to 4096 (default 192)", 4096));
  EXPECT_TRUE(quotes("65,536", 65536));
  EXPECT_TRUE(quotes("after 65,535 iterations", 65535));
  EXPECT_FALSE(quotes("65,5366", 65536));
  EXPECT_FALSE(quotes("14096", 4096));
  EXPECT_FALSE(quotes("4096.5", 4096));
}

// The steps row: E0501 is the entry's range; the loop budget over
// llvmpipe's limit is only a warning of render, which check does not give.
TEST(Readme, StepsRangeIsAnErrorTheLoopBudgetAWarning) {
  EXPECT_EQ(diag_codes(compile("s.sdf", "render { steps = 4097 }\nscene = sphere(1)\n")), std::vector<std::string>{"E0501"});
  Compilation c = compile_ok("render { steps = 4096; aa = 8 }\nscene = sphere(1)\n");
  EXPECT_TRUE(diag_codes(c).empty());
  std::string scene = (std::filesystem::temp_directory_path() / ("sdfc_readme_" + std::to_string(::getpid()) + ".sdf")).string();
  write_file(scene, "render { steps = 4096; aa = 8 }\nscene = sphere(1)\n");
  EXPECT_EQ(run_sdfc("check " + scene), 0);
  std::string err;
  EXPECT_EQ(run_sdfc("render " + scene + " --backend cpu --size 2x2 -o /dev/null", nullptr, &err), 0) << err;
  EXPECT_NE(err.find("llvmpipe silently stops a shader after " + std::to_string(render::kLlvmpipeLoopLimit)), std::string::npos) << err;
  std::filesystem::remove(scene);
}

// "Number literals must fit a float": what docs/language.md's line says of
// 1e-999 and 1e39 is what the checker gives them.
TEST(Readme, LiteralsTooSmallOrLargeAreAsDocumented) {
  std::string page = read_file(source_dir() + "/docs/language.md");
  size_t at = page.find("- Number literals must fit a float");
  ASSERT_NE(at, std::string::npos);
  std::string line = page.substr(at, page.find("\n- ", at + 1) - at);
  for (const char* tiny : {"1e-50", "1e-999"}) {
    EXPECT_EQ(diag_codes(compile("s.sdf", std::string("scene = sphere(1 + ") + tiny + ")\n")), std::vector<std::string>{"W0003"});
    EXPECT_NE(line.find(std::string("`") + tiny + "`"), std::string::npos) << line;
  }
  EXPECT_NE(line.find("W0003"), std::string::npos) << line;
  EXPECT_EQ(diag_codes(compile("s.sdf", "scene = sphere(1e39)\n")), std::vector<std::string>{"E0104"});
  EXPECT_NE(line.find("E0104"), std::string::npos) << line;
}

}  // namespace
}  // namespace sdf::test
