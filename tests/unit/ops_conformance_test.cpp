// Walks the op table: every op through the interpreter (float and double) and
// the constant folder, on ordinary and awkward inputs, against a reference
// written here, separately from ops.def and ops.h.
#include <gtest/gtest.h>
#include <xmmintrin.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <set>

#include "interp.h"
#include "ir.h"
#include "tape.h"

namespace sdf {
namespace {

// pow at its edges, as ops.def pins them (what the shader's sdf_pow spells
// out): NaN for x < 0 before anything else; 1 for y = 0 and for x = 1, even
// with a NaN; then a NaN is NaN; at x = +-0, +inf for y < 0 and +0 for y > 0,
// negated for -0 when y is an odd integer. Zeros by their bits: a denormal
// under DAZ goes to libm's pow, as in the float interpreter.
template <class T>
bool zero_bits(T v) {
  using U = std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>;
  return (std::bit_cast<U>(v) << 1) == 0;
}
template <class T>
T pow_edges(T a, T b) {
  if (a < 0) return T(NAN);
  if (zero_bits(b) || a == 1) return T(1);
  if (std::isnan(a) || std::isnan(b)) return T(NAN);
  if (zero_bits(a)) {
    T r = b < 0 ? T(INFINITY) : T(0);
    return std::signbit(a) && std::fmod(std::fabs(b), T(2)) == 1 ? -r : r;
  }
  return std::pow(a, b);
}

// The word hash and corner read of a float: -0 and denormals as 0, every NaN as one NaN.
template <class T>
uint32_t float_word(T v) {
  auto f = static_cast<float>(v);
  if (std::fpclassify(f) == FP_ZERO || std::fpclassify(f) == FP_SUBNORMAL) return 0u;
  return std::isnan(f) ? 0x7fc00000u : std::bit_cast<uint32_t>(f);
}
// lowbias32.
uint32_t lowbias(uint32_t h) {
  for (auto [shift, mul] : {std::pair{16u, 0x7feb352du}, std::pair{15u, 0x846ca68bu}}) {
    h ^= h >> shift;
    h *= mul;
  }
  return h ^ (h >> 16);
}

// An independent statement of each op's semantics (see ops.def for why each
// choice is the one GLSL makes or the one pinned), computed in T.
template <class T>
T reference(const std::string& op, T a, T b, T c = 0) {
  if (op == "neg") return -a;
  if (op == "abs") return std::signbit(a) ? -a : a;
  if (op == "sign") return std::isnan(a) ? T(0) : a > 0 ? T(1) : a < 0 ? T(-1) : T(0);
  if (op == "floor") return std::floor(a);
  if (op == "fract") return a - std::floor(a);
  if (op == "sqrt") return std::sqrt(a);
  if (op == "sin") return std::sin(a);
  if (op == "cos") return std::cos(a);
  if (op == "exp") return std::exp(a);
  if (op == "exp2") return std::exp2(a);
  if (op == "log") return std::log(a);
  if (op == "log2") return std::log2(a);
  if (op == "add") return a + b;
  if (op == "sub") return a - b;
  if (op == "mul") return a * b;
  if (op == "div") return a / b;
  if (op == "min") return std::isnan(a) ? b : std::isnan(b) ? a : (b < a ? b : a);
  if (op == "max") return std::isnan(a) ? b : std::isnan(b) ? a : (b > a ? b : a);
  if (op == "mod") return a - b * std::floor(a / b);
  if (op == "pow") return pow_edges(a, b);
  if (op == "atan2") return std::isnan(a) || std::isnan(b) ? T(NAN) : a == 0 && b == 0 ? T(0) : std::atan2(a, b);
  if (op == "step") return b < a ? T(0) : T(1);
  if (op == "less") return !std::isnan(a) && !std::isnan(b) && a < b ? T(1) : T(0);
  if (op == "lesseq") return !std::isnan(a) && !std::isnan(b) && !(b < a) ? T(1) : T(0);
  if (op == "equal") return !std::isnan(a) && !std::isnan(b) && !(a < b) && !(b < a) ? T(1) : T(0);
  if (op == "select") return std::isnan(a) || a < 0 || a > 0 ? b : c;
  if (op == "repeat" || op == "repeat_cell") {  // the whole number nearest a / b, a tie up; none below FLT_MIN
    T x = a / b, n = std::fabs(b) < FLT_MIN ? T(0) : std::round(x);
    if (x - n == T(0.5)) n = n + 1;  // std::round takes a negative tie down
    return op == "repeat_cell" ? n : n == 0 ? a : a - b * n;
  }
  if (op == "hash") {  // lowbias32 folding in the three float words, -0 and denormals as 0, NaN as one NaN
    uint32_t h = lowbias(lowbias(lowbias(float_word(a) ^ 0x9e3779b9u) ^ float_word(b)) ^ float_word(c));
    return static_cast<T>(static_cast<double>(h >> 8) / 16777216.0);
  }
  if (op == "corner") {  // noise's corner: one lowbias32 of the three words times their primes, in [-1, 1)
    uint32_t h = lowbias((float_word(a) * 0x8da6b343u) ^ (float_word(b) * 0xd8163841u) ^ (float_word(c) * 0xcb1ab31fu));
    return static_cast<T>(static_cast<double>(h >> 8) / 8388608.0 - 1.0);
  }
  if (op == "length") {  // hypot, but NaN when an operand is (C's hypot lets an infinity win)
    if (std::isnan(a) || std::isnan(b) || std::isnan(c)) return T(NAN);
    if (std::isinf(a) || std::isinf(b) || std::isinf(c)) return T(INFINITY);
    return static_cast<T>(std::hypot(std::hypot(double(a), double(b)), double(c)));
  }
  ADD_FAILURE() << "no reference for op " << op;
  return T(NAN);
}
const std::set<std::string> kReferenced = {"neg", "abs", "sign", "floor", "fract", "sqrt", "sin", "cos",
                                           "exp", "exp2", "log", "log2", "add", "sub", "mul", "div",
                                           "min", "max", "mod", "pow", "atan2", "step", "repeat", "length",
                                           "less", "lesseq", "equal", "select", "hash", "corner", "repeat_cell"};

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
    for (double b : kInputs) {
      if (arity == 2) {
        sets.push_back({a, b, 0});
        continue;
      }
      for (double c : kInputs) sets.push_back({a, b, c});
    }
  }
  return sets;
}

// The length op is the plain formula where it is safe and hypot's scaling
// elsewhere: within 2 ULP of the exact length (rounded to T), NaN and
// infinities as hypot gives them.
template <class T>
bool length_matches(T got, T want) {
  if (std::isnan(want) || std::isinf(want)) return same(got, want);
  T ulp = std::nextafter(std::fabs(want), T(INFINITY)) - std::fabs(want);
  return std::fabs(got - want) <= 2 * ulp + (std::is_same_v<T, float> ? T(FLT_MIN) : T(0));
}

TEST(OpsConformance, EveryOpHasAReferenceAndAGlslSpelling) {
  for (int i = 0; i < kOpCount; ++i) {
    const OpInfo& info = kOpInfo[i];
    if (info.leaf) continue;
    std::string name = info.name;
    if (name != "noise") {
      EXPECT_TRUE(kReferenced.count(name)) << "no reference for op " << name;
    }
    ASSERT_NE(info.glsl, nullptr) << name;
    std::string glsl = info.glsl;
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(glsl.find("$" + std::to_string(k)) != std::string::npos, k < info.arity) << name << ": " << glsl;
  }
}

// Denormals: GLSL lets an implementation flush them, and the float
// interpreter runs with FTZ/DAZ, which flushes arithmetic but not sign and
// bit operations (abs, neg, min) nor libm's special paths. So for float, a
// result is right when it matches the reference on the raw operands or on the
// flushed ones, with the result flushed or not.
bool float_matches(Op op_id, float got, float a, float b, float c3) {
  std::string op = op_info(op_id).name;
  unsigned saved = _mm_getcsr();
  std::vector<float> candidates;
  for (bool ftz : {false, true}) {
    _mm_setcsr(ftz ? (saved | 0x8040u) : (saved & ~0x8040u));
    candidates.push_back(reference<float>(op, a, b, c3));
    candidates.push_back(reference<float>(op, flush(a), flush(b), flush(c3)));
  }
  _mm_setcsr(saved);
  for (float c : candidates)
    if (same(got, c) || same(got, flush(c)) || (op == "length" && length_matches(got, c))) return true;
  // libm transcendentals may differ by one rounding from float-in-float
  bool libm = op_info(op_id).accuracy == Accuracy::Libm;
  float c = candidates[0];
  return libm && std::isfinite(c) && std::fabs(got - c) <= std::fabs(std::nextafter(c, INFINITY) - c);
}

TEST(OpsConformance, InterpreterAndFolderMatchTheReference) {
  for (int i = 0; i < kOpCount; ++i) {
    const OpInfo& info = kOpInfo[i];
    std::string name = info.name;
    if (info.leaf || name == "noise") continue;
    auto op = static_cast<Op>(i);
    bool length = name == "length";
    for (auto [a, b, c] : operand_sets(info.arity)) {
      double want = reference<double>(name, a, b, c);
      double got = interpret<double>(op, a, b, c);
      EXPECT_TRUE(length ? length_matches(got, want) : same(got, want))
          << name << "(" << a << ", " << b << ", " << c << ") double: " << got << " want " << want;
      double folded = fold(op, a, b, c);
      EXPECT_TRUE(same(folded, got)) << name << "(" << a << ", " << b << ") folded: " << folded;
      auto fa = static_cast<float>(a), fb = static_cast<float>(b), fc = static_cast<float>(c);
      float fgot = interpret<float>(op, fa, fb, fc);
      EXPECT_TRUE(float_matches(op, fgot, fa, fb, fc))
          << name << "(" << fa << ", " << fb << ") float: " << fgot << " want " << reference<float>(name, fa, fb);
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
    // at a lattice corner the value is the hashed corner value: same bits in float
    double corner = interpret<double>(Op::Noise, x, 1, 2);
    EXPECT_EQ(static_cast<double>(interpret<float>(Op::Noise, static_cast<float>(x), 1.0f, 2.0f)), corner);
  }
  EXPECT_EQ(interpret<double>(Op::Noise, -0.0, 0.25, 0.25), interpret<double>(Op::Noise, 0.0, 0.25, 0.25));
  for (double v : {double(NAN), double(INFINITY), 1e30}) {
    EXPECT_FALSE(std::isinf(interpret<double>(Op::Noise, v, 0, 0)));
  }
}

// corner: at a lattice point noise is its corner value, the same bits in
// float and double and folded, far out too (while the point is a float).
TEST(OpsConformance, CornerIsNoiseAtItsLatticePoint) {
  for (double x : {-3.0, 0.0, 1.0, 1024.0, 4000001.0, 16777215.0, -16777216.0})
    for (double y : {-1.0, 2.0})
      for (double z : {0.0, 7.0}) {
        double n = interpret<double>(Op::Noise, x, y, z), c = interpret<double>(Op::Corner, x, y, z);
        EXPECT_EQ(c, n) << x << " " << y << " " << z;
        EXPECT_EQ(static_cast<double>(interpret<float>(Op::Corner, float(x), float(y), float(z))), c);
        EXPECT_EQ(fold(Op::Corner, x, y, z), c);
      }
  EXPECT_EQ(interpret<double>(Op::Corner, -0.0, 1e-40, 3), interpret<double>(Op::Corner, 0, 0, 3));
}

// repeat keeps p's own copy where floor(p / c + 0.5) would round the tie
// p / c + 0.5 to even (odd p / c in [2^23, 2^24), and p / c = 0.5 - 2^-25),
// and repeat_cell is that copy's index: the same in float, double and the
// folder (issue 25, N4).
TEST(OpsConformance, RepeatKeepsItsCopyWhereTheTieWouldRound) {
  for (double x : {10000001.0, 10000003.0, -10000001.0, 16777215.0, 8388609.0, 0.5 - 0x1p-25}) {
    double n = x == 0.5 - 0x1p-25 ? 0 : x, q = x - n;
    EXPECT_EQ(interpret<float>(Op::Repeat, float(x), 1.0f, 0.0f), q) << x;
    EXPECT_EQ(interpret<double>(Op::Repeat, x, 1.0, 0.0), q) << x;
    EXPECT_EQ(fold(Op::Repeat, x, 1, 0), q) << x;
    EXPECT_EQ(interpret<float>(Op::RepeatCell, float(x), 1.0f, 0.0f), n) << x;
    EXPECT_EQ(interpret<double>(Op::RepeatCell, x, 1.0, 0.0), n) << x;
    EXPECT_EQ(fold(Op::RepeatCell, x, 1, 0), n) << x;
  }
  // a tie goes up, whatever the period's sign; the copy stays within half a period
  EXPECT_EQ(interpret<float>(Op::RepeatCell, 0.5f, 1.0f, 0.0f), 1.0f);
  EXPECT_EQ(interpret<float>(Op::RepeatCell, -0.5f, 1.0f, 0.0f), 0.0f);
  EXPECT_EQ(interpret<float>(Op::RepeatCell, 2.5f, -1.0f, 0.0f), -2.0f);
  EXPECT_EQ(interpret<float>(Op::Repeat, 2.5f, -1.0f, 0.0f), 0.5f);
}

// A period below the smallest normal float is no repetition in float and in
// double alike (issue 25, N7): p itself, in cell 0.
TEST(OpsConformance, ADenormalPeriodIsNoRepetition) {
  for (double c : {1e-45, -1e-45, 1e-39, 0.0}) {
    EXPECT_EQ(interpret<double>(Op::Repeat, 0.3, c, 0.0), 0.3) << c;
    EXPECT_EQ(interpret<float>(Op::Repeat, 0.3f, float(c), 0.0f), 0.3f) << c;
    EXPECT_EQ(interpret<double>(Op::RepeatCell, 0.3, c, 0.0), 0.0) << c;
    EXPECT_EQ(interpret<float>(Op::RepeatCell, 0.3f, float(c), 0.0f), 0.0f) << c;
    EXPECT_EQ(fold(Op::Repeat, 0.3, c, 0), 0.3) << c;
  }
  EXPECT_NE(interpret<double>(Op::Repeat, 0.3, 1e-37, 0.0), 0.3);  // a normal float period repeats
}

// The libm ops take a denormal operand as the zero of its sign in float, as
// the arithmetic around them and llvmpipe do: pow(0, -1e-40) is pow(0, -0).
TEST(OpsConformance, LibmOpsTakeAFloatDenormalAsZero) {
  EXPECT_EQ(interpret<float>(Op::Pow, 0.0f, -1e-40f, 0.0f), 1.0f);
  EXPECT_EQ(interpret<float>(Op::Pow, 1e-40f, 0.5f, 0.0f), 0.0f);
  EXPECT_EQ(interpret<float>(Op::Pow, 1e-40f, 1e-40f, 0.0f), 1.0f);
  EXPECT_EQ(interpret<float>(Op::Log, 1e-40f, 0.0f, 0.0f), -INFINITY);
  EXPECT_EQ(interpret<float>(Op::Log2, -1e-40f, 0.0f, 0.0f), -INFINITY);
  EXPECT_EQ(interpret<float>(Op::Atan2, 1e-40f, 1e-40f, 0.0f), 0.0f);
  EXPECT_EQ(interpret<double>(Op::Log2, 0x1p-140, 0.0, 0.0), -140.0);  // double keeps them
}

TEST(OpsConformance, FloatInterpreterFlushesDenormals) {
  EXPECT_EQ(interpret<float>(Op::Mul, 1e-20f, 1e-20f, 0.0f), 0.0f);
  EXPECT_EQ(interpret<float>(Op::Add, 1e-40f, 0.0f, 0.0f), 0.0f);
  EXPECT_GT(interpret<double>(Op::Mul, 1e-160, 1e-160, 0.0), 0.0);
}

}  // namespace
}  // namespace sdf
