#include <gtest/gtest.h>

#include "compile.h"
#include "test_util.h"

namespace sdf::test {
namespace {

std::string ast_of(const std::string& text) {
  Compilation c = compile("t.sdf", text);
  EXPECT_TRUE(c.parsed);
  return ast::dump(c.program, *c.source);
}

TEST(Parser, PrecedenceAndAssociativity) {
  EXPECT_EQ(ast_of("scene = 1 - 2 * -p.x"),
            "scene @1:1\n"
            "  binary - @1:9\n"
            "    number 1 @1:9\n"
            "    binary * @1:13\n"
            "      number 2 @1:13\n"
            "      unary - @1:17\n"
            "        swizzle .x @1:18\n"
            "          name p @1:18\n");
}

TEST(Parser, CallsWithNamedArgumentsAndLoops) {
  std::string a = ast_of("scene = smooth_union(for i in 0..2 { sphere(i) }, k: 0.1)");
  EXPECT_NE(a.find("call smooth_union"), std::string::npos);
  EXPECT_NE(a.find("for i"), std::string::npos);
  EXPECT_NE(a.find("arg k"), std::string::npos);
}

TEST(Parser, OneErrorPerBrokenStatement) {
  Compilation c = compile("t.sdf", "let a = )\nlet b = (\nlet c = 1 +\nscene = sphere(1)\n");
  std::vector<std::string> codes = diag_codes(c);
  EXPECT_EQ(codes, (std::vector<std::string>{"E0201", "E0201", "E0201"}));
}

TEST(Parser, DeepNestingIsAnErrorNotACrash) {
  for (int depth : {300, 5000, 100000}) {
    std::string text = "scene = " + std::string(static_cast<size_t>(depth), '(') + "1" +
                       std::string(static_cast<size_t>(depth), ')');
    Compilation c = compile("t.sdf", text);
    ASSERT_FALSE(c.diags.all().empty());
    EXPECT_EQ(c.diags.all()[0].id, DiagId::E0202) << depth;
    std::string minus = "scene = " + std::string(static_cast<size_t>(depth), '-') + "1";
    Compilation m = compile("t.sdf", minus);
    ASSERT_FALSE(m.diags.all().empty());
    EXPECT_EQ(m.diags.all()[0].id, DiagId::E0202) << depth;
  }
}

TEST(Parser, SettingsBlocks) {
  EXPECT_EQ(ast_of("light key { intensity = 2; shadows = 0 }\nmaterial stone {\n  color = 0.5\n}\nbackground {}\nscene = 1"),
            "light key @1:1\n"
            "  entry intensity @1:13\n"
            "    number 2 @1:25\n"
            "  entry shadows @1:28\n"
            "    number 0 @1:38\n"
            "material stone @2:1\n"
            "  entry color @3:3\n"
            "    number 0.5 @3:11\n"
            "background @5:1\n"
            "scene @6:1\n"
            "  number 1 @6:9\n");
  Compilation c = compile("t.sdf", "material stone { color = 1 }\nlight { intensity = 1 }\nscene = 1\n");
  ASSERT_EQ(c.program.stmts.size(), 3u);
  const ast::Stmt& m = c.program.stmts[0];
  EXPECT_EQ(m.kind, ast::StmtKind::Block);
  EXPECT_EQ(m.name, "material");
  EXPECT_EQ(m.label, "stone");
  EXPECT_EQ(c.source->text().substr(m.label_span.begin, m.label_span.end - m.label_span.begin), "stone");
  EXPECT_EQ(c.program.stmts[1].label, "");
}

TEST(Parser, BrokenBlocksGiveOneErrorEach) {
  // A material without its name, a camera with one, a missing '}', an entry
  // without '=': each one error, and the parser goes on at the next block.
  Compilation c = compile("t.sdf", "material { color = 1 }\ncamera main { fov = 40 }\nrender { steps = 4\n"
                                   "background { sky }\nlight { intensity = 2 }\nscene = sphere(1)\n");
  EXPECT_EQ(diag_codes(c), (std::vector<std::string>{"E0201", "E0201", "E0201", "E0201"}));
}

TEST(Parser, DiagnosticTextGolden) {
  Compilation c = compile("scene.sdf", "let r = 1\nscene = union(spehre(r), box(vec3(1)))\n");
  ASSERT_EQ(c.diags.all().size(), 1u);
  EXPECT_EQ(render_diagnostic(*c.source, c.diags.all()[0], false),
            "scene.sdf:2:15: error[E0302]: unknown function 'spehre' (did you mean 'sphere'?)\n"
            " 2 | scene = union(spehre(r), box(vec3(1)))\n"
            "   |               ^^^^^^\n");
}

}  // namespace
}  // namespace sdf::test
