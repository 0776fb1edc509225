// Diagnostics that teach: the help line and the fix-its are data on the
// Diagnostic, printed after the caret lines; a fix-it applied to the source
// gives a scene that compiles; the foreign-name table points only at names
// this build has; W0002 and W0004 stay quiet on every example and tour scene.
#include <gtest/gtest.h>

#include <optional>

#include "foreign_names.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// The first diagnostic with the id, or nullopt.
std::optional<Diagnostic> first(const Compilation& c, DiagId id) {
  for (const Diagnostic& d : c.diags.all())
    if (d.id == id) return d;
  return std::nullopt;
}

std::string rendered(const Compilation& c) { return render_all(*c.source, c.diags, false); }

// ---- the full text of a few, pinned ----

TEST(Teach, PositionalKSaysByNameWithTheReplacement) {
  Compilation c = compile("t.sdf", "scene = smooth_union(sphere(1), box(vec3(1)), 0.2)\n");
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0430"});
  EXPECT_EQ(rendered(c),
            "t.sdf:1:47: error[E0430]: smooth_union takes k by name: a number among its shapes is read as a shape\n"
            " 1 | scene = smooth_union(sphere(1), box(vec3(1)), 0.2)\n"
            "   |                                               ^^^\n"
            "  help: write 'k: 0.2'\n"
            " 1 | scene = smooth_union(sphere(1), box(vec3(1)), k: 0.2)\n"
            "   |                                               ~~~~~~\n");
}

TEST(Teach, EqualsInANamedArgumentSaysColon) {
  Compilation c = compile("t.sdf", "scene = sphere(r = 1)\n");
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0220"});
  EXPECT_EQ(rendered(c),
            "t.sdf:1:18: error[E0220]: a named argument takes ':', not '='\n"
            " 1 | scene = sphere(r = 1)\n"
            "   |                  ^\n"
            "  help: write 'r: 1'\n"
            " 1 | scene = sphere(r: 1)\n"
            "   |                ~~~\n");
}

TEST(Teach, SeparateComponentsAreOneErrorWithVec3) {
  Compilation c = compile("t.sdf", "scene = translate(sphere(1), 1, 0, 0)\n");
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0431"});
  EXPECT_EQ(rendered(c),
            "t.sdf:1:30: error[E0431]: argument 'offset' of translate is a vec3, but its components are given as 3 "
            "separate arguments\n"
            " 1 | scene = translate(sphere(1), 1, 0, 0)\n"
            "   |                              ^^^^^^^\n"
            "  help: use vec3(1, 0, 0)\n"
            " 1 | scene = translate(sphere(1), vec3(1, 0, 0))\n"
            "   |                              ~~~~~~~~~~~~~\n");
}

TEST(Teach, ShadertoyInputSaysWhyAFieldCannotReadIt) {
  Compilation c = compile("t.sdf", "scene = sphere(fragCoord.x)\n");
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0330"});
  auto d = first(c, DiagId::E0330);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->message, "'fragCoord' (Shadertoy's) is not available in a field");
  EXPECT_NE(d->help.find("a function of the point p only"), std::string::npos) << d->help;
  EXPECT_TRUE(d->fixes.empty());
}

TEST(Teach, IqNameGetsSdfcsNameAndDropsP) {
  std::string text = "scene = sdSphere(p, 1)\n";
  Compilation c = compile("t.sdf", text);
  auto d = first(c, DiagId::E0302);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->message, "unknown function 'sdSphere'");
  EXPECT_NE(d->help.find("sdfc calls iq's sdSphere 'sphere': sphere(r: float >= 0)"), std::string::npos) << d->help;
  EXPECT_EQ(apply_fixes(text, *d), "scene = sphere(1)\n");
}

// ---- fix-its give scenes that compile ----

TEST(Teach, FixItsMakeTheSceneCompile) {
  struct Case { const char* text; DiagId id; };
  for (const Case& k : {
           Case{"scene = smooth_union(sphere(1), box(vec3(1)), 0.2)\n", DiagId::E0430},
           Case{"scene = smooth_subtract(sphere(1), box(vec3(0.5)), 0.1)\n", DiagId::E0430},
           Case{"scene = sphere(r = 1)\n", DiagId::E0220},
           Case{"scene = round_box(vec3(1), r = 0.1 * 2)\n", DiagId::E0220},
           Case{"scene = translate(sphere(1), 1, 0, 0)\n", DiagId::E0431},
           Case{"scene = box(1, 0.5, 1)\n", DiagId::E0431},
           Case{"let x = 2\nscene = translate(sphere(1), x, 0, -1)\n", DiagId::E0431},
           Case{"scene = sphere(1 + 0.1 * iTime)\n", DiagId::E0301},
           Case{"scene = opU(sphere(1), box(vec3(0.5)))\n", DiagId::E0302},
           Case{"scene = fBox(p, vec3(1))\n", DiagId::E0302},
           Case{"scene = fSphere(p, 1)\n", DiagId::E0302},
           Case{"float d = length(p) - 1.0;\nscene = d\n", DiagId::E0221},
           Case{"scene = { let a = 1; return length(p) - a }\n", DiagId::E0222},
       }) {
    Compilation c = compile("t.sdf", k.text);
    ASSERT_EQ(c.diags.error_count(), 1) << k.text << rendered(c);
    auto d = first(c, k.id);
    ASSERT_TRUE(d) << k.text << rendered(c);
    EXPECT_FALSE(d->help.empty()) << k.text;
    ASSERT_FALSE(d->fixes.empty()) << k.text;
    std::string fixed = apply_fixes(k.text, *d);
    Compilation again = compile("t.sdf", fixed);
    EXPECT_FALSE(again.diags.has_errors()) << k.text << " -> " << fixed << rendered(again);
  }
}

// ---- one error per construct ----

TEST(Teach, OperatorsOfCAreOneErrorEachWithHelp) {
  struct Case { const char* text; const char* help; };
  for (const Case& k : {
           Case{"scene = length(p) - (1 ? 2 : 3)\n", "select(c, a, b)"},
           Case{"scene = length(p) - 5 % 3\n", "mod(x, y)"},
           Case{"scene = length(p) - (1 && 2)\n", "'and'"},
           Case{"scene = length(p) - (1 || 2)\n", "'or'"},
           Case{"scene = length(p) - !1\n", "'not'"},
       }) {
    Compilation c = compile("t.sdf", k.text);
    EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0101"}) << k.text << rendered(c);
    auto d = first(c, DiagId::E0101);
    ASSERT_TRUE(d);
    EXPECT_NE(d->help.find(k.help), std::string::npos) << d->help;
  }
}

TEST(Teach, PastedGlslFunctionIsOneErrorThenParsingGoesOn) {
  Compilation c = compile("t.sdf",
                          "float map(vec3 p) {\n"
                          "  float d = length(p) - 1.0;\n"
                          "  return d;\n"
                          "}\n"
                          "scene = spehre(1)\n");
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0223"}) << rendered(c);
  auto d = first(c, DiagId::E0223);
  ASSERT_TRUE(d);
  // every function reads p: a parameter p would be E0307, so no fix-it
  EXPECT_NE(d->help.find("write 'fn map() = ...'"), std::string::npos) << d->help;
  EXPECT_NE(d->help.find("leave p out of the parameters and the calls"), std::string::npos) << d->help;
  EXPECT_TRUE(d->fixes.empty());
}

TEST(Teach, ParamWithBadDefaultIsNotUnknownLater) {
  Compilation c = compile("t.sdf", "param r = 5 in [0, 2]\nscene = sphere(r) + r\n");
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0505"}) << rendered(c);
}

// ---- the foreign-name table ----

TEST(Teach, ForeignNamesPointOnlyAtNamesThisBuildHas) {
  int found = 0;
  for (const ForeignName& f : kForeignNames) {
    EXPECT_EQ(find_builtin(f.name), nullptr) << f.name << " is an sdfc built-in itself";
    EXPECT_NE(std::string_view(f.note), "") << f.name;
    const ForeignName* row = find_foreign(f.name);
    bool target = !f.sdfc || is_scene_input(f.sdfc) || find_builtin(f.sdfc);
    EXPECT_EQ(row != nullptr, target) << f.name << " -> " << (f.sdfc ? f.sdfc : "(none)");
    found += row != nullptr;
  }
  EXPECT_GE(found, 40);
  // The names the issue lists, against the built-ins every build has.
  for (auto [from, to] : {std::pair{"sdTorus", "torus"}, {"opSmoothUnion", "smooth_union"}, {"sdBox", "box"},
                          {"opU", "union"}, {"opRep", "repeat"}, {"pMod3", "repeat"}, {"iTime", "t"}}) {
    const ForeignName* row = find_foreign(from);
    ASSERT_NE(row, nullptr) << from;
    EXPECT_STREQ(row->sdfc, to);
  }
  const ForeignName* frag = find_foreign("fragCoord");
  ASSERT_NE(frag, nullptr);
  EXPECT_EQ(frag->sdfc, nullptr);
}

// ---- warnings that are right ----

// No example and no tour scene gets W0002 (none has an unused definition)
// or W0004 (their radii are constants, params in range or per-cell values);
// the tests/lang scenes are held to their annotations by the Lang suite.
TEST(Teach, ExamplesAndTourScenesGetNoUnusedOrSizeWarning) {
  std::vector<std::filesystem::path> files = files_under(source_dir() + "/examples", ".sdf");
  for (const auto& f : files_under(source_dir() + "/docs/tour", ".sdf")) files.push_back(f);
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    Compilation c = compile(f.string(), read_file(f));
    for (const Diagnostic& d : c.diags.all())
      EXPECT_TRUE(d.id != DiagId::W0002 && d.id != DiagId::W0004) << f << ": " << render_diagnostic(*c.source, d, false);
  }
}

TEST(Teach, SizeWarningSaysWhyAndOnlyWhereItMustBe) {
  auto warned = [](const std::string& text) {
    Compilation c = compile("t.sdf", text);
    EXPECT_FALSE(c.diags.has_errors()) << rendered(c);
    return first(c, DiagId::W0004);
  };
  auto d = warned("scene = sphere(0.5 + 0.1 * p.x)\n");
  ASSERT_TRUE(d);
  EXPECT_NE(d->message.find("depends on the point p"), std::string::npos) << d->message;
  EXPECT_NE(d->help.find("sdfc audit"), std::string::npos) << d->help;
  d = warned("param a = 0.5 in [0, 1]\nscene = sphere(a - 0.25)\n");
  ASSERT_TRUE(d);
  EXPECT_NE(d->message.find("can be negative: its values lie in [-0.25"), std::string::npos) << d->message;
  EXPECT_TRUE(warned("scene = sphere(t)\n"));
  EXPECT_TRUE(warned("scene = cone(1, abs(sin(t)))\n"));  // h must be > 0: abs can reach 0
  EXPECT_FALSE(warned("scene = sphere(0.5 + 0.2 * sin(t))\n"));
  EXPECT_FALSE(warned("param a = 0.5 in [0.1, 1]\nscene = sphere(a * 2)\n"));
  EXPECT_FALSE(warned("scene = box(vec3(0.3, 0.2 + 0.1 * abs(sin(floor(p.x))), 0.3))\n"));
}

}  // namespace
}  // namespace sdf::test
