// The step field of a render (render/step_bounds.h): with the
// derived bounds on, no example overshoots on either backend, nor a strong
// twist, nor the noisy arms without their radius cut, while without them
// (render.lipschitz = 1: plain sphere tracing) those overshoot; the
// override replaces the derived bounds; the CLI reports them (render
// --verbose, dump --stage lipschitz, audit).
#include <gtest/gtest.h>

#include "framing.h"
#include "scene_settings.h"
#include "render_test_util.h"
#include "step_bounds.h"
#include "interp.h"
#include "tape.h"

namespace sdf::test {
namespace {

// The example's settings as the driver makes them: its blocks, else framed.
render::RenderSettings settings_for(const Scene& s) {
  render::RenderSettings st;
  FrameInputs in = frame_of(s, st);
  render::apply_scene_blocks(s, in, st);
  if (!st.camera_given) render::fit_settings(render::frame_scene(s, in, 16.0 / 9, st.camera), st);
  st.view = render::View::Stats;
  return st;
}

struct Overshoot {
  render::RenderStats gpu, cpu;
};

Overshoot stats(const Scene& s, const render::RenderSettings& st, int w = 160, int h = 90) {
  return {render::stats_of(gpu_image(s, st, w, h).rgba), render::stats_of(cpu_image(s, st, w, h).rgba)};
}

class GpuStepBounds : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(GpuStepBounds, NoExampleOvershoots) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(read_file(GetParam()));
  const Scene& s = *c.scene;
  render::RenderSettings st = settings_for(s), plain = st;
  plain.march.lipschitz = 1;
  Overshoot with = stats(s, st), without = stats(s, plain);
  std::printf("[ steps ] %-18s overshoot GPU %zu CPU %zu (plain sphere tracing: %zu), steps/ray %.1f (plain %.1f)\n",
              GetParam().stem().c_str(), with.gpu.overshoot, with.cpu.overshoot, without.gpu.overshoot,
              double(with.gpu.total_steps) / double(with.gpu.pixels),
              double(without.gpu.total_steps) / double(without.gpu.pixels));
  EXPECT_EQ(with.gpu.overshoot, 0u);
  EXPECT_EQ(with.cpu.overshoot, 0u);
}

INSTANTIATE_TEST_SUITE_P(Examples, GpuStepBounds,
                         testing::ValuesIn(files_under(std::filesystem::path(source_dir()) / "examples", ".sdf")),
                         [](const testing::TestParamInfo<std::filesystem::path>& i) { return i.param.stem().string(); });

// A field that over-estimates badly, a strong twist: plain sphere tracing
// overshoots, the derived bound does not, and the steps still suffice.
TEST(GpuStepBounds, AStrongTwistNoLongerOvershoots) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(
      "camera { eye = vec3(2.2, 0.8, 3.0); target = vec3(0, 0, 0); fov = 50 }\n"
      "scene = union(twist(box(vec3(0.3, 1.4, 0.3)), 4), plane(vec3(0, 1, 0), 1.5))\n");
  render::RenderSettings st = settings_for(*c.scene), plain = st;
  plain.march.lipschitz = 1;
  Overshoot with = stats(*c.scene, st), without = stats(*c.scene, plain);
  std::printf("[ steps ] twist 4: overshoot with bounds GPU %zu CPU %zu, plain %zu; steps/ray %.1f (plain %.1f)\n",
              with.gpu.overshoot, with.cpu.overshoot, without.gpu.overshoot,
              double(with.gpu.total_steps) / double(with.gpu.pixels),
              double(without.gpu.total_steps) / double(without.gpu.pixels));
  EXPECT_GT(without.gpu.overshoot, 50u);  // the problem is real
  EXPECT_EQ(with.gpu.overshoot, 0u);
  EXPECT_EQ(with.cpu.overshoot, 0u);
  EXPECT_LT(with.gpu.out_of_steps, with.gpu.pixels / 100);
}

// The step value of a stepped scene at (x, y, z), in double.
double step_at(const Scene& s, double x, double y, double z) {
  const Root* m = render::march_root(s);
  if (!m) return eval_at(s, x, y, z, true);
  Tape tape = make_tape(s.ir, m->nodes[1]);
  Evaluator<double> ev(tape);
  return ev.eval_one(x, y, z);
}

// The seed's noisy arms without their radius cut: their turn grows with rr,
// so the derived bound (sound) is large; the march is stepped by it however
// large (no cap below it, where it would overshoot), and the report names
// the part with its bound.
TEST(StepBounds, TheUncutNoisyArmsAreSteppedByTheirOwnBound) {
  std::string arms = read_file(source_dir() + "/examples/arms_noisy.sdf");
  size_t cut = arms.find("intersect(star, sphere(1))");
  ASSERT_NE(cut, std::string::npos);
  arms.replace(cut, std::string("intersect(star, sphere(1))").size(), "star");
  size_t grows = arms.find("min(dot(p.xz, p.xz), 1)");
  ASSERT_NE(grows, std::string::npos);
  arms.replace(grows, std::string("min(dot(p.xz, p.xz), 1)").size(), "dot(p.xz, p.xz)");
  size_t hand = arms.find("render { lipschitz = 4 }");
  if (hand != std::string::npos) arms.replace(hand, std::string("render { lipschitz = 4 }").size(), "");
  Compilation c = compile_ok(arms);
  render::RenderSettings st = settings_for(*c.scene);
  render::StepReport r;
  Scene b = render::bounded_scene(*c.scene, st, frame_of(*c.scene, st), render::render_reach(st, {0, 0, 0}), &r);
  ASSERT_GE(r.parts.size(), 1u);  // the smooth union opened: each arm is a part
  double largest = 0;
  for (const render::StepPart& p : r.parts) {
    EXPECT_FALSE(p.unbounded);
    largest = std::max(largest, p.bound);
  }
  EXPECT_GT(largest, 16);  // above the old cap, where the part was left as it is
  ASSERT_NE(render::march_root(b), nullptr);
  std::string text;
  for (const std::string& line : render::step_report_lines(r)) text += line + "\n";
  EXPECT_NE(text.find("L <= "), std::string::npos) << text;
  render::RenderStats slow{.pixels = 100, .out_of_steps = 20};
  std::vector<std::string> w = render::out_of_steps_lines(r, slow);
  ASSERT_EQ(w.size(), 1u);
  for (const render::StepPart& p : r.parts)
    EXPECT_NE(w[0].find("at bytes " + std::to_string(p.span.begin)), std::string::npos) << w[0];
  EXPECT_TRUE(render::out_of_steps_lines(r, {.pixels = 100, .out_of_steps = 10}).empty());
}

// The distance is the distance: a stepped scene's roots[0] is the field as
// written, everywhere; only the march root's step differs from it, never
// of the other sign.
TEST(StepBounds, TheDistanceIsKeptAndTheStepIsBesideIt) {
  Compilation c = compile_ok("scene = union(twist(box(vec3(0.3, 1.4, 0.3)), 4), translate(sphere(0.5), vec3(3, 0, 0)))");
  render::RenderSettings st;
  Scene b = render::bounded_scene(*c.scene, st, frame_of(*c.scene, st), 50);
  ASSERT_NE(render::march_root(b), nullptr);
  for (double x = -4; x <= 4; x += 0.37)
    for (double y = -2; y <= 2; y += 0.41) {
      double d = eval_at(b, x, y, 0.1, true), s = step_at(b, x, y, 0.1);
      EXPECT_EQ(d, eval_at(*c.scene, x, y, 0.1, true)) << x << " " << y;
      EXPECT_EQ(s < 0, d < 0) << x << " " << y;
    }
}

// A shape displaced by a bounded term steps as the shape away from it (the
// shell's bound): the step is the larger of f / L and (core + lo) / L(core).
TEST(StepBounds, ADisplacedShapeStepsByItsShellAwayFromIt) {
  Compilation c = compile_ok("scene = sphere(1) + 0.2 * fbm(6 * p, octaves: 4)");
  render::RenderSettings st;
  render::StepReport r;
  Scene b = render::bounded_scene(*c.scene, st, frame_of(*c.scene, st), 50, &r);
  ASSERT_EQ(r.parts.size(), 1u);
  EXPECT_TRUE(r.parts[0].shell);
  EXPECT_GT(r.parts[0].bound, 2);
  EXPECT_LE(r.parts[0].core_bound, 1 + 1e-9);
  // 1 away from the sphere's surface the step is about the sphere's distance less the shell's depth
  double s = step_at(b, 0, 2, 0), d = eval_at(b, 0, 2, 0, true);
  EXPECT_GT(s, 0.5 * d);
  EXPECT_LE(s, d);
}

// A smooth union is opened: its surface lies where min(a, b) <= k / 4, so
// the march steps by the nearer of a - k/4 and b - k/4, each bounded on its
// own: near the sphere, far from the twist, the step is the sphere's
// distance less k / 4.
TEST(StepBounds, ASmoothUnionIsSteppedAsTheMinOfItsOperands) {
  Compilation c = compile_ok(
      "scene = smooth_union(twist(box(vec3(0.3, 1.4, 0.3)), 4), translate(sphere(0.5), vec3(3, 0, 0)), k: 0.2)");
  render::RenderSettings st;
  render::StepReport r;
  Scene b = render::bounded_scene(*c.scene, st, frame_of(*c.scene, st), 50, &r);
  ASSERT_EQ(r.parts.size(), 1u);  // the twist alone
  EXPECT_TRUE(r.parts[0].guarded);
  ASSERT_NE(render::march_root(b), nullptr);
  double d = eval_at(b, 3, 0.9, 0, true), s = step_at(b, 3, 0.9, 0);
  EXPECT_NEAR(s, 0.4 - 0.05, 1e-6);  // the correction's largest value, k / 4, as intervals round it outwards
  EXPECT_LE(s, 0.4 - 0.05);
  EXPECT_LE(s, d);
  EXPECT_EQ(d, eval_at(*c.scene, 3, 0.9, 0, true));
}

TEST(StepBounds, OnlyTheOverEstimatingPartIsBoundedAndTheOverrideTurnsThemOff) {
  Compilation c = compile_ok("scene = union(twist(box(vec3(0.3, 1.4, 0.3)), 4), translate(sphere(0.5), vec3(3, 0, 0)))");
  render::RenderSettings st;
  render::StepReport r;
  Scene b = render::bounded_scene(*c.scene, st, frame_of(*c.scene, st), 50, &r);
  ASSERT_EQ(r.parts.size(), 1u);
  EXPECT_TRUE(r.parts[0].guarded);
  EXPECT_GT(r.parts[0].bound, 1.5);
  EXPECT_LT(r.parts[0].bound, r.whole);
  ASSERT_NE(render::march_root(b), nullptr);
  // the sphere is untouched: far from the twist the step is the sphere's distance
  EXPECT_DOUBLE_EQ(step_at(b, 3, 0.7, 0), eval_at(*c.scene, 3, 0.7, 0, true));
  st.march.lipschitz = 3;
  Scene o = render::bounded_scene(*c.scene, st, frame_of(*c.scene, st), 50, &r);
  EXPECT_TRUE(r.overridden);
  EXPECT_EQ(render::march_root(o), nullptr);
  EXPECT_EQ(o.ir.size(), c.scene->ir.size());
  EXPECT_DOUBLE_EQ(render::relative_settings(st, {0, 0, 0}, o).march.step_scale, 1.0 / 3);
}

TEST(StepBoundsCli, DumpAndAuditShowTheBounds) {
  std::string out, err;
  std::string scene = source_dir() + "/examples/twisted_column.sdf";
  ASSERT_EQ(run_sdfc("dump --stage lipschitz " + scene, &out, &err), 0) << err;
  EXPECT_NE(out.find("L <= "), std::string::npos);
  EXPECT_NE(out.find(" over\n"), std::string::npos) << out;
  EXPECT_NE(out.find("root distance"), std::string::npos);
  EXPECT_NE(out.find("twisted_column.sdf:"), std::string::npos) << out;  // the part, located
  ASSERT_EQ(run_sdfc("audit --samples 3000 " + scene, &out, &err), 0) << out << err;
  EXPECT_NE(out.find("derived bound: L <= "), std::string::npos) << out;
  EXPECT_NE(out.find("largest sampled |grad|: "), std::string::npos) << out;
  EXPECT_EQ(run_sdfc("audit --samples 0 " + scene, &out, &err), 2);
  EXPECT_NE(err.find("--samples"), std::string::npos) << err;
}

TEST(GpuStepBoundsCli, VerboseRenderSaysWhichPartsAreBounded) {
  std::string out, err;
  std::string png = testing::TempDir() + "/steps_verbose.png";
  ASSERT_EQ(run_sdfc("render " + source_dir() + "/examples/twisted_column.sdf --size 48x27 --verbose -o " + png, &out, &err), 0)
      << err;
  EXPECT_NE(err.find("step bounds: the distance over-estimates"), std::string::npos) << err;
  EXPECT_NE(err.find("twisted_column.sdf:"), std::string::npos) << err;
  ASSERT_EQ(run_sdfc("render " + source_dir() + "/examples/columns.sdf --size 48x27 --verbose -o " + png, &out, &err), 0)
      << err;
  EXPECT_NE(err.find("plain steps"), std::string::npos) << err;
}

}  // namespace
}  // namespace sdf::test
