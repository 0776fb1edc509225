// fbm's level of detail (render/detail.h): the octave cap, the fade by
// wavelength against the footprint, the outer factors that are part of the
// amplitude, and what the fade costs the image against LOD off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "detail.h"
#include "render_test_util.h"
#include "scene_settings.h"

namespace sdf::test {
namespace {

GlslShader drawn_shader(const Scene& s, const render::RenderSettings& settings) {
  return emit_fragment(s, render::march_main(settings, s));
}

// ---- fbm's octaves: the cap and the level of detail ----

size_t count_op(const Scene& s, Op op) {
  size_t n = 0;
  std::vector<char> live = s.ir.reached(s.root_nodes());
  for (size_t i = 0; i < live.size(); ++i) n += live[i] && s.ir.node(static_cast<NodeId>(i)).op == op;
  return n;
}

Scene example(const char* name, render::RenderSettings& settings) {
  Compilation c = compile_ok(read_file(std::filesystem::path(source_dir()) / "examples" / name));
  EXPECT_TRUE(c.scene);
  render::apply_scene_blocks(*c.scene, {}, settings);
  return std::move(*c.scene);
}

TEST(Detail, OctaveCapStopsEveryFbm) {
  render::RenderSettings s;
  Scene scene = example("columns_detail.sdf", s);
  ASSERT_EQ(scene.octaves.size(), 4u);  // fbm(8 * p, octaves: 4)
  EXPECT_EQ(count_op(scene, Op::Noise), 4u);
  s.detail.lod = false;
  for (int cap : {0, 1, 3, 4, 16}) {
    s.detail.max_octaves = cap;
    Scene d = render::detail_scene(scene, s, 90, 0.0);
    EXPECT_EQ(count_op(d, Op::Noise), static_cast<size_t>(std::min(cap, 4))) << cap;
  }
  s.detail.max_octaves = 4;  // nothing to cap, no LOD: the scene itself
  EXPECT_EQ(render::detail_scene(scene, s, 90, 0.0).ir.size(), scene.ir.size());
}

// The fade: an octave counts fully where its wavelength is kFullWavelength
// footprints or more, not at all at half that or less, linearly between.
TEST(Detail, OctavesFadeByWavelengthAgainstTheFootprint) {
  Compilation one = compile_ok("scene = p.y + fbm(p, octaves: 1, amplitude: 0.1)");
  Compilation two = compile_ok("scene = p.y + fbm(p, octaves: 2, amplitude: 0.1)");
  render::RenderSettings s;
  s.camera.eye = {0, 0, 0};
  s.camera.fov = 90;  // k = 2 / height
  const int height = 100;
  double k = render::footprint_per_distance(s, height);
  EXPECT_NEAR(k, 0.02, 1e-12);
  Scene d = render::detail_scene(*two.scene, s, height, 0.0);
  // octave 1 has wavelength 0.5 (noise(2 p)): full within `full` of the
  // eye, gone beyond twice that (where octave 0, wavelength 1, begins to
  // fade).
  const double full = 0.5 / (render::kFullWavelength * k);
  for (double at : {0.2, 0.9, 1.1, 1.5, 1.8, 1.95}) {
    double x = at * full * 0.6, y = at * full * 0.8;
    double v1 = eval_at(*one.scene, x, y, 0.3, true), v2 = eval_at(*two.scene, x, y, 0.3, true);
    double r = std::hypot(at * full, 0.3);
    double w = std::clamp(2 - 2 * (k * r) * render::kFullWavelength / (2 * 0.5), 0.0, 1.0);
    EXPECT_NEAR(eval_at(d, x, y, 0.3, true), v1 + w * (v2 - v1), 1e-12) << at;
  }
}

// An octave far below a footprint and too flat to tilt a normal fades on
// its amplitude too; one as fine but steeper is kept while it is resolved.
TEST(Detail, FaintOctavesFadeOnTheirAmplitude) {
  render::RenderSettings s;
  s.camera.eye = {0, 0, 4};
  const int height = 90;
  Compilation faint = compile_ok("scene = sphere(1) + fbm(p, octaves: 2, amplitude: 1e-5)");
  Compilation steep = compile_ok("scene = sphere(1) + fbm(p, octaves: 2, amplitude: 0.01)");
  EXPECT_EQ(count_op(render::detail_scene(*faint.scene, s, height, 2.0), Op::Noise), 0u);
  EXPECT_EQ(count_op(render::detail_scene(*steep.scene, s, height, 2.0), Op::Noise), 2u);
}

// One field, five spellings: the constant outside the fbm is part of the
// amplitude the fade reads, so the faded fields agree to rounding.
TEST(Detail, ConstantOuterFactorsAreTheAmplitude) {
  const char* spellings[] = {
      "scene = sphere(1) + fbm(4 * p, octaves: 8, amplitude: 0.05)",
      "scene = sphere(1) + 0.05 * fbm(4 * p, octaves: 8)",
      "scene = sphere(1) - fbm(4 * p, octaves: 8) * -0.05",
      "scene = sphere(1) + fbm(4 * p, octaves: 8) / 20",
      "scene = sphere(1) + 0.1 * (0.5 * fbm(4 * p, octaves: 8) + 1) - 0.1",
  };
  render::RenderSettings s;
  s.camera.eye = {0, 0, 6};
  const int height = 90;
  Compilation first = compile_ok(spellings[0]);
  Scene base = render::detail_scene(*first.scene, s, height, 2.5);
  ASSERT_LT(count_op(base, Op::Noise), 8u);  // some octaves are out of reach: the fade is at work
  for (const char* text : spellings) {
    Compilation c = compile_ok(text);
    Scene d = render::detail_scene(*c.scene, s, height, 2.5);
    EXPECT_EQ(count_op(d, Op::Noise), count_op(base, Op::Noise)) << text;
    for (double t : {0.0, 0.7, 1.9, 2.6, 4.4}) {
      double x = std::cos(t), y = std::sin(3 * t) * 0.3, z = std::sin(t) + 0.2 * t;
      EXPECT_NEAR(eval_at(d, x, y, z, true), eval_at(base, x, y, z, true), 1e-12) << text << " at " << t;
    }
  }
}

render::RenderSettings far_camera(render::RenderSettings s, double factor) {
  for (size_t i = 0; i < 3; ++i) s.camera.eye[i] = s.camera.target[i] + (s.camera.eye[i] - s.camera.target[i]) * factor;
  return s;
}

TEST(Detail, FarCameraDropsOctavesItCannotSee) {
  render::RenderSettings s;
  Scene scene = example("columns_detail.sdf", s);
  const int h = 90;
  size_t near_noise = 0, far_noise = 0, lines_near = 0, lines_far = 0;
  for (double factor : {1.0, 12.0}) {
    render::RenderSettings f = far_camera(s, factor);
    Scene d = render::detail_scene(scene, f, h, frame_of(scene, f));
    size_t noise = count_op(d, Op::Noise), lines = drawn_shader(d, f).line_node.size();
    std::printf("[ detail ] camera x%-4g nearest %.3f footprint/distance %.5f: %zu of 4 octaves, %zu shader lines\n", factor,
                render::nearest_distance(scene, f, frame_of(scene, f)), render::footprint_per_distance(f, h), noise, lines);
    (factor == 1.0 ? near_noise : far_noise) = noise;
    (factor == 1.0 ? lines_near : lines_far) = lines;
  }
  EXPECT_EQ(near_noise, 4u);
  EXPECT_LT(far_noise, near_noise);
  EXPECT_LT(lines_far, lines_near);
}

// LOD on against off, far away: close images; and both backends agree with
// LOD on, since both draw the same rebuilt scene.
TEST(DetailGpu, LodKeepsTheImageAndTheBackendsAgree) {
  REQUIRE_RENDER_GL();
  render::RenderSettings s0;
  Scene scene = example("columns_detail.sdf", s0);
  render::RenderSettings on = far_camera(s0, 6.0), off = on;
  off.detail.lod = false;
  const int w = 160, h = 90;
  Image img_on = gpu_image(scene, on, w, h), img_off = gpu_image(scene, off, w, h);
  double p = psnr(img_on, img_off);
  render::RenderSettings st = on;
  st.view = render::View::Stats;
  Comparison cmp = compare(gpu_image(scene, st, w, h), cpu_image(scene, st, w, h), img_on, cpu_image(scene, on, w, h));
  std::printf("[ detail ] columns_detail x6: LOD on against off PSNR %.1f dB; GL against CPU with LOD: hit mask %.3f%%, "
              "PSNR %.1f dB\n", p, 100 * cmp.mask_agree, cmp.psnr);
  EXPECT_GE(p, 30.0);
  EXPECT_GE(cmp.mask_agree, 0.999);
  EXPECT_GE(cmp.psnr, 40.0);
}

// A displaced sphere seen from `distance` (its octaves 8 to 1/64 of a unit
// across: the far views cannot resolve the finest).
render::RenderSettings rock_view(double distance) {
  render::RenderSettings s;
  s.camera.eye = {0, 0.4 * distance, distance};
  s.camera.target = {0, 0, 0};
  return s;
}
std::string rock(const char* displacement) { return std::string("scene = sphere(1) + ") + displacement; }

// The two spellings draw the same image: their faded fields differ only by
// the order of the float products (0.05 * (n0 + 0.5 n1) against 0.05 n0 +
// 0.025 n1), a few ulps of the distance, which moves a hit by far less than
// a colour level.
TEST(Detail, SpellingsOfOneFieldRenderAlike) {
  Compilation a = compile_ok(rock("fbm(4 * p, octaves: 8, amplitude: 0.05)"));
  Compilation b = compile_ok(rock("0.05 * fbm(4 * p, octaves: 8)"));
  for (double dist : {3.0, 9.0}) {
    render::RenderSettings s = rock_view(dist);
    double p = psnr(cpu_image(*a.scene, s, 160, 90), cpu_image(*b.scene, s, 160, 90));
    std::printf("[ detail ] rock at %g: amplitude: 0.05 against 0.05 * fbm PSNR %.1f dB\n", dist, p);
    EXPECT_GE(p, 60.0) << dist;
  }
}

// LOD on against off at the default settings, near and far: within 25 dB
// of it, and no more than 1.5 dB farther than LOD off from the same view at
// aa 4 (the fade removes detail finer than a sample; that detail is part
// of the aa-4 image's shading, so the fade cannot be closer to it than
// LOD off, only not much farther). The faded field steps soundly: no
// overshooting pixel (the step bounds are derived from the faded field).
TEST(Detail, LodOnStaysNearLodOff) {
  Compilation c = compile_ok(rock("0.05 * fbm(4 * p, octaves: 8)"));
  for (double dist : {3.0, 9.0, 27.0}) {
    render::RenderSettings on = rock_view(dist), off = on, fine = on, st = on;
    off.detail.lod = false;
    fine.detail.lod = false;
    fine.aa = 4;
    st.view = render::View::Stats;
    Image img_on = cpu_image(*c.scene, on, 160, 90), img_off = cpu_image(*c.scene, off, 160, 90);
    Image truth = cpu_image(*c.scene, fine, 160, 90);
    double p = psnr(img_on, img_off), p_on = psnr(img_on, truth), p_off = psnr(img_off, truth);
    render::RenderStats stats = render::stats_of(cpu_image(*c.scene, st, 160, 90).rgba);
    std::printf("[ detail ] rock at %g: LOD on against off PSNR %.1f dB; against aa 4: on %.1f dB, off %.1f dB; "
                "overshoot %zu\n", dist, p, p_on, p_off, stats.overshoot);
    EXPECT_GE(p, 25.0) << dist;
    EXPECT_GE(p_on, p_off - 1.5) << dist;
    EXPECT_EQ(stats.overshoot, 0u) << dist;
  }
}

}  // namespace
}  // namespace sdf::test
