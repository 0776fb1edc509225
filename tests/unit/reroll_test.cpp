// Re-rolling (compiler/reroll.h) and its emission (glsl.cpp): which marked
// loops match and which do not (a different trip, an escaping node, a first
// trip that folded differently), per-trip constants, several state values,
// the loop budget just under and over, marks kept by compact() and the
// renderer's replays, and on llvmpipe that the rolled shader equals the
// interpreter on the unrolled IR.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "glsl_validate.h"
#include "reroll.h"
#include "shader_budget.h"
#include "render_test_util.h"
#include "tape.h"

namespace sdf::test {
namespace {

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A scene of a hand-made IR: root is the distance; compacted as the checker does.
Scene scene_of(const Ir& ir, NodeId root) {
  std::vector<NodeId> roots{root};
  Ir c = ir.compact(roots);
  Scene s{.ir = std::move(c), .roots = {Root{.name = "distance", .type = Type::Float, .nodes = {roots[0], 0, 0}}},
          .params = {}, .node_span = {}};
  s.node_span.assign(s.ir.size(), Span{0, 0});
  return s;
}

std::vector<RolledLoop> matched(const Scene& s) {
  std::vector<NodeId> roots = s.root_nodes();
  std::vector<char> live = s.ir.reached(roots), hoisted(s.ir.size(), 0);
  return match_loops(s.ir, roots, live, hoisted);
}

// A fractal-like loop by hand: state (x, y, z) and a done flag; each trip
//   r2 = x*x + y*y + z*z, done' = max(done, step(4, r2)),
//   new = (x*y*c_k + p.x, y - z + p.y, z*0.5 + p.z*c_k), state' = state + (new - state)(1 - done'),
// with c_k a per-trip constant; `trips` trips; the distance is sqrt(r2) at the end - 1.
struct Fractal {
  Ir ir;
  NodeId root = 0;
  Ir::LoopMark mark;
};
Fractal fractal(int trips, bool mark_it = true) {
  Fractal f;
  Ir& ir = f.ir;
  NodeId px = ir.input(Op::X), py = ir.input(Op::Y), pz = ir.input(Op::Z);
  std::vector<NodeId> st{px, py, pz, ir.constant(0)};
  f.mark.boundary.push_back(st);
  for (int k = 0; k < trips; ++k) {
    NodeId c = ir.constant(0.5 + 0.007 * k);  // never 1, which would fold
    NodeId x = st[0], y = st[1], z = st[2], done = st[3];
    NodeId r2 = ir.make(Op::Add, ir.make(Op::Add, ir.make(Op::Mul, x, x), ir.make(Op::Mul, y, y)), ir.make(Op::Mul, z, z));
    NodeId d2 = ir.make(Op::Max, done, ir.make(Op::Step, ir.constant(4), r2));
    NodeId keep = ir.make(Op::Sub, ir.constant(1), d2);
    NodeId nx = ir.make(Op::Add, ir.make(Op::Mul, ir.make(Op::Mul, x, y), c), px);
    NodeId ny = ir.make(Op::Add, ir.make(Op::Sub, y, z), py);
    NodeId nz = ir.make(Op::Add, ir.make(Op::Mul, z, ir.constant(0.5)), ir.make(Op::Mul, pz, c));
    auto blend = [&](NodeId old, NodeId now) { return ir.make(Op::Add, old, ir.make(Op::Mul, ir.make(Op::Sub, now, old), keep)); };
    st = {blend(x, nx), blend(y, ny), blend(z, nz), d2};
    f.mark.boundary.push_back(st);
  }
  NodeId r2 = ir.make(Op::Add, ir.make(Op::Add, ir.make(Op::Mul, st[0], st[0]), ir.make(Op::Mul, st[1], st[1])),
                      ir.make(Op::Mul, st[2], st[2]));
  f.root = ir.make(Op::Sub, ir.make(Op::Sqrt, r2), ir.constant(1));
  if (mark_it) ir.mark_loop(f.mark);
  return f;
}

TEST(Reroll, SumOverALoopIsMarkedAndRolls) {
  Compilation c = compile_ok("scene = -log(sum(for i in 0..64 { exp(-4 * length(p - vec3(0.1 * i, 0, 0))) })) / 4");
  ASSERT_EQ(c.scene->ir.loop_marks().size(), 1u);
  EXPECT_EQ(c.scene->ir.loop_marks()[0].boundary.size(), 64u);  // the first value, then after each trip
  std::vector<RolledLoop> loops = matched(*c.scene);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].first, 0u);
  EXPECT_EQ(loops[0].trips, 63u);
  EXPECT_EQ(loops[0].state_in.size(), 1u);
  // the x offset differs from trip to trip; -4 and the shared y*y + z*z do not
  ASSERT_EQ(loops[0].constants.size(), 1u);
  EXPECT_EQ(loops[0].constants[0].values.size(), 63u);
  EXPECT_DOUBLE_EQ(loops[0].constants[0].values[5], 0.1 * 6);
}

TEST(Reroll, SeveralValuesAndShortLoopsAreNotMarked) {
  EXPECT_TRUE(compile_ok("scene = sum(p.x, p.y, for i in 0..4 { p.z * i })").scene->ir.loop_marks().empty());
  EXPECT_TRUE(compile_ok("scene = sum(for i in 0..1 { p.z })").scene->ir.loop_marks().empty());
  EXPECT_EQ(compile_ok("scene = product(for i in 1..4 { p.z + i })").scene->ir.loop_marks().size(), 1u);
}

TEST(Reroll, TheRolledShaderIsSmallerAndValidates) {
  Compilation c = compile_ok("scene = -log(sum(for i in 0..200 { exp(-4 * length(p - vec3(0.1 * i, 0, 0))) })) / 4");
  GlslShader g = probe_shader(*c.scene);
  EXPECT_EQ(count(g.source, "for (int i = 0; i < 199; i++)"), 1u);
  // the per-trip constants (one a trip) in a table: one texel a trip
  const UniformDecl* table = g.interface.find("sdf_loops");
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->source, UniformSource::Table);
  const ShaderTable& t = g.interface.tables.at(table->index);
  EXPECT_EQ(t.rgba[4 * 5], static_cast<float>(0.1 * 6));  // trip 6's x offset
  EXPECT_EQ(count(g.source, "vec4 k0_0 = texelFetch(sdf_loops"), 1u);
  EXPECT_EQ(g.rolled_iterations, 199u);
  EXPECT_LT(std::count(g.source.begin(), g.source.end(), '\n'), 200);
  // the shader budget counts the body once (its lines are tagged with the first trip's nodes)
  ShaderSize rolled = measure_shader(*c.scene, g);
  ShaderSize unrolled = measure_shader(*c.scene, emit_fragment(*c.scene, gl::probe_main(false), {.loop_budget = 0}));
  EXPECT_LT(rolled.map_lines, 20u);
  EXPECT_GE(unrolled.map_lines, 199u * 5);  // five nodes a trip
  GlslCheck check = validate_glsl(g.source, ShaderStage::Fragment);
  EXPECT_TRUE(check.ok) << check.log;
}

TEST(Reroll, ABodyBelowTheThresholdStaysUnrolled) {
  // 7 trips of a few lines: fewer than kRollMinLines unrolled
  Compilation c = compile_ok("scene = sum(for i in 0..8 { p.x * i })");
  EXPECT_EQ(c.scene->ir.loop_marks().size(), 1u);
  EXPECT_EQ(matched(*c.scene).size(), 1u);
  GlslShader g = probe_shader(*c.scene);
  EXPECT_EQ(count(g.source, "for (int i"), 0u);
  EXPECT_EQ(g.rolled_iterations, 0u);
}

TEST(Reroll, TheThresholdIsTheDeclaredOne) { EXPECT_EQ(GlslOptions{}.roll_min_lines, kRollMinLines); }

TEST(Reroll, SeveralStateValuesAndADoneFlag) {
  Fractal f = fractal(40);
  Scene s = scene_of(f.ir, f.root);
  ASSERT_EQ(s.ir.loop_marks().size(), 1u);  // compact kept the mark
  std::vector<RolledLoop> loops = matched(s);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].state_in.size(), 4u);
  // the first trip reads the done flag as the constant 0: it folded differently
  EXPECT_EQ(loops[0].first, 1u);
  EXPECT_EQ(loops[0].trips, 39u);
  EXPECT_EQ(loops[0].constants.size(), 2u);  // c_k twice: in x and in z
}

TEST(Reroll, ATripOfOtherCodeEndsTheRun) {
  Fractal f = fractal(30, false);
  // trips 0..30, then one more trip of other code (a min instead of the blend)
  Ir& ir = f.ir;
  std::vector<NodeId> st = f.mark.boundary.back();
  std::vector<NodeId> next{ir.make(Op::Min, st[0], ir.input(Op::X)), st[1], st[2], st[3]};
  f.mark.boundary.push_back(next);
  NodeId root = ir.make(Op::Add, next[0], ir.make(Op::Add, next[1], next[2]));
  ir.mark_loop(f.mark);
  Scene s = scene_of(ir, root);
  std::vector<RolledLoop> loops = matched(s);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].first, 1u);
  EXPECT_EQ(loops[0].trips, 29u);  // trips 1..29; the last stays straight-line
}

TEST(Reroll, NoTripMatchesNothingRolls) {
  Ir ir;
  NodeId x = ir.input(Op::X);
  Ir::LoopMark m;
  m.boundary.push_back({x});
  const Op ops[] = {Op::Sin, Op::Cos, Op::Exp, Op::Abs, Op::Sqrt, Op::Floor};
  NodeId s = x;
  for (Op op : ops) m.boundary.push_back({s = ir.make(Op::Add, ir.make(op, s), x)});
  ir.mark_loop(m);
  EXPECT_TRUE(matched(scene_of(ir, s)).empty());
}

TEST(Reroll, ANodeReadOutsideItsTripStopsTheRoll) {
  Fractal f = fractal(20, false);
  Ir& ir = f.ir;
  // the done flag of trip 5 (a region node) read by the result as well
  NodeId escaped = f.mark.boundary[5][3];
  NodeId inner = ir.node(f.mark.boundary[5][0]).b;  // trip 4's (new - old) * keep
  ir.mark_loop(f.mark);
  EXPECT_EQ(matched(scene_of(ir, ir.make(Op::Add, f.root, escaped))).size(), 0u);  // a partial state read after the loop
  EXPECT_EQ(matched(scene_of(ir, ir.make(Op::Add, f.root, inner))).size(), 0u);    // a node inside a trip
  EXPECT_EQ(matched(scene_of(ir, f.root)).size(), 1u);
}

TEST(Reroll, CompactDropsAMarkWhoseNodesDidNotSurvive) {
  Fractal f = fractal(10);
  NodeId other = f.ir.make(Op::Sin, f.ir.input(Op::X));
  EXPECT_EQ(scene_of(f.ir, other).ir.loop_marks().size(), 0u);
  Scene kept = scene_of(f.ir, f.root);
  ASSERT_EQ(kept.ir.loop_marks().size(), 1u);
  EXPECT_EQ(kept.ir.loop_marks()[0].boundary.size(), 11u);
}

TEST(Reroll, TheRenderersReplaysKeepTheMarks) {
  Compilation c = compile_ok("scene = -log(sum(for i in 0..40 { exp(-4 * length(p - vec3(0.1 * i, 0, 0))) })) / 4");
  Scene moved = render::relative_scene(*c.scene, {1e5, 0, 0}, 100);
  ASSERT_EQ(moved.ir.loop_marks().size(), 1u);
  EXPECT_EQ(matched(moved).size(), 1u);
  GlslShader g = probe_shader(moved);
  EXPECT_EQ(count(g.source, "for (int i = 0; i < 39; i++)"), 1u);
}

TEST(Reroll, TheLoopBudgetJustUnderAndOver) {
  Fractal f = fractal(40);
  Scene s = scene_of(f.ir, f.root);
  GlslShader fits = emit_fragment(s, gl::probe_main(false), {.loop_budget = 39});
  EXPECT_EQ(fits.rolled_iterations, 39u);
  EXPECT_EQ(fits.unrolled_for_budget, 0u);
  EXPECT_EQ(count(fits.source, "for (int i = 0; i < 39; i++)"), 1u);
  GlslShader over = emit_fragment(s, gl::probe_main(false), {.loop_budget = 38});
  EXPECT_EQ(over.rolled_iterations, 0u);
  EXPECT_EQ(over.unrolled_for_budget, 1u);
  EXPECT_EQ(count(over.source, "for (int i"), 0u);
  EXPECT_GT(std::count(over.source.begin(), over.source.end(), '\n'), 3 * std::count(fits.source.begin(), fits.source.end(), '\n'));
}

// The probe's distances against the float interpreter on the unrolled IR.
void expect_gpu_equals_interpreter(const Scene& s, float half) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-half, half);
  std::vector<float> xyz, x, y, z;
  for (int i = 0; i < 4096; ++i) {
    xyz.insert(xyz.end(), {u(rng), u(rng), u(rng)});
    x.push_back(xyz[xyz.size() - 3]), y.push_back(xyz[xyz.size() - 2]), z.push_back(xyz.back());
  }
  std::vector<float> gpu = gpu_probe(s, xyz), cpu(x.size());
  ASSERT_EQ(gpu.size(), cpu.size());
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ev(tape);
  ev.eval(x.data(), y.data(), z.data(), x.size(), cpu.data());
  size_t differ = 0;
  for (size_t i = 0; i < cpu.size(); ++i) {
    double tol = std::max(1e-5, 1e-4 * std::fabs(cpu[i]));
    differ += !(std::fabs(gpu[i] - cpu[i]) <= tol) && !(std::isinf(cpu[i]) && gpu[i] == cpu[i]);
  }
  EXPECT_EQ(differ, 0u);
}

TEST(RerollGpu, RolledSumEqualsTheInterpreter) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok("scene = -log(sum(for i in 0..300 { exp(-4 * length(p - vec3(0.01 * i, 0, 0))) })) / 4");
  ASSERT_EQ(probe_shader(*c.scene).rolled_iterations, 299u);
  expect_gpu_equals_interpreter(*c.scene, 3);
}

TEST(RerollGpu, RolledStateLoopEqualsTheInterpreter) {
  REQUIRE_RENDER_GL();
  Fractal f = fractal(60);
  Scene s = scene_of(f.ir, f.root);
  GlslShader g = probe_shader(s);
  ASSERT_EQ(g.rolled_iterations, 59u);
  GlslCheck check = validate_glsl(g.source, ShaderStage::Fragment);
  EXPECT_TRUE(check.ok) << check.log;
  expect_gpu_equals_interpreter(s, 1.2f);
}

}  // namespace
}  // namespace sdf::test
