// Messages say what is true: operator chains, numbers out of float range,
// a byte order mark, columns in characters after non-ASCII text, points-file
// locations, and the cap on warnings.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <optional>

#include "test_util.h"

namespace sdf::test {
namespace {

std::string temp_file(const std::string& name, const std::string& text) {
  auto path = std::filesystem::temp_directory_path() / ("sdfc_msg_" + std::to_string(::getpid()) + "_" + name);
  write_file(path, text);
  return path.string();
}

// The one diagnostic of a compilation with this id, or a failure.
std::optional<Diagnostic> only(const Compilation& c, DiagId id) {
  std::optional<Diagnostic> found;
  int n = 0;
  for (const Diagnostic& d : c.diags.all())
    if (d.id == id) { found = d; ++n; }
  EXPECT_EQ(n, 1) << "diagnostics: " << testing::PrintToString(diag_codes(c));
  return n == 1 ? found : std::nullopt;
}

bool has(const Compilation& c, DiagId id) {
  for (const Diagnostic& d : c.diags.all())
    if (d.id == id) return true;
  return false;
}

LineCol where(const Compilation& c, const Diagnostic& d) { return c.source->line_col(d.span.begin); }

// "let a = 1 + 1 + ... + 1" with this many terms, and a scene that uses it.
std::string chain(int terms, const char* op) {
  std::string s = "let a = 1";
  for (int i = 1; i < terms; ++i) s += std::string(" ") + op + " 1";
  return s + "\nscene = sphere(a)\n";
}

// ---- operator chains ----

TEST(Messages, ASumOfMoreThan256TermsSaysSo) {
  EXPECT_TRUE(compile_ok(chain(256, "+")).scene);
  Compilation c = compile("t.sdf", chain(257, "+"));
  auto d = only(c, DiagId::E0202);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->message.find("a sum of more than 256 terms"), std::string::npos) << d->message;
  EXPECT_NE(d->message.find("the limit on operator chains is 255 operators"), std::string::npos) << d->message;
  EXPECT_EQ(d->message.find("nested"), std::string::npos) << d->message;
  // It points at the 256th operator: the first is at column 11, then one
  // every 4 columns; a note points at the first term.
  EXPECT_EQ(where(c, *d).col, 11u + 4 * 255);
  ASSERT_EQ(d->notes.size(), 1u);
  EXPECT_EQ(c.source->line_col(d->notes[0].span.begin).col, 9u);
}

TEST(Messages, AProductAndMixedSignsCountAsOneChainEach) {
  // a - b + c is one chain; so is a * b / c.
  std::string mixed = "let a = 0";
  for (int i = 0; i < 256; ++i) mixed += i % 2 ? " + 0" : " - 0";
  mixed += "\nscene = sphere(1) + a\n";
  auto d = only(compile("t.sdf", mixed), DiagId::E0202);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->message.find("a sum of more than 256 terms"), std::string::npos) << d->message;

  auto product = [](int factors) {
    std::string s = "scene = sphere(1";
    for (int i = 1; i < factors; ++i) s += i % 2 ? " * 1" : " / 1";
    return s + ")\n";
  };
  // Inside sphere( ) the call is one more level: 255 factors fit, and a
  // chain of 257 is too long whatever surrounds it.
  EXPECT_TRUE(compile_ok(product(255)).scene);
  Compilation over = compile("t.sdf", product(257));
  d = only(over, DiagId::E0202);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->message.find("a product of more than 256 factors"), std::string::npos) << d->message;
}

TEST(Messages, NestingThatAChainPushesOverTheLimitNamesBoth) {
  // 256 factors are a legal chain, but inside sphere( ) they make 257 levels.
  std::string s = "scene = sphere(1";
  for (int i = 1; i < 256; ++i) s += " * 1";
  auto d = only(compile("t.sdf", s + ")\n"), DiagId::E0202);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->message.find("nesting limit is 256 levels"), std::string::npos) << d->message;
  EXPECT_NE(d->message.find("each operator of a chain"), std::string::npos) << d->message;
}

TEST(Messages, RunsOfSignsAndDotsAreChainsToo) {
  auto signs = [](int n) {
    std::string s = "scene = sphere(1) + ";
    for (int i = 0; i < n; ++i) s += "- ";
    return s + "1\n";
  };
  EXPECT_FALSE(has(compile("t.sdf", signs(254)), DiagId::E0202));
  auto d = only(compile("t.sdf", signs(300)), DiagId::E0202);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->message.find("more than 255 signs in a row"), std::string::npos) << d->message;

  auto dots = [](int n) {
    std::string s = "scene = sphere(p";
    for (int i = 0; i < n; ++i) s += ".x";
    return s + ")\n";
  };
  EXPECT_FALSE(has(compile("t.sdf", dots(254)), DiagId::E0202));
  d = only(compile("t.sdf", dots(300)), DiagId::E0202);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->message.find("more than 255 '.' in one chain"), std::string::npos) << d->message;
}

// ---- numbers ----

TEST(Messages, NumbersTooSmallForAFloatReadAsZeroWithAWarning) {
  for (const char* tiny : {"1e-999", "1e-50", "7e-46", "0.5e-45"}) {
    Compilation c = compile("t.sdf", std::string("let a = ") + tiny + "\nscene = sphere(1) + a\n");
    auto d = only(c, DiagId::W0003);
    ASSERT_TRUE(d.has_value()) << tiny;
    EXPECT_NE(d->message.find("underflows a float (the smallest is about 1.4e-45): it reads as 0"), std::string::npos) << d->message;
    EXPECT_EQ(where(c, *d).line, 1u);
    EXPECT_EQ(where(c, *d).col, 9u);
  }
  // Zero, however written, and denormals that float keeps, are numbers.
  for (const char* fine : {"0e-999", "0.0", "1e-40", "1.5e-45", "1e-38"}) {
    Compilation c = compile("t.sdf", std::string("scene = sphere(1) + ") + fine + "\n");
    EXPECT_TRUE(c.diags.all().empty()) << fine << ": " << testing::PrintToString(diag_codes(c));
  }
}

TEST(Messages, NumbersTooLargeForAFloatSaySo) {
  for (const char* big : {"1e39", "1e999", "3.5e38"}) {
    auto d = only(compile("t.sdf", std::string("scene = sphere(") + big + ")\n"), DiagId::E0104);
    ASSERT_TRUE(d.has_value()) << big;
    EXPECT_NE(d->message.find("is beyond the range of a float (about 3.4e38)"), std::string::npos) << d->message;
  }
}

// ---- byte order mark ----

TEST(Messages, AByteOrderMarkAtTheStartIsSkipped) {
  const std::string bom = "\xEF\xBB\xBF";
  EXPECT_TRUE(compile_ok(bom + "scene = sphere(1)\n").scene);
  Compilation c = compile("t.sdf", bom + "scene = sphere(q)\n");
  auto d = only(c, DiagId::E0301);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(where(c, *d).line, 1u);
  EXPECT_EQ(where(c, *d).col, 16u);
  EXPECT_EQ(render_diagnostic(*c.source, *d, false),
            "t.sdf:1:16: error[E0301]: unknown name 'q'\n"
            " 1 | scene = sphere(q)\n"
            "   |                ^\n");
  EXPECT_EQ(run_sdfc("check " + temp_file("bom.sdf", bom + "scene = sphere(1)\n")), 0);

  // Anywhere else it is an invisible character, and the message names it.
  Compilation mid = compile("t.sdf", "scene = sphere(1)" + bom + "\n");
  d = only(mid, DiagId::E0101);
  ASSERT_TRUE(d.has_value());
  EXPECT_NE(d->message.find("U+FEFF (a byte order mark)"), std::string::npos) << d->message;
  EXPECT_EQ(where(mid, *d).col, 18u);
}

// ---- columns in characters ----

TEST(Messages, ColumnsCountCharactersAfterNonAsciiText) {
  // Full text: the column and the caret after 'é' and '→' in a comment.
  Compilation c = compile("scene.sdf", "/* é → */ scene = sphere(q)\n");
  auto d = only(c, DiagId::E0301);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(render_diagnostic(*c.source, *d, false),
            "scene.sdf:1:26: error[E0301]: unknown name 'q'\n"
            " 1 | /* é → */ scene = sphere(q)\n"
            "   |                          ^\n");
}

TEST(Messages, CaretLinesKeepTabsAndWideCharacters) {
  Compilation tabs = compile("t.sdf", "\t/*\té */\tscene = sphere(q)\n");
  auto d = only(tabs, DiagId::E0301);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(where(tabs, *d).col, 25u);  // a tab is one character
  EXPECT_EQ(render_diagnostic(*tabs.source, *d, false),
            "t.sdf:1:25: error[E0301]: unknown name 'q'\n"
            " 1 | \t/*\té */\tscene = sphere(q)\n"
            "   | \t  \t    \t" + std::string(15, ' ') + "^\n");
  // East Asian wide characters take two columns of a terminal.
  Compilation wide = compile("t.sdf", "/* 日本 */ scene = sphere(qq)\n");
  d = only(wide, DiagId::E0301);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(where(wide, *d).col, 25u);
  EXPECT_EQ(render_diagnostic(*wide.source, *d, false),
            "t.sdf:1:25: error[E0301]: unknown name 'qq'\n"
            " 1 | /* 日本 */ scene = sphere(qq)\n"
            "   | " + std::string(26, ' ') + "^^\n");
}

TEST(Messages, InvalidUtf8IsLocatedInCharacters) {
  Compilation c = compile("t.sdf", "// é\xFF\n");
  auto d = only(c, DiagId::E0001);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(where(c, *d).col, 5u);
  EXPECT_EQ(render_diagnostic(*c.source, *d, false),
            "t.sdf:1:5: error[E0001]: invalid UTF-8: the file must be UTF-8 text\n"
            " 1 | // é?\n"
            "   |     ^\n");
}

TEST(Messages, ALongLineShowsAWindowAroundTheSpan) {
  std::string pad(5000, ' ');
  Compilation c = compile("t.sdf", "scene = sphere(1)" + pad + "+ qq" + pad + "\n");
  auto d = only(c, DiagId::E0301);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(where(c, *d).col, 17u + 5000 + 3);
  std::string text = render_diagnostic(*c.source, *d, false);
  EXPECT_LT(text.size(), 400u) << text;
  // The caret line ends with the carets, right under 'qq'.
  size_t caret_line = text.rfind("   | ");
  size_t carets = text.find("^^", caret_line);
  ASSERT_NE(carets, std::string::npos) << text;
  size_t source_line = text.find(" 1 | ");
  EXPECT_EQ(text.substr(source_line + (carets - caret_line), 2), "qq") << text;
  EXPECT_NE(text.find(" 1 | ..."), std::string::npos) << text;
}

// ---- characters that cannot start a token ----

TEST(Messages, UnexpectedCharactersSayWhatToWrite) {
  struct Case { const char* text; const char* words; uint32_t col, len; };
  for (const Case& k : {
           Case{"scene = sphere(1) \xE2\x88\x92 1\n", "U+2212 (a minus sign): write '-'", 19, 3},
           Case{"scene = sphere(1) \xE2\x80\x8B\n", "zero width space", 19, 3},
           Case{"scene = sphere(1) ^ 2\n", "use pow(x, y)", 19, 1},
           Case{"# a comment\nscene = sphere(1)\n", "comments start with '//'", 1, 1},
           Case{"let \xCE\xBB = 1\nscene = sphere(1)\n", "outside comments a scene is ASCII", 5, 2},
           Case{"scene = sphere(1) $$$ \n", "'$'", 19, 3},  // one error for the run
       }) {
    Compilation c = compile("t.sdf", k.text);
    auto d = only(c, DiagId::E0101);
    ASSERT_TRUE(d.has_value()) << k.text;
    EXPECT_NE(d->message.find(k.words), std::string::npos) << d->message;
    EXPECT_EQ(where(c, *d).col, k.col) << k.text;
    EXPECT_EQ(d->span.end - d->span.begin, k.len) << k.text;
  }
  // An operator lookalike reads as the operator: one mistake, one error.
  EXPECT_EQ(diag_codes(compile("t.sdf", "scene = sphere(2 \xE2\x88\x92 1)\n")), std::vector<std::string>{"E0101"});
}

// ---- points files ----

TEST(Messages, PointsFileErrorsGiveLineAndColumn) {
  std::string scene = temp_file("sphere.sdf", "scene = sphere(1)\n");
  struct Case { const char* text; const char* want; };
  for (const Case& k : {
           Case{"0 0 0\n# é\n 1, é 2\n", ":3:5: error: 'é' is not a number"},
           Case{"1 2x 3\n", ":1:3: error: '2x' is not a number"},
           Case{"1 2\n", ":1:4: error: expected three numbers (x y z, separated by spaces or commas), found 2"},
           Case{"1 2 3 4 # four\n", ":1:7: error: a fourth number '4'"},
           Case{"1,,2,3\n", ":1:2: error: a comma with no number after it"},
           Case{"1, 2, 3,\n", ":1:8: error: a comma with no number after it"},
       }) {
    std::string points = temp_file("points.txt", k.text), err;
    EXPECT_EQ(run_sdfc("eval " + scene + " --points " + points, nullptr, &err), 1) << k.text;
    EXPECT_NE(err.find(points + k.want), std::string::npos) << err;
  }
  std::string out;
  EXPECT_EQ(run_sdfc("eval " + scene + " --points " + temp_file("bom.txt", "\xEF\xBB\xBF" "2 0 0\n"), &out), 0);
  EXPECT_EQ(out, "1\n");
}

TEST(Messages, PointsThatUnderflowReadAsZero) {
  std::string scene = temp_file("sphere.sdf", "scene = sphere(1)\n"), out;
  for (const char* prec : {"", " --double"}) {
    EXPECT_EQ(run_sdfc("eval " + scene + prec + " --at 1e-999,-1e-999,0 --at inf,0,0", &out), 0);
    EXPECT_EQ(out, "-1\ninf\n") << prec;
  }
}

// ---- the cap on warnings ----

TEST(Messages, TheSinkKeepsFiftyWarningsAndCountsTheRest) {
  DiagSink sink;
  for (uint32_t i = 0; i < 80; ++i) sink.report(DiagId::W0002, {i, i + 1}, "unused");
  sink.report(DiagId::W0002, {70, 71}, "unused");  // the same again is not counted twice
  EXPECT_EQ(sink.all().size(), 50u);
  EXPECT_EQ(sink.dropped_warnings(), 30);
  EXPECT_TRUE(sink.report(DiagId::E0301, {0, 1}, "an error still counts"));
  EXPECT_EQ(sink.error_count(), 1);
  Source src("t.sdf", std::string(100, 'a'));
  std::string text = render_all(src, sink, false);
  EXPECT_NE(text.find("\n... and 30 more warnings\n"), std::string::npos);
}

TEST(Messages, TwoHundredThousandUnusedLetsPrintFiftyWarnings) {
  std::string text;
  for (int i = 0; i < 200000; ++i) text += "let a" + std::to_string(i) + " = " + std::to_string(i) + "\n";
  text += "scene = sphere(1)\n";
  std::string path = temp_file("unused.sdf", text), err;
  double before = children_cpu_seconds();
  EXPECT_EQ(run_sdfc("check " + path, nullptr, &err), 0);
  double cpu = children_cpu_seconds() - before;
  size_t shown = 0;
  for (size_t at = err.find("warning[W0002]"); at != std::string::npos; at = err.find("warning[W0002]", at + 1)) ++shown;
  EXPECT_EQ(shown, 50u);
  EXPECT_NE(err.find("... and 199950 more warnings\n"), std::string::npos) << err.substr(err.size() - 200);
  EXPECT_LT(err.size(), 20000u);
  // The sink's duplicate search was linear: 22 s of CPU here before, 1.5 s now.
  EXPECT_LT(cpu, 12.0);
}

// Settings blocks: the full text of the errors a user meets first.
TEST(Messages, BlockErrorsNameTheEntryTheBlockAndTheFix) {
  Compilation c = compile("s.sdf", "camera {\n  fvo = 40\n}\nmaterial red { color = vec3(1, 0, 0) }\n"
                                   "scene = paint(sphere(1), rde)\n");
  std::string text;
  for (const Diagnostic& d : c.diags.all()) text += render_diagnostic(*c.source, d, false);
  EXPECT_EQ(text,
            "s.sdf:2:3: error[E0310]: camera has no entry 'fvo' (did you mean 'fov'?)\n"
            " 2 |   fvo = 40\n"
            "   |   ^^^\n"
            "  note: the entries of camera are eye, target, up, fov\n"
            "s.sdf:5:26: error[E0314]: unknown material 'rde' (did you mean 'red'?)\n"
            " 5 | scene = paint(sphere(1), rde)\n"
            "   |                          ^^^\n");
  Compilation later = compile("s.sdf", "scene = paint(sphere(1), red)\nmaterial red { color = vec3(1, 0, 0) }\n");
  auto d = only(later, DiagId::E0314);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->notes.size(), 1u);
  EXPECT_EQ(d->notes[0].message, "material 'red' is defined later, here; a material must come before its use");
  EXPECT_EQ(later.source->line_col(d->notes[0].span.begin).line, 2u);
  Compilation p = compile("s.sdf", "let wave = sin(p.x)\nlight { intensity = 2 + wave }\nscene = sphere(1)\n");
  auto e = only(p, DiagId::E0409);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->message, "entry 'intensity' of light is computed once per frame, so it cannot depend on the point p");
}

}  // namespace
}  // namespace sdf::test
