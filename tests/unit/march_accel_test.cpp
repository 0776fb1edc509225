// The accelerated march (render.march = 1, Balint and Valasek's step from
// the last two distances, with the fall-back and the failed point's reuse of
// march.glsl's step 2): on every example it finds the surfaces plain sphere
// tracing finds (no more overshooting pixels, the hit masks agree) in fewer
// steps; where the planar extrapolation would jump a thin wall it falls
// back; a failed point's distance is reused, not evaluated again; and the
// shader and the CPU renderer step alike (the Gpu tests).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "cpu.h"
#include "cpu_steps.h"
#include "knobs.h"
#include "render_test_util.h"
#include "scene_settings.h"
#include "shader.h"
#include "test_util.h"

namespace sdf::test {
namespace {

constexpr double kRelax = 1.9;

render::RenderSettings accelerated(render::RenderSettings s) {
  s.march.method = render::MarchMethod::Accelerated;
  s.march.relax = kRelax;
  return s;
}

// The example's own settings in the stats view, the camera moved towards its
// target until a fifth of the pixels hit when the scene has none (as
// render_cpu_test does).
render::RenderSettings stats_settings(const Scene& s) {
  render::RenderSettings st;
  render::apply_scene_blocks(s, {}, st);
  st.view = render::View::Stats;
  st.march.relax = 1;
  st.march.method = render::MarchMethod::Relaxed;
  for (int k = 0; k < 4 && !st.camera_given && render::stats_of(cpu_image(s, st, 40, 24).rgba).hit < 40 * 24 / 5; ++k)
    for (int i = 0; i < 3; ++i) st.camera.eye[size_t(i)] *= 0.5;
  return st;
}

double mask_agreement(const Image& a, const Image& b) {
  size_t agree = 0, n = a.rgba.size() / 4;
  for (size_t i = 0; i < n; ++i) agree += (a.rgba[i * 4 + 2] & 1) == (b.rgba[i * 4 + 2] & 1);
  return double(agree) / double(std::max<size_t>(n, 1));
}

class MarchAccelExample : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(MarchAccelExample, FindsThePlainSurfacesInFewerSteps) {
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  render::RenderSettings plain = stats_settings(*c.scene), fast = accelerated(plain);
  Image a = cpu_image(*c.scene, plain, 160, 90), b = cpu_image(*c.scene, fast, 160, 90);
  render::RenderStats p = render::stats_of(a.rgba), q = render::stats_of(b.rgba);
  double agree = mask_agreement(a, b);
  std::printf("[ accel ] %-18s steps %llu against plain %llu (%.2fx), overshoot %zu against %zu, hit masks agree on "
              "%.2f%%\n",
              GetParam().stem().c_str(), static_cast<unsigned long long>(q.total_steps),
              static_cast<unsigned long long>(p.total_steps), double(q.total_steps) / double(p.total_steps), q.overshoot,
              p.overshoot, 100 * agree);
  EXPECT_LE(q.overshoot, p.overshoot) << "the accelerated march stepped past a surface plain tracing did not";
  EXPECT_LT(q.total_steps, p.total_steps);
  // Grazing rays stop at other points within the hit threshold (or run out
  // of steps at other points); steps_bench measures both against the
  // reference, where the accelerated march is at equal error.
  EXPECT_GE(agree, 0.99);
}

INSTANTIATE_TEST_SUITE_P(Examples, MarchAccelExample,
                         testing::ValuesIn(files_under(std::filesystem::path(source_dir()) / "examples", ".sdf")),
                         [](const testing::TestParamInfo<std::filesystem::path>& i) { return i.param.stem().string(); });

// A ray along t through a field f(t), stepped by march_step in double: the
// points it evaluated, and the ray at the end.
struct Walk {
  std::vector<double> at;
  render::steps::Ray<double> ray;
};
Walk walk(const std::function<double(double)>& f, int method, double relax) {
  render::MarchValuesOf<double> m;
  m.far = 40, m.hit_eps = 4e-4, m.hit_floor = 0.1, m.min_step = 0, m.step_scale = 1;
  m.relax = relax, m.method = method;
  Walk w;
  w.ray.omega = relax;
  for (bool go = true; go;) {
    w.at.push_back(w.ray.t);
    double d = f(w.ray.t);
    go = render::steps::march_step(w.ray, d, d, m, 192);
  }
  return w;
}

// Parallel to a floor at distance 1 the extrapolation takes steps of 1.9;
// at t = 9.5 it would land at 11.26, past a wall 0.1 thick at t = 10.5
// (where the two unbounding spheres no longer overlap): it falls back to
// the plain step from 9.5 and hits the wall's near face, as plain does.
TEST(MarchAccel, FallsBackWhereTheExtrapolationWouldJumpAWall) {
  auto f = [](double t) { return std::min(1.0, std::fabs(t - 10.5) - 0.05); };
  Walk plain = walk(f, 0, 1), fast = walk(f, 1, kRelax);
  ASSERT_TRUE(plain.ray.cls & render::kPixelHit);
  ASSERT_TRUE(fast.ray.cls & render::kPixelHit);
  EXPECT_NEAR(plain.ray.t, 10.45, 1e-3);
  EXPECT_NEAR(fast.ray.t, plain.ray.t, 1e-3);
  bool back = false;
  for (size_t i = 1; i < fast.at.size(); ++i) back = back || fast.at[i] < fast.at[i - 1];
  EXPECT_TRUE(back) << "no step fell back";
  EXPECT_LT(fast.at.size(), plain.at.size());
}

// The same without a fall-back check would go through: the relaxed march at
// relax 1.9 falls back once and relaxes no more.
TEST(MarchAccel, TheRelaxedMarchAlsoFallsBackThere) {
  auto f = [](double t) { return std::min(1.0, std::fabs(t - 10.5) - 0.05); };
  Walk relaxed = walk(f, 0, kRelax);
  ASSERT_TRUE(relaxed.ray.cls & render::kPixelHit);
  EXPECT_NEAR(relaxed.ray.t, 10.45, 1e-3);
  EXPECT_EQ(relaxed.ray.omega, 1.0);
}

// A point whose step failed (its sphere does not meet the previous one) but
// whose distance is positive: once the plain step's sphere reaches it, the
// ray moves to it without evaluating the field there again. Here the step
// from 9.5 lands at 11.4 (d = 0.4, spheres 1 + 0.4 < 1.9), the plain step
// goes to 10.5 (d = 1, which reaches 11.4), and the next evaluation is past
// 11.4.
TEST(MarchAccel, AFailedPointIsReusedNotEvaluatedAgain) {
  auto f = [](double t) { return std::min(1.0, std::fabs(t - 11.5) + 0.3); };
  Walk fast = walk(f, 1, kRelax);
  size_t fail = 0;
  for (size_t i = 0; i < fast.at.size(); ++i)
    if (std::fabs(fast.at[i] - 11.4) < 1e-9) fail = i;
  ASSERT_GT(fail, 0u) << "the step from 9.5 did not land at 11.4";
  ASSERT_LT(fail + 2, fast.at.size());
  EXPECT_NEAR(fast.at[fail + 1], 10.5, 1e-9) << "the fall-back is the plain step from 9.5";
  EXPECT_GT(fast.at[fail + 2], 11.4) << "11.4 was evaluated again";
  for (size_t i = 0; i < fast.at.size(); ++i) {
    if (i == fail) continue;
    EXPECT_GT(std::fabs(fast.at[i] - 11.4), 1e-9) << "evaluated twice at step " << i;
  }
  EXPECT_FALSE(fast.ray.cls & render::kPixelHit);
}

// The knob: the render block and --set reach it; the range is 0 or 1.
TEST(MarchAccel, IsAKnobOfTheRenderBlock) {
  const render::Knob* k = render::find_knob("march");
  ASSERT_NE(k, nullptr);
  render::RenderSettings s;
  std::string error;
  EXPECT_TRUE(render::set_knob(s, "march", 1, error)) << error;
  EXPECT_EQ(s.march.method, render::MarchMethod::Accelerated);
  EXPECT_FALSE(render::set_knob(s, "march", 2, error));
  EXPECT_EQ(error, "render.march must be 0 or 1, got 2");
  EXPECT_FALSE(render::set_knob(s, "march", -1, error));
  EXPECT_FALSE(render::set_knob(s, "march", 0.5, error));
  Compilation c = compile_ok("render { march = 1 }\nscene = sphere(1)\n");
  render::RenderSettings b;
  render::apply_scene_blocks(*c.scene, {}, b);
  EXPECT_EQ(b.march.method, render::MarchMethod::Accelerated);
}

// The shader and the CPU renderer step alike under the accelerated march:
// the same step count and hit mask on every example.
class GpuMarchAccel : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(GpuMarchAccel, ShaderAndCpuStepAlike) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  render::RenderSettings st = accelerated(stats_settings(*c.scene));
  Image g = gpu_image(*c.scene, st, 96, 54, true, false), k = cpu_image(*c.scene, st, 96, 54);
  render::RenderStats gs = render::stats_of(g.rgba), ks = render::stats_of(k.rgba);
  double diff = std::fabs(double(gs.total_steps) - double(ks.total_steps)) / std::max(1.0, double(gs.total_steps));
  std::printf("[ accel parity ] %-18s steps GPU %llu CPU %llu, hit masks agree on %.3f%%\n", GetParam().stem().c_str(),
              static_cast<unsigned long long>(gs.total_steps), static_cast<unsigned long long>(ks.total_steps),
              100 * mask_agreement(g, k));
  EXPECT_LE(diff, 0.001);
  EXPECT_GE(mask_agreement(g, k), 0.999);
  EXPECT_EQ(gs.overshoot, ks.overshoot);
}

INSTANTIATE_TEST_SUITE_P(Examples, GpuMarchAccel,
                         testing::ValuesIn(files_under(std::filesystem::path(source_dir()) / "examples", ".sdf")),
                         [](const testing::TestParamInfo<std::filesystem::path>& i) { return i.param.stem().string(); });

}  // namespace
}  // namespace sdf::test
