// The renderer's two implementations agree (march.glsl on GL, cpu.cpp over
// the interpreter): on every example, the same hit mask on at least 99.9% of
// the pixels, a PSNR of at least 40 dB on the pixels both hit, and total
// primary-ray steps within 0.1%. The figures are printed per example.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cpu.h"
#include "gl_context.h"
#include "gl_draw.h"
#include "render_test_util.h"
#include "shader.h"
#include "scene_settings.h"
#include "test_util.h"

namespace sdf::test {
namespace {

class GpuRenderParity : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(GpuRenderParity, CpuImageMatchesTheShader) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  // The scene's own settings (camera, lights, background, render block);
  // for a scene without a camera, the default one moved towards its target
  // until a fifth of the pixels hit: the examples' scales differ (framing.h
  // frames a scene for the driver; this test does not depend on it).
  render::RenderSettings shaded;
  render::apply_scene_blocks(s, {}, shaded);
  render::RenderSettings stats = shaded;
  stats.view = render::View::Stats;
  for (int k = 0; k < 4 && !shaded.camera_given && render::stats_of(cpu_image(s, stats, 40, 24).rgba).hit < 40 * 24 / 5; ++k) {
    for (int i = 0; i < 3; ++i) shaded.camera.eye[size_t(i)] *= 0.5;
    stats.camera = shaded.camera;
  }
  Image gs = gpu_image(s, stats, 160, 90), cs = cpu_image(s, stats, 160, 90);
  Image gi = gpu_image(s, shaded, 160, 90), ci = cpu_image(s, shaded, 160, 90);
  ASSERT_EQ(gs.rgba.size(), cs.rgba.size());
  ASSERT_EQ(gi.rgba.size(), ci.rgba.size());
  Comparison cmp = compare(gs, cs, gi, ci);
  render::RenderStats g = render::stats_of(gs.rgba), k = render::stats_of(cs.rgba);
  double step_diff = std::fabs(double(g.total_steps) - double(k.total_steps)) / std::max<double>(1.0, double(g.total_steps));
  std::printf("[ parity ] %-18s hit mask agrees on %.3f%% of pixels (%zu hit), PSNR %.1f dB on both-hit pixels, "
              "steps GPU %llu CPU %llu (%.4f%%)\n",
              GetParam().stem().c_str(), 100.0 * cmp.mask_agree, g.hit, cmp.psnr,
              static_cast<unsigned long long>(g.total_steps), static_cast<unsigned long long>(k.total_steps),
              100.0 * step_diff);
  EXPECT_GE(cmp.mask_agree, 0.999);
  EXPECT_GE(cmp.psnr, 40.0);
  EXPECT_LE(step_diff, 0.001);
  EXPECT_EQ(g.non_finite, k.non_finite);
}

INSTANTIATE_TEST_SUITE_P(Examples, GpuRenderParity,
                         testing::ValuesIn(files_under(std::filesystem::path(source_dir()) / "examples", ".sdf")),
                         [](const testing::TestParamInfo<std::filesystem::path>& i) { return i.param.stem().string(); });

// Every view and the lighting switches, on one scene: the two agree there
// too (a view the CPU did not implement as the shader does would show).
TEST(GpuRenderParity, EveryViewAndSwitch) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(
      "scene = union(smooth_union(sphere(0.6), translate(box(vec3(0.4)), vec3(0.6, 0.2, 0)), k: 0.2), "
      "plane(vec3(0, 1, 0), 0.6))\n");
  ASSERT_TRUE(c.scene);
  std::vector<render::RenderSettings> cases;
  for (render::View v : {render::View::Shaded, render::View::Steps, render::View::Normals, render::View::Depth,
                         render::View::Ao, render::View::Shadow, render::View::Material}) {
    render::RenderSettings st;
    st.view = v;
    cases.push_back(st);
  }
  render::RenderSettings off;
  off.lighting.ao = off.lighting.shadows = off.lighting.specular = off.lighting.fog = false;
  off.lighting.normal_taps = 4;
  off.aa = 2;
  off.march.relax = 1.4;
  cases.push_back(off);
  render::RenderSettings lights;  // two shadow casters, one of them a point light, and a sky
  lights.lights = {{.kind = render::Light::Kind::Point, .position = {1.5, 2.0, 1.0}, .color = {1, 0.8, 0.6}, .softness = 16},
                   {.kind = render::Light::Kind::Directional, .direction = {-0.5, 0.6, 0.3}, .intensity = 0.5},
                   {.kind = render::Light::Kind::Sky, .direction = {0, 1, 0}, .intensity = 0.3}};
  cases.push_back(lights);
  render::RenderSettings shadow_view = lights;
  shadow_view.view = render::View::Shadow;
  cases.push_back(shadow_view);
  for (const render::RenderSettings& st : cases) {
    Image g = gpu_image(*c.scene, st, 96, 54), k = cpu_image(*c.scene, st, 96, 54);
    double p = psnr(g, k);
    std::printf("[ parity ] view %-8s aa %d: PSNR %.1f dB\n", render::view_name(st.view), st.aa, p);
    EXPECT_GE(p, 40.0) << render::view_name(st.view);
  }
}

TEST(RenderCpu, ACancelledRenderReturnsNothing) {
  Compilation c = compile_ok("scene = sphere(1)\n");
  ASSERT_TRUE(c.scene);
  Cancel cancel;
  cancel.requested = 2;
  render::RenderSettings st;
  EXPECT_FALSE(render::render_cpu(*c.scene, st, frame_of(*c.scene, st), {.width = 64, .height = 64, .cancel = &cancel}));
  EXPECT_EQ(cancel.armed.load(), 0);
  cancel.requested = 0;
  render::CpuCounters counters;
  auto img = render::render_cpu(*c.scene, st, frame_of(*c.scene, st),
                                {.width = 64, .height = 64, .threads = 1, .counters = &counters});
  ASSERT_TRUE(img);
  EXPECT_EQ(img->rgba.size(), 64u * 64u * 4u);
  EXPECT_GE(counters.field_evals, counters.primary_steps);
  EXPECT_GE(counters.primary_steps, 64u * 64u);
}

// trace_pixel replays a pixel: its steps end as the render's did, name the
// union's operand that decided the distance, and give the pixel's colour.
TEST(RenderTrace, ExplainsAPixel) {
  std::string text = "scene = union(sphere(0.6), plane(vec3(0, 1, 0), 0.6))\n";
  Compilation c = compile_ok(text);
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  render::RenderSettings st;
  Image img = cpu_image(s, st, 64, 36);
  render::RenderSettings stats = st;
  stats.view = render::View::Stats;
  Image si = cpu_image(s, stats, 64, 36);
  auto trace = [&](int x, int y) { return render::trace_pixel(s, st, frame_of(s, st), 64, 36, x, y); };
  std::string centre = trace(32, 18), floor = trace(32, 34), sky = trace(32, 1);
  std::printf("%s", centre.c_str());
  for (const std::string* t : {&centre, &floor}) {
    EXPECT_NE(t->find(" hit"), std::string::npos) << *t;
    EXPECT_NE(t->find("decided by"), std::string::npos) << *t;
    EXPECT_NE(t->find("normal ("), std::string::npos) << *t;
    EXPECT_NE(t->find("light 0 (directional): diffuse"), std::string::npos) << *t;
    EXPECT_NE(t->find("ambient occlusion"), std::string::npos) << *t;
    EXPECT_NE(t->find("fog"), std::string::npos) << *t;
  }
  EXPECT_NE(sky.find("miss (sky)"), std::string::npos) << sky;
  // the steps printed are the stats view's count for that pixel
  size_t px = (18 * 64 + 32) * 4;
  int steps = si.rgba[px] | (si.rgba[px + 1] << 8);
  EXPECT_NE(centre.find("  " + std::to_string(steps) + " steps"), std::string::npos) << steps << "\n" << centre;
  char colour[64];
  std::snprintf(colour, sizeof colour, "final colour (%d, %d, %d)", img.rgba[px], img.rgba[px + 1], img.rgba[px + 2]);
  EXPECT_NE(centre.find(colour), std::string::npos) << colour << "\n" << centre;
  // the last step's deciding node is the sphere's for the centre, the plane's for the floor: different nodes,
  // each with a span in the text
  auto last_decider = [](const std::string& t) {
    size_t at = t.rfind("decided by ");
    return t.substr(at, t.find('\n', at) - at);
  };
  EXPECT_NE(last_decider(centre), last_decider(floor));
  EXPECT_NE(last_decider(centre).find("at bytes"), std::string::npos) << last_decider(centre);
  EXPECT_NE(centre.find("min -> %"), std::string::npos);
  EXPECT_EQ(trace(64, 0), "pixel outside the image\n");
}

}  // namespace
}  // namespace sdf::test
