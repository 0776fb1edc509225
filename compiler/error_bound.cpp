#include "error_bound.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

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

double mul_error(double a, double ea, double b, double eb, double r) {
  return std::fabs(a) * eb + std::fabs(b) * ea + ea * eb + round_half(r);
}
double div_error(double a, double ea, double b, double eb, double r) {
  if (std::fabs(b) <= eb) return kInf;
  return (std::fabs(a) * eb + std::fabs(b) * ea) / (std::fabs(b) * (std::fabs(b) - eb)) + round_half(r);
}
double log2_error(double a, double ea, double r) {
  if (a - ea <= 0) return kInf;
  return -std::log2(1 - ea / a) + round_libm(r);
}
double exp2_error(double a, double ea, double r) { return std::exp2(a) * (std::exp2(ea) - 1) + round_libm(r); }

ErrorBound node_bound(const Node& n, const ErrorBound& A, const ErrorBound& B, const ErrorBound& C, double r) {
  double a = A.value, b = B.value, ea = A.error, eb = B.error;
  switch (n.op) {
    case Op::Const: case Op::X: case Op::Y: case Op::Z: case Op::Time: case Op::Param:
      return {r, input_error(r)};
    case Op::Neg: case Op::Abs: return {r, ea};
    case Op::Sign: return {r, std::fabs(a) <= ea ? 2.0 : 0.0};
    case Op::Floor: return {r, jump_floor(a, ea)};
    case Op::Fract: return {r, ea + jump_floor(a, ea) + round_half(r)};
    case Op::Sqrt: {
      double e = std::sqrt(ea);
      if (a > 0) e = std::min(e, ea / std::sqrt(a));
      return {r, e + round_half(r)};
    }
    case Op::Sin: case Op::Cos: return {r, std::min(ea, 2.0) + round_libm(r)};
    case Op::Exp: return {r, std::exp(a) * std::expm1(ea) + round_libm(r)};
    case Op::Exp2: return {r, exp2_error(a, ea, r)};
    case Op::Log: return {r, a - ea <= 0 ? kInf : -std::log1p(-ea / a) + round_libm(r)};
    case Op::Log2: return {r, log2_error(a, ea, r)};
    case Op::Add: case Op::Sub: return {r, ea + eb + round_half(r)};
    case Op::Mul: return {r, mul_error(a, ea, b, eb, r)};
    case Op::Div: return {r, div_error(a, ea, b, eb, r)};
    case Op::Min: case Op::Max: return {r, std::max(ea, eb)};
    case Op::Mod: {  // a - b * floor(a / b), step by step
      double q = a / b, eq = div_error(a, ea, b, eb, q);
      double f = std::floor(q), ef = jump_floor(q, eq);
      double m = b * f, em = mul_error(b, eb, f, ef, m);
      return {r, ea + em + round_half(r)};
    }
    case Op::Pow: {  // exp2(b * log2(a)), then powf's own rounding
      if (a - ea <= 0) return {r, kInf};
      double l = std::log2(a), el = log2_error(a, ea, l);
      double m = b * l, em = mul_error(b, eb, l, el, m);
      return {r, exp2_error(m, em, r) + round_libm(r)};
    }
    case Op::Atan2: {  // atan2(y = a, x = b): Lipschitz 1/radius, and a 2 pi cut along x < 0
      double radius = std::hypot(a, b), e = ea + eb;
      if (radius <= e || (b < 0 && std::fabs(a) <= ea)) return {r, 2 * M_PI + round_libm(r)};
      return {r, e / (radius - e) + round_libm(r)};
    }
    case Op::Step: return {r, std::fabs(b - a) <= ea + eb ? 1.0 : 0.0};
    case Op::Noise: {
      // |d noise / d axis| <= 1.5 (the fade's slope) * 2 (corner spread) = 3;
      // past 2^23 the float lattice is not the double one: anything in [-1, 1].
      double big = 8388608.0;
      if (std::fabs(a) > big || std::fabs(b) > big || std::fabs(C.value) > big) return {r, 2.0};
      return {r, 3 * (ea + eb + C.error) + 1e-6};
    }
  }
  return {r, kInf};
}

}  // namespace

ErrorBound float_error_bound(const Ir& ir, NodeId root, const std::vector<double>& params, double x, double y,
                             double z, double t) {
  const auto& nodes = ir.nodes();
  std::vector<ErrorBound> b(root + 1);
  for (NodeId i = 0; i <= root; ++i) {
    const Node& n = nodes[i];
    double r;
    switch (n.op) {
      case Op::Const: r = n.value; break;
      case Op::X: r = x; break;
      case Op::Y: r = y; break;
      case Op::Z: r = z; break;
      case Op::Time: r = t; break;
      case Op::Param: r = params[static_cast<size_t>(n.value)]; break;
      default: r = apply_op<double>(n.op, b[n.a].value, b[n.b].value, b[n.c].value); break;
    }
    int arity = op_info(n.op).arity;
    const ErrorBound none{0, 0};
    b[i] = node_bound(n, arity > 0 ? b[n.a] : none, arity > 1 ? b[n.b] : none, arity > 2 ? b[n.c] : none, r);
    if (std::isnan(b[i].error) || std::isnan(r)) b[i].error = kInf;
  }
  return b[root];
}

BoundCheck check_float_bound(const Scene& s, const std::vector<std::array<double, 3>>& points) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  std::vector<double> params;
  for (size_t i = 0; i < s.params.size(); ++i) {
    params.push_back(s.params[i].value);
    ef.set_param(i, params.back());
    ed.set_param(i, params.back());
  }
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
