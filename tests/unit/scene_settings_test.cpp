// The scene's blocks as render settings (render/scene_settings.h):
// per-frame roots named BLOCK.ENTRY, evaluated at the frame's time and
// params, override the defaults; lights replace the default lights.
#include <gtest/gtest.h>

#include "scene_settings.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// A sphere with a camera whose eye moves with t and a param, one point light
// and a render block, built straight in the IR.
Scene with_blocks() {
  Scene s{.ir = Ir{}, .roots = {}, .params = {{.name = "h", .value = 2, .lo = 0, .hi = 5, .span = {}}}, .node_span = {}};
  Ir& ir = s.ir;
  NodeId x = ir.input(Op::X), y = ir.input(Op::Y), z = ir.input(Op::Z), t = ir.input(Op::Time);
  NodeId d = ir.make(Op::Sub, ir.make(Op::Sqrt, ir.make(Op::Add, ir.make(Op::Mul, x, x),
                                                         ir.make(Op::Add, ir.make(Op::Mul, y, y), ir.make(Op::Mul, z, z)))),
                     ir.constant(1));
  auto c = [&](double v) { return ir.constant(v); };
  s.roots = {{.name = "distance", .type = Type::Float, .nodes = {d, 0, 0}},
             {.name = "camera.eye", .type = Type::Vec3, .nodes = {ir.make(Op::Add, t, c(1)), ir.param(0), c(5)}},
             {.name = "camera.fov", .type = Type::Float, .nodes = {c(40), 0, 0}},
             {.name = "light.0.position", .type = Type::Vec3, .nodes = {c(0), c(4), c(0)}},
             {.name = "light.0.intensity", .type = Type::Float, .nodes = {c(2), 0, 0}},
             {.name = "light.1.direction", .type = Type::Vec3, .nodes = {c(1), c(1), c(0)}},
             {.name = "background.fog_density", .type = Type::Float, .nodes = {c(0.01), 0, 0}},
             {.name = "render.steps", .type = Type::Float, .nodes = {c(300), 0, 0}},
             {.name = "render.ao", .type = Type::Float, .nodes = {c(0), 0, 0}}};
  return s;
}

TEST(SceneSettings, BlocksOverrideTheDefaultsAtTheFrame) {
  Scene s = with_blocks();
  render::RenderSettings settings;
  render::apply_scene_blocks(s, {.time = 0.5, .params = {3}}, settings);
  EXPECT_TRUE(settings.camera_given);
  EXPECT_EQ(settings.camera.eye, (render::Vec3{1.5, 3, 5}));
  EXPECT_EQ(settings.camera.target, render::Camera{}.target);  // not given: the default
  EXPECT_EQ(settings.camera.fov, 40);
  ASSERT_EQ(settings.lights.size(), 2u);
  EXPECT_EQ(settings.lights[0].kind, render::Light::Kind::Point);
  EXPECT_EQ(settings.lights[0].position, (render::Vec3{0, 4, 0}));
  EXPECT_EQ(settings.lights[0].intensity, 2);
  EXPECT_EQ(settings.lights[1].kind, render::Light::Kind::Directional);
  EXPECT_EQ(settings.lights[1].intensity, render::Light{}.intensity);
  EXPECT_EQ(settings.background.fog_density, 0.01);
  EXPECT_EQ(settings.march.max_steps, 300);
  EXPECT_FALSE(settings.lighting.ao);
  EXPECT_TRUE(settings.lighting.shadows);
  // another frame, another eye
  render::RenderSettings later;
  render::apply_scene_blocks(s, {.time = 2, .params = {3}}, later);
  EXPECT_EQ(later.camera.eye[0], 3);
}

TEST(SceneSettings, NoBlocksLeaveTheDefaults) {
  Compilation c = compile_ok("scene = sphere(1)\n");
  render::RenderSettings settings;
  render::apply_scene_blocks(*c.scene, {}, settings);
  EXPECT_FALSE(settings.camera_given);
  EXPECT_TRUE(settings.lights.empty());
  EXPECT_EQ(settings.march.max_steps, render::March{}.max_steps);
}

}  // namespace
}  // namespace sdf::test
