// The default look (issue 27): unpainted members of the scene's top-level
// union get the palette (a ground grey, then distinct colours), the fog a
// scene does not set scales with the far distance, and a hit fades into the
// sky before far; on GL (llvmpipe) and on the CPU, which agree.
#include <gtest/gtest.h>

#include <set>

#include "blocks.h"
#include "render_test_util.h"

namespace sdf::test {
namespace {

Scene scene_of(const std::string& text) {
  Compilation c = compile_ok(text);
  return c.scene ? *c.scene : Scene{.ir = Ir{}, .roots = {}, .params = {}, .node_span = {}};
}

// Both backends, and their agreement.
template <class F>
void on_both(const Scene& s, const render::RenderSettings& st, int w, int h, F f) {
  Image g = gpu_image(s, st, w, h), c = cpu_image(s, st, w, h);
  f("GPU", g);
  f("CPU", c);
  EXPECT_LT(differing(g, c), 0.002) << "GPU and CPU images disagree";
}

constexpr const char* kPlaneAndTwoSpheres =
    "scene = union(plane(vec3(0, 1, 0), 0.5), translate(sphere(0.45), vec3(-0.6, 0, 0)),\n"
    "              translate(sphere(0.45), vec3(0.6, 0, 0)))\n";

render::RenderSettings looking_at_the_spheres() {
  render::RenderSettings st;
  st.camera = {.eye = {0, 1.2, 2.6}, .target = {0, -0.1, 0}};
  st.camera_given = true;
  return st;
}

// The colours of the material view (albedo, gamma encoded) that cover at
// least `least` pixels.
std::map<uint32_t, size_t> colours(const Image& img, size_t least) {
  std::map<uint32_t, size_t> n;
  for (size_t i = 0; i + 3 < img.rgba.size(); i += 4)
    ++n[uint32_t(img.rgba[i]) << 16 | uint32_t(img.rgba[i + 1]) << 8 | img.rgba[i + 2]];
  std::erase_if(n, [&](const auto& kv) { return kv.second < least || kv.first == 0; });  // 0: the view's sky
  return n;
}

TEST(GpuLook, GroundAndObjectsWithoutMaterialsHaveDifferentColours) {
  REQUIRE_RENDER_GL();
  Scene s = scene_of(kPlaneAndTwoSpheres);
  ASSERT_NE(s.find_root("material.color"), nullptr);
  render::RenderSettings st = looking_at_the_spheres();
  st.view = render::View::Material;
  on_both(s, st, 128, 72, [](const char* who, const Image& img) {
    std::map<uint32_t, size_t> n = colours(img, 200);
    for (auto [c, k] : n) std::printf("[ look ] %s: colour %06x on %zu pixels\n", who, c, k);
    EXPECT_EQ(n.size(), 3u) << who << ": the ground and the two spheres";
  });
}

// The palette's first object colour is the material block's default, so a
// scene of one shape (or of one object and painted ones) is as before; a
// second object gets a colour of its own; a scene painted as a whole keeps
// its material.
TEST(Look, OneShapeAndPaintedScenesKeepTheirMaterials) {
  EXPECT_EQ(scene_of("scene = sphere(1)\n").find_root("material.color"), nullptr);
  EXPECT_EQ(scene_of("scene = union(sphere(1))\n").find_root("material.color"), nullptr);
  EXPECT_NE(scene_of("scene = union(sphere(1), box(vec3(0.5)))\n").find_root("material.color"), nullptr);
  // seen through a let and an instancing call
  EXPECT_NE(scene_of("let w = union(plane(), sphere(1))\nscene = translate(w, vec3(1e5, 0, 0))\n").find_root("material.color"),
            nullptr);
  Scene painted = scene_of(
      "material m { color = vec3(0.1, 0.2, 0.3) }\nscene = paint(union(plane(), sphere(1)), m)\n");
  const Root* c = painted.find_root("material.color");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(painted.ir.is_const(c->nodes[0], 0.1));
  EXPECT_EQ(kPalette[0][0], find_entry(BlockKind::Material, "color")->def[0]);
}

// A scene and the same scene 100 times as large, each with its camera and
// a far distance to fit (no framing): the fog the scene does not set
// follows far, so both look alike; a density set by hand is kept, and then
// the large scene is fogged over.
TEST(GpuLook, FogFollowsTheFarDistance) {
  REQUIRE_RENDER_GL();
  auto scene_at = [](double k) {
    std::string s = std::to_string(k);
    return scene_of("scene = union(plane(vec3(0, 1, 0), 0.5 * " + s + "),\n"
                    "  for i in 0..5 { translate(sphere(0.5 * " + s + "), vec3(i - 2, 0, -5 * i) * " + s + ") })\n");
  };
  auto settings_at = [](double k) {
    render::RenderSettings st;
    st.camera = {.eye = {0, 1.5 * k, 4 * k}, .target = {0, 0, -8 * k}};
    st.camera_given = true;
    st.march.far = 40 * k;
    st.lighting.ao = st.lighting.shadows = false;  // their lengths are absolute
    return st;
  };
  Scene small = scene_at(1), large = scene_at(100);
  render::RenderSettings set_by_hand = settings_at(100);
  set_by_hand.background.fog_density_set = true;
  on_both(large, settings_at(100), 128, 72, [&](const char* who, const Image& img) {
    Image ref = std::string(who) == "GPU" ? gpu_image(small, settings_at(1), 128, 72) : cpu_image(small, settings_at(1), 128, 72);
    Image fogged = std::string(who) == "GPU" ? gpu_image(large, set_by_hand, 128, 72) : cpu_image(large, set_by_hand, 128, 72);
    std::printf("[ look ] %s: at 100x %.4f of the pixels differ from 1x; with the density set by hand %.4f\n", who,
                differing(img, ref), differing(fogged, ref));
    EXPECT_LT(differing(img, ref), 0.01) << who;
    EXPECT_GT(differing(fogged, ref), 0.3) << who;
  });
}

// The largest change of colour between neighbouring rows of pixel column x
// (any channel, in 1/255).
int largest_row_step(const Image& img, int w, int h, int x) {
  int most = 0;
  for (int y = 1; y < h; ++y)
    for (int c = 0; c < 3; ++c) {
      size_t a = (size_t(y - 1) * w + x) * 4 + c, b = (size_t(y) * w + x) * 4 + c;
      most = std::max(most, std::abs(int(img.rgba[a]) - int(img.rgba[b])));
    }
  return most;
}

// A column that reaches up past far: its hits fade into the sky before the
// cut, so no two neighbouring rows differ much; without the fade they do.
TEST(GpuLook, ATallColumnFadesIntoTheSkyBeforeFar) {
  REQUIRE_RENDER_GL();
  constexpr int kW = 48, kH = 160;
  Scene s = scene_of("scene = translate(cylinder(2), vec3(0, 0, -30))\n");
  render::RenderSettings st;
  st.camera = {.eye = {0, 0, 0}, .target = {0, 1, -1}, .fov = 110};
  st.camera_given = true;
  st.lighting.fog = false;
  st.march.relax = 1;  // an over-relaxed first step (1.9 x 28) would pass far before any test
  render::RenderSettings cut = st;
  cut.background.sky_fade = 0;
  int with_cut = largest_row_step(cpu_image(s, cut, kW, kH), kW, kH, kW / 2);
  on_both(s, st, kW, kH, [&](const char* who, const Image& img) {
    int step = largest_row_step(img, kW, kH, kW / 2);
    std::printf("[ look ] %s: largest step between rows %d / 255 (%d without the fade)\n", who, step, with_cut);
    EXPECT_LT(step * 4, with_cut) << who;
  });
  EXPECT_GT(with_cut, 40);
}

}  // namespace
}  // namespace sdf::test
