// Time at any t (issue 25, item 3): per-point expressions of t keep t's
// digits at t = 1e9. Ir::make reduces a periodic function's fixed part
// modulo its period (sin(p.x + t) reads mod(t, 2 pi), computed on the host in
// double), so the float interpreter, the double one and the shader agree, and
// an animation's frames at t0 = 1e9 move as at t0 = 0; what cannot be
// reduced (a translation by t) gets a located warning. Real GL on llvmpipe.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "host_uniforms.h"
#include "interp.h"
#include "render_test_util.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

constexpr double kFar = 1e9;
const char* kWavy = "scene = sphere(0.5) + 0.1 * sin(p.x * 4 + t) + 0.05 * cos(3 * (p.y - 2 * t))\n";

double wavy(double x, double y, double z, double t) {
  return std::sqrt(x * x + y * y + z * z) - 0.5 + 0.1 * std::sin(x * 4 + t) + 0.05 * std::cos(3 * (y - 2 * t));
}

TEST(FarTime, PeriodicFunctionsOfTKeepTheirDigitsInFloat) {
  Compilation c = compile_ok(kWavy);
  ASSERT_TRUE(c.scene);
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<float> f(tape);
  Evaluator<double> d(tape);
  for (double t : {0.0, 1.25, kFar, kFar + 0.5, -kFar}) {
    f.set_time(t);
    d.set_time(t);
    for (float x : {-0.4f, 0.1f, 0.3f}) {
      double want = wavy(x, 0.2, -0.1, t);
      EXPECT_NEAR(d.eval_one(x, 0.2f, -0.1f), want, 1e-6) << "double at t=" << t;
      EXPECT_NEAR(f.eval_one(x, 0.2f, -0.1f), want, 1e-5) << "float at t=" << t;
    }
  }
}

TEST(FarTime, GpuProbeAgreesWithTheInterpreterAtLargeT) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(kWavy);
  ASSERT_TRUE(c.scene);
  std::vector<float> xyz = {-0.4f, 0.2f, -0.1f, 0.1f, 0.2f, -0.1f, 0.3f, -0.3f, 0.2f};
  std::vector<float> gpu = gpu_probe(*c.scene, xyz, kFar);
  ASSERT_EQ(gpu.size(), 3u);
  for (size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(gpu[i], wavy(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], kFar), 1e-5) << "point " << i;
}

render::RenderSettings front() {
  render::RenderSettings s;
  s.camera = {.eye = {0, 0.3, 2.2}, .target = {0, 0, 0}, .up = {0, 1, 0}, .fov = 50};
  s.camera_given = true;
  return s;
}

Image drawn_at(const Scene& world, double t, bool gpu) {
  render::RenderSettings s = front();
  render::FramePlan plan = plan_of(world, s, 96, 54, t);
  return draw_frame(plan, plan.first, plan.inputs(t), gpu);
}

// Frames a quarter second apart differ at 1e9 as at 0, and GL and the CPU
// renderer draw the same frame there.
TEST(FarTime, GpuAndCpuAnimationAtLargeTMovesAndAgrees) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(kWavy);
  ASSERT_TRUE(c.scene);
  for (double t0 : {0.0, kFar}) {
    Image a = drawn_at(*c.scene, t0, true), b = drawn_at(*c.scene, t0 + 0.25, true);
    Image cpu = drawn_at(*c.scene, t0, false);
    double moved = psnr(a, b), agree = psnr(a, cpu);
    std::printf("[ time ] t0 = %g: frames 0.25 apart %.1f dB apart; GL against CPU %.1f dB\n", t0, moved, agree);
    EXPECT_LT(moved, 40) << "the frames at t0 = " << t0 << " do not move";
    EXPECT_GT(agree, 40) << "GL and the CPU renderer differ at t0 = " << t0;
  }
}

TEST(FarTime, ATranslationByTIsFoundWhereFloatCannotHoldIt) {
  Compilation c = compile_ok("scene = union(sphere(0.5) + 0.1 * sin(p.x + t), translate(box(vec3(0.2)), vec3(0.001 * t, 0, 0)))\n");
  ASSERT_TRUE(c.scene);
  std::vector<NodeId> results = {c.scene->distance()};
  EXPECT_TRUE(coarse_time_reads(*c.scene, results, {.time = 1000}).empty());
  auto reads = coarse_time_reads(*c.scene, results, {.time = kFar});
  ASSERT_EQ(reads.size(), 1u) << "only the translation reads a large t in float";
  EXPECT_NEAR(std::fabs(reads[0].value), 1e6, 1);
}

TEST(FarTime, GpuRenderWarnsOfATranslationByTAtItsSpan) {
  TempDir dir;
  write_file(dir / "moving.sdf", "scene = translate(box(vec3(0.2)), vec3(0.001 * t, 0, 0))\n");
  write_file(dir / "wavy.sdf", kWavy);
  std::string err;
  EXPECT_EQ(run_sdfc("render " + dir / "moving.sdf" + " -o " + dir / "a.png" +
                         " --size 32x18 --eye 0,0,3 --target 0,0,0 --time 1e9", nullptr, &err), 0) << err;
  EXPECT_NE(err.find("moving.sdf:1:"), std::string::npos) << err;
  EXPECT_NE(err.find("reads 1e+06 in float, whose spacing there is 0.0625"), std::string::npos) << err;
  err.clear();
  EXPECT_EQ(run_sdfc("render " + dir / "wavy.sdf" + " -o " + dir / "b.png" + " --size 32x18 --time 1e9", nullptr, &err), 0) << err;
  EXPECT_EQ(err.find("in float, whose spacing"), std::string::npos) << err;
}

}  // namespace
}  // namespace sdf::test
