// Fix-its that are proven: every place in the compiler that attaches a
// fix-it has cases here, each a scene that is correct but for one mistake;
// the mistake's fix-it, applied to the text, must give a scene with no error
// at all. Where a fix would not check (a shape given to 'and', iq's call
// whose arguments do not map one to one) none is offered and the help says
// what to write. Every row of the foreign-name table (foreign_names.h) is
// applied this way. A count of the sites in the compiler's sources fails
// when a new one is added without a row in kSites and its cases.
#include <gtest/gtest.h>

#include <map>
#include <optional>

#include "foreign_names.h"
#include "test_util.h"

namespace sdf::test {
namespace {

std::string rendered(const Compilation& c) { return render_all(*c.source, c.diags, false); }

std::optional<Diagnostic> first(const Compilation& c, DiagId id) {
  for (const Diagnostic& d : c.diags.all())
    if (d.id == id) return d;
  return std::nullopt;
}

// The scene's one error has the id and a fix-it, and the text with that
// fix-it applied checks with no error.
void expect_fix_checks(const std::string& text, DiagId id, const std::string& what) {
  Compilation c = compile("t.sdf", text);
  ASSERT_EQ(c.diags.error_count(), 1) << what << ": " << text << rendered(c);
  auto d = first(c, id);
  ASSERT_TRUE(d) << what << ": " << text << rendered(c);
  EXPECT_FALSE(d->help.empty()) << what;
  ASSERT_FALSE(d->fixes.empty()) << what << ": " << text << rendered(c);
  std::string fixed = apply_fixes(text, *d);
  Compilation again = compile("t.sdf", fixed);
  EXPECT_FALSE(again.diags.has_errors()) << what << ": " << text << " -> " << fixed << rendered(again);
}

// The scene's error has the id, a help line holding `help` and no fix-it.
void expect_help_only(const std::string& text, DiagId id, const std::string& help) {
  Compilation c = compile("t.sdf", text);
  auto d = first(c, id);
  ASSERT_TRUE(d) << text << rendered(c);
  EXPECT_TRUE(d->fixes.empty()) << text << rendered(c);
  EXPECT_NE(d->help.find(help), std::string::npos) << text << rendered(c);
}

// ---- the sites ----

// A site that attaches fix-its: the file, and what it is (the case's tag).
struct Site {
  const char* tag;
  const char* file;
};
constexpr Site kSites[] = {
    {"E0220 named argument with '='", "parser.cpp"},
    {"E0221 GLSL declaration", "parser.cpp"},
    {"E0222 return in a block", "parser.cpp"},
    {"E0223 GLSL function", "parser.cpp"},
    {"E0430 positional k", "checker_teach.cpp"},
    {"E0431 split vector", "checker_teach.cpp"},
    {"E0101 C operator between conditions", "checker_teach.cpp"},
    {"E0101 C operator between shapes", "checker_teach.cpp"},
    {"E0301/E0302 foreign name", "checker_eval.cpp"},  // every row: ForeignRowsFixesCheck
    {"E0103 number with a suffix", "lexer.cpp"},
};
// parser.cpp attaches fix-its through teach(); these of its calls have none.
constexpr int kParserTeachWithoutFix = 2;  // E0222 at the top level, E0224

struct Case {
  const char* tag;
  const char* text;
  DiagId id;
};
const Case kCases[] = {
    {"E0220 named argument with '='", "scene = sphere(r = 1)\n", DiagId::E0220},
    {"E0220 named argument with '='", "scene = round_box(vec3(1), r = 0.1 * 2)\n", DiagId::E0220},
    {"E0221 GLSL declaration", "float d = length(p) - 1.0;\nscene = d\n", DiagId::E0221},
    {"E0221 GLSL declaration", "vec3 q = p * 2\nscene = sphere(1) + q.x * 0\n", DiagId::E0221},
    {"E0222 return in a block", "scene = { let a = 1; return length(p) - a }\n", DiagId::E0222},
    {"E0103 number with a suffix", "scene = sphere(1.0f)\n", DiagId::E0103},
    {"E0103 number with a suffix", "scene = rotate_y(box(vec3(1, 0.5, 0.5)), 90deg)\n", DiagId::E0103},
    {"E0103 number with a suffix", "scene = rotate_y(box(vec3(1, 0.5, 0.5)), 1.5rad)\n", DiagId::E0103},
    {"E0223 GLSL function", "float ball(vec3 q, float r) { length(q) - r }\nscene = ball(p, 1)\n", DiagId::E0223},
    {"E0430 positional k", "scene = smooth_union(sphere(1), box(vec3(1)), 0.2)\n", DiagId::E0430},
    {"E0430 positional k", "scene = smooth_subtract(sphere(1), box(vec3(0.5)), 0.1)\n", DiagId::E0430},
    {"E0431 split vector", "scene = translate(sphere(1), 1, 0, 0)\n", DiagId::E0431},
    {"E0431 split vector", "let x = 2\nscene = translate(sphere(1), x, 0, -1)\n", DiagId::E0431},
    {"E0101 C operator between conditions", "scene = select(p.x > 0 && p.y > 0, sphere(1), box(vec3(0.5)))\n",
     DiagId::E0101},
    {"E0101 C operator between conditions", "scene = if p.x > 0 || p.y > 0 then sphere(1) else sphere(0.5)\n",
     DiagId::E0101},
    {"E0101 C operator between shapes", "scene = sphere(1) & box(1.5)\n", DiagId::E0101},
    {"E0101 C operator between shapes", "let a = sphere(1)\nlet b = box(vec3(0.5))\nscene = (a && b)\n", DiagId::E0101},
    {"E0101 C operator between shapes", "scene = sphere(1) | translate(box(vec3(0.5)), vec3(2, 0, 0))\n",
     DiagId::E0101},
    {"E0301/E0302 foreign name", "scene = sdTorus(p, vec2(1, 0.3))\n", DiagId::E0302},
    {"E0301/E0302 foreign name", "scene = opSmoothUnion(sphere(1), box(vec3(0.5)), 0.1)\n", DiagId::E0302},
};

// Occurrences of `needle` in the compiler source file.
int count_in(const std::string& file, const std::string& needle) {
  std::string text = read_file(source_dir() + "/compiler/" + file);
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

TEST(FixIt, EverySiteOfTheCompilerIsInTheTableWithACase) {
  std::map<std::string, int> sites;  // file -> sites
  for (const Site& s : kSites) ++sites[s.file];
  int parser = sites["parser.cpp"];
  sites.erase("parser.cpp");
  for (const auto& entry : std::filesystem::directory_iterator(source_dir() + "/compiler")) {
    std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".cpp" || name == "diagnostics.cpp" || name == "parser.cpp") continue;
    EXPECT_EQ(count_in(name, "fixes.push_back"), sites.count(name) ? sites[name] : 0)
        << name << ": a fix-it site is missing from kSites, or one is gone";
  }
  // parser.cpp's one push_back is in teach(); each call with a fix is a site
  EXPECT_EQ(count_in("parser.cpp", "fixes.push_back"), 1);
  EXPECT_EQ(count_in("parser.cpp", "teach(DiagId::"), parser + kParserTeachWithoutFix);
  for (const Site& s : kSites) {
    bool has = false;
    for (const Case& k : kCases) has = has || std::string_view(k.tag) == s.tag;
    EXPECT_TRUE(has) << "no case for " << s.tag;
  }
}

TEST(FixIt, EveryCaseFixChecks) {
  for (const Case& k : kCases) expect_fix_checks(k.text, k.id, k.tag);
}

// The three of issue 27, as the issue gives them.
TEST(FixIt, TheIssuesThreeGiveWhatChecks) {
  auto fixed = [](const std::string& text, DiagId id) {
    Compilation c = compile("t.sdf", text);
    auto d = first(c, id);
    return d ? apply_fixes(text, *d) : std::string("(no ") + diag_info(id).code + ")\n" + rendered(c);
  };
  EXPECT_EQ(fixed("scene = sphere(1) & box(1.5)\n", DiagId::E0101), "scene = intersect(sphere(1), box(1.5))\n");
  EXPECT_EQ(fixed("scene = sdTorus(p, vec2(1, 0.3))\n", DiagId::E0302), "scene = torus(1, 0.3)\n");
  EXPECT_EQ(fixed("let a = sphere(1)\nlet b = box(vec3(1))\nscene = opSmoothUnion(a, b, 0.1)\n", DiagId::E0302),
            "let a = sphere(1)\nlet b = box(vec3(1))\nscene = smooth_union(a, b, k: 0.1)\n");
  EXPECT_EQ(fixed("scene = sphere(1) && box(1.5)\n", DiagId::E0101), "scene = intersect(sphere(1), box(1.5))\n");
  EXPECT_EQ(fixed("scene = sphere(1) || box(1.5)\n", DiagId::E0101), "scene = union(sphere(1), box(1.5))\n");
  EXPECT_EQ(fixed("scene = select(p.x > 0 && p.y > 0, sphere(1), box(1))\n", DiagId::E0101),
            "scene = select(p.x > 0 and p.y > 0, sphere(1), box(1))\n");
}

// Where the fix would not check, there is none: the help says it in words.
TEST(FixIt, NoneWhereItWouldNotCheck) {
  expect_help_only("scene = sphere(1 & 2)\n", DiagId::E0101, "'and' joins conditions");
  expect_help_only("scene = length(p) - !1\n", DiagId::E0101, "'not'");
  // a GLSL parameter p: sdfc's functions read p themselves (E0307 otherwise)
  expect_help_only("float map(vec3 p) { length(p) - 1 }\nscene = map(p)\n", DiagId::E0223, "leave p out");
  expect_help_only("scene = sphere(1.5x)\n", DiagId::E0103, "");
  expect_help_only("scene = smooth_union(sphere(1), box(vec3(1)), -0.2)\n", DiagId::E0430, "k must be >= 0");
  // the moved point is not p: sphere(1) would drop it
  expect_help_only("let q = p - vec3(1, 0, 0)\nscene = sdSphere(q, 1)\n", DiagId::E0302, "sdfc calls iq's sdSphere");
  expect_help_only("scene = sdTorus(p, vec2(1, 0.3), 2)\n", DiagId::E0302, "torus(R: float");
  expect_help_only("scene = opSmoothUnion(sphere(1), box(vec3(1)), k: 0.1)\n", DiagId::E0302, "smooth_union");
  expect_help_only("scene = opRep(p, vec3(2))\n", DiagId::E0302, "repeat(shape, c) takes the shape");
}

// ---- the help lines of issue 27's unhelpful messages ----

// Each mistake: its one error's id, line and column, and a part of its help.
TEST(FixIt, UnhelpfulMessagesGetAHelpLine) {
  struct Help {
    const char* text;
    DiagId id;
    uint32_t line, col;
    const char* help;
  };
  for (const Help& k : {
           Help{"scene = smooth_union(sphere(1), box(vec3(0.5)), r: 0.2)\n", DiagId::E0402, 1, 49, "write 'k: 0.2'"},
           Help{"scene = sphere(1.5.2)\n", DiagId::E0103, 1, 16, "a vector's components apart"},
           Help{"let r = 1\nscene = sphere(R)\n", DiagId::E0301, 2, 16, "names are case-sensitive: write 'r'"},
           Help{"scene = rotate_y(box(vec3(1)), 90deg)\n", DiagId::E0103, 1, 32, "radians: write (90 * PI / 180)"},
           Help{"scene = min(sphere(1), box(vec3(0.5)), k: 0.1)\n", DiagId::E0402, 1, 40,
                "smooth_union(a, b, k: 0.1)"},
           Help{"scene = max(sphere(1), box(vec3(0.5)), k: 0.1)\n", DiagId::E0402, 1, 40, "smooth_intersect"},
           Help{"scene = sphere 1\n", DiagId::E0201, 1, 16, "in parentheses: write sphere(1)"},
           Help{"scene = sphere(1.0f)\n", DiagId::E0103, 1, 16, "no type suffix"},
           Help{"scene = cube(1)\n", DiagId::E0302, 1, 9, "box takes the half-extents"},
           Help{"param n = 3 in [1, 8]\nscene = union(for i in 0..n { translate(sphere(0.3), vec3(i, 0, 0)) })\n",
                DiagId::E0407, 2, 27, "cannot read a param"},
           Help{"let q = p\nq.x = 1\nscene = sphere(1)\n", DiagId::E0201, 2, 1, "let q2 = vec3(NEW, q.y, q.z)"},
           Help{"scene = cube 2 >> colour red\n", DiagId::E0201, 1, 14, "this reads as Curv"},
           Help{"scene = (sphere 1 #[0 0 0])\n", DiagId::E0201, 1, 17, "this reads as libfive's Scheme"},
           Help{"scene = (sphere 1 #[0 0 0])\n", DiagId::E0101, 1, 19, "write vec3(x, y, z)"},
       }) {
    Compilation c = compile("t.sdf", k.text);
    auto d = first(c, k.id);
    ASSERT_TRUE(d) << k.text << rendered(c);
    LineCol at = c.source->line_col(d->span.begin);
    EXPECT_EQ(at.line, k.line) << k.text << rendered(c);
    EXPECT_EQ(at.col, k.col) << k.text << rendered(c);
    EXPECT_NE(d->help.find(k.help), std::string::npos) << k.text << rendered(c);
  }
}

// ---- every row of the foreign-name table ----

// A use of each row's name, as its own vocabulary writes it, in a scene
// that is otherwise correct.
const std::map<std::string, std::string> kForeignUses = {
    {"sdSphere", "sdSphere(p, 1)"},
    {"sdBox", "sdBox(p, vec3(1, 0.5, 0.5))"},
    {"sdRoundBox", "sdRoundBox(p, vec3(1), 0.1)"},
    {"sdTorus", "sdTorus(p, vec2(1, 0.3))"},
    {"sdCapsule", "sdCapsule(p, vec3(0), vec3(0, 1, 0), 0.2)"},
    {"sdCylinder", "sdCylinder(p, vec3(0.5, 0, 0.2))"},
    {"sdCappedCylinder", "sdCappedCylinder(p, 1, 0.5)"},
    {"sdCone", "sdCone(p, vec2(0.6, 0.8), 1)"},
    {"sdPlane", "sdPlane(p, vec3(0, 1, 0), 1)"},
    {"sdEllipsoid", "sdEllipsoid(p, vec3(1, 0.5, 0.5))"},
    {"sdSegment", "sdSegment(p, vec3(0), vec3(1))"},
    {"sdHexPrism", "sdHexPrism(p, vec2(0.5, 1))"},
    {"sdTriPrism", "sdTriPrism(p, vec2(0.5, 1))"},
    {"sdCappedCone", "sdCappedCone(p, 1, 0.5, 0.2)"},
    {"sdSolidAngle", "sdSolidAngle(p, vec2(0.5, 0.8), 1)"},
    {"sdLink", "sdLink(p, 0.5, 0.4, 0.1)"},
    {"sdOctahedron", "sdOctahedron(p, 1)"},
    {"sdPyramid", "sdPyramid(p, 1)"},
    {"sdCircle", "extrude(sdCircle(p.xy, 1), 0.5)"},
    {"sdPolygon", "extrude(sdPolygon(p.xy, vec2(0), vec2(1, 0), vec2(0, 1)), 0.5)"},
    {"opExtrusion", "opExtrusion(p, circle(1), 0.5)"},
    {"opRevolution", "opRevolution(p, circle(0.3), 1)"},
    {"opU", "opU(sphere(1), box(vec3(0.5)))"},
    {"opUnion", "opUnion(sphere(1), box(vec3(0.5)))"},
    {"opS", "opS(sphere(0.5), box(vec3(1)))"},
    {"opSubtraction", "opSubtraction(sphere(0.5), box(vec3(1)))"},
    {"opI", "opI(sphere(1), box(vec3(0.8)))"},
    {"opIntersection", "opIntersection(sphere(1), box(vec3(0.8)))"},
    {"opSmoothUnion", "opSmoothUnion(sphere(1), box(vec3(0.5)), 0.1)"},
    {"opSmoothSubtraction", "opSmoothSubtraction(sphere(0.5), box(vec3(1)), 0.1)"},
    {"opSmoothIntersection", "opSmoothIntersection(sphere(1), box(vec3(0.8)), 0.1)"},
    {"opRep", "opRep(p, vec3(2))"},
    {"opRepetition", "opRepetition(p, 2)"},
    {"opRepLim", "opRepLim(p, 2, vec3(3))"},
    {"opTwist", "opTwist(p, 1)"},
    {"opCheapBend", "opCheapBend(p, 1)"},
    {"opRound", "opRound(box(vec3(0.5)), 0.1)"},
    {"opOnion", "opOnion(sphere(1), 0.1)"},
    {"opElongate", "opElongate(p, sphere(1), vec3(1, 0, 0))"},
    {"fSphere", "fSphere(p, 1)"},
    {"fBox", "fBox(p, vec3(1))"},
    {"fBoxCheap", "fBoxCheap(p, vec3(1))"},
    {"fTorus", "fTorus(p, 0.3, 1)"},
    {"fCapsule", "fCapsule(p, vec3(0), vec3(0, 1, 0), 0.2)"},
    {"fCylinder", "fCylinder(p, 0.5, 1)"},
    {"fPlane", "fPlane(p, vec3(0, 1, 0), 1)"},
    {"fOctahedron", "fOctahedron(p, 1)"},
    {"fHexagonCircumcircle", "fHexagonCircumcircle(p, vec2(1, 0.5))"},
    {"fOpUnionRound", "fOpUnionRound(sphere(1), box(vec3(0.5)), 0.1)"},
    {"fOpIntersectionRound", "fOpIntersectionRound(sphere(1), box(vec3(0.8)), 0.1)"},
    {"fOpDifferenceRound", "fOpDifferenceRound(box(vec3(1)), sphere(0.5), 0.1)"},
    {"pMod1", "pMod1(p.x, 2)"},
    {"pMod2", "pMod2(p.xz, vec2(2))"},
    {"pMod3", "pMod3(p, vec3(2))"},
    {"pModPolar", "pModPolar(p.xz, 6)"},
    {"cube", "cube(1)"},
    {"iTime", "sphere(1 + 0.1 * iTime)"},
    {"iGlobalTime", "sphere(1 + 0.1 * sin(iGlobalTime))"},
    {"iResolution", "sphere(iResolution.y)"},
    {"fragCoord", "sphere(fragCoord.x)"},
    {"gl_FragCoord", "sphere(gl_FragCoord.x)"},
    {"fragColor", "sphere(fragColor.x)"},
    {"iFrame", "sphere(iFrame)"},
    {"iMouse", "sphere(iMouse.x)"},
    {"iChannel0", "sphere(iChannel0)"},
};

// Each row: a rewrite's fix checks; a row without one gives its help and
// no fix; a name the field cannot read is E0330 with no fix.
TEST(FixIt, ForeignRowsFixesCheck) {
  int rewritten = 0;
  for (const ForeignName& f : kForeignNames) {
    auto use = kForeignUses.find(f.name);
    ASSERT_NE(use, kForeignUses.end()) << "no use of " << f.name << " in kForeignUses";
    std::string text = "scene = " + use->second + "\n";
    bool called = use->second.find(std::string(f.name) + "(") != std::string::npos;
    if (!find_foreign(f.name)) continue;  // its target is not in this build: an unknown name
    if (!f.sdfc) {
      expect_help_only(text, DiagId::E0330, "");
    } else if (f.rewrite) {
      expect_fix_checks(text, called ? DiagId::E0302 : DiagId::E0301, f.name);
      ++rewritten;
    } else {
      expect_help_only(text, DiagId::E0302, std::string("'") + f.sdfc + "'");
    }
  }
  EXPECT_GE(rewritten, 40);
}

// Every fix-it the tests/lang corpus offers, applied: the diagnostic is gone
// and no error stands where the fix put its text (the files hold other
// mistakes, so not every fixed file checks).
TEST(FixIt, LangCorpusFixesRemoveTheirError) {
  int fixes = 0;
  for (const auto& path : files_under(source_dir() + "/tests/lang", ".sdf")) {
    std::string text = read_file(path);
    Compilation c = compile(path.string(), text);
    for (const Diagnostic& d : c.diags.all()) {
      if (d.fixes.empty()) continue;
      ++fixes;
      Compilation again = compile(path.string(), apply_fixes(text, d));
      uint32_t at = d.fixes[0].span.begin;
      uint32_t end = at;
      for (const FixIt& f : d.fixes) end = std::max<uint32_t>(end, f.span.begin + static_cast<uint32_t>(f.text.size()));
      for (const Diagnostic& e : again.diags.all())
        EXPECT_FALSE(e.severity() == Severity::Error && e.span.begin >= at && e.span.begin < std::max(end, at + 1))
            << path << ": " << render_diagnostic(*c.source, d, false) << " gives "
            << render_diagnostic(*again.source, e, false);
    }
  }
  EXPECT_GE(fixes, 10);
}

}  // namespace
}  // namespace sdf::test
