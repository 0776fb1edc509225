// The renderer's lighting terms, views and budgets (march.glsl, on GL and on
// the CPU): each term switched off changes the image only where it should;
// the steps view shows overshoot where a field is not a distance bound; a
// scene far from the origin has no NaN pixel; material roots colour the
// image; the loop budget; golden images on llvmpipe.
#include <gtest/gtest.h>

#include <cstdlib>

#include "glsl_validate.h"
#include "render_test_util.h"

namespace sdf::test {
namespace {

constexpr const char* kBoxOnPlane = "scene = union(box(vec3(0.5)), plane(vec3(0, 1, 0), 0.5))\n";
constexpr int kW = 128, kH = 72;

// A key light from behind the box, low, so that its shadow falls on the
// plane in view, and a glossier default material.
render::RenderSettings lit() {
  render::RenderSettings st;
  st.lights = {{.kind = render::Light::Kind::Directional, .direction = {-0.6, 0.5, -0.1}},
               {.kind = render::Light::Kind::Sky, .direction = {0, 1, 0}, .color = {0.35, 0.5, 0.8}, .intensity = 0.4}};
  st.material.specular = 1.0;
  st.material.roughness = 0.6;
  return st;
}

Scene scene_of(const std::string& text) {
  Compilation c = compile_ok(text);
  return c.scene ? *c.scene : Scene{.ir = Ir{}, .roots = {}, .params = {}, .node_span = {}};
}

bool same_pixel(const Image& a, const Image& b, size_t i) {
  return a.rgba[i * 4] == b.rgba[i * 4] && a.rgba[i * 4 + 1] == b.rgba[i * 4 + 1] && a.rgba[i * 4 + 2] == b.rgba[i * 4 + 2];
}

// Switching a term off (off) against on: pixels where `where` is white (the
// term is exactly 1 there) do not change; some others do.
void expect_changes_only_where_term_below_one(const Image& on, const Image& off, const Image& where, const char* what) {
  size_t open = 0, changed_open = 0, changed = 0;
  for (size_t i = 0; i < on.rgba.size() / 4; ++i) {
    bool white = where.rgba[i * 4] == 255;
    bool same = same_pixel(on, off, i);
    open += white;
    changed_open += white && !same;
    changed += !same;
  }
  std::printf("[ lighting ] %s: %zu pixels at exactly 1, %zu of them changed; %zu changed in all\n", what, open,
              changed_open, changed);
  EXPECT_GT(open, 100u) << what;
  EXPECT_EQ(changed_open, 0u) << what;
  EXPECT_GT(changed, 20u) << what << " changes nothing";
}

// Both backends.
template <class F>
void on_both(F f) {
  f("GPU", [](const Scene& s, const render::RenderSettings& st) { return gpu_image(s, st, kW, kH); });
  f("CPU", [](const Scene& s, const render::RenderSettings& st) { return cpu_image(s, st, kW, kH); });
}

TEST(GpuLighting, AoOffLeavesOpenPixelsUnchanged) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kBoxOnPlane);
  on_both([&](const char* who, auto draw) {
    render::RenderSettings on, off, view;
    off.lighting.ao = false;
    view.view = render::View::Ao;
    expect_changes_only_where_term_below_one(draw(s, on), draw(s, off), draw(s, view), who);
  });
}

TEST(GpuLighting, ShadowsOffChangesOnlyPixelsInShadow) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kBoxOnPlane);
  on_both([&](const char* who, auto draw) {
    render::RenderSettings on = lit(), off = lit(), view = lit();
    off.lighting.shadows = false;
    view.view = render::View::Shadow;
    expect_changes_only_where_term_below_one(draw(s, on), draw(s, off), draw(s, view), who);
  });
}

TEST(GpuLighting, SpecularAndFogEachChangeHitsAndNotTheSky) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kBoxOnPlane);
  render::RenderSettings on = lit(), no_spec = lit(), no_fog = lit(), stats;
  on.background.fog_density = no_spec.background.fog_density = no_fog.background.fog_density = 0.05;
  no_spec.lighting.specular = false;
  no_fog.lighting.fog = false;
  stats.view = render::View::Stats;
  Image base = gpu_image(s, on, kW, kH), a = gpu_image(s, no_spec, kW, kH), b = gpu_image(s, no_fog, kW, kH);
  Image st = gpu_image(s, stats, kW, kH);
  size_t sky = 0, spec_changed = 0, fog_changed = 0;
  for (size_t i = 0; i < st.rgba.size() / 4; ++i) {
    bool hit = st.rgba[i * 4 + 2] & render::kPixelHit;
    spec_changed += !same_pixel(base, a, i);
    fog_changed += !same_pixel(base, b, i);
    if (hit) continue;
    ++sky;
    EXPECT_TRUE(same_pixel(base, a, i) && same_pixel(base, b, i)) << "sky pixel " << i;
  }
  EXPECT_GT(sky, 100u);
  EXPECT_GT(spec_changed, 20u) << "specular off changes nothing";
  EXPECT_GT(fog_changed, 20u) << "fog off changes nothing";
}

TEST(GpuLighting, ShadowsOfTheDefaultLightFallWhereTheLightIsBlocked) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kBoxOnPlane);
  render::RenderSettings view;
  view.view = render::View::Shadow;
  Image g = gpu_image(s, view, kW, kH), c = cpu_image(s, view, kW, kH);
  size_t dark = 0;
  for (size_t i = 0; i < g.rgba.size() / 4; ++i) dark += g.rgba[i * 4] < 128;
  EXPECT_GT(dark, 50u) << "the box casts no shadow on the plane";
  EXPECT_GE(psnr(g, c), 40.0);
}

// A twist of 4 radians per unit on a box 4 units tall: the field's Lipschitz
// bound is far above 1, so plain sphere tracing steps through the surface.
constexpr const char* kTooStrongTwist = "scene = twist(box(vec3(0.5, 2, 0.5)), 4)\n";

render::RenderStats stats_with_step_scale(const Scene& s, double scale, bool gpu, Image* steps_view = nullptr) {
  render::RenderSettings st;
  st.march.step_scale = scale;
  st.march.lipschitz = 1;  // plain sphere tracing: the derived bounds (step_bounds_test.cpp) off
  st.march.max_steps = 512;
  st.view = render::View::Stats;
  Image img = gpu ? gpu_image(s, st, kW, kH) : cpu_image(s, st, kW, kH);
  if (steps_view) {
    st.view = render::View::Steps;
    *steps_view = gpu ? gpu_image(s, st, kW, kH) : cpu_image(s, st, kW, kH);
  }
  return render::stats_of(img.rgba);
}

size_t white_pixels(const Image& img) {
  size_t n = 0;
  for (size_t i = 0; i + 3 < img.rgba.size(); i += 4)
    n += img.rgba[i] == 255 && img.rgba[i + 1] == 255 && img.rgba[i + 2] == 255;
  return n;
}

TEST(GpuViews, StepsViewMarksOvershootOfATooStrongTwistAndNoneWithACorrectStepScale) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kTooStrongTwist);
  for (bool gpu : {true, false}) {
    Image bad_view, good_view;
    render::RenderStats bad = stats_with_step_scale(s, 1.0, gpu, &bad_view);
    // |grad| <= sqrt(1 + (k r)^2) with r = 0.5 * sqrt(2): about 3, so 1/3 is safe
    render::RenderStats good = stats_with_step_scale(s, 0.3, gpu, &good_view);
    std::printf("[ views ] %s: overshoot %zu pixels at step scale 1, %zu at 0.3 (white in the steps view: %zu, %zu)\n",
                gpu ? "GPU" : "CPU", bad.overshoot, good.overshoot, white_pixels(bad_view), white_pixels(good_view));
    EXPECT_GT(bad.overshoot, 20u);
    EXPECT_EQ(good.overshoot, 0u);
    EXPECT_EQ(white_pixels(bad_view), bad.overshoot);
    EXPECT_EQ(white_pixels(good_view), 0u);
    EXPECT_GT(good.hit, 200u);
  }
}

// Over-relaxation (Keinert et al.): fewer steps on a true distance, the same
// surface, no overshoot (a relaxed step that lands inside falls back).
TEST(GpuViews, OverRelaxationSavesStepsAndKeepsTheSurface) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of("scene = union(smooth_union(sphere(0.6), translate(box(vec3(0.4)), vec3(0.6, 0.2, 0)), k: 0.2), "
                     "plane(vec3(0, 1, 0), 0.6))\n");
  render::RenderSettings plain, relaxed;
  plain.view = relaxed.view = render::View::Stats;
  plain.march.relax = 1;
  relaxed.march.method = render::MarchMethod::Relaxed;
  relaxed.march.relax = 1.5;
  Image a = gpu_image(s, plain, kW, kH), b = gpu_image(s, relaxed, kW, kH);
  render::RenderStats p = render::stats_of(a.rgba), r = render::stats_of(b.rgba);
  size_t agree = 0;
  for (size_t i = 0; i < a.rgba.size() / 4; ++i) agree += (a.rgba[i * 4 + 2] & 1) == (b.rgba[i * 4 + 2] & 1);
  std::printf("[ views ] relax 1.5: %llu steps against %llu, hit masks agree on %zu of %zu pixels\n",
              static_cast<unsigned long long>(r.total_steps), static_cast<unsigned long long>(p.total_steps), agree,
              p.pixels);
  EXPECT_LT(r.total_steps, p.total_steps);
  EXPECT_EQ(r.overshoot, 0u);
  EXPECT_GE(double(agree), 0.995 * double(p.pixels));
  EXPECT_EQ(r.total_steps, render::stats_of(cpu_image(s, relaxed, kW, kH).rgba).total_steps);
}

TEST(GpuViews, StepsViewHasALegendAlongTheBottom) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kBoxOnPlane);
  render::RenderSettings st;
  st.view = render::View::Steps;
  Image g = gpu_image(s, st, kW, kH);
  // bottom row: dark blue at the left, red at the right, the same on every legend row
  const uint8_t* left = &g.rgba[(size_t(kH - 1) * kW) * 4];
  const uint8_t* right = &g.rgba[(size_t(kH - 1) * kW + kW - 1) * 4];
  EXPECT_LT(left[0], 10);
  EXPECT_GT(left[2], 60);
  EXPECT_GT(right[0], 250);
  EXPECT_LT(right[2], 10);
  for (int x = 0; x < kW; ++x) {
    size_t bottom = size_t(kH - 1) * kW + size_t(x), above = size_t(kH - 2) * kW + size_t(x);
    EXPECT_EQ(g.rgba[bottom * 4], g.rgba[above * 4]);
    EXPECT_EQ(g.rgba[bottom * 4 + 2], g.rgba[above * 4 + 2]);
  }
  EXPECT_GE(psnr(g, cpu_image(s, st, kW, kH)), 40.0);
  // with room (a strip of 9 rows at 144), "0" at the left and "192" at the
  // right in light grey, the same on both backends
  Image big = gpu_image(s, st, 256, 144), cbig = cpu_image(s, st, 256, 144);
  size_t left_ink = 0, right_ink = 0, strip_diff = 0;
  for (size_t y = 144 - 9; y < 144; ++y)
    for (size_t x = 0; x < 256; ++x) {
      const uint8_t* q = &big.rgba[(y * 256 + x) * 4];
      bool ink = q[0] == 217 && q[1] == 217 && q[2] == 217;
      (x < 8 ? left_ink : right_ink) += ink && (x < 8 || x >= 256 - 16);
      for (size_t k = 0; k < 3; ++k) strip_diff += std::abs(int(q[k]) - int(cbig.rgba[(y * 256 + x) * 4 + k])) > 1;
      if (ink) {
        EXPECT_TRUE(same_pixel(big, cbig, y * 256 + x));
      }
    }
  EXPECT_EQ(left_ink, 12u) << "the glyph of 0 has 12 pixels";
  EXPECT_EQ(right_ink, 8u + 12u + 11u) << "the glyphs of 1, 9 and 2";
  // the ink is integer arithmetic, the same bits; the ramp's colours may
  // differ by a rounding (the driver may divide as x * (1 / y))
  EXPECT_LE(strip_diff, 256u * 9u / 50u);
}

TEST(GpuViews, InsideASolidIsClassified) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of("scene = sphere(10)\n");
  render::RenderSettings st;
  st.view = render::View::Stats;
  render::RenderStats g = render::stats_of(gpu_image(s, st, 32, 18).rgba);
  render::RenderStats c = render::stats_of(cpu_image(s, st, 32, 18).rgba);
  EXPECT_EQ(g.inside, g.pixels);
  EXPECT_EQ(c.inside, c.pixels);
}

TEST(GpuViews, NanDistanceGivesTheNanColourAndTheStatsBit) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of("scene = sphere(1) + sqrt(p.x - 100)\n");
  render::RenderSettings st;
  Image g = gpu_image(s, st, 32, 18), c = cpu_image(s, st, 32, 18);
  for (const Image* img : {&g, &c})
    for (size_t i = 0; i < img->rgba.size(); i += 4) {
      EXPECT_EQ(img->rgba[i], render::kNanColor[0]);
      EXPECT_EQ(img->rgba[i + 1], render::kNanColor[1]);
      EXPECT_EQ(img->rgba[i + 2], render::kNanColor[2]);
    }
  st.view = render::View::Stats;
  EXPECT_EQ(render::stats_of(gpu_image(s, st, 32, 18).rgba).non_finite, 32u * 18u);
  EXPECT_EQ(render::stats_of(cpu_image(s, st, 32, 18).rgba).non_finite, 32u * 18u);
}

// Far from the origin the normal's step stays above the hit point's ulps.
TEST(GpuViews, ARepeatedSceneSeenFarAlongTheRepeatAxisHasNoNanPixel) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of("scene = union(repeat(sphere(0.4), vec3(2, 0, 0)), plane(vec3(0, 1, 0), 0.5))\n");
  render::RenderSettings st;
  st.camera.eye = {1e5, 1.0, 3.0};
  st.camera.target = {1e5 - 2.0, 0.0, 0.0};
  for (render::View v : {render::View::Shaded, render::View::Normals}) {
    st.view = v;
    for (bool gpu : {true, false}) {
      Image img = gpu ? gpu_image(s, st, kW, kH) : cpu_image(s, st, kW, kH);
      size_t nan = 0;
      for (size_t i = 0; i < img.rgba.size(); i += 4)
        nan += img.rgba[i] == render::kNanColor[0] && img.rgba[i + 1] == render::kNanColor[1] &&
               img.rgba[i + 2] == render::kNanColor[2];
      EXPECT_EQ(nan, 0u) << (gpu ? "GPU " : "CPU ") << render::view_name(v);
    }
  }
  st.view = render::View::Stats;
  render::RenderStats r = render::stats_of(gpu_image(s, st, kW, kH).rgba);
  EXPECT_GT(r.hit, r.pixels / 3) << "the spheres and the plane are in view";
  EXPECT_EQ(r.non_finite, 0u);
}

// A scene with material roots built by hand (the checker's paint() makes
// them from a scene file): colour red for x > 0, blue elsewhere.
Scene with_material(Scene s, bool bump) {
  // These roots replace the scene's own (the default palette's).
  std::erase_if(s.roots, [](const Root& r) { return r.name.starts_with("material."); });
  Ir& ir = s.ir;
  NodeId x = ir.input(Op::X), z = ir.input(Op::Z);
  NodeId right = ir.make(Op::Step, ir.constant(0), x);
  NodeId left = ir.make(Op::Sub, ir.constant(1), right);
  s.roots.push_back({.name = "material.color", .type = Type::Vec3, .nodes = {right, ir.constant(0.1), left}});
  s.roots.push_back({.name = "material.roughness", .type = Type::Float, .nodes = {ir.constant(0.2), 0, 0}});
  if (bump) {
    NodeId h = ir.make(Op::Mul, ir.constant(0.02),
                       ir.make(Op::Mul, ir.make(Op::Sin, ir.make(Op::Mul, x, ir.constant(40))),
                               ir.make(Op::Sin, ir.make(Op::Mul, z, ir.constant(40)))));
    s.roots.push_back({.name = "material.bump", .type = Type::Float, .nodes = {h, 0, 0}});
  }
  std::vector<NodeId> ids = s.root_nodes();
  s.ir = ir.compact(ids);
  size_t k = 0;
  for (Root& root : s.roots)
    for (int c = 0; c < root.size(); ++c) root.nodes[size_t(c)] = ids[k++];
  s.node_span.assign(s.ir.size(), Span{0, 0});
  return s;
}

TEST(GpuMaterials, ColourRootsPaintTheImageOnBothBackends) {
  REQUIRE_RENDER_GL();
  Scene s = with_material(scene_of(kBoxOnPlane), false);
  GlslShader sh = emit_fragment(s, render::march_main({}, s));
  EXPECT_NE(sh.source.find("#define SDF_ALBEDO(p) map_material_color(p)"), std::string::npos);
  EXPECT_NE(sh.source.find("#define SDF_ROUGHNESS(p) r_material_roughness"), std::string::npos);
  EXPECT_NE(sh.source.find("#define SDF_SPECULAR(p) uMatSpecular"), std::string::npos);
  render::RenderSettings st;
  st.view = render::View::Material;
  Image g = gpu_image(s, st, kW, kH), c = cpu_image(s, st, kW, kH);
  size_t red = 0, blue = 0;
  for (size_t i = 0; i < g.rgba.size(); i += 4) {
    red += g.rgba[i] == 255 && g.rgba[i + 2] == 0;
    blue += g.rgba[i] == 0 && g.rgba[i + 2] == 255;
  }
  EXPECT_GT(red, 200u);
  EXPECT_GT(blue, 200u);
  EXPECT_GE(psnr(g, c), 40.0);
  st.view = render::View::Shaded;
  EXPECT_GE(psnr(gpu_image(s, st, kW, kH), cpu_image(s, st, kW, kH)), 40.0);
}

// A finite distance with a colour that is not (a NaN albedo): magenta, and
// the stats view's non-finite bit, on both backends.
TEST(GpuMaterials, ANonFiniteColourIsMagentaAndCountedInTheStats) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kBoxOnPlane);
  std::erase_if(s.roots, [](const Root& r) { return r.name.starts_with("material."); });  // the palette's
  Ir& ir = s.ir;
  NodeId nan = ir.make(Op::Sqrt, ir.make(Op::Sub, ir.input(Op::X), ir.constant(100)));
  s.roots.push_back({.name = "material.color", .type = Type::Vec3, .nodes = {nan, nan, nan}});
  std::vector<NodeId> ids = s.root_nodes();
  s.ir = ir.compact(ids);
  size_t k = 0;
  for (Root& root : s.roots)
    for (int c = 0; c < root.size(); ++c) root.nodes[size_t(c)] = ids[k++];
  s.node_span.assign(s.ir.size(), Span{0, 0});
  render::RenderSettings st, stats;
  stats.view = render::View::Stats;
  for (bool gpu : {true, false}) {
    Image img = gpu ? gpu_image(s, st, 64, 36) : cpu_image(s, st, 64, 36);
    render::RenderStats r = render::stats_of((gpu ? gpu_image(s, stats, 64, 36) : cpu_image(s, stats, 64, 36)).rgba);
    size_t magenta = 0;
    for (size_t i = 0; i < img.rgba.size(); i += 4)
      magenta += img.rgba[i] == 255 && img.rgba[i + 1] == 0 && img.rgba[i + 2] == 255;
    EXPECT_GT(r.hit, 100u);
    EXPECT_EQ(r.non_finite, r.hit) << (gpu ? "GPU" : "CPU");
    EXPECT_EQ(magenta, r.hit) << (gpu ? "GPU" : "CPU");
  }
}

TEST(GpuMaterials, BumpChangesTheNormalsNotTheGeometry) {
  REQUIRE_RENDER_GL();
  Scene flat = with_material(scene_of(kBoxOnPlane), false), bumped = with_material(scene_of(kBoxOnPlane), true);
  render::RenderSettings st, no_bump;
  st.view = no_bump.view = render::View::Normals;
  no_bump.lighting.bump = false;
  Image a = gpu_image(flat, st, kW, kH), b = gpu_image(bumped, st, kW, kH);
  EXPECT_LT(psnr(a, b), 40.0) << "the bump changes no normal";
  EXPECT_EQ(gpu_image(bumped, no_bump, kW, kH).rgba, a.rgba) << "bump = false still bumps";
  EXPECT_GE(psnr(b, cpu_image(bumped, st, kW, kH)), 40.0);
  render::RenderSettings stats;
  stats.view = render::View::Stats;
  EXPECT_EQ(gpu_image(flat, stats, kW, kH).rgba, gpu_image(bumped, stats, kW, kH).rgba);
}

TEST(LoopBudget, WorstCaseIterationsFollowTheSettings) {
  Scene s = scene_of(kBoxOnPlane);
  render::RenderSettings d;
  // 192 steps + 6 taps + 5 AO + 1 shadow light x 32 + 3 x 2 lights
  EXPECT_EQ(render::loop_iterations(d, &s), 192u + 6u + 5u + 32u + 6u);
  render::RenderSettings aa = d;
  aa.aa = 3;
  EXPECT_EQ(render::loop_iterations(aa, &s), 9u * (192u + 6u + 5u + 32u + 6u));
  render::RenderSettings stats = aa;
  stats.view = render::View::Stats;  // one sample, shaded for the non-finite bit
  EXPECT_EQ(render::loop_iterations(stats, &s), 192u + 6u + 5u + 32u + 6u);
  render::RenderSettings depth = aa;
  depth.view = render::View::Depth;  // primary rays only
  EXPECT_EQ(render::loop_iterations(depth, &s), 9u * 192u);
  render::RenderSettings off = d;
  off.lighting.ao = off.lighting.shadows = false;
  off.lighting.normal_taps = 4;
  EXPECT_EQ(render::loop_iterations(off, &s), 192u + 4u + 6u);
  render::RenderSettings big = d;
  big.aa = 4;
  big.march.max_steps = 5000;
  EXPECT_GT(render::loop_iterations(big, &s), render::kLlvmpipeLoopLimit);
  EXPECT_LE(render::loop_iterations(d, &s), render::kLlvmpipeLoopLimit);
  // the defines carry the same bounds
  GlslShader sh = emit_fragment(s, render::march_main(aa, s));
  EXPECT_NE(sh.source.find("#define SDF_SAMPLES 9"), std::string::npos);
  EXPECT_NE(sh.source.find("#define SDF_SECONDARY 43"), std::string::npos);
}

// Every view of the table and every switch gives a shader glslang accepts (llvmpipe is lenient;
// other drivers follow the specification), with two copies of map().
TEST(RenderShader, EveryVariantPassesGlslang) {
  Scene s = with_material(scene_of(kBoxOnPlane), true);
  std::vector<render::RenderSettings> variants;
  for (const render::ViewInfo& v : render::kViews) {
    render::RenderSettings st;
    st.view = v.view;
    variants.push_back(st);
  }
  render::RenderSettings off;
  off.lighting.ao = off.lighting.shadows = off.lighting.specular = off.lighting.fog = off.lighting.bump = false;
  off.lighting.normal_taps = 4;
  off.aa = 3;
  variants.push_back(off);
  render::RenderSettings many;
  for (int i = 0; i < 8; ++i) many.lights.push_back({.kind = i % 2 ? render::Light::Kind::Point : render::Light::Kind::Directional});
  variants.push_back(many);
  for (const render::RenderSettings& st : variants)
    for (const Scene* scene : {static_cast<const Scene*>(&s), static_cast<const Scene*>(nullptr)}) {
      ShaderMain m = scene ? render::march_main(st, *scene) : render::march_main(st);
      GlslShader sh = emit_fragment(s, m);
      GlslCheck check = validate_glsl(sh.source, ShaderStage::Fragment);
      EXPECT_TRUE(check.ok) << render::view_name(st.view) << ": " << check.log;
      EXPECT_EQ(sh.map_calls, 2u);
    }
}

TEST(RenderSettingsCheck, NamesTheFirstSettingOutOfRangeAndTheBackendsClampIt) {
  EXPECT_EQ(render::check_settings({}), "");
  render::RenderSettings st;
  st.aa = 0;
  EXPECT_EQ(render::check_settings(st), "render.aa must be a whole number in [1, 8], got 0");
  render::RenderSettings taps;
  taps.lighting.normal_taps = 5;
  EXPECT_EQ(render::check_settings(taps), "render.normal_taps must be 4 or 6, got 5");
  render::RenderSettings relax;
  relax.march.relax = 2.5;
  EXPECT_EQ(render::check_settings(relax), "render.relax must be in [1, 2], got 2.5");
  render::RenderSettings steps;
  steps.march.max_steps = -3;
  EXPECT_NE(render::check_settings(steps).find("render.steps"), std::string::npos);
  // unchecked, the CPU renderer draws what aa = 1 and one step draw
  Scene s = scene_of(kBoxOnPlane);
  render::RenderSettings one;
  one.march.max_steps = 1;
  EXPECT_EQ(cpu_image(s, st, 16, 9).rgba, cpu_image(s, render::RenderSettings{}, 16, 9).rgba);
  EXPECT_EQ(cpu_image(s, steps, 16, 9).rgba, cpu_image(s, one, 16, 9).rgba);
  EXPECT_EQ(render::loop_iterations(st, &s), render::loop_iterations({}, &s));
  EXPECT_TRUE(render::render_cpu(s, st, frame_of(s, st), {.width = -4, .height = 3}));
}

// Small renders, bit-exact on llvmpipe (tests/golden/images/NAME.rgba, raw
// RGBA8, top row first); elsewhere within 30 dB. SDFC_UPDATE_GOLDEN=1
// rewrites them.
class GpuGoldenImage : public testing::TestWithParam<const char*> {};

TEST_P(GpuGoldenImage, MatchesItsGolden) {
  REQUIRE_RENDER_GL();
  std::string name = GetParam();
  std::string file = name.substr(0, name.rfind('_'));
  Scene s = scene_of(read_file(std::filesystem::path(source_dir()) / "examples" / (file + ".sdf")));
  render::RenderSettings st;
  std::string view = name.substr(name.rfind('_') + 1);
  ASSERT_TRUE(render::parse_view(view, st.view)) << view;
  Image img = gpu_image(s, st, 64, 36);
  auto golden = std::filesystem::path(source_dir()) / "tests/golden/images" / (name + ".rgba");
  std::string bytes(img.rgba.begin(), img.rgba.end());
  if (std::getenv("SDFC_UPDATE_GOLDEN")) {
    std::filesystem::create_directories(golden.parent_path());
    write_file(golden, bytes);
  }
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing; run with SDFC_UPDATE_GOLDEN=1";
  std::string want = read_file(golden);
  ASSERT_EQ(want.size(), bytes.size());
  if (render_context()->describe().find("llvmpipe") != std::string::npos) {
    EXPECT_EQ(want, bytes) << name << " changed on llvmpipe; if intended, regenerate the goldens";
  } else {
    Image w{64, 36, std::vector<uint8_t>(want.begin(), want.end())};
    EXPECT_GE(psnr(w, img), 30.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Images, GpuGoldenImage,
                         testing::Values("columns_shaded", "twisted_column_steps", "combination_normals",
                                         "columns_ao", "columns_shadow"),
                         [](const testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

}  // namespace
}  // namespace sdf::test
