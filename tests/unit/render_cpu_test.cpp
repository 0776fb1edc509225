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
  // One field on both sides: the CPU renderer does not instance large
  // unions (instancing_test.cpp bounds what instancing changes on GL).
  Image gs = gpu_image(s, stats, 160, 90, true, false), cs = cpu_image(s, stats, 160, 90);
  Image gi = gpu_image(s, shaded, 160, 90, true, false), ci = cpu_image(s, shaded, 160, 90);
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

constexpr const char* kViewScene =
    "scene = union(smooth_union(sphere(0.6), translate(box(vec3(0.4)), vec3(0.6, 0.2, 0)), k: 0.2), "
    "plane(vec3(0, 1, 0), 0.6))\n";

// The class bits of pixel i of a readout view's image (settings.h: B in
// the stats view, A in the ray view).
uint8_t pixel_class(render::View v, const Image& img, size_t i) { return img.rgba[i * 4 + (v == render::View::Stats ? 2 : 3)]; }

// The share of pixels whose hit bit agrees between two images of readout view v.
double hits_agree(render::View v, const Image& a, const Image& b) {
  size_t n = a.rgba.size() / 4, same = 0;
  for (size_t i = 0; i < n; ++i) same += (pixel_class(v, a, i) & render::kPixelHit) == (pixel_class(v, b, i) & render::kPixelHit);
  return n ? double(same) / double(n) : 0;
}

// Every view of the table and the lighting switches, on one scene: the two
// agree there too (a view the CPU did not implement as the shader does
// would show): a picture within 40 dB, a readout's hit bits on 99.9% of the
// pixels (its steps and t are compared on the examples above and in
// render_double_test.cpp).
TEST(GpuRenderParity, EveryViewAndSwitch) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(kViewScene);
  ASSERT_TRUE(c.scene);
  for (const render::ViewInfo& v : render::kViews) {
    if (!v.readout) continue;
    render::RenderSettings st;
    st.view = v.view;
    double agree = hits_agree(v.view, gpu_image(*c.scene, st, 96, 54), cpu_image(*c.scene, st, 96, 54));
    std::printf("[ parity ] view %-8s hit bits agree on %.3f%% of pixels\n", v.name, 100 * agree);
    EXPECT_GE(agree, 0.999) << v.name;
  }
  std::vector<render::RenderSettings> cases;
  for (const render::ViewInfo& v : render::kViews) {
    render::RenderSettings st;
    st.view = v.view;
    if (!v.readout) cases.push_back(st);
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

// ---- the views' table (render/views.def) ----

// Every row's name parses back to it, the render shader defines every
// row's macro, and march.glsl has a branch of its own for it (the shader
// keeps only the branch of its view: shader.cpp resolves the #ifs).
TEST(RenderViews, EveryRowParsesBackAndHasItsBranchInTheShader) {
  Compilation c = compile_ok(kViewScene);
  ASSERT_TRUE(c.scene);
  std::string shader = emit_fragment(*c.scene, render::march_main({}, *c.scene)).source;
  std::string march = read_file(std::filesystem::path(source_dir()) / "render/march.glsl");
  for (const render::ViewInfo& v : render::kViews) {
    render::View back = v.view == render::View::Shaded ? render::View::Ray : render::View::Shaded;
    ASSERT_TRUE(render::parse_view(v.name, back)) << v.name;
    EXPECT_EQ(back, v.view) << v.name;
    EXPECT_STREQ(render::view_name(v.view), v.name);
    EXPECT_NE(render::view_names().find(v.name), std::string::npos) << v.name;
    std::string define = std::string("#define ") + v.define + " " + std::to_string(static_cast<int>(v.view)) + "\n";
    EXPECT_NE(shader.find(define), std::string::npos) << define;
    EXPECT_NE(march.find(std::string("SDF_VIEW == ") + v.define), std::string::npos) << v.name << ": no branch in march.glsl";
  }
  render::View unchanged = render::View::Depth;
  EXPECT_FALSE(render::parse_view("Shaded", unchanged));
  EXPECT_FALSE(render::parse_view("", unchanged));
  EXPECT_EQ(unchanged, render::View::Depth);
}

// Every row renders on the CPU renderer: an image of its own (no two views
// draw the same pixels); a readout view marches one sample per pixel
// whatever the aa, and its class bits decode to some hits and some misses;
// a picture view marches aa x aa.
TEST(RenderViews, EveryRowRendersOnTheCpu) {
  Compilation c = compile_ok(kViewScene);
  ASSERT_TRUE(c.scene);
  const int w = 48, h = 27;
  std::vector<Image> drawn;
  for (const render::ViewInfo& v : render::kViews) {
    render::RenderSettings st;
    st.view = v.view;
    Image img = cpu_image(*c.scene, st, w, h);
    ASSERT_EQ(img.rgba.size(), size_t(w * h * 4)) << v.name;
    for (const Image& other : drawn) EXPECT_NE(img.rgba, other.rgba) << v.name << " draws another view's image";
    // The primary rays' steps at aa 2 against aa 1: about 4 times as many
    // with 4 samples a pixel, about as many with one (the first sample's).
    render::RenderSettings aa = st;
    aa.aa = 2;
    render::CpuCounters one, four;
    cpu_image(*c.scene, st, w, h, &one);
    cpu_image(*c.scene, aa, w, h, &four);
    double ratio = double(four.primary_steps) / double(std::max<uint64_t>(1, one.primary_steps));
    EXPECT_TRUE(v.readout ? ratio < 1.5 : ratio > 3) << v.name << ": " << ratio << " times the steps at aa 2";
    if (v.readout) {
      size_t hit = 0;
      for (size_t i = 0; i < size_t(w * h); ++i) hit += (pixel_class(v.view, img, i) & render::kPixelHit) != 0;
      EXPECT_GT(hit, 0u) << v.name;
      EXPECT_LT(hit, size_t(w * h)) << v.name;
    }
    drawn.push_back(img);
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
