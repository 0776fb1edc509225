// The shader holds only what the scene and its settings need (shader.cpp,
// glsl.cpp); fbm's level of detail (render/detail.h) is detail_test.cpp's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "detail.h"
#include "glsl_validate.h"
#include "render_test_util.h"
#include "scene_settings.h"

namespace sdf::test {
namespace {

// The shader's code: its text less the comments (march.glsl's header
// documents every term, switched on or not).
std::string code(const std::string& source) {
  std::string out;
  for (size_t pos = 0; pos < source.size();) {
    size_t end = std::min(source.find('\n', pos), source.size());
    std::string line = source.substr(pos, end - pos);
    out += line.substr(0, line.find("//")) + "\n";
    pos = end + 1;
  }
  return out;
}
bool has(const GlslShader& g, const std::string& text) { return code(g.source).find(text) != std::string::npos; }

GlslShader drawn_shader(const Scene& s, const render::RenderSettings& settings) {
  return emit_fragment(s, render::march_main(settings, s));
}

// A scene with every term the renderer can switch: materials with colour,
// specular, roughness and bump fields, and fbm.
const char* kFull = R"(
material rock { color = vec3(0.6, 0.5, 0.4) + 0.1 * vec3(sin(p.x)); specular = 0.3 + 0.1 * sin(p.y);
                roughness = 0.5 + 0.1 * sin(p.z); bump = 0.01 * noise(9 * p) }
scene = paint(sphere(1) + 0.05 * fbm(3 * p, octaves: 3), rock)
)";

struct Feature {
  const char* name;
  std::function<void(render::RenderSettings&)> off;
  std::vector<std::string> gone;  // text of the shader with it on, absent with it off
};

std::vector<Feature> features() {
  return {
      {"ao", [](render::RenderSettings& s) { s.lighting.ao = false; }, {"uAoDelta", "uAoStrength"}},
      {"ao_samples 0", [](render::RenderSettings& s) { s.lighting.ao_samples = 0; }, {"uAoDelta", "uAoStrength"}},
      {"shadows", [](render::RenderSettings& s) { s.lighting.shadows = false; },
       {"sdf_next_shadow", "uShadowStart", "uShadowMinStep", "uShadowMaxStep"}},
      {"no light casts shadows",
       [](render::RenderSettings& s) {
         s.lights = render::default_lights();
         for (render::Light& l : s.lights) l.shadows = false;
       },
       {"sdf_next_shadow", "uShadowStart"}},
      {"bump", [](render::RenderSettings& s) { s.lighting.bump = false; }, {"sdf_bump", "map_material_bump"}},
      {"fog", [](render::RenderSettings& s) { s.lighting.fog = false; }, {"uFogColor", "uFogDensity"}},
      {"specular", [](render::RenderSettings& s) { s.lighting.specular = false; },
       {"map_material_specular", "map_material_roughness", "float ks ="}},
      {"octaves 0", [](render::RenderSettings& s) { s.detail.max_octaves = 0; }, {}},
  };
}

TEST(EmitNeeded, EachTermSwitchedOffLeavesTheShader) {
  Compilation c = compile_ok(kFull);
  ASSERT_TRUE(c.scene);
  render::RenderSettings on;
  on.detail.lod = false;
  auto [s_on, set_on] = as_drawn(*c.scene, on, true, 90);
  GlslShader full = drawn_shader(s_on, set_on);
  std::printf("[ shader ] %-24s %6zu bytes\n", "all on", full.source.size());
  for (const Feature& f : features()) {
    render::RenderSettings off = on;
    f.off(off);
    auto [s, settings] = as_drawn(*c.scene, off, true, 90);
    GlslShader g = drawn_shader(s, settings);
    std::printf("[ shader ] %-24s %6zu bytes\n", f.name, g.source.size());
    EXPECT_LT(g.source.size(), full.source.size()) << f.name;
    for (const std::string& t : f.gone) {
      EXPECT_TRUE(has(full, t)) << f.name << ": " << t;
      EXPECT_FALSE(has(g, t)) << f.name << ": " << t;
    }
    GlslCheck v = validate_glsl(g.source, ShaderStage::Fragment);
    EXPECT_TRUE(v.ok) << f.name << "\n" << v.log;
  }
}

TEST(EmitNeeded, NoFbmNoBumpMeansNoNoiseCode) {
  Compilation c = compile_ok("scene = sphere(1)");
  GlslShader g = drawn_shader(*c.scene, {});
  EXPECT_FALSE(has(g, "sdf_noise"));
  EXPECT_FALSE(has(g, "SDF_BUMP"));
  EXPECT_FALSE(has(g, "sdf_bump"));
  // fbm's octaves all capped away: its helper goes with them.
  Compilation f = compile_ok("scene = sphere(1) + 0.1 * fbm(p)");
  render::RenderSettings none;
  none.detail.max_octaves = 0;
  EXPECT_TRUE(has(drawn_shader(*f.scene, {}), "sdf_noise"));
  EXPECT_FALSE(has(drawn_shader(render::detail_scene(*f.scene, none, 90, 0.0), none), "sdf_noise"));
}

TEST(EmitNeeded, UnusedParamsAndHelpersAreNotEmitted) {
  // r reaches only a hoisted node (a uniform computed on the host), h only
  // the camera (a per-frame root), k the field per point; mod only the camera.
  Compilation c = compile_ok(R"(
param r = 1 in [0, 2]
param h = 1 in [0, 5]
param k = 0.1 in [0, 1]
camera { eye = vec3(0, h, 4 + mod(t, 2)); target = vec3(0) }
scene = sphere(2 * r) + k * sin(p.x)
)");
  ASSERT_TRUE(c.scene);
  GlslShader g = drawn_shader(*c.scene, {});
  EXPECT_TRUE(has(g, "uniform float u_k;"));
  EXPECT_FALSE(has(g, "u_r"));
  EXPECT_FALSE(has(g, "u_h"));
  EXPECT_FALSE(has(g, "sdf_mod"));
  EXPECT_EQ(g.interface.find(UniformSource::Param, 0), nullptr);
  EXPECT_NE(g.interface.find(UniformSource::Param, 2), nullptr);
  EXPECT_TRUE(validate_glsl(g.source, ShaderStage::Fragment).ok);
}

TEST(EmitNeeded, UnusedMaterialRootsAreNotEmitted) {
  Compilation c = compile_ok(kFull);
  render::RenderSettings s;
  s.lighting.specular = false;
  s.lighting.bump = false;
  GlslShader g = drawn_shader(*c.scene, s);
  EXPECT_TRUE(has(g, "map_material_color"));
  EXPECT_FALSE(has(g, "map_material_specular"));
  EXPECT_FALSE(has(g, "map_material_roughness"));
  EXPECT_FALSE(has(g, "map_material_bump"));
  EXPECT_FALSE(has(g, "uMatSpecular"));
}

TEST(EmitNeeded, ConditionalsResolveWhereTheDefinesDecide) {
  std::vector<std::string> d = {"A 1", "B 0", "F(p) p", "V 3"};
  std::string text = "x\n#ifdef A\na\n#else\nnot a\n#endif\n#if B > 0\nb\n#elif V == 3 || B\nv\n#endif\n"
                     "#ifndef F\nno f\n#endif\n#if defined(Q)\nq\n#else\nnot q\n#endif\ny\n";
  EXPECT_EQ(render::resolve_conditionals(text, d), "x\na\nv\n#if defined(Q)\nq\n#else\nnot q\n#endif\ny\n");
  EXPECT_EQ(render::resolve_conditionals("#if B\n#if Q\nq\n#endif\n#endif\nz\n", d), "z\n");
}

// Each term off still renders, and the GL image matches the CPU renderer's.
TEST(EmitNeededGpu, EveryTermOffRendersAsTheCpu) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(kFull);
  render::RenderSettings base;
  base.camera_given = true;
  base.camera.eye = {0, 0.5, 3.2};
  for (const Feature& f : features()) {
    render::RenderSettings s = base;
    f.off(s);
    render::RenderSettings st = s;
    st.view = render::View::Stats;
    Comparison cmp = compare(gpu_image(*c.scene, st, 48, 32), cpu_image(*c.scene, st, 48, 32),
                             gpu_image(*c.scene, s, 48, 32), cpu_image(*c.scene, s, 48, 32));
    EXPECT_GE(cmp.mask_agree, 0.99) << f.name;
    EXPECT_GE(cmp.psnr, 30.0) << f.name;
  }
}

}  // namespace
}  // namespace sdf::test
