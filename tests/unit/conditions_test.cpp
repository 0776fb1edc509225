// Conditions (issue 12, item 2): the comparison and select ops (NaN pinned),
// their ranges, gradients, pruning and error bounds; the condition type's
// errors and their help lines; the lexer's tokens and line rule; and the
// shader against the float interpreter on scenes with conditions, NaN
// comparisons included.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "error_bound.h"
#include "gl_context.h"
#include "gl_util.h"
#include "gl_draw.h"
#include "glsl.h"
#include "lipschitz.h"
#include "prune.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// One op over inputs x, y, z on the interpreter.
template <class T>
T run_op(Op op, T a, T b, T c = 0) {
  Ir ir;
  NodeId x = ir.input(Op::X), y = ir.input(Op::Y), z = ir.input(Op::Z);
  std::vector<NodeId> roots{ir.make(op, x, y, z)};
  Ir small = ir.compact(roots);
  Tape tape = make_tape(small, roots[0]);
  Evaluator<T> ev(tape);
  return ev.eval_one(a, b, c);
}

// The op in float and double, and folded from constants: all three agree.
double op3(Op op, double a, double b, double c = 0) {
  double d = run_op<double>(op, a, b, c);
  float f = run_op<float>(op, static_cast<float>(a), static_cast<float>(b), static_cast<float>(c));
  Ir ir;
  NodeId k = ir.make(op, ir.constant(a), ir.constant(b), ir.constant(c));
  EXPECT_TRUE(ir.is_const(k));
  double folded = ir.const_value(k);
  bool same = (std::isnan(d) && std::isnan(f) && std::isnan(folded)) || (d == f && d == folded);
  EXPECT_TRUE(same) << op_info(op).name << "(" << a << ", " << b << ", " << c << "): double " << d << ", float " << f
                    << ", folded " << folded;
  return d;
}

TEST(ConditionOps, EveryComparisonWithNaNIsFalse) {
  for (Op op : {Op::Less, Op::LessEq, Op::Equal})
    for (auto [a, b] : {std::pair{NAN, 1.0}, {1.0, NAN}, {NAN, NAN}, {NAN, INFINITY}}) EXPECT_EQ(op3(op, a, b), 0);
  EXPECT_EQ(op3(Op::Less, 1, 2), 1);
  EXPECT_EQ(op3(Op::Less, 2, 2), 0);
  EXPECT_EQ(op3(Op::LessEq, 2, 2), 1);
  EXPECT_EQ(op3(Op::Equal, -0.0, 0.0), 1);  // -0 equals 0
  EXPECT_EQ(op3(Op::Equal, INFINITY, INFINITY), 1);
  EXPECT_EQ(op3(Op::Less, -INFINITY, -1e30), 1);
}

TEST(ConditionOps, SelectPicksAWhereTheConditionIsNotZero) {
  EXPECT_EQ(op3(Op::Select, 1, 2, 3), 2);
  EXPECT_EQ(op3(Op::Select, 0, 2, 3), 3);
  EXPECT_EQ(op3(Op::Select, -0.0, 2, 3), 3);  // -0 is 0
  EXPECT_EQ(op3(Op::Select, NAN, 2, 3), 2);   // NaN != 0
  EXPECT_EQ(op3(Op::Select, -5, 2, 3), 2);
  EXPECT_TRUE(std::isnan(op3(Op::Select, 1, NAN, 3)));  // the picked side's NaN is kept
  EXPECT_EQ(op3(Op::Select, 0, NAN, 3), 3);             // the other side's is not
  // a known condition or equal sides leave no select in the IR
  Ir ir;
  NodeId x = ir.input(Op::X), y = ir.input(Op::Y);
  EXPECT_EQ(ir.make(Op::Select, ir.constant(1), x, y), x);
  EXPECT_EQ(ir.make(Op::Select, ir.constant(0), x, y), y);
  EXPECT_EQ(ir.make(Op::Select, ir.make(Op::Less, x, y), y, y), y);
}

TEST(ConditionOps, RangesOfComparisonsAndSelect) {
  const Interval lo{0, 1, false}, hi{2, 3, false}, maybe_nan{0, 1, true};
  EXPECT_EQ(iv::less(lo, hi), (Interval{1, 1, false}));
  EXPECT_EQ(iv::less(hi, lo), (Interval{0, 0, false}));
  EXPECT_EQ(iv::less(maybe_nan, hi), (Interval{0, 1, false}));  // a NaN would make it 0
  EXPECT_EQ(iv::less(hi, maybe_nan), (Interval{0, 0, false}));  // 0 either way
  EXPECT_EQ(iv::less_eq(Interval{1, 2, false}, Interval{2, 3, false}), (Interval{1, 1, false}));
  EXPECT_EQ(iv::less(Interval{1, 2, false}, Interval{2, 3, false}), (Interval{0, 1, false}));
  EXPECT_EQ(iv::equal(Interval{2, 2, false}, Interval{2, 2, false}), (Interval{1, 1, false}));
  EXPECT_EQ(iv::equal(lo, hi), (Interval{0, 0, false}));
  EXPECT_EQ(iv::equal(Interval::point(NAN), Interval::point(NAN)), (Interval{0, 1, false}));
  const Interval a{-1, 1, false}, b{5, 6, true};
  EXPECT_EQ(iv::select(Interval{1, 1, false}, a, b), a);
  EXPECT_EQ(iv::select(Interval{0.5, 1, true}, a, b), a);  // a NaN condition picks a too
  EXPECT_EQ(iv::select(Interval{0, 0, false}, a, b), b);
  EXPECT_EQ(iv::select(Interval{0, 1, false}, a, b), (Interval{-1, 6, true}));
  EXPECT_EQ(iv::select(Interval::point(NAN), a, b), (Interval{-1, 6, true}));
}

// select(x < 0, 3 x, y): slope 1 where the box has x > 0, 3 where x < 0, the
// larger where the box holds both.
TEST(ConditionOps, LipschitzOfSelectIsThePickedSides) {
  Ir ir;
  NodeId x = ir.input(Op::X), y = ir.input(Op::Y);
  NodeId s = ir.make(Op::Select, ir.make(Op::Less, x, ir.constant(0)), ir.make(Op::Mul, ir.constant(3), x), y);
  auto bound = [&](Interval bx) { return lipschitz(ir, Box{.x = bx, .y = {-1, 1}, .z = {-1, 1}}).bound(s); };
  EXPECT_DOUBLE_EQ(bound({1, 2}), 1);
  EXPECT_DOUBLE_EQ(bound({-2, -1}), 3);
  EXPECT_DOUBLE_EQ(bound({-1, 1}), 3);
  NodeId less = ir.make(Op::Less, x, y);
  EXPECT_EQ(lipschitz(ir, Box::cube(1)).bound(less), 0);  // a comparison is flat between its jumps
}

size_t count_op(const Tape& t, Op op) {
  size_t n = 0;
  for (const Instr& in : t.code) n += in.op == op;
  return n;
}

// Over a box on one side of the condition, the select and the side it does
// not pick go, and the pruned tape gives the full tape's bits there.
TEST(ConditionOps, PruneDropsTheSideTheConditionDoesNotPick) {
  Compilation c = compile_ok("scene = if p.x > 0 then sphere(1) else torus(1, 0.25)\n");
  ASSERT_TRUE(c.scene);
  Tape full = make_tape(c.scene->ir, c.scene->distance());
  ASSERT_EQ(count_op(full, Op::Select), 1u);
  Box right{.x = {1, 2}, .y = {-1, 1}, .z = {-1, 1}}, left{.x = {-2, -1}, .y = {-1, 1}, .z = {-1, 1}};
  Tape r = prune_tape(full, right, {}), l = prune_tape(full, left, {});
  EXPECT_EQ(count_op(r, Op::Select), 0u);
  EXPECT_EQ(count_op(l, Op::Select), 0u);
  EXPECT_LT(r.code.size(), full.code.size());
  EXPECT_LT(l.code.size(), full.code.size());
  EXPECT_EQ(prune_tape(full, Box::cube(1), {}).code.size(), full.code.size());  // both sides live
  Evaluator<float> ef(full), er(r), el(l);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1), v(1, 2);
  for (int i = 0; i < 500; ++i) {
    float x = v(rng), y = u(rng), z = u(rng);
    EXPECT_EQ(ef.eval_one(x, y, z), er.eval_one(x, y, z));
    EXPECT_EQ(ef.eval_one(-x, y, z), el.eval_one(-x, y, z));
  }
}

// Near the edge of a comparison the float and double interpreters may pick
// different sides: the error bound says so (the gap between the sides),
// and holds at every point.
TEST(ConditionOps, ErrorBoundCoversASideThatFloatPicksOtherwise) {
  Compilation c = compile_ok("scene = select(p.x * 3 < 0.3, 1, 5) + p.y\n");
  ASSERT_TRUE(c.scene);
  std::vector<std::array<double, 3>> pts;
  for (int i = -50; i <= 50; ++i) pts.push_back({0.1 + i * 1e-9, 0.5, 0});
  BoundCheck b = check_float_bound(*c.scene, pts);
  EXPECT_TRUE(b.violation.empty()) << b.violation;
  ErrorBound at_edge = float_error_bound(c.scene->ir, c.scene->distance(), {}, 0.1, 0.5, 0, 0);
  EXPECT_GE(at_edge.error, 4.0);
  ErrorBound away = float_error_bound(c.scene->ir, c.scene->distance(), {}, 0.5, 0.5, 0, 0);
  EXPECT_LT(away.error, 1e-6);
}

// ---- the condition type: errors with their help lines ----

// The one diagnostic of text, with its help line.
std::pair<std::string, std::string> only_error(const std::string& text) {
  Compilation c = compile("test.sdf", text);
  EXPECT_EQ(c.diags.all().size(), 1u) << render_all(*c.source, c.diags, false);
  if (c.diags.all().empty()) return {};
  const Diagnostic& d = c.diags.all()[0];
  return {diag_info(d.id).code, d.help};
}

TEST(ConditionTypes, ConditionsAreNotNumbers) {
  EXPECT_EQ(only_error("let b = p.x > 0\nscene = sphere(1) + b * 2\n"),
            (std::pair<std::string, std::string>{"E0421", "to scale by it, write select(b, 2, 0)"}));
  EXPECT_EQ(only_error("scene = sphere(1) + (p.x > 0)\n"),
            (std::pair<std::string, std::string>{"E0421", "to count it as 1 or 0, write select(p.x > 0, 1, 0)"}));
  EXPECT_EQ(only_error("scene = sphere(p.y < 1)\n").first, "E0421");
  EXPECT_EQ(only_error("scene = p.y < 1\n").first, "E0421");
  Compilation c = compile("test.sdf", "param k = (1 < 2) in [0, 1]\nscene = sphere(1)\n");
  ASSERT_FALSE(c.diags.all().empty());
  EXPECT_EQ(std::string(diag_info(c.diags.all()[0].id).code), "E0421");
}

TEST(ConditionTypes, NumbersAreNotConditions) {
  EXPECT_EQ(only_error("let x = p.x\nscene = if x then sphere(1) else sphere(2)\n"),
            (std::pair<std::string, std::string>{"E0420", "compare it, e.g. x > 0"}));
  EXPECT_EQ(only_error("scene = select(p, sphere(1), sphere(2))\n"),
            (std::pair<std::string, std::string>{"E0420", "compare a component, e.g. p.x > 0"}));
  EXPECT_EQ(only_error("scene = select(not 1, sphere(1), sphere(2))\n").first, "E0420");
  EXPECT_EQ(only_error("scene = select(p.x > 0 or 1, sphere(1), sphere(2))\n").first, "E0420");
}

TEST(ConditionTypes, VectorsCompareByComponents) {
  auto [id, help] = only_error("scene = select(p < vec3(1), sphere(1), sphere(2))\n");
  EXPECT_EQ(id, "E0422");
  EXPECT_NE(help.find("compare components, e.g. p.x < 0"), std::string::npos) << help;
}

TEST(ConditionTypes, BranchesHaveOneTypeWithNoBroadcast) {
  EXPECT_EQ(only_error("scene = length(if p.x > 0 then p else 1)\n").first, "E0423");
  EXPECT_EQ(only_error("scene = length(select(p.x > 0, 1, p))\n").first, "E0423");
  // both branches are checked, the one not taken at a point too
  EXPECT_EQ(only_error("scene = if 1 > 0 then sphere(1) else sphere(p)\n").first, "E0405");
}

TEST(ConditionSyntax, ChainedComparisonsSayWhatToWrite) {
  EXPECT_EQ(only_error("scene = select(0 < p.x < 1, sphere(1), sphere(2))\n"),
            (std::pair<std::string, std::string>{"E0210", "to test both, write '0 < p.x and p.x < 1'"}));
  EXPECT_EQ(only_error("scene = if p.x > 0 then sphere(1)\n").first, "E0212");
  EXPECT_EQ(only_error("scene = 1 + if p.x > 0 then sphere(1) else sphere(2)\n").first, "E0211");
}

TEST(ConditionSyntax, TokensAndTheLineBreakBeforeThenOrElse) {
  Source src("t.sdf", "a <= b >= c == d != e < f > g = h\nif x\n then y\n\n else z\n");
  DiagSink sink;
  std::vector<Token> toks = lex(src, sink);
  std::vector<Tok> kinds;
  for (const Token& t : toks) kinds.push_back(t.kind);
  const std::vector<Tok> want = {Tok::Ident, Tok::LessEq, Tok::Ident, Tok::GreaterEq, Tok::Ident, Tok::EqEq,
                                 Tok::Ident, Tok::NotEq,  Tok::Ident, Tok::Less,      Tok::Ident, Tok::Greater,
                                 Tok::Ident, Tok::Assign, Tok::Ident, Tok::Newline,   Tok::KwIf,  Tok::Ident,
                                 Tok::KwThen, Tok::Ident, Tok::KwElse, Tok::Ident,    Tok::Newline, Tok::Eof};
  EXPECT_EQ(kinds, want);
  EXPECT_FALSE(sink.has_errors());
  // a statement after an if on the next line still starts a statement
  Compilation c = compile_ok("let d = if p.y > 0 then sphere(1)\n  else sphere(2)\nscene = d\n");
  ASSERT_TRUE(c.scene);
  EXPECT_EQ(eval_at(*c.scene, 0, 3, 0, true), 2);
  EXPECT_EQ(eval_at(*c.scene, 0, -3, 0, true), 1);
}

// ---- the shader against the float interpreter ----




// Points on a grid through the scenes' edges (x = -1, 0, 1 exactly among
// them) and random ones.
std::vector<float> probe_points() {
  std::vector<float> xyz;
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j) xyz.insert(xyz.end(), {0.25f * static_cast<float>(i), 0.25f * static_cast<float>(j), 0.3f});
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3, 3);
  for (int i = 0; i < 2000; ++i) xyz.insert(xyz.end(), {u(rng), u(rng), u(rng)});
  return xyz;
}

TEST(GpuConditions, ShaderAgreesWithTheInterpreterNaNComparisonsIncluded) {
  if (!context()) GTEST_SKIP() << "no GL context can be made on this machine";
  std::vector<float> xyz = probe_points();
  // the NaN scene needs the shader's sqrt of a negative to be a NaN (GLSL
  // leaves it undefined; llvmpipe and NVIDIA's give NaN): check that first
  Compilation root = compile_ok("scene = sqrt(p.x) + p.y\n");
  ASSERT_TRUE(std::isnan(gpu_distances(*root.scene, {-1, 0, 0})[0]));
  const char* scenes[] = {
      // every comparison of a NaN, each a bit of the distance: only != holds
      "fn bit(c, w) = select(c, w, 0)\nlet r = sqrt(p.x)\n"
      "scene = bit(r < 1, 1) + bit(r <= 1, 2) + bit(r > 1, 4) + bit(r >= 1, 8) + bit(r == r, 16) + bit(r != r, 32)\n",
      // a NaN condition (not 0) picks a
      "scene = select(sqrt(p.x) > -1 or not (sqrt(p.x) <= 2), 1, 2) + select(p.y == 0.5, 10, 0)\n",
      "scene = if p.y > 0 then sphere(1) else box(vec3(0.8))\n",
      "scene = select(p.x > 0 and p.y < 0 or not (p.z > 0.5), sphere(1), torus(1, 0.25))\n",
      "let c = floor(p.x / 2 + 0.5)\n"
      "scene = if mod(c, 2) == 1 then repeat(sphere(0.5), vec3(2, 0, 0)) else repeat(box(vec3(0.4)), vec3(2, 0, 0))\n",
  };
  for (const char* text : scenes) {
    Compilation c = compile_ok(text);
    ASSERT_TRUE(c.scene) << text;
    std::vector<float> gpu = gpu_distances(*c.scene, xyz), cpu = cpu_distances(*c.scene, xyz);
    ASSERT_EQ(gpu.size(), cpu.size()) << text;
    size_t over = 0, nan = 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
      nan += std::isnan(cpu[i]);
      bool same = (std::isnan(gpu[i]) && std::isnan(cpu[i])) || std::fabs(gpu[i] - cpu[i]) <= 4e-6f;
      if (!same && over++ < 3)
        ADD_FAILURE() << text << "at (" << xyz[3 * i] << ", " << xyz[3 * i + 1] << ", " << xyz[3 * i + 2]
                      << "): gpu " << gpu[i] << ", cpu " << cpu[i];
    }
    EXPECT_EQ(over, 0u) << text;
    EXPECT_EQ(nan, 0u) << text;  // the conditions pick finite sides everywhere
  }
}

}  // namespace
}  // namespace sdf::test
