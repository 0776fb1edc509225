// sdfc crosscheck end to end: the real binary, the probe shader on a real GL
// context (llvmpipe here and in CI) against the float and the double
// interpreters. A scene with a known amplifier is reported at its source
// span and fails; a clean scene passes with a small difference; an op outside
// its GPU domain is named where it is written; bad input gets located errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>

#include "gl_util.h"
#include "test_util.h"

namespace sdf::test {
namespace {

#define REQUIRE_GL() \
  if (!context()) GTEST_SKIP() << "no GL context can be made on this machine"

std::string scene_file(const std::string& name, const std::string& text) {
  auto path = std::filesystem::temp_directory_path() / ("sdfc_crosscheck_" + std::to_string(::getpid()) + "_" + name);
  write_file(path, text);
  return path.string();
}

// The worst difference a report line gives: "NAME: worst D (...".
double worst(const std::string& out, const std::string& name) {
  size_t at = out.find(name + ": worst ");
  if (at == std::string::npos) return -1;
  return std::strtod(out.c_str() + at + name.size() + 8, nullptr);
}

// cos(x / 1000) - 1 cancels every digit float's cos has: the sub's relative
// error jumps from cos's rounding to about one, and the 1e6 makes it visible
// in the distance. The note names the sub, (cos(...) - 1), on line 1 at
// column 12.
TEST(Crosscheck, ACancellationIsNamedAtItsSpanAndFails) {
  REQUIRE_GL();
  std::string path = scene_file("cancel.sdf", "let bump = (cos(p.x * 0.001) - 1) * 1e6\nscene = sphere(1) + bump\n");
  std::string out, err;
  EXPECT_EQ(run_sdfc("crosscheck " + path + " --samples 200", &out, &err), 1) << out << err;
  EXPECT_NE(out.find("FAILED:"), std::string::npos) << out;
  EXPECT_GT(worst(out, "float - double"), 1e-3) << out;
  EXPECT_GT(worst(out, "gpu - double"), 1e-3) << out;
  std::string where = path + ":1:12: note[N0070]: the float evaluation's relative error jumps";
  EXPECT_NE(err.find(where), std::string::npos) << err;
  EXPECT_NE(err.find("at this sub"), std::string::npos) << err;
  std::string caret = "| let bump = (cos(p.x * 0.001) - 1) * 1e6\n   |" + std::string(12, ' ') + std::string(22, '^') + "\n";
  EXPECT_NE(err.find(caret), std::string::npos) << err;
}

// The brief's catastrophic cancellation: 1e4 added and taken away again
// keeps only float's spacing at 1e4 (about 1e-3) of the sphere's distance.
TEST(Crosscheck, AnAddedAndSubtractedOffsetIsNamed) {
  REQUIRE_GL();
  std::string path = scene_file("offset.sdf", "scene = sphere(1) + (p.x + 1e4) - 1e4\n");
  std::string out, err;
  EXPECT_EQ(run_sdfc("crosscheck " + path + " --samples 100", &out, &err), 1) << out << err;
  EXPECT_NE(err.find(path + ":1:9: note[N0070]"), std::string::npos) << err;
  EXPECT_NE(err.find("at this sub"), std::string::npos) << err;
  EXPECT_GT(worst(out, "float - double"), 1e-4) << out;
}

// A clean scene: every pair within the tolerance, the float interpreter
// within its forward error bound, no amplifier named.
TEST(Crosscheck, ACleanScenePassesWithASmallDifference) {
  REQUIRE_GL();
  std::string out, err;
  EXPECT_EQ(run_sdfc("crosscheck " + source_dir() + "/examples/arms.sdf --samples 300", &out, &err), 0) << out << err;
  EXPECT_NE(out.find("passed: every difference within the tolerance"), std::string::npos) << out;
  double f = worst(out, "float - double"), g = worst(out, "gpu - double");
  EXPECT_GE(f, 0) << out;
  EXPECT_LT(f, 4e-6) << out;
  EXPECT_GE(g, 0) << out;
  EXPECT_LT(g, 4e-5) << out;
  EXPECT_EQ(err.find("N0070"), std::string::npos) << err;
  EXPECT_EQ(out.find("beyond its bound"), std::string::npos) << out;
  EXPECT_NE(out.find("1200 points"), std::string::npos) << out;
}

// pow of a negative base is outside pow's GPU domain: named at the call.
TEST(Crosscheck, AnOpOutsideItsGpuDomainIsNamed) {
  REQUIRE_GL();
  std::string path = scene_file("pow.sdf", "let w = 0.1\nscene = sphere(1) + w * pow(p.x - 0.25, 2)\n");
  std::string out, err;
  run_sdfc("crosscheck " + path + " --samples 100", &out, &err);
  EXPECT_NE(err.find(path + ":2:25: note[N0071]: pow is evaluated outside its GPU domain"), std::string::npos) << err;
  EXPECT_NE(out.find("ops outside their GPU domain: 1"), std::string::npos) << out;
}

// --at alone checks only its points; --backend cpu needs no GL.
TEST(Crosscheck, GivenPointsAndTheCpuBackend) {
  std::string path = scene_file("given.sdf", "scene = sphere(1)\n");
  std::string out, err;
  EXPECT_EQ(run_sdfc("crosscheck " + path + " --backend cpu --at 1,0,0 0.5,0.5,0.5", &out, &err), 0) << out << err;
  EXPECT_NE(out.find(": 2 points, t = 0"), std::string::npos) << out;
  EXPECT_NE(out.find("no GPU (--backend cpu)"), std::string::npos) << out;
  EXPECT_EQ(out.find("gpu - double"), std::string::npos) << out;
  EXPECT_EQ(run_sdfc("crosscheck " + path + " --backend cpu --at 1,0,0 --samples 10", &out, &err), 0) << err;
  EXPECT_NE(out.find(": 41 points"), std::string::npos) << out;
}

TEST(Crosscheck, BadInputGetsLocatedErrors) {
  std::string bad = scene_file("bad.sdf", "scene = spehre(1)\n"), good = scene_file("good.sdf", "scene = sphere(1)\n");
  std::string err;
  EXPECT_EQ(run_sdfc("crosscheck " + bad + " --backend cpu", nullptr, &err), 1);
  EXPECT_NE(err.find(bad + ":1:9: error[E0302]"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("crosscheck " + good + " --backend cpu --at 1,2", nullptr, &err), 2);
  EXPECT_NE(err.find("--at expects X,Y,Z, got '1,2'"), std::string::npos) << err;
  std::string pts = scene_file("pts.txt", "1 0 0\n1 oops 0\n");
  EXPECT_EQ(run_sdfc("crosscheck " + good + " --backend cpu --points " + pts, nullptr, &err), 1);
  EXPECT_NE(err.find(pts + ":2:"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("crosscheck " + good + " --backend cpu --samples 0"), 2);
  EXPECT_EQ(run_sdfc("crosscheck " + good + " --backend vulkan"), 2);
  EXPECT_EQ(run_sdfc("crosscheck " + good + " --backend cpu --at 1,0,0 --points " + pts), 2);
}

}  // namespace
}  // namespace sdf::test
