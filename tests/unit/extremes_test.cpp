// Scenes at the extremes, and the defects of the numerics issue, each on the
// float and double interpreter, the GPU probe and both renderers: finite
// values where the documented formula is finite (and the right ones where it
// has a closed form), no NaN or infinite pixel, a march within its budget.
#include <gtest/gtest.h>

#include <cfloat>

#include "interp.h"
#include "cpu.h"
#include "scene_settings.h"
#include "render_test_util.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

struct Case {
  const char* name;
  const char* text;
  std::vector<std::array<double, 4>> at;  // x, y, z, the exact distance (NaN: only finite)
  double time = 0;
};

constexpr double kAny = NAN;

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"scale_tiny", "scene = scale(sphere(1), 1e-20)\n", {{1, 0, 0, 1}, {0, 0, 0, -1e-20}, {3e18, 0, 0, 3e18}, {0, 2, 0, 2}}},
      {"scale_huge", "scene = scale(sphere(1), 1e20)\n", {{0, 0, 0, -1e20}, {1, 0, 0, -1e20}, {3e20, 0, 0, 2e20}}},
      {"twist_zero", "scene = twist(box(vec3(0.5, 1, 0.5)), 0)\n", {{0, 0, 0, -0.5}, {1, 0, 0, 0.5}}},
      {"twist_huge", "scene = twist(box(vec3(0.5, 1, 0.5)), 1e6)\n", {{0, 0, 0, -0.5}, {0.2, 0.3, 0.1, kAny}, {3, 5, 1, kAny}}},
      {"repeat_tiny", "scene = repeat(sphere(2e-7), vec3(1e-6, 0, 0))\n", {{0, 0, 0, -2e-7}, {1e-6, 0, 0, -2e-7}, {0, 1, 0, 1 - 2e-7}}},
      {"repeat_huge", "scene = repeat(sphere(1), vec3(1e16, 0, 0))\n", {{0.5, 0, 0, -0.5}, {-0.5, 0, 0, -0.5}, {3, 0, 0, 2}, {1e16, 0, 0, -1}}},
      {"repeat_1e8", "scene = repeat(sphere(1), vec3(1e8, 0, 0))\n", {{0.5, 0, 0, -0.5}, {1, 0, 0, 0}, {3, 0, 0, 2}}},
      {"fbm_0", "scene = sphere(1) + 0.1 * fbm(p, octaves: 0)\n", {{0, 0, 0, -1}, {2, 0, 0, 1}}},
      {"fbm_16", "scene = sphere(1) + 0.1 * fbm(p, octaves: 16)\n", {{0, 0, 0, kAny}, {2, 0, 0, kAny}, {1e6, 3, 0, kAny}}},
      {"zero_sizes", "scene = union(sphere(0), box(vec3(0)), capsule(vec3(0), vec3(0), 0), torus(0, 0), cylinder(0))\n",
       {{0, 0, 0, 0}, {1, 0, 0, 1}, {0, 2, 0, 0}, {0, 0, 3, 3}}},
      {"ellipsoid", "scene = ellipsoid(vec3(1, 2, 3))\n", {{0, 0, 0, -1}, {2, 0, 0, 1}, {1e20, 0, 0, kAny}, {1e30, 1e30, 0, kAny}}},
      // issue 25, N5 and N8: scale-free, and continuous at the centre (-min(radii) there and next to it)
      {"ellipsoid_tiny", "scene = ellipsoid(vec3(1e-20, 2e-20, 3e-20))\n",
       {{0, 0, 0, -1e-20}, {2e-20, 0, 0, 1e-20}, {0, 0, 4e-20, kAny}, {1, 1, 1, kAny}}},
      {"ellipsoid_centre", "scene = ellipsoid(vec3(0.5, 0.8, 1.1))\n",
       {{0, 0, 0, -0.5}, {0, 0, 1e-30, -0.5}, {1e-30, 1e-30, 1e-30, -0.5}, {0, 0, 1.1, 0}, {0.7, 0, 0, 0.2}}},
      {"sphere_1e30", "scene = sphere(1e30)\n", {{1e30, 0, 0, 0}, {0, 0, 0, -1e30}, {2e30, 0, 0, 1e30}}},
      {"far_length", "scene = sphere(1)\n", {{2e19, 0, 0, 2e19}, {1e-25, 0, 0, -1}, {1e38, 1e38, 0, 1.4142135623730951e38}}},
      {"long_capsule", "scene = capsule(vec3(-1e19, 0, 0), vec3(1e19, 0, 0), 1)\n", {{0, 0, 0, -1}, {0, 2, 0, 1}, {5e18, 3, 0, 2}}},
      {"smooth_k_denormal", "scene = smooth_union(sphere(1), box(vec3(0.5)), k: 1e-39)\n", {{0, 0, 0, -1}, {2, 0, 0, 1}}},
      {"smooth_param_k_0", "param k = 0 in [0, 1]\nscene = smooth_union(sphere(1), box(vec3(0.5)), k: k)\n", {{0, 0, 0, -1}, {2, 0, 0, 1}}},
      {"repeat_param_period_0", "param c = 0 in [0, 4]\nscene = union(repeat(sphere(0.4), vec3(c, 0, 0)), plane(vec3(0, 1, 0), 1))\n",
       {{0, 0, 0, -0.4}, {3, 0, 0, 1}, {2, 0, 0, 1}}},
      // issue 25, N7: a period below the smallest normal float is no repetition, in double too
      {"repeat_param_period_denormal",
       "param c = 1e-45 in [0, 4]\nscene = union(repeat(sphere(0.4), vec3(c, 0, 0)), plane(vec3(0, 1, 0), 1))\n",
       {{0, 0, 0, -0.4}, {3, 0, 0, 1}, {2, 0, 0, 1}}},
      {"time_1e6", "scene = translate(sphere(1), vec3(0, 0.5 * sin(t), 0))\n", {{0, 3, 0, kAny}, {0, 0, 0, kAny}}, 1e6},
      {"time_1e9", "scene = translate(sphere(1), vec3(0, 0.5 * sin(t), 0))\n", {{0, 3, 0, kAny}, {0, 0, 0, kAny}}, 1e9},
  };
  return c;
}

class GpuExtreme : public testing::TestWithParam<Case> {};

TEST_P(GpuExtreme, FiniteAndRightOnEveryBackend) {
  const Case& k = GetParam();
  Compilation c = compile_ok(k.text);
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  std::vector<float> xyz;
  for (auto [x, y, z, want] : k.at) xyz.insert(xyz.end(), {float(x), float(y), float(z)});
  std::vector<float> gpu;
  if (render_context()) gpu = gpu_probe(s, xyz, k.time);
  for (size_t i = 0; i < k.at.size(); ++i) {
    auto [x, y, z, want] = k.at[i];
    double d = eval_at(s, x, y, z, true, k.time), f = eval_at(s, x, y, z, false, k.time);
    std::string where = std::string(k.name) + " at (" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) + ")";
    ASSERT_TRUE(std::isfinite(d)) << where << " double: " << d;
    ASSERT_TRUE(std::isfinite(f)) << where << " float: " << f;
    if (!std::isnan(want)) {
      // the exact value, to the precision float has at this scale
      double tol = 1e-6 * std::max({1.0, std::fabs(want), std::fabs(x), std::fabs(y), std::fabs(z)});
      EXPECT_NEAR(d, want, tol * 1e-6) << where << " double";
      EXPECT_NEAR(f, want, tol) << where << " float";
    }
    if (!gpu.empty()) {
      ASSERT_TRUE(std::isfinite(gpu[i])) << where << " GPU: " << gpu[i];
      EXPECT_NEAR(gpu[i], f, 1e-6 * std::max(1.0, std::fabs(f)) + 1e-6) << where << " GPU against float";
    }
  }
}

// The whole render at the scene's framing (or the default camera), on GL
// and on the CPU: no pixel is NaN or infinite, and every ray ends within the
// step budget.
TEST_P(GpuExtreme, RendersWithNoNonFinitePixel) {
  const Case& k = GetParam();
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(k.text);
  ASSERT_TRUE(c.scene);
  render::RenderSettings s;
  s.view = render::View::Stats;
  for (const Image& img : {gpu_image(*c.scene, s, 48, 27), cpu_image(*c.scene, s, 48, 27)}) {
    render::RenderStats st = render::stats_of(img.rgba);
    EXPECT_EQ(st.non_finite, 0u) << k.name;
    EXPECT_LE(st.max_steps, s.march.max_steps) << k.name;
    EXPECT_EQ(st.pixels, 48u * 27u);
  }
}

INSTANTIATE_TEST_SUITE_P(Numerics, GpuExtreme, testing::ValuesIn(cases()), [](const auto& p) { return std::string(p.param.name); });

// The probe's distances and the float interpreter's, the same bits (NaN as NaN).
void expect_same_bits(const std::vector<float>& gpu, const Scene& s, const std::vector<float>& xyz) {
  if (gpu.empty()) return;
  for (size_t i = 0; i < xyz.size() / 3; ++i) {
    double f = eval_at(s, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], false);
    std::string where = "at (" + std::to_string(xyz[3 * i]) + ", " + std::to_string(xyz[3 * i + 1]) + ", " +
                        std::to_string(xyz[3 * i + 2]) + ")";
    EXPECT_TRUE(gpu[i] == f || (std::isnan(gpu[i]) && std::isnan(f))) << where << ": GPU " << gpu[i] << ", float " << f;
  }
}

// issue 25, N4: at odd multiples of the period in [2^23, 2^24), where
// floor(p / c + 0.5) rounds the tie to even, repeat keeps p's own copy, and
// cell is that copy's index on every backend (hash(cell) shows it).
TEST(GpuExtremeEdges, RepeatKeepsItsCopyAtOddMultiplesFarAway) {
  Compilation c = compile_ok("scene = repeat(sphere(0.2) + 0.01 * hash(cell), vec3(1, 0, 0))\n");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  std::vector<float> xyz;
  for (int i = 0; i < 200; ++i) xyz.insert(xyz.end(), {float(1e7 + 0.37 * i), 0.0f, 0.0f});
  std::vector<float> gpu;
  if (render_context()) gpu = gpu_probe(s, xyz);
  for (size_t i = 0; i < 200; ++i) {
    float x = xyz[3 * i];
    double d = eval_at(s, x, 0, 0, true), f = eval_at(s, x, 0, 0, false);
    EXPECT_LT(d, -0.18) << "double at " << x;  // p's own copy: the sphere's inside
    EXPECT_NEAR(f, d, 1e-7) << "float at " << x;
  }
  expect_same_bits(gpu, s, xyz);
}

// issue 25, N5: the ellipsoid at an infinite point is +inf, as every other
// primitive is, and NaN at a NaN point, on every backend.
TEST(GpuExtremeEdges, EllipsoidIsInfiniteAtInfinity) {
  Compilation c = compile_ok("scene = ellipsoid(vec3(0.5, 0.8, 1.1))\n");
  ASSERT_TRUE(c.scene);
  std::vector<float> xyz = {INFINITY, 0, 0, -INFINITY, 0, 0, 0, INFINITY, 1, INFINITY, -INFINITY, INFINITY, NAN, 0, 0};
  for (bool use_double : {false, true})
    for (size_t i = 0; i < xyz.size() / 3; ++i) {
      double d = eval_at(*c.scene, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], use_double);
      if (i + 1 < xyz.size() / 3) EXPECT_EQ(d, INFINITY) << i << (use_double ? " double" : " float");
      else EXPECT_TRUE(std::isnan(d)) << d;
    }
  if (render_context()) expect_same_bits(gpu_probe(*c.scene, xyz), *c.scene, xyz);
}

// Cameras at the extremes: inside a solid (at a sphere's exact centre, where
// the normal's central difference is 0), on a plane looking along it, and
// looking away from everything.
TEST(GpuExtremeCameras, InsideOnAPlaneAndAtNothing) {
  REQUIRE_RENDER_GL();
  struct Cam {
    const char* text;
    render::Vec3 eye, target;
  };
  const Cam cams[] = {{"scene = sphere(1)\n", {0, 0, 0}, {0, 0, 1}},
                      {"scene = box(vec3(1))\n", {0.5, 0.5, 0.5}, {1, 0.5, 0.5}},
                      {"scene = plane(vec3(0, 1, 0), 0)\n", {0, 0, 0}, {1, 0, 0}},
                      {"scene = translate(sphere(1), vec3(0, 100, 0))\n", {0, 0, 0}, {0, -1, 0}}};
  for (const Cam& cam : cams) {
    Compilation c = compile_ok(cam.text);
    for (render::View v : {render::View::Stats, render::View::Shaded}) {
      render::RenderSettings s;
      s.camera.eye = cam.eye;
      s.camera.target = cam.target;
      s.camera_given = true;
      s.view = v;
      for (const Image& img : {gpu_image(*c.scene, s, 40, 24), cpu_image(*c.scene, s, 40, 24)}) {
        if (v == render::View::Stats) {
          EXPECT_EQ(render::stats_of(img.rgba).non_finite, 0u) << cam.text;
          continue;
        }
        size_t magenta = 0;
        for (size_t i = 0; i < img.rgba.size(); i += 4)
          magenta += img.rgba[i] == 255 && img.rgba[i + 1] == 0 && img.rgba[i + 2] == 255;
        EXPECT_EQ(magenta, 0u) << cam.text;
      }
    }
  }
}

// Defects of the issue that are about the tools: none of glsl, render and
// probe exits 70 on a scene check accepts; what is certainly beyond float
// is refused by check itself, with its location.
TEST(GpuExtremeCli, NoBackendFailureOnWhatCheckAccepts) {
  std::string dir = testing::TempDir();
  write_file(dir + "/inf.sdf", "scene = min(sphere(1), 1e30 * 1e30)\n");
  std::string out, err;
  EXPECT_EQ(run_sdfc("check " + dir + "/inf.sdf", &out, &err), 1);
  EXPECT_NE(err.find("inf.sdf:1:24: error[E0511]"), std::string::npos) << err;
  for (const char* text : {"scene = capsule(vec3(-1e19, 0, 0), vec3(1e19, 0, 0), 1)\n", "scene = sphere(1e30)\n",
                           "scene = ellipsoid(vec3(1, 2, 3))\n", "scene = smooth_union(sphere(1), box(vec3(0.5)), k: 1e-39)\n"}) {
    write_file(dir + "/ok.sdf", text);
    ASSERT_EQ(run_sdfc("check " + dir + "/ok.sdf", &out, &err), 0) << text << err;
    EXPECT_EQ(run_sdfc("glsl " + dir + "/ok.sdf", &out, &err), 0) << text << err;
    EXPECT_EQ(run_sdfc("probe " + dir + "/ok.sdf --at 0,0,0 --at 1e20,0,0", &out, &err), 0) << text << err;
    EXPECT_EQ(out.find("nan"), std::string::npos) << text << out;
    EXPECT_EQ(run_sdfc("render " + dir + "/ok.sdf -o " + dir + "/ok.png --size 32x18", &out, &err), 0) << text << err;
  }
}

}  // namespace
}  // namespace sdf::test
