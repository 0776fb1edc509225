#include <gtest/gtest.h>

#include "ir.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

TEST(Ir, HashConsingSharesEqualNodes) {
  Ir ir;
  NodeId x = ir.input(Op::X), y = ir.input(Op::Y);
  EXPECT_EQ(ir.make(Op::Add, x, y), ir.make(Op::Add, y, x));  // commutative operands sorted
  EXPECT_NE(ir.make(Op::Sub, x, y), ir.make(Op::Sub, y, x));
  EXPECT_EQ(ir.make(Op::Sin, x), ir.make(Op::Sin, x));
}

TEST(Ir, FoldsConstantsAndAppliesIdentities) {
  Ir ir;
  NodeId x = ir.input(Op::X);
  NodeId k = ir.make(Op::Mul, ir.constant(2), ir.constant(3));
  ASSERT_TRUE(ir.is_const(k));
  EXPECT_EQ(ir.const_value(k), 6);
  EXPECT_EQ(ir.make(Op::Add, x, ir.constant(0)), x);
  EXPECT_EQ(ir.make(Op::Add, ir.constant(0), x), x);
  EXPECT_EQ(ir.make(Op::Mul, x, ir.constant(1)), x);
  EXPECT_EQ(ir.make(Op::Min, x, x), x);
  EXPECT_EQ(ir.make(Op::Neg, ir.make(Op::Neg, x)), x);
  EXPECT_EQ(ir.make(Op::Abs, ir.make(Op::Neg, x)), ir.make(Op::Abs, x));
}

// The identities GLSL drivers apply whatever the operands (NaN rule): folded
// in the IR, so no backend keeps a NaN that another folds away.
TEST(Ir, AppliesTheIdentitiesDriversApplyToNaN) {
  Ir ir;
  NodeId x = ir.input(Op::X), y = ir.input(Op::Y);
  NodeId a = ir.make(Op::Log, ir.make(Op::Sub, x, ir.constant(100)));  // NaN for x < 100
  auto is_zero = [&](NodeId n) { return ir.is_const(n, 0.0); };
  EXPECT_TRUE(is_zero(ir.make(Op::Mul, a, ir.constant(0))));
  EXPECT_TRUE(is_zero(ir.make(Op::Mul, ir.constant(-0.0), a)));
  EXPECT_TRUE(is_zero(ir.make(Op::Div, ir.constant(0), a)));
  EXPECT_TRUE(is_zero(ir.make(Op::Sub, a, a)));
  EXPECT_TRUE(is_zero(ir.make(Op::Add, a, ir.make(Op::Neg, a))));
  EXPECT_TRUE(is_zero(ir.make(Op::Add, ir.make(Op::Neg, a), a)));
  EXPECT_EQ(ir.make(Op::Sub, ir.make(Op::Add, a, y), a), y);
  EXPECT_EQ(ir.make(Op::Sub, ir.make(Op::Add, y, a), a), y);
  EXPECT_EQ(ir.make(Op::Add, ir.make(Op::Sub, y, a), a), y);
  EXPECT_EQ(ir.make(Op::Add, a, ir.make(Op::Sub, y, a)), y);
  // Mesa keeps these, so the IR does too.
  EXPECT_FALSE(ir.is_const(ir.make(Op::Div, a, a)));
  EXPECT_NE(ir.make(Op::Sub, a, ir.make(Op::Sub, a, y)), y);
  EXPECT_FALSE(ir.is_const(ir.make(Op::Div, a, ir.constant(0))));
}

TEST(Ir, CompactKeepsOnlyWhatTheRootUses) {
  Ir ir;
  NodeId x = ir.input(Op::X);
  ir.make(Op::Sin, ir.input(Op::Y));  // dead
  NodeId root = ir.make(Op::Add, x, ir.constant(1));
  std::vector<NodeId> roots{root};
  Ir small = ir.compact(roots);
  EXPECT_EQ(small.size(), 3u);
  EXPECT_EQ(dump_ir(small, roots[0], {}), "%0 = x\n%1 = const 1\n%2 = add %0 %1\nroot %2\n");
}

TEST(Ir, OnlyWhatTheSceneUsesSurvives) {
  Compilation c = compile_ok("let unused_shape = torus(1, 0.2)\nscene = sphere(1) + 0 * 1\n");
  const Scene& s = *c.scene;
  // x, y, z, length, const 1, sub: nothing of the torus
  EXPECT_EQ(s.ir.size(), 6u) << dump_ir(s.ir, s.distance(), {});
  EXPECT_FALSE(s.uses_time());
  Compilation t = compile_ok("scene = sphere(1 + 0.1 * sin(t))\n");
  EXPECT_TRUE(t.scene->uses_time());
}

TEST(Ir, CommonSubexpressionsAreShared) {
  Compilation a = compile_ok("scene = sphere(1)\n");
  Compilation b = compile_ok("scene = min(sphere(1), sphere(1), length(p) - 1)\n");
  EXPECT_EQ(a.scene->ir.size(), b.scene->ir.size());
}

// The numbering is canonical: the same expression (up to the order of a
// commutative op's operands) dumps the same, whatever order the checker made
// its nodes in. (An n-ary union folds left, so reordering three shapes
// changes the expression itself: min(min(a, b), c) is not min(min(c, a), b).)
// The unions are inside an intersect: a scene that is a union gives its
// members the default palette in order, so swapping them swaps colours.
TEST(Ir, NumberingDoesNotDependOnCreationOrder) {
  auto ir_of = [](const std::string& text) {
    Compilation c = compile_ok(text);
    return c.scene ? dump_ir(c.scene->ir, c.scene->distance(), {}) : std::string();
  };
  EXPECT_EQ(ir_of("scene = intersect(union(torus(1, 0.2), box(vec3(0.5))), sphere(9))\n"),
            ir_of("scene = intersect(union(box(vec3(0.5)), torus(1, 0.2)), sphere(9))\n"));
  EXPECT_EQ(ir_of("scene = smooth_union(sphere(1), box(vec3(0.5)), k: 0.1) * (p.x + p.y)\n"),
            ir_of("scene = (p.y + p.x) * smooth_union(sphere(1), box(vec3(0.5)), k: 0.1)\n"));
  EXPECT_EQ(ir_of("let a = sin(p.x) * cos(p.y)\nlet b = length(p)\nscene = a + b\n"),
            ir_of("let b = length(p)\nlet a = cos(p.y) * sin(p.x)\nscene = b + a\n"));
}

TEST(Ir, NodeLimitIsAnErrorNotAnExhaustion) {
  CompileOptions opt;
  opt.ir.max_nodes = 2000;
  Compilation c = compile("t.sdf", "scene = union(for i in 0..1000 { sphere(i * 0.001 + 1) + sin(p.x * i) })\n", opt);
  ASSERT_FALSE(c.scene);
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0503"});
}

TEST(Tape, ReusesRegistersAndMatchesTheIr) {
  Compilation c = compile_ok("scene = union(for i in 0..20 { translate(sphere(0.1), vec3(i, 0, 0)) })\n");
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  // constants and inputs hold one register each; temporaries are reused
  size_t fixed = 1 + tape.constants.size() + tape.params.size() + 3;
  EXPECT_LE(tape.num_regs - fixed, 8u) << dump_tape(tape, {});
  EXPECT_GT(tape.code.size(), 60u);
  Evaluator<double> ev(tape);
  EXPECT_NEAR(ev.eval_one(7, 0, 0), -0.1, 1e-12);
}

TEST(Tape, BatchesAgreeWithSinglePoints) {
  Compilation c = compile_ok("scene = smooth_union(box(vec3(1)), sphere(1.3), k: 0.2) + 0.1 * noise(4 * p)\n");
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<float> ev(tape);
  std::vector<float> x, y, z, out(1000);
  for (int i = 0; i < 1000; ++i) {
    x.push_back(std::sin(static_cast<float>(i) * 0.37f) * 2);
    y.push_back(std::cos(static_cast<float>(i) * 0.11f) * 2);
    z.push_back(std::sin(static_cast<float>(i) * 0.05f + 1) * 2);
  }
  ev.eval(x.data(), y.data(), z.data(), x.size(), out.data());
  for (int i = 0; i < 1000; i += 37) {
    EXPECT_EQ(out[i], ev.eval_one(x[i], y[i], z[i])) << i;
  }
}

}  // namespace
}  // namespace sdf::test
