#include "error_bound.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "hoist.h"
#include "interp.h"
#include "tape.h"

namespace sdf {
namespace {

constexpr double kInf = INFINITY;

// One float ULP at |v| (the spacing of floats there), for the rounding terms.
double ulpf(double v) {
  auto f = static_cast<float>(std::fabs(v));
  if (!std::isfinite(f)) return kInf;
  return static_cast<double>(std::nextafter(f, INFINITY) - f);
}
double round_half(double r) { return 0.5 * ulpf(r) + FLT_MIN; }  // + - * / sqrt: correctly rounded, then maybe flushed
double round_libm(double r) { return ulpf(r) + FLT_MIN; }        // glibc's float libm: within 1 ULP
double input_error(double v) { return std::fabs(v - static_cast<double>(static_cast<float>(v))) + FLT_MIN; }

double jump_floor(double a, double ea) { return std::floor(a + ea) - std::floor(a - ea); }

// The error an op's operands bring through it, before its own rounding.
double mul_prop(double a, double ea, double b, double eb) { return std::fabs(a) * eb + std::fabs(b) * ea + ea * eb; }
double div_prop(double a, double ea, double b, double eb) {
  if (std::fabs(b) <= eb) return kInf;
  return (std::fabs(a) * eb + std::fabs(b) * ea) / (std::fabs(b) * (std::fabs(b) - eb));
}
double log2_prop(double a, double ea) { return a - ea <= 0 ? kInf : -std::log2(1 - ea / a); }
double exp2_prop(double a, double ea) { return std::exp2(a) * (std::exp2(ea) - 1); }

// The rounding of the op's own result, from the accuracy column of ops.def
// (Composite ops round inside their rule instead).
double own_rounding(Op op, double r) {
  switch (op_info(op).accuracy) {
    case Accuracy::Exact: return 0;
    case Accuracy::Rounded: return round_half(r);
    case Accuracy::Libm: return round_libm(r);
    case Accuracy::Composite: return 0;
  }
  return kInf;
}

// x - y * n with n = floor(x / y + shift) (mod: shift 0; repeat: 1/2), step by step.
double nearest_copy_error(double a, double ea, double b, double eb, double shift, double r) {
  double q = a / b, eq = div_prop(a, ea, b, eb) + round_half(q);
  double qs = q + shift, eqs = eq + (shift != 0 ? round_half(qs) : 0);
  double f = std::floor(qs), ef = jump_floor(qs, eqs);
  double m = b * f, em = mul_prop(b, eb, f, ef) + round_half(m);
  return ea + em + round_half(r);
}

// select(c, a, b): the picked side's error, or, where the float condition
// may fall on the other side of 0, the gap between the sides as well.
double select_error(const ErrorBound& cond, const ErrorBound& a, const ErrorBound& b) {
  bool picks_a = cond.value != 0;
  bool may_flip = cond.error > 0 && (!picks_a || std::fabs(cond.value) <= cond.error);
  if (!may_flip) return picks_a ? a.error : b.error;
  return std::max(a.error, b.error) + std::fabs(a.value - b.value);
}

// The error of node n's value r from its operands' bounds, its own rounding
// aside (own_rounding adds it).
double propagated(const Node& n, const ErrorBound& A, const ErrorBound& B, const ErrorBound& C, double r) {
  double a = A.value, b = B.value, ea = A.error, eb = B.error;
  switch (n.op) {
    case Op::Const: case Op::X: case Op::Y: case Op::Z: case Op::Time: case Op::Param:
      return input_error(r);
    case Op::Neg: case Op::Abs: return ea;
    case Op::Sign: return std::fabs(a) <= ea ? 2.0 : 0.0;
    case Op::Floor: return jump_floor(a, ea);
    case Op::Fract: return ea + jump_floor(a, ea);
    case Op::Sqrt: {
      double e = std::sqrt(ea);
      return a > 0 ? std::min(e, ea / std::sqrt(a)) : e;
    }
    case Op::Sin: case Op::Cos: return std::isinf(ea) ? kInf : std::min(ea, 2.0);  // float's operand may be inf: sin NaN
    case Op::Exp: return std::exp(a) * std::expm1(ea);
    case Op::Exp2: return exp2_prop(a, ea);
    case Op::Log: return a - ea <= 0 ? kInf : -std::log1p(-ea / a);
    case Op::Log2: return log2_prop(a, ea);
    case Op::Add: case Op::Sub: return ea + eb;
    case Op::Mul: return mul_prop(a, ea, b, eb);
    case Op::Div: return div_prop(a, ea, b, eb);
    case Op::Min: case Op::Max: return std::max(ea, eb);
    case Op::Mod: return nearest_copy_error(a, ea, b, eb, 0, r);
    case Op::Repeat:  // p itself with no repetition (and in the origin's copy, which the steps allow for)
      return std::fabs(b) < FLT_MIN && eb == 0 ? ea : nearest_copy_error(a, ea, b, eb, 0.5, r);
    case Op::RepeatCell: {  // the whole number next to a / b: exact unless a / b may cross a half
      if (std::fabs(b) < FLT_MIN && eb == 0) return 0;
      double q = a / b, eq = div_prop(a, ea, b, eb) + round_half(q);
      return jump_floor(q + 0.5, eq);
    }
    case Op::Pow: {  // exp2(b * log2(a)), then powf's own rounding (the column's)
      if (a - ea <= 0) return kInf;
      double l = std::log2(a), el = log2_prop(a, ea) + round_libm(l);
      double m = b * l, em = mul_prop(b, eb, l, el) + round_half(m);
      return exp2_prop(m, em) + round_libm(r);
    }
    case Op::Atan2: {  // atan2(y = a, x = b): Lipschitz 1/radius, and a 2 pi cut along x < 0
      double radius = std::hypot(a, b), e = ea + eb;
      if (std::isinf(e)) return kInf;  // float's operand may be NaN, and so the result
      if (radius <= e || (b < 0 && std::fabs(a) <= ea)) return 2 * M_PI;
      return e / (radius - e);
    }
    case Op::Step: return std::fabs(b - a) <= ea + eb ? 1.0 : 0.0;
    case Op::Less: case Op::LessEq: case Op::Equal: return ea + eb > 0 && std::fabs(b - a) <= ea + eb ? 1.0 : 0.0;
    case Op::Select: return select_error(A, B, C);
    case Op::Noise: {
      // |d noise / d axis| <= 1.5 (the fade's slope) * 2 (corner spread) = 3;
      // past 2^23 the float lattice is not the double one: anything in [-1, 1].
      double big = 8388608.0;
      if (std::isinf(ea + eb + C.error)) return kInf;  // float's operand may be inf or NaN: noise NaN
      if (std::fabs(a) > big || std::fabs(b) > big || std::fabs(C.value) > big) return 2.0;
      return 3 * (ea + eb + C.error) + 1e-6;
    }
    case Op::Hash: return ea == 0 && eb == 0 && C.error == 0 ? 0.0 : 1.0;  // same operands, same bits; else anything in [0, 1)
    case Op::Corner: return ea == 0 && eb == 0 && C.error == 0 ? 0.0 : 2.0;  // same operands, same bits; else anything in [-1, 1)
    case Op::Length:
      // Lipschitz 1 in each operand; three rounded products, two sums and a
      // square root (or the scaled path's divisions) stay within 3 ULP, and a
      // result below FLT_MIN may be flushed.
      return ea + eb + C.error + 3 * ulpf(r) + FLT_MIN;
  }
  return kInf;
}

ErrorBound node_bound(const Node& n, const ErrorBound& A, const ErrorBound& B, const ErrorBound& C, double r) {
  return {r, propagated(n, A, B, C, r) + own_rounding(n.op, r)};
}

}  // namespace

ErrorBound float_error_bound(const Ir& ir, NodeId root, const std::vector<double>& params, double x, double y,
                             double z, double t) {
  const auto& nodes = ir.nodes();
  std::vector<ErrorBound> b(root + 1);
  std::vector<char> hoisted(root + 1, 0);
  for (NodeId h : hoisted_nodes(ir, {root})) hoisted[h] = 1;
  for (NodeId i = 0; i <= root; ++i) {
    const Node& n = nodes[i];
    double r = 0;  // each case sets it: the switch names every op
    switch (n.op) {
      case Op::Const: r = n.value; break;
      case Op::X: r = x; break;
      case Op::Y: r = y; break;
      case Op::Z: r = z; break;
      case Op::Time: r = t; break;
      case Op::Param: r = params[static_cast<size_t>(n.value)]; break;
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
        r = apply_op<double>(n.op, b[n.a].value, b[n.b].value, b[n.c].value);
        break;
    }
    int arity = op_info(n.op).arity;
    const ErrorBound none{0, 0};
    b[i] = node_bound(n, arity > 0 ? b[n.a] : none, arity > 1 ? b[n.b] : none, arity > 2 ? b[n.c] : none, r);
    if (hoisted[i]) b[i].error = input_error(r);  // computed in double, then rounded: an input of the float code
    if (std::isnan(b[i].error) || std::isnan(r)) b[i].error = kInf;
  }
  return b[root];
}

BoundCheck check_float_bound(const Scene& s, const std::vector<std::array<double, 3>>& points) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  std::vector<double> params = s.param_defaults();
  ef.set_params(params);
  ed.set_params(params);
  BoundCheck out;
  size_t bounded = 0;
  for (auto [x, y, z] : points) {
    double d = ed.eval_one(x, y, z);
    float f = ef.eval_one(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    ErrorBound b = float_error_bound(s.ir, s.distance(), params, x, y, z, 0);
    if (std::isnan(d) || std::isinf(b.error)) continue;
    double diff = std::isnan(f) ? kInf : std::fabs(static_cast<double>(f) - d);
    out.worst_ratio = std::max(out.worst_ratio, diff / b.error);
    out.mean_bound += b.error;
    ++bounded;
    if (diff > b.error * 1.0001 + 1e-30 && out.violation.empty()) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "float %.9g vs double %.17g at (%g, %g, %g): |diff| %.3g > bound %.3g", f, d, x, y,
                    z, diff, b.error);
      out.violation = buf;
    }
  }
  if (bounded) out.mean_bound /= static_cast<double>(bounded);
  return out;
}

}  // namespace sdf
