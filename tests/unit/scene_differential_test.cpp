// The generated-scene differential: 300 well-formed scenes from a grammar
// (scene_gen.h, a fixed seed) over the ops and built-ins with awkward
// constants, each evaluated by the float and the double interpreter and the
// GPU probe (llvmpipe) at 32 points, and one scene in five drawn by the CPU
// renderer and the shader (scene_diff.h says what agreeing means). What GLSL
// leaves undefined and ops.def pins (pow(0, y <= 0), atan of a NaN) shows
// here as a shader that disagrees with the interpreter.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "compile.h"
#include "gl_util.h"
#include "scene_diff.h"
#include "scene_gen.h"
#include "test_util.h"

namespace sdf::test {
namespace {

TEST(SceneDifferentialGpu, GeneratedScenesAgreeEverywhere) {
  if (!context()) GTEST_SKIP() << "no GL context can be made on this machine";
  std::mt19937 rng(2026);
  SceneGen gen([&] { return static_cast<uint32_t>(rng()); });
  Points3 pts = differential_points();
  int checked = 0, rendered = 0, failed = 0;
  for (int i = 0; i < 300; ++i) {
    std::string text = gen.scene();
    Compilation c = compile("generated.sdf", text);
    if (!c.scene) continue;
    ++checked;
    std::string why = interpreter_disagreement(*c.scene, pts);
    if (why.empty()) why = probe_disagreement(*context(), *c.scene, pts);
    if (why.empty() && checked % 5 == 0) {
      ++rendered;
      why = render_disagreement(*context(), *c.scene);
    }
    if (!why.empty() && ++failed <= 5) ADD_FAILURE() << "scene " << i << ": " << why << "\n" << text;
  }
  std::printf("[ generated ] %d of 300 scenes checked, %d rendered, %d disagree\n", checked, rendered, failed);
  EXPECT_EQ(failed, 0);
  EXPECT_GE(checked, 150) << "the grammar makes too few well-formed scenes";
}

// The fuzz target's finding: pow(p.x, -2) at p.x = 1e-30 is 1e60, inf in
// float, so the rotation's sin is NaN and the union drops that arm; the
// error bound took sin to stay within 2 of double whatever its operand.
TEST(SceneDifferential, AnOverflowedSinHasNoBound) {
  std::string text = read_file(source_dir() + "/tests/fuzz/regressions/scene_diff_sin_of_overflow.sdf");
  Compilation c = compile_ok(text);
  ASSERT_TRUE(c.scene);
  EXPECT_EQ(interpreter_disagreement(*c.scene, differential_points()), "");
}

}  // namespace
}  // namespace sdf::test
