// Value ranges: interval arithmetic over the extended reals, one rule per
// core op (the range column of ops.def names these functions).
//
// An Interval [lo, hi] holds every value a node can take, infinities
// included, and `nan` says whether it may also be NaN. The rules follow the
// pinned semantics of ops.h (min and max drop a NaN operand, sign(NaN) = 0,
// pow of a negative is NaN...). They are sound for the double interpreter and,
// once Ir widens each rounded result outward by a float rounding (ir.cpp),
// for the float interpreter too: every value either computes lies inside.
// Rules may be loose (the hull of a periodic function is [-1, 1]) but never
// tight where a value can escape; tests/unit/ranges_test.cpp samples them.
#pragma once
#include <algorithm>
#include <cfloat>
#include <cmath>

namespace sdf {

struct Interval {
  double lo = -INFINITY, hi = INFINITY;
  bool nan = false;  // the value may be NaN

  static Interval point(double v) { return std::isnan(v) ? Interval{0, 0, true} : Interval{v, v, false}; }
  static Interval all() { return {-INFINITY, INFINITY, false}; }
  bool contains(double v) const { return std::isnan(v) ? nan : (v >= lo && v <= hi); }
  bool contains_zero() const { return lo <= 0 && hi >= 0; }
  bool finite() const { return std::isfinite(lo) && std::isfinite(hi); }
  // Every value is beyond float's range (or NaN): certainly not a float.
  bool beyond_float() const { return lo > FLT_MAX || hi < -FLT_MAX; }
  bool operator==(const Interval&) const = default;
};

namespace iv {

inline Interval hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi), a.nan || b.nan};
}
// [lo, hi] from candidate endpoints; a NaN candidate (inf - inf, 0 * inf)
// means the op can make a NaN, and the range is then everything.
inline Interval from(std::initializer_list<double> c, bool nan) {
  double lo = INFINITY, hi = -INFINITY;
  for (double v : c) {
    if (std::isnan(v)) return {-INFINITY, INFINITY, true};
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi, nan};
}
inline Interval neg(const Interval& a) { return {-a.hi, -a.lo, a.nan}; }
inline Interval abs(const Interval& a) {
  if (a.lo >= 0) return a;
  if (a.hi <= 0) return neg(a);
  return {0, std::max(-a.lo, a.hi), a.nan};
}
inline Interval sign(const Interval& a) {
  double lo = a.lo > 0 ? 1 : a.lo < 0 ? -1 : 0, hi = a.hi > 0 ? 1 : a.hi < 0 ? -1 : 0;
  if (a.nan) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
  return {lo, hi, false};
}
inline Interval floor(const Interval& a) { return {std::floor(a.lo), std::floor(a.hi), a.nan || !a.finite()}; }
inline Interval fract(const Interval& a) {
  bool nan = a.nan || !a.finite();  // inf - floor(inf)
  if (std::floor(a.lo) == std::floor(a.hi) && a.finite()) return {a.lo - std::floor(a.lo), a.hi - std::floor(a.lo), nan};
  return {0, 1, nan};
}
inline Interval sqrt(const Interval& a) {
  bool nan = a.nan || a.lo < 0;
  if (a.hi < 0) return {0, 0, true};
  return {std::sqrt(std::max(a.lo, 0.0)), std::sqrt(a.hi), nan};
}
// sin and cos: the hull [-1, 1] unless the interval is short and monotonic
// is not worth the ulps; NaN at infinities.
inline Interval periodic(const Interval& a) { return {-1, 1, a.nan || !a.finite()}; }
inline Interval exp(const Interval& a) { return {std::exp(a.lo), std::exp(a.hi), a.nan}; }
inline Interval exp2(const Interval& a) { return {std::exp2(a.lo), std::exp2(a.hi), a.nan}; }
inline Interval log(const Interval& a) {
  if (a.hi < 0) return {0, 0, true};
  return {std::log(std::max(a.lo, 0.0)), std::log(a.hi), a.nan || a.lo < 0};
}
inline Interval log2(const Interval& a) {
  if (a.hi < 0) return {0, 0, true};
  return {std::log2(std::max(a.lo, 0.0)), std::log2(a.hi), a.nan || a.lo < 0};
}
inline Interval add(const Interval& a, const Interval& b) {
  return from({a.lo + b.lo, a.hi + b.hi}, a.nan || b.nan);
}
inline Interval sub(const Interval& a, const Interval& b) { return add(a, neg(b)); }
inline Interval mul(const Interval& a, const Interval& b) {
  // 0 * inf is NaN: it can happen when one side reaches 0 and the other an infinity
  bool zero_inf = (a.contains_zero() && !b.finite()) || (b.contains_zero() && !a.finite());
  auto m = [](double x, double y) { return (x == 0 || y == 0) ? 0.0 : x * y; };
  return from({m(a.lo, b.lo), m(a.lo, b.hi), m(a.hi, b.lo), m(a.hi, b.hi)}, a.nan || b.nan || zero_inf);
}
inline Interval div(const Interval& a, const Interval& b) {
  bool nan = a.nan || b.nan || (a.contains_zero() && b.contains_zero()) || (!a.finite() && !b.finite());
  if (b.contains_zero()) {
    // b reaches 0 (from one side or both): anything, or a half-line
    if (b.lo == 0 && b.hi == 0) return {-INFINITY, INFINITY, true};
    if (b.lo >= 0 && a.lo >= 0) return {0, INFINITY, nan};
    if (b.lo >= 0 && a.hi <= 0) return {-INFINITY, 0, nan};
    if (b.hi <= 0 && a.lo >= 0) return {-INFINITY, 0, nan};
    if (b.hi <= 0 && a.hi <= 0) return {0, INFINITY, nan};
    return {-INFINITY, INFINITY, nan};
  }
  auto d = [](double x, double y) { return (std::isinf(x) && std::isinf(y)) ? 0.0 : x / y; };
  Interval r = from({d(a.lo, b.lo), d(a.lo, b.hi), d(a.hi, b.lo), d(a.hi, b.hi)}, nan);
  if (!a.finite() && !b.finite()) r = hull(r, {-INFINITY, INFINITY, true});
  return r;
}
// min and max drop a NaN operand (ops.h): a side that may be NaN lets the
// other side through unchanged.
inline Interval min(const Interval& a, const Interval& b) {
  Interval r{std::min(a.lo, b.lo), std::min(a.hi, b.hi), a.nan && b.nan};
  if (a.nan) r = hull(r, {b.lo, b.hi, r.nan});
  if (b.nan) r = hull(r, {a.lo, a.hi, r.nan});
  return r;
}
inline Interval max(const Interval& a, const Interval& b) {
  Interval r{std::max(a.lo, b.lo), std::max(a.hi, b.hi), a.nan && b.nan};
  if (a.nan) r = hull(r, {b.lo, b.hi, r.nan});
  if (b.nan) r = hull(r, {a.lo, a.hi, r.nan});
  return r;
}
// x - y n with n the integer nearest x / y (mod, repeat): once |x / y|
// passes 2^21 the rounding of y n can leave any value up to 2 (|x| + |y|).
inline bool huge_ratio(const Interval& a, const Interval& b) {
  double am = std::max(std::fabs(a.lo), std::fabs(a.hi));
  double bm = std::min(std::fabs(b.lo), std::fabs(b.hi));
  return b.contains_zero() || !(am < bm * 2097152.0);
}
inline Interval wide(const Interval& a, const Interval& b) {
  double m = 2 * (std::max(std::fabs(a.lo), std::fabs(a.hi)) + std::max(std::fabs(b.lo), std::fabs(b.hi)));
  return {-m, m, false};
}
// mod(a, b) = a - b floor(a / b): in [0, b] for b > 0, [b, 0] for b < 0;
// NaN where b reaches 0 or a an infinity.
inline Interval mod(const Interval& a, const Interval& b) {
  bool nan = a.nan || b.nan || b.contains_zero() || !a.finite() || !b.finite();
  double m = std::max(std::fabs(b.lo), std::fabs(b.hi));
  Interval r = b.lo > 0 ? Interval{0, b.hi, nan} : b.hi < 0 ? Interval{b.lo, 0, nan} : Interval{-m, m, nan};
  return huge_ratio(a, b) ? hull(r, wide(a, b)) : r;
}
inline Interval pow(const Interval& a, const Interval& b) {
  bool nan = a.nan || b.nan || a.lo < 0;
  if (a.hi < 0) return {0, 0, true};
  Interval pos{std::max(a.lo, 0.0), a.hi, false};
  // exp2(b log2 a): monotonic in each operand on a >= 0
  Interval l = log2(pos);
  Interval e = mul(l, b);
  Interval r = exp2(e);
  r.nan = r.nan || nan;
  if (pos.lo == 0) r.lo = 0;
  if (b.contains_zero() || e.nan) r = hull(r, {0, INFINITY, r.nan});  // 0^0 = 1, inf^0 = 1
  return r;
}
inline Interval atan2(const Interval& y, const Interval& x) {
  bool nan = y.nan || x.nan;
  if (y.lo >= 0 && x.lo > 0) return {0, M_PI / 2, nan};
  if (y.hi <= 0 && x.lo > 0) return {-M_PI / 2, 0, nan};
  if (y.lo > 0) return {0, M_PI, nan};
  if (y.hi < 0) return {-M_PI, 0, nan};
  return {-M_PI, M_PI, nan};
}
inline Interval step(const Interval& edge, const Interval& x) {
  // x < edge ? 0 : 1, and 1 when either is NaN
  if (x.hi < edge.lo && !x.nan && !edge.nan) return {0, 0, false};
  if (x.lo >= edge.hi) return {1, 1, false};
  return {0, 1, false};
}
// Comparisons: 1 where every pair of values compares true, 0 where every
// pair compares false (a NaN compares false), else either.
inline Interval less(const Interval& a, const Interval& b) {
  if (!a.nan && !b.nan && a.hi < b.lo) return {1, 1, false};
  if (a.lo >= b.hi) return {0, 0, false};
  return {0, 1, false};
}
inline Interval less_eq(const Interval& a, const Interval& b) {
  if (!a.nan && !b.nan && a.hi <= b.lo) return {1, 1, false};
  if (a.lo > b.hi) return {0, 0, false};
  return {0, 1, false};
}
inline Interval equal(const Interval& a, const Interval& b) {
  if (!a.nan && !b.nan && a.lo == a.hi && b.lo == b.hi && a.lo == b.lo) return {1, 1, false};
  if (a.hi < b.lo || b.hi < a.lo) return {0, 0, false};
  return {0, 1, false};
}
// Whether a condition's range decides select: its value is never 0 (NaN
// counts as not 0) or always exactly 0.
inline bool never_zero(const Interval& c) { return c.lo > 0 || c.hi < 0; }
inline bool always_zero(const Interval& c) { return c.lo == 0 && c.hi == 0 && !c.nan; }
inline Interval select(const Interval& c, const Interval& a, const Interval& b) {
  if (never_zero(c)) return a;
  if (always_zero(c)) return b;
  return hull(a, b);
}
// noise is in [-1, 1]; NaN from an infinite coordinate (inf - floor(inf)).
inline Interval noise(const Interval& a, const Interval& b, const Interval& c) {
  return {-1, 1, a.nan || b.nan || c.nan || !a.finite() || !b.finite() || !c.finite()};
}
// hash is in [0, 1) and never NaN: it reads the operands' bits.
inline Interval hash(const Interval&, const Interval&, const Interval&) { return {0, 1, false}; }
// corner is noise's corner value, in [-1, 1) and never NaN.
inline Interval corner(const Interval&, const Interval&, const Interval&) { return {-1, 1, false}; }
// length(a, b, c) (ops.h): the robust Euclidean length, NaN if an operand is.
inline Interval length(const Interval& a, const Interval& b, const Interval& c) {
  Interval x = abs(a), y = abs(b), z = abs(c);
  auto h = [](double u, double v, double w) { return std::hypot(std::hypot(u, v), w); };
  return {h(x.lo, y.lo, z.lo), h(x.hi, y.hi, z.hi), a.nan || b.nan || c.nan};
}
// The period may be one that means no repetition: 0, or below the smallest
// normal float (ops.h, repeat_cell).
inline bool may_not_repeat(const Interval& c) {
  return c.contains_zero() || std::min(std::fabs(c.lo), std::fabs(c.hi)) < FLT_MIN;
}
// repeat(p, c) = p - c n with n = repeat_cell(p, c), or p where n = 0
// (ops.h): within half a period of 0.
inline Interval repeat(const Interval& p, const Interval& c) {
  double half = 0.5 * std::max(std::fabs(c.lo), std::fabs(c.hi));
  Interval r{-half, half, p.nan || c.nan || !c.finite() || !p.finite()};
  if (may_not_repeat(c)) r = hull(r, p);
  return huge_ratio(p, c) ? hull(r, wide(p, c)) : r;
}
// repeat_cell(p, c): a whole number next to p / c, or 0 without repetition.
inline Interval repeat_cell(const Interval& p, const Interval& c) {
  Interval x = div(p, c);
  Interval r{std::floor(x.lo), std::floor(x.hi) + 1, x.nan || !x.finite()};
  return may_not_repeat(c) ? hull(r, Interval::point(0)) : r;
}

}  // namespace iv
}  // namespace sdf
