// The render layer owns the frame (render/frame.h, render/renderer.h): the
// plan's steps (framing, its time, the origin, the drawn scene), the
// renderer's program cache and its failures as data. That the faces which
// call it draw the same pixels (`sdfc render` and the library's render) is
// install_test.cpp's ApiGpuSlow.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "frame.h"
#include "render_test_util.h"
#include "renderer.h"
#include "test_util.h"

namespace sdf::test {
namespace {

Compilation example(const std::string& name) {
  return compile_ok(read_file(std::filesystem::path(source_dir()) / "examples" / (name + ".sdf")));
}

// A scene without a camera block: the plan frames it at the request's
// aspect and fits every frame's settings; a camera flag turns framing off.
TEST(FramePlan, FramesAtTheRequestsAspectUnlessACameraIsGiven) {
  Compilation c = compile_ok("scene = min(box(vec3(4, 1, 1)), sphere(1.5))");
  render::FramePlan wide = render::plan_frame(*c.scene, {.width = 400, .height = 100});
  render::FramePlan tall = render::plan_frame(*c.scene, {.width = 100, .height = 400});
  ASSERT_TRUE(wide.framing && tall.framing);
  EXPECT_EQ(wide.first.camera.eye, wide.framing->camera.eye);
  EXPECT_NE(wide.framing->camera.eye, tall.framing->camera.eye);  // a tall image needs the camera farther back
  EXPECT_EQ(wide.settings(wide.inputs(0.5)).camera.eye, wide.first.camera.eye);
  render::FramePlan given = render::plan_frame(*c.scene, {.camera = {.eye = render::Vec3{0, 1, 9}}});
  EXPECT_FALSE(given.framing);
  EXPECT_EQ(given.first.camera.eye, (render::Vec3{0, 1, 9}));
  EXPECT_TRUE(given.first.camera_given);
}

// Settings given as they are: no framing when asked so, and the plan's
// params default to the scene's.
TEST(FramePlan, SettingsGivenAsTheyAreAndParamsDefaulted) {
  Compilation c = example("monster");
  render::RenderSettings s;
  s.camera.eye = {0, 0, 30};
  render::FramePlan p = render::plan_frame(*c.scene, {.settings = s, .frame_camera = false});
  EXPECT_FALSE(p.framing);
  EXPECT_EQ(p.first.camera.eye, s.camera.eye);
  ASSERT_EQ(p.request.params.size(), c.scene->params.size());
  for (size_t i = 0; i < c.scene->params.size(); ++i) EXPECT_EQ(p.request.params[i], c.scene->params[i].value);
}

// A camera far from 0: the origin is its eye on the 64-unit grid and the
// drawn scene and settings are about it; near 0 the origin is 0.
TEST(FramePlan, TheOriginIsTheFirstEyeOnItsGrid) {
  Compilation c = compile_ok("scene = sphere(1)");
  render::FramePlan far = render::plan_frame(*c.scene, {.camera = {.eye = render::Vec3{1000, 0, 3}, .target = render::Vec3{1000, 0, 0}}});
  EXPECT_EQ(far.origin, (render::Vec3{1024, 0, 0}));
  EXPECT_EQ(far.drawn_settings(far.first).camera.eye, (render::Vec3{-24, 0, 3}));
  render::FramePlan near = render::plan_frame(*c.scene, {.camera = {.eye = render::Vec3{0, 0, 3}}});
  EXPECT_EQ(near.origin, (render::Vec3{0, 0, 0}));
  for (double x : {-2.0, 0.0, 0.5, 3.0}) {
    EXPECT_EQ(eval_at(near.drawn, x, 0.25, 1, true), eval_at(*c.scene, x, 0.25, 1, true)) << x;  // about 0: the same field
    EXPECT_EQ(eval_at(far.drawn, x - 1024, 0.25, 1, true), eval_at(*c.scene, x, 0.25, 1, true)) << x;  // about the origin
  }
}

// An animation's shards frame at its first frame: framing_time decides the
// camera, time the drawn scene's frame.
TEST(FramePlan, FramingTimeIsTheCamerasTime) {
  Compilation c = compile_ok("param r = 1 in [0.5, 8]\nscene = sphere(r + t)");
  render::FramePlan at0 = render::plan_frame(*c.scene, {.time = 0});
  render::FramePlan at3 = render::plan_frame(*c.scene, {.time = 3});
  render::FramePlan shard = render::plan_frame(*c.scene, {.time = 3, .framing_time = 0.0});
  ASSERT_TRUE(at0.framing && at3.framing && shard.framing);
  EXPECT_NE(at0.framing->camera.eye, at3.framing->camera.eye);
  EXPECT_EQ(shard.framing->camera.eye, at0.framing->camera.eye);
}

// One program per kind of draw: the image's and the stats view's, linked
// once however many frames are drawn.
TEST(RendererGpu, OneProgramPerKindOfDraw) {
  REQUIRE_RENDER_GL();
  Compilation c = example("twisted_column");
  render::FramePlan plan = render::plan_frame(*c.scene, {.width = 32, .height = 18});
  std::vector<std::string> said;
  render::GlRenderer r(plan, {.verbose = true, .say = [&](const std::string& l) { said.push_back(l); }});
  ASSERT_TRUE(r.prepare(plan.first)) << r.failure().message;
  r.attach(*render_context());
  for (double t : {0.0, 0.5, 1.0}) {
    ASSERT_TRUE(r.draw(plan.settings(plan.inputs(t)), plan.inputs(t))) << r.failure().message;
    ASSERT_TRUE(r.stats(plan.settings(plan.inputs(t)), plan.inputs(t)));
  }
  size_t linked = 0;
  for (const std::string& l : said) linked += l.rfind("GL program ", 0) == 0;
  EXPECT_EQ(linked, 2u);
}

// A failure is data: over the shader budget nothing is drawn and the
// message is the driver's; a renderer prints nothing itself.
TEST(Renderer, OverTheBudgetIsAFailureNotAPrint) {
  Compilation c = example("hall");
  render::FramePlan plan = render::plan_frame(*c.scene, {.width = 32, .height = 18});
  render::GlRenderer r(plan, {.shader_budget = 10});
  testing::internal::CaptureStderr();
  EXPECT_FALSE(r.prepare(plan.first));
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(r.failure().kind, render::FrameFailure::Kind::OverBudget);
  EXPECT_EQ(r.failure().message.rfind("error: ", 0), 0u) << r.failure().message;
}

}  // namespace
}  // namespace sdf::test
