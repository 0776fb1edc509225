// Walks the op table: every op through the interpreter (float and double) and
// the constant folder, on ordinary and awkward inputs, against a reference
// written here, separately from ops.def and ops.h.
#include <gtest/gtest.h>
#include <xmmintrin.h>

#include <bit>
#include <cmath>
#include <functional>
#include <map>

#include "interp.h"
#include "ir.h"
#include "tape.h"

namespace sdf {
namespace {

using Ref = std::function<double(double, double, double)>;

// An independent statement of each op's semantics (see ops.def for why each
// choice is the one GLSL makes or the one pinned).
const std::map<std::string, Ref>& references() {
  static const std::map<std::string, Ref> refs = {
      {"neg", [](double a, double, double) { return -a; }},
      {"abs", [](double a, double, double) { return a < 0 || (a == 0 && std::signbit(a)) ? -a : a; }},
      {"sign", [](double a, double, double) { return std::isnan(a) ? 0.0 : a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0; }},
      {"floor", [](double a, double, double) { return std::floor(a); }},
      {"fract", [](double a, double, double) { return a - std::floor(a); }},
      {"sqrt", [](double a, double, double) { return std::sqrt(a); }},
      {"sin", [](double a, double, double) { return std::sin(a); }},
      {"cos", [](double a, double, double) { return std::cos(a); }},
      {"exp", [](double a, double, double) { return std::exp(a); }},
      {"exp2", [](double a, double, double) { return std::exp2(a); }},
      {"log", [](double a, double, double) { return std::log(a); }},
      {"log2", [](double a, double, double) { return std::log2(a); }},
      {"add", [](double a, double b, double) { return a + b; }},
      {"sub", [](double a, double b, double) { return a - b; }},
      {"mul", [](double a, double b, double) { return a * b; }},
      {"div", [](double a, double b, double) { return a / b; }},
      {"min", [](double a, double b, double) { return std::isnan(a) ? b : std::isnan(b) ? a : (b < a ? b : a); }},
      {"max", [](double a, double b, double) { return std::isnan(a) ? b : std::isnan(b) ? a : (b > a ? b : a); }},
      {"mod", [](double a, double b, double) { return a - b * std::floor(a / b); }},
      {"pow", [](double a, double b, double) { return a < 0 ? NAN : std::pow(a, b); }},
      {"atan2", [](double y, double x, double) { return x == 0 && y == 0 ? 0.0 : std::atan2(y, x); }},
      {"step", [](double e, double x, double) { return x < e ? 0.0 : 1.0; }},
  };
  return refs;
}

const double kInputs[] = {0.0, -0.0, 1.0, -1.0, 0.5, -2.5, 3.0, 100.0, 1e30, -1e30, 1e-40, -1e-300,
                          INFINITY, -INFINITY, NAN, 0.1, 7.25, -0.75};

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// Runs one op on the interpreter with its operands as inputs x, y, z.
template <class T>
T interpret(Op op, T a, T b, T c) {
  Ir ir;
  const Op leaves[3] = {Op::X, Op::Y, Op::Z};
  NodeId args[3] = {0, 0, 0};
  for (int k = 0; k < op_info(op).arity; ++k) args[k] = ir.input(leaves[k]);
  NodeId root = ir.make(op, args[0], args[1], args[2]);
  std::vector<NodeId> roots{root};
  Ir small = ir.compact(roots);
  Tape tape = make_tape(small, roots[0]);
  Evaluator<T> ev(tape);
  return ev.eval_one(a, b, c);
}

double fold(Op op, double a, double b, double c) {
  Ir ir;
  NodeId root = ir.make(op, ir.constant(a), ir.constant(b), ir.constant(c));
  EXPECT_TRUE(ir.is_const(root)) << op_info(op).name;
  return ir.const_value(root);
}

// Float reference: operands and result flushed to zero when denormal, as the
// float interpreter and llvmpipe do, computed in float.
float flush(float v) { return std::fpclassify(v) == FP_SUBNORMAL ? std::copysign(0.0f, v) : v; }

std::vector<std::array<double, 3>> operand_sets(int arity) {
  std::vector<std::array<double, 3>> sets;
  for (double a : kInputs) {
    if (arity == 1) {
      sets.push_back({a, 0, 0});
      continue;
    }
    for (double b : kInputs) sets.push_back({a, b, 0});
  }
  return sets;
}

TEST(OpsConformance, EveryOpHasAReferenceAndAGlslSpelling) {
  for (int i = 0; i < kOpCount; ++i) {
    const OpInfo& info = kOpInfo[i];
    if (info.leaf) continue;
    std::string name = info.name;
    if (name != "noise") {
      EXPECT_TRUE(references().count(name)) << "no reference for op " << name;
    }
    ASSERT_NE(info.glsl, nullptr) << name;
    std::string glsl = info.glsl;
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(glsl.find("$" + std::to_string(k)) != std::string::npos, k < info.arity) << name << ": " << glsl;
  }
}

TEST(OpsConformance, InterpreterAndFolderMatchTheReference) {
  for (int i = 0; i < kOpCount; ++i) {
    const OpInfo& info = kOpInfo[i];
    if (info.leaf || std::string(info.name) == "noise") continue;
    auto op = static_cast<Op>(i);
    const Ref& ref = references().at(info.name);
    for (auto [a, b, c] : operand_sets(info.arity)) {
      double want = ref(a, b, c);
      double got = interpret<double>(op, a, b, c);
      EXPECT_TRUE(same(got, want)) << info.name << "(" << a << ", " << b << ") double: " << got << " want " << want;
      double folded = fold(op, a, b, c);
      EXPECT_TRUE(same(folded, want)) << info.name << "(" << a << ", " << b << ") folded: " << folded;
      auto fa = static_cast<float>(a), fb = static_cast<float>(b), fc = static_cast<float>(c);
      unsigned saved = _mm_getcsr();
      _mm_setcsr(saved | 0x8040u);
      auto fwant = flush(static_cast<float>(ref(flush(fa), flush(fb), flush(fc))));
      _mm_setcsr(saved);
      // the float reference goes through double, so allow the one rounding
      // of a transcendental that double-then-float can differ by
      float fgot = interpret<float>(op, fa, fb, fc);
      bool exact = info.arity == 2 || std::string(info.name) == "neg" || std::string(info.name) == "abs" ||
                   std::string(info.name) == "floor" || std::string(info.name) == "fract" ||
                   std::string(info.name) == "sign" || std::string(info.name) == "sqrt";
      if (std::string(info.name) == "pow" || std::string(info.name) == "atan2") exact = false;
      if (exact || std::isnan(fwant) || std::isinf(fwant))
        EXPECT_TRUE(same(fgot, fwant)) << info.name << "(" << fa << ", " << fb << ") float: " << fgot << " want " << fwant;
      else
        EXPECT_LE(std::fabs(fgot - fwant), 2 * std::fabs(std::nextafter(fwant, INFINITY) - fwant))
            << info.name << "(" << fa << ", " << fb << ") float: " << fgot << " want " << fwant;
    }
  }
}

// noise: corner values are the same bits in float and double; the result
// stays in [-1, 1]; it is continuous across cell faces; -0 hashes as +0.
TEST(OpsConformance, NoiseIsBoundedContinuousAndHashedExactly) {
  for (double x = -3.1; x < 3.2; x += 0.37)
    for (double y = -2.3; y < 2.4; y += 0.41) {
      double d = interpret<double>(Op::Noise, x, y, 0.3);
      float f = interpret<float>(Op::Noise, static_cast<float>(x), static_cast<float>(y), 0.3f);
      EXPECT_GE(d, -1.0);
      EXPECT_LE(d, 1.0);
      EXPECT_NEAR(f, d, 1e-6);
      EXPECT_EQ(fold(Op::Noise, x, y, 0.3), d);
    }
  for (double x : {-2.0, -1.0, 0.0, 1.0, 5.0}) {
    double at = interpret<double>(Op::Noise, x, 0.5, 0.5);
    EXPECT_NEAR(interpret<double>(Op::Noise, x - 1e-9, 0.5, 0.5), at, 1e-6);
    EXPECT_EQ(static_cast<double>(interpret<float>(Op::Noise, static_cast<float>(x), 0.5f, 0.5f)), at);
  }
  EXPECT_EQ(interpret<double>(Op::Noise, -0.0, 0.25, 0.25), interpret<double>(Op::Noise, 0.0, 0.25, 0.25));
  for (double v : {double(NAN), double(INFINITY), 1e30}) {
    EXPECT_FALSE(std::isinf(interpret<double>(Op::Noise, v, 0, 0)));
  }
}

TEST(OpsConformance, FloatInterpreterFlushesDenormals) {
  EXPECT_EQ(interpret<float>(Op::Mul, 1e-20f, 1e-20f, 0.0f), 0.0f);
  EXPECT_EQ(interpret<float>(Op::Add, 1e-40f, 0.0f, 0.0f), 0.0f);
  EXPECT_GT(interpret<double>(Op::Mul, 1e-160, 1e-160, 0.0), 0.0);
}

}  // namespace
}  // namespace sdf
