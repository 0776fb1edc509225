// Noise and fbm far from the origin (issue 25, item 2 and N3). Noise read
// at world coordinates far out (the scene where it is, the camera at D): on
// GL and on the CPU renderer in float, the image is the double CPU
// renderer's (at most 0.1% of pixels differ) at D = 1e2 .. 4e7, each corner
// of the far lattice hashed from K + floor(v) (render/relative.h,
// far_noise_scene). And a scene
// displaced by noise or fbm, moved D away with the camera moved along,
// renders as it does at the origin on GL and on the CPU renderer (at most
// 0.1% of pixels differ) at D = 1e2 .. 4e7, and the step bounds' part boxes
// (render/step_bounds.h) are the origin's boxes moved by D: the search that
// finds them runs on the part with its own offsets taken out. Without that,
// the box of the fbm rock followed its place among the search's cells and
// the image differed on 0.14% of pixels at 1e3. Real GL on llvmpipe.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "render_test_util.h"
#include "test_util.h"

namespace sdf::test {
namespace {

constexpr int kW = 160, kH = 90;

// A rock (a sphere displaced by 5 octaves of fbm) on an fbm-displaced
// ground: two parts that over-estimate, the rock's stepped in its box.
const char* kFbm =
    "union(sphere(1) + 0.15 * fbm(p * 3, octaves: 5), plane(vec3(0, 1, 0), 1) + 0.2 * fbm(p, octaves: 4))";
// A sphere displaced by one octave of noise, on a plain floor.
const char* kNoise = "union(sphere(1) + 0.1 * noise(p * 4), plane(vec3(0, 1, 0), 1))";

// The shape translated by (d, 0, 0); the shape's spans do not depend on d.
Compilation moved(const char* shape, double d) {
  char at[64];
  std::snprintf(at, sizeof at, "vec3(%.17g, 0, 0)", d);
  Compilation c = compile_ok(std::string("scene = translate(") + shape + ", " + at + ")\n");
  EXPECT_TRUE(c.scene) << shape;
  return c;
}

render::RenderSettings seen_from(double x) {
  render::RenderSettings s;
  s.camera = {.eye = {x + 0.3, 1.5, 4}, .target = {x, 0, 0}, .up = {0, 1, 0}, .fov = 60};
  s.camera_given = true;
  return s;
}

const double kFar[] = {1e2, 1e3, 1e5, 1e6, 4e7};

using Draw = Image (*)(const Scene&, const render::RenderSettings&);
Image on_gpu(const Scene& s, const render::RenderSettings& st) { return gpu_image(s, st, kW, kH); }
Image on_cpu(const Scene& s, const render::RenderSettings& st) { return cpu_image(s, st, kW, kH); }

void far_matches_origin(Draw draw, const char* backend) {
  for (const char* shape : {kNoise, kFbm}) {
    Compilation here = moved(shape, 0);
    ASSERT_TRUE(here.scene);
    Image origin = draw(*here.scene, seen_from(0));
    for (double d : kFar) {
      Compilation there = moved(shape, d);
      ASSERT_TRUE(there.scene);
      double share = differing(origin, draw(*there.scene, seen_from(d)));
      std::printf("[ far noise ] %s, %s at %g: %.3f%% of pixels differ from the origin render\n", backend,
                  shape == kFbm ? "fbm rock on fbm ground" : "noise-displaced sphere", d, 100 * share);
      EXPECT_LE(share, 0.001) << backend << " " << shape << " at " << d;
    }
  }
}

TEST(FarNoise, GpuRenderMatchesTheOriginRender) {
  REQUIRE_RENDER_GL();
  far_matches_origin(on_gpu, "GL");
}

TEST(FarNoise, CpuRenderMatchesTheOriginRender) { far_matches_origin(on_cpu, "CPU"); }

// A ground displaced by noise or fbm read where the camera is: its lattice
// 4e5 .. 1.6e8 cells from the origin at the far distances (past 2^24 both
// hash the lattice point rounded to float).
const char* kGroundNoise = "plane(vec3(0, 1, 0), 1) + 0.2 * noise(p * 4)";
const char* kGroundFbm = "plane(vec3(0, 1, 0), 1) + 0.2 * fbm(p * 4, octaves: 4)";

Image on_cpu_double(const Scene& s, const render::RenderSettings& st) {
  render::RenderSettings d = st;
  d.precision = render::Precision::Double;
  return cpu_image(s, d, kW, kH);
}

void far_lattice_matches_double(Draw draw, const char* backend) {
  for (const char* shape : {kGroundNoise, kGroundFbm}) {
    Compilation c = compile_ok(std::string("scene = ") + shape + "\n");
    ASSERT_TRUE(c.scene) << shape;
    for (double d : kFar) {
      render::RenderSettings s = seen_from(d);
      double share = differing(on_cpu_double(*c.scene, s), draw(*c.scene, s));
      std::printf("[ far noise ] %s, %s seen at %g: %.3f%% of pixels differ from the double render\n", backend,
                  shape, d, 100 * share);
      EXPECT_LE(share, 0.001) << backend << " " << shape << " at " << d;
    }
  }
}

TEST(FarNoise, GpuRenderOfAFarLatticeMatchesDouble) {
  REQUIRE_RENDER_GL();
  far_lattice_matches_double(on_gpu, "GL");
}

TEST(FarNoise, CpuRenderOfAFarLatticeMatchesDouble) { far_lattice_matches_double(on_cpu, "CPU"); }

// The part boxes, bounds and local grids of the fbm scene moved by d are the
// origin's, the boxes moved by d (in world coordinates: the drawn box plus
// the render origin).
TEST(FarNoise, StepBoxesMoveWithTheScene) {
  Compilation here = moved(kFbm, 0);
  ASSERT_TRUE(here.scene);
  render::FramePlan at0 = plan_of(*here.scene, seen_from(0), kW, kH);
  size_t guarded = 0;
  for (const render::StepPart& p : at0.steps.parts) guarded += p.guarded;
  ASSERT_EQ(guarded, 1u);  // the rock; the ground's surface is not finite
  for (double d : {1e3, 1e5, 1e6}) {
    Compilation there = moved(kFbm, d);
    ASSERT_TRUE(there.scene);
    render::FramePlan far = plan_of(*there.scene, seen_from(d), kW, kH);
    ASSERT_EQ(far.steps.parts.size(), at0.steps.parts.size()) << d;
    for (const render::StepPart& p : at0.steps.parts) {
      const render::StepPart* q = nullptr;
      for (const render::StepPart& r : far.steps.parts)
        if (r.span.begin == p.span.begin && r.span.end == p.span.end) q = &r;
      ASSERT_NE(q, nullptr) << d;
      EXPECT_EQ(q->guarded, p.guarded) << d;
      EXPECT_NEAR(q->bound, p.bound, 1e-9 * p.bound) << d;
      EXPECT_EQ(q->grid, p.grid) << d;
      EXPECT_NEAR(q->cell_hi, p.cell_hi, 1e-9 * p.cell_hi) << d;
      if (!p.guarded) continue;
      for (size_t i = 0; i < 3; ++i) {
        double shift = far.origin[i] - at0.origin[i] - (i == 0 ? d : 0);
        EXPECT_NEAR(q->lo[i] + shift, p.lo[i], 1e-6) << d << " axis " << i;
        EXPECT_NEAR(q->hi[i] + shift, p.hi[i], 1e-6) << d << " axis " << i;
      }
      std::printf("[ far noise ] the rock's box at %g: (%.4f, %.4f, %.4f) .. (%.4f, %.4f, %.4f) about the origin %g\n", d,
                  q->lo[0], q->lo[1], q->lo[2], q->hi[0], q->hi[1], q->hi[2], far.origin[0]);
    }
  }
}

}  // namespace
}  // namespace sdf::test
