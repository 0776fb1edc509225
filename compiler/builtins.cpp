#include "builtins.h"

#include <cfloat>
#include <charconv>
#include <cmath>

namespace sdf {
namespace {

using namespace lm;

constexpr double kTau = 6.283185307179586;
// Guards a divisor whose range reaches zero (lm::at_least): the smallest
// normal float, so the guard itself is never flushed.
constexpr double kTiny = FLT_MIN;

// ---- math ----
template <Op op> Value unary(Lowering& L) { return map(L.ir(), op, L.arg(0)); }
template <Op op> Value binary(Lowering& L) { return map(L.ir(), op, L.arg(0), L.arg(1)); }
// ---- materials through combinations ----
// The weight of b in the hard min (max) of a and b: 1 where b alone is the
// smaller (larger), so ties and NaNs keep a, as min and max do.
Value hard_weight(Ir& ir, Op hard, const Value& a, const Value& b) {
  Value a_wins = hard == Op::Min ? map(ir, Op::Step, a, b) : map(ir, Op::Step, b, a);
  return sub(ir, num(ir, 1), a_wins);
}
// min or max of two floats, taking the material of the side that is chosen.
Value pick(Lowering& L, Op hard, const Value& a, const Value& b) {
  Ir& ir = L.ir();
  Value r = map(ir, hard, a, b);
  if (r.type == Type::Float && a.mat != b.mat) r.mat = L.materials().mix(ir, a.mat, b.mat, hard_weight(ir, hard, a, b));
  return r;
}
template <Op op> Value fold_pick(Lowering& L) {
  Value r = L.rest(0);
  for (size_t j = 1; j < L.rest_count(); ++j) r = pick(L, op, r, L.rest(j));
  return r;
}
Value paint(Lowering& L) {
  Value shape = L.arg(0);
  uint32_t mat = 0;
  if (!L.material_arg(1, mat)) return Value::error();
  shape.mat = mat;
  return shape;
}
Value do_atan(Lowering& L) { return map(L.ir(), Op::Atan2, L.arg(0), L.arg(1)); }
Value do_clamp(Lowering& L) { return clamp(L.ir(), L.arg(0), L.arg(1), L.arg(2)); }
// mix of two fields mixes their materials by the same factor.
Value do_mix(Lowering& L) {
  Value a = L.arg(0), b = L.arg(1), f = L.arg(2);
  Value r = mix(L.ir(), a, b, f);
  if (r.type == Type::Float && a.mat != b.mat) r.mat = L.materials().mix(L.ir(), a.mat, b.mat, f);
  return r;
}
Value do_smoothstep(Lowering& L) {
  Value e0 = L.arg(0), e1 = L.arg(1);
  Value w = sub(L.ir(), e1, e0);
  for (int i = 0; i < w.size(); ++i)
    if (L.ir().is_const(w[i], 0.0)) {
      L.error(DiagId::E0501, L.call_span(), "smoothstep needs edge0 != edge1 (they are equal here)");
      return Value::error();
    }
  return smoothstep(L.ir(), e0, e1, L.arg(2));
}
Value do_length(Lowering& L) { return length(L.ir(), L.arg(0)); }
Value do_dot(Lowering& L) { return dot(L.ir(), L.arg(0), L.arg(1)); }
Value do_normalize(Lowering& L) { return normalize(L.ir(), L.arg(0)); }
Value do_cross(Lowering& L) { return cross(L.ir(), L.arg(0), L.arg(1)); }
Value do_distance(Lowering& L) { return length(L.ir(), sub(L.ir(), L.arg(0), L.arg(1))); }

// vec2(...) and vec3(...): one float broadcast, or components adding up.
template <int N> Value construct(Lowering& L) {
  std::vector<NodeId> comps;
  for (size_t j = 0; j < L.rest_count(); ++j) {
    Value v = L.rest(j);
    for (int i = 0; i < v.size(); ++i) comps.push_back(v[i]);
  }
  if (L.rest_count() == 1 && comps.size() == 1) comps.assign(N, comps[0]);
  if (comps.size() != N) {
    L.error(DiagId::E0405, L.call_span(),
            "vec" + std::to_string(N) + "(...) needs 1 or " + std::to_string(N) + " components in all, got " +
                std::to_string(comps.size()));
    return Value::error();
  }
  Value r{static_cast<Type>(N), {}};
  for (int i = 0; i < N; ++i) r.c[static_cast<size_t>(i)] = comps[static_cast<size_t>(i)];
  return r;
}

// ---- loops: sum, product ----
// The values folded left to right with op (a float broadcast to the vectors'
// size). When the arguments are one for loop, the running value after each
// trip is recorded (Ir::mark_loop): boundary[0] is the first trip's value and
// boundary[k] the value after trip k, so every trip from the second on is
// the same code, state = state op value_k (reroll.h rolls them back).
template <Op op> Value fold_loop(Lowering& L) {
  Ir& ir = L.ir();
  Value r = L.rest(0);
  for (size_t j = 1; j < L.rest_count(); ++j)  // a float first value broadcast to the vectors' size
    if (Type t = L.rest(j).type; r.type == Type::Float && t != Type::Float) r = Value{t, {r[0], r[0], r[0]}};
  Ir::LoopMark mark;
  auto record = [&] { mark.boundary.emplace_back(r.c.begin(), r.c.begin() + r.size()); };
  record();
  for (size_t j = 1; j < L.rest_count(); ++j) {
    r = map(ir, op, r, L.rest(j));
    record();
  }
  r.mat = 0;
  if (L.one_loop() && L.rest_count() > 1) ir.mark_loop(std::move(mark));
  return r;
}

// ---- primitives, at the current point ----
Value swz(const Value& v, std::initializer_list<int> idx) {
  return swizzle(v, idx.begin(), static_cast<int>(idx.size()));
}

Value sphere(Lowering& L) { return sub(L.ir(), length(L.ir(), L.point()), L.arg(0)); }

// length(max(q, 0)) + min(max(q.x, q.y, q.z), 0) with q = |p| - b
Value box_q(Ir& ir, const Value& q) {
  Value outside = length(ir, map(ir, Op::Max, q, num(ir, 0)));
  Value inside = map(ir, Op::Min, max_component(ir, q), num(ir, 0));
  return add(ir, outside, inside);
}
Value box(Lowering& L) {
  Ir& ir = L.ir();
  return box_q(ir, sub(ir, map(ir, Op::Abs, L.point()), L.arg(0)));
}
Value round_box(Lowering& L) {
  Ir& ir = L.ir();
  Value r = L.arg(1);
  Value q = add(ir, sub(ir, map(ir, Op::Abs, L.point()), L.arg(0)), r);
  return sub(ir, box_q(ir, q), r);
}
Value torus(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point();
  Value q{Type::Vec2, {sub(ir, length(ir, swz(p, {0, 2})), L.arg(0))[0], p[1], 0}};
  return sub(ir, length(ir, q), L.arg(1));
}
Value plane(Lowering& L) {
  Ir& ir = L.ir();
  return add(ir, dot(ir, L.point(), normalize(ir, L.arg(0))), L.arg(1));
}
// Distance to the segment a-b; a degenerate segment is a point. The
// projection is dot(pa, u) / |ba| with u the unit direction, not
// dot(pa, ba) / dot(ba, ba), which overflows for a long segment.
Value segment_dist(Ir& ir, const Value& p, const Value& a, const Value& b) {
  Value pa = sub(ir, p, a), ba = sub(ir, b, a);
  Value len = at_least(ir, length(ir, ba), kTiny);
  Value h = clamp(ir, div(ir, dot(ir, pa, div(ir, ba, len)), len), num(ir, 0), num(ir, 1));
  return length(ir, sub(ir, pa, mul(ir, ba, h)));
}
Value capsule(Lowering& L) { return sub(L.ir(), segment_dist(L.ir(), L.point(), L.arg(0), L.arg(1)), L.arg(2)); }
Value segment(Lowering& L) { return segment_dist(L.ir(), L.point(), L.arg(0), L.arg(1)); }
Value axis(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), d = normalize(ir, L.arg(0));
  return length(ir, sub(ir, p, mul(ir, d, dot(ir, p, d))));
}
Value cylinder(Lowering& L) { return sub(L.ir(), length(L.ir(), swz(L.point(), {0, 2})), L.arg(0)); }
Value capped_cylinder(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point();
  Value w{Type::Vec2, {length(ir, swz(p, {0, 2}))[0], p[1], 0}};
  Value d = sub(ir, map(ir, Op::Abs, w), Value::vec2(L.arg(0)[0], L.arg(1)[0]));
  return add(ir, map(ir, Op::Min, max_component(ir, d), num(ir, 0)), length(ir, map(ir, Op::Max, d, num(ir, 0))));
}
// A cone with its base disc (radius r) at y = 0 and its apex at y = h: the
// exact distance of iq's capped cone, with q = (r, -h) the base rim seen from
// the apex.
Value cone(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point();
  Value r = L.arg(0), h = L.arg(1);
  Value q = Value::vec2(r[0], neg(ir, h)[0]);
  Value w = Value::vec2(length(ir, swz(p, {0, 2}))[0], sub(ir, component(p, 1), h)[0]);
  Value qq = dot(ir, q, q);
  Value a = sub(ir, w, mul(ir, q, clamp(ir, div(ir, dot(ir, w, q), qq), num(ir, 0), num(ir, 1))));
  Value bx = clamp(ir, div(ir, component(w, 0), at_least(ir, component(q, 0), kTiny)), num(ir, 0), num(ir, 1));
  Value b = sub(ir, w, Value::vec2(mul(ir, component(q, 0), bx)[0], q[1]));
  Value d = map(ir, Op::Min, length(ir, a), length(ir, b));  // = sqrt(min(a.a, b.b)), without overflow
  // k = sign(q.y) = -1: s = max(-(w.x*q.y - w.y*q.x), -(w.y - q.y))
  Value s1 = neg(ir, sub(ir, mul(ir, component(w, 0), component(q, 1)), mul(ir, component(w, 1), component(q, 0))));
  Value s2 = neg(ir, sub(ir, component(w, 1), component(q, 1)));
  Value s = map(ir, Op::Max, s1, s2);
  return mul(ir, d, map(ir, Op::Sign, s));
}
// iq's ellipsoid bound k0 (k0 - 1) / k1 with k0 = |p / r|, k1 = |p / r^2|:
// exact for spheres, a close approximation otherwise (no closed form
// exists). Written scale-free, with s = min(radii) and u = r / s (>= 1, its
// least exactly 1) so that no square of a radius flushes or overflows, and
// p = m q scaled by its largest component m: (m n1 - s) n1 / n2 with
// n1 = |q / u|, n2 = |q / u^2| (n1 / n2 in [1, max u], taken as 1 at the
// centre, where q = 0). Inside, never below -s: every interior point is
// within s of the surface (the short axis' half-chord through it is at most
// s), while iq's form reaches -max(radii) next to the centre along the long
// axis and gives -s at it; the bound makes the interior continuous there. An
// infinite component of p gives +inf, as every primitive does (q would be
// inf / inf).
Value ellipsoid(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), r = L.arg(0);
  Value s = min_component(ir, r), u = div(ir, r, s);
  Value m = max_component(ir, map(ir, Op::Abs, p));
  Value q = div(ir, p, at_least(ir, m, kTiny));
  Value n1 = length(ir, div(ir, q, u)), n2 = length(ir, div(ir, q, mul(ir, u, u)));
  Value centre = map(ir, Op::Step, n2, num(ir, 0));  // 1 where n2 = 0 (q = 0)
  Value ratio = div(ir, add(ir, n1, centre), add(ir, n2, centre));
  Value d = mul(ir, sub(ir, mul(ir, m, n1), s), ratio);
  d = select(ir, less_eq(ir, m, num(ir, FLT_MAX)), d, m);
  return select(ir, less(ir, d, neg(ir, s)), neg(ir, s), d);  // not max, which would drop a NaN
}

// ---- combination ----
// The carved face is where max(a, -b) takes -b: it has b's material (neg
// keeps it).
Value do_subtract(Lowering& L) {
  Ir& ir = L.ir();
  Value r = L.rest(0);
  for (size_t j = 1; j < L.rest_count(); ++j) r = pick(L, Op::Max, r, neg(ir, L.rest(j)));
  return r;
}

// Polynomial smooth min/max (iq): h = max(k - |a - b|, 0) / k, then
// min(a, b) - h*h*k/4. k = 0 is exactly the hard op: folded away when k is a
// constant, and guarded where k's range reaches below FLT_MIN (a param, or a
// denormal constant that float flushes to 0): the divisor is then at least
// FLT_MIN, and the numerator is exactly 0 wherever k is.
// Materials mix by iq's blend factor of this smooth min: with m = h*h/2, the
// weight of b is m where a wins the hard op and 1 - m where b wins, i.e.
// w = m + s (1 - 2m) with s the hard op's weight of b (hard_weight). It is
// continuous (1/2 where a = b), and the hard op's choice where h = 0, which
// is everywhere |a - b| >= k and everywhere when k = 0.
Value smooth(Lowering& L, Op hard, const Value& a, const Value& b, const Value& k) {
  Ir& ir = L.ir();
  if (ir.is_const(k[0], 0.0)) return pick(L, hard, a, b);
  Value kd = at_least(ir, k, kTiny);
  Value h = div(ir, map(ir, Op::Max, sub(ir, k, map(ir, Op::Abs, sub(ir, a, b))), num(ir, 0)), kd);
  Value corr = mul(ir, mul(ir, mul(ir, h, h), k), num(ir, 0.25));
  Value r = hard == Op::Min ? sub(ir, map(ir, Op::Min, a, b), corr) : add(ir, map(ir, Op::Max, a, b), corr);
  if (a.mat == b.mat) return r;
  Value m = mul(ir, mul(ir, h, h), num(ir, 0.5));
  Value w = add(ir, m, mul(ir, hard_weight(ir, hard, a, b), sub(ir, num(ir, 1), mul(ir, m, num(ir, 2)))));
  r.mat = L.materials().mix(ir, a.mat, b.mat, w);
  return r;
}
Value smooth_union(Lowering& L) {
  Value r = L.rest(0);
  for (size_t j = 1; j < L.rest_count(); ++j) r = smooth(L, Op::Min, r, L.rest(j), L.arg(1));
  return r;
}
Value smooth_intersect(Lowering& L) {
  Value r = L.rest(0);
  for (size_t j = 1; j < L.rest_count(); ++j) r = smooth(L, Op::Max, r, L.rest(j), L.arg(1));
  return r;
}
Value smooth_subtract(Lowering& L) {
  Value r = L.rest(0);
  for (size_t j = 1; j < L.rest_count(); ++j) r = smooth(L, Op::Max, r, neg(L.ir(), L.rest(j)), L.arg(1));
  return r;
}

// ---- instancing: evaluate the shape at the inverse-transformed point ----
Value translate(Lowering& L) { return L.arg_at(0, sub(L.ir(), L.point(), L.arg(1))); }

// rotate_*(shape, a) is the shape turned by a: evaluated at p turned by -a.
// rotate_*(v, a) with a vec3 v turns the vector itself.
bool shape_or_vec3(Lowering& L, Type t) {
  if (t == Type::Float || t == Type::Vec3 || t == Type::Error) return true;
  L.error(DiagId::E0405, L.call_span(), std::string("expected a shape (float) or a vec3 to rotate, got ") + type_name(t));
  return false;
}
template <Value (*rot)(Ir&, const Value&, const Value&)>
Value rotate_about(Lowering& L) {
  Type t = L.arg_type(0);
  if (!shape_or_vec3(L, t)) return Value::error();
  if (t == Type::Vec3) return rot(L.ir(), L.arg(0), L.arg(1));
  return L.arg_at(0, rot(L.ir(), L.point(), neg(L.ir(), L.arg(1))));
}
Value rotate(Lowering& L) {
  Ir& ir = L.ir();
  Type t = L.arg_type(0);
  if (!shape_or_vec3(L, t)) return Value::error();
  Value k = normalize(ir, L.arg(1));
  if (t == Type::Vec3) return rotate_axis(ir, L.arg(0), k, L.arg(2));
  return L.arg_at(0, rotate_axis(ir, L.point(), k, neg(ir, L.arg(2))));
}
// Reflects the half-space behind the plane (through the origin, normal n)
// onto the front: p - 2 min(p.n, 0) n; an axis normal is an abs().
Value mirror(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), n = L.arg(1);
  if (is_const(ir, n)) {
    int axis = -1, nonzero = 0;
    for (int i = 0; i < 3; ++i)
      if (ir.const_value(n[i]) != 0) { axis = i; ++nonzero; }
    if (nonzero == 1 && ir.const_value(n[axis]) > 0) {
      Value q = p;
      q.c[static_cast<size_t>(axis)] = ir.make(Op::Abs, p[axis]);
      return L.arg_at(0, q);
    }
  }
  Value u = normalize(ir, n);
  Value d = map(ir, Op::Min, dot(ir, p, u), num(ir, 0));
  return L.arg_at(0, sub(ir, p, mul(ir, u, mul(ir, d, num(ir, 2)))));
}

// ---- repetition ----
// repeat and polar give their shape the cell's index as `cell` (the cells
// section below): the copy the point is in, or with neighbours the min over
// that copy and the adjacent ones, each at its own local point and index.

// ---- axes ----
// An operation about an axis a other than its own (y for revolve, polar and
// twist, z for extrude and bend) is the operation turned as a whole by a
// rotation M that takes its own axis to a. A rotation about a after M would
// take it there too; the spin chosen keeps a second axis of the operation's
// as near a world direction as the plane across a allows: for extrude and
// bend their y near world y (along y: their x on world x), so a profile
// stands upright as seen from the new axis; for polar, twist and revolve
// their x near world x (along x: on world y), where polar's first copy is
// centred. M is orthogonal, so the distance stays as exact as it was; for
// x, y and z its entries are 0 and +-1, and the point's coordinates are
// only permuted and negated (no rounding). The operation's own axis gives
// the identity, and the IR it gives without the argument.
using Frame = std::array<std::array<double, 3>, 3>;  // M[row][column]
using Dir = std::array<double, 3>;

double dot3(const Dir& a, const Dir& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Dir cross3(const Dir& a, const Dir& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
// w without its part along the unit a (twice, so that what is left is
// orthogonal to a to the rounding), normalised; false where too little is
// left to give a direction.
bool across(const Dir& a, Dir w, Dir& out) {
  for (int pass = 0; pass < 2; ++pass) {
    double t = dot3(w, a);
    for (size_t k = 0; k < 3; ++k) w[k] -= t * a[k];
  }
  double len = std::sqrt(dot3(w, w));
  if (!(len > 1e-6)) return false;
  for (size_t k = 0; k < 3; ++k) out[k] = w[k] / len;
  return true;
}
// The frame whose column `own` is the unit axis a and column `kept` the
// world direction `near` across a (or, where a lies along near, column
// `kept2` the direction `near2` across a), right-handed: column k is
// column k+1 cross column k+2.
Frame axis_frame(size_t own, const Dir& a, size_t kept, const Dir& near, size_t kept2, const Dir& near2) {
  std::array<Dir, 3> c{};
  c[own] = a;
  if (!across(a, near, c[kept])) {
    kept = kept2;
    across(a, near2, c[kept]);
  }
  size_t third = 3 - own - kept;
  c[third] = cross3(c[(third + 1) % 3], c[(third + 2) % 3]);
  Frame m{};
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = 0; j < 3; ++j) m[i][j] = c[j][i];
  return m;
}
// sum_j w_j v_j: no term for a zero weight, and no product for a weight of 1 or -1.
NodeId weighted(Ir& ir, const std::array<double, 3>& w, const Value& v) {
  NodeId sum = Ir::kNoNode;
  for (int j = 0; j < 3; ++j) {
    double c = w[static_cast<size_t>(j)];
    if (c == 0) continue;
    NodeId term = c == 1 ? v[j] : c == -1 ? ir.make(Op::Neg, v[j]) : ir.make(Op::Mul, ir.constant(c), v[j]);
    sum = sum == Ir::kNoNode ? term : ir.make(Op::Add, sum, term);
  }
  return sum;
}
// M^T p: the point in the operation's own frame.
Value to_frame(Ir& ir, const Frame& m, const Value& p) {
  Value q{Type::Vec3, {}};
  for (size_t i = 0; i < 3; ++i) q.c[i] = weighted(ir, {m[0][i], m[1][i], m[2][i]}, p);
  return q;
}
// M q: a point of the operation's own frame back in the caller's.
Value from_frame(Ir& ir, const Frame& m, const Value& q) {
  Value p{Type::Vec3, {}};
  for (size_t i = 0; i < 3; ++i) p.c[i] = weighted(ir, m[i], q);
  return p;
}
// The frame of parameter i, an Axis, for an operation whose own axis is
// `own`: 1 (y; its x near world x, else on world y) or 2 (z; its y near
// world y, else its x on world x).
bool frame_arg(Lowering& L, size_t i, int own, Frame& m) {
  Dir a{};
  if (!L.axis_arg(i, a)) return false;
  m = own == 1 ? axis_frame(1, a, 0, {1, 0, 0}, 0, {0, 1, 0}) : axis_frame(2, a, 1, {0, 1, 0}, 0, {1, 0, 0});
  return true;
}

// ---- distortion ----
Value twist(Lowering& L) {
  Frame m;
  if (!frame_arg(L, 2, 1, m)) return Value::error();
  Ir& ir = L.ir();
  Value p = to_frame(ir, m, L.point());
  return L.arg_at(0, from_frame(ir, m, rotate_y(ir, p, mul(ir, L.arg(1), component(p, 1)))));
}
Value bend(Lowering& L) {
  Frame m;
  if (!frame_arg(L, 2, 2, m)) return Value::error();
  Ir& ir = L.ir();
  Value p = to_frame(ir, m, L.point());
  return L.arg_at(0, from_frame(ir, m, rotate_z(ir, p, mul(ir, L.arg(1), component(p, 0)))));
}
Value warp(Lowering& L) { return L.arg_at(0, L.arg(1)); }

// ---- modifiers ----
Value rounded(Lowering& L) { return sub(L.ir(), L.arg(0), L.arg(1)); }
Value shell(Lowering& L) { return sub(L.ir(), map(L.ir(), Op::Abs, L.arg(0)), L.arg(1)); }

// ---- detail ----
Value noise(Lowering& L) {
  Value q = L.arg(0);
  return Value::scalar(L.ir().make(Op::Noise, q[0], q[1], q[2]));
}
// amplitude * sum_i gain^i noise(q * lacunarity^i)
Value fbm(Lowering& L) {
  Ir& ir = L.ir();
  Value q = L.arg(0), lac = L.arg(2), gain = L.arg(3);
  auto octaves = static_cast<int>(ir.const_value(L.arg(1)[0]));
  Value sum = num(ir, 0), amp = L.arg(4), freq = num(ir, 1);
  for (int i = 0; i < octaves; ++i) {
    Value qi = mul(ir, q, freq);
    Value term = mul(ir, amp, Value::scalar(ir.make(Op::Noise, qi[0], qi[1], qi[2])));
    L.octave(term[0], amp[0], i);
    sum = add(ir, sum, term);
    amp = mul(ir, amp, gain);
    freq = mul(ir, freq, lac);
  }
  return sum;
}

// ---- vocabulary ----
// a where c is 1, b where c is 0 (c a step: exactly 0 or 1), exactly, with
// no branch: a * c + b * (1 - c) is a or b itself for finite a and b.
Value sel(Ir& ir, const Value& c, const Value& a, const Value& b) {
  return add(ir, mul(ir, a, c), mul(ir, b, sub(ir, num(ir, 1), c)));
}
// 1 where x < edge, else 0 (a strict comparison: 1 - step(edge, x)).
Value below(Ir& ir, const Value& x, const Value& edge) { return sub(ir, num(ir, 1), map(ir, Op::Step, edge, x)); }
// 1 where x >= 0, else -1: a sign whose zero counts as positive (where a
// formula's sign(0) = 0 would zero a distance that is not 0).
Value sign_of(Ir& ir, const Value& x) { return sub(ir, mul(ir, map(ir, Op::Step, num(ir, 0), x), num(ir, 2)), num(ir, 1)); }
Value xy(const Value& p) { return swz(p, {0, 1}); }
Value x_of(const Value& v) { return component(v, 0); }
Value y_of(const Value& v) { return component(v, 1); }
Value v2(const Value& x, const Value& y) { return Value::vec2(x[0], y[0]); }
Value v3(const Value& x, const Value& y, const Value& z) { return Value::vec3(x[0], y[0], z[0]); }
// The point of the profile plane at (x, y): profiles read p.x and p.y only.
Value flat(Ir& ir, const Value& x, const Value& y) { return v3(x, y, num(ir, 0)); }
// (length(p.xz), p.y): the half-plane of a solid of revolution about y.
Value radial(Ir& ir, const Value& p) { return v2(length(ir, swz(p, {0, 2})), component(p, 1)); }

// scale(s, v) with a vec3 v: s(p / v) * min(v). The map p / v stretches
// distances by at most 1 / min(v), so the result is a bound (never above the
// distance), exact only where v is uniform.
Value scale(Lowering& L) {
  Ir& ir = L.ir();
  Value f = L.arg(1);
  if (f.type == Type::Vec2) {
    L.error(DiagId::E0405, L.call_span(), "scale's factor must be a float (uniform) or a vec3 (per axis), got vec2");
    return Value::error();
  }
  Value shrink = f.type == Type::Vec3 ? min_component(ir, f) : f;
  return mul(ir, L.arg_at(0, div(ir, L.point(), f)), shrink);
}
Value elongate(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), h = L.arg(1);
  return L.arg_at(0, sub(ir, p, clamp(ir, p, neg(ir, h), h)));
}

// 2D profiles: float fields of p.x and p.y. Each marks itself exact at the
// point (p.x, p.y) alone (Ir::mark_exact: no z coordinate), where its
// arguments do not vary with p, as the checker marks a 3D primitive; extrude
// and revolve build on that mark (mark_solid), which no 3D shape's has.
Value mark_profile(Lowering& L, const Value& r, const std::vector<Value>& args) {
  Ir& ir = L.ir();
  if (r.type != Type::Float || !ir.varies(r[0]) || op_info(ir.node(r[0]).op).leaf) return r;
  for (const Value& a : args)
    for (int k = 0; k < a.size(); ++k)
      if (ir.varies(a[k])) return r;
  Value p = L.point();
  ir.mark_exact(r[0], {p[0], p[1], Ir::kNoNode});
  return r;
}
Value circle(Lowering& L) {
  Value r = L.arg(0);
  return mark_profile(L, sub(L.ir(), length(L.ir(), xy(L.point())), r), {r});
}
Value rect(Lowering& L) {
  Ir& ir = L.ir();
  Value half = L.arg(0);
  return mark_profile(L, box_q(ir, sub(ir, map(ir, Op::Abs, xy(L.point())), half)), {half});
}
Value round_rect(Lowering& L) {
  Ir& ir = L.ir();
  Value half = L.arg(0), r = L.arg(1);
  Value d = sub(ir, box_q(ir, add(ir, sub(ir, map(ir, Op::Abs, xy(L.point())), half), r)), r);
  return mark_profile(L, d, {half, r});
}
Value segment2d(Lowering& L) {
  Value a = L.arg(0), b = L.arg(1);
  return mark_profile(L, segment_dist(L.ir(), xy(L.point()), a, b), {a, b});
}
// iq's sdPolygon: the nearest edge, and the sign from the crossings of a ray
// along +x (an edge flips it where all three of its tests agree).
Value polygon_edge_flip(Ir& ir, const Value& p, const Value& vi, const Value& vj) {
  Value e = sub(ir, vj, vi), w = sub(ir, p, vi);
  Value c1 = sub(ir, num(ir, 1), below(ir, y_of(p), y_of(vi)));
  Value c2 = below(ir, y_of(p), y_of(vj));
  Value c3 = below(ir, mul(ir, y_of(e), x_of(w)), mul(ir, x_of(e), y_of(w)));
  Value one = num(ir, 1);
  Value all = mul(ir, mul(ir, c1, c2), c3);
  Value none = mul(ir, mul(ir, sub(ir, one, c1), sub(ir, one, c2)), sub(ir, one, c3));
  return sub(ir, one, mul(ir, add(ir, all, none), num(ir, 2)));  // -1 where it flips, else 1
}
Value polygon(Lowering& L) {
  Ir& ir = L.ir();
  size_t n = L.rest_count();
  if (n < 3) {
    L.error(DiagId::E0540, L.call_span(),
            "polygon needs at least 3 vertices, got " + std::to_string(n) + ": list them in order, polygon(vec2(0, 0), vec2(1, 0), vec2(0, 1))");
    return Value::error();
  }
  Value p = xy(L.point());
  std::vector<Value> v;
  for (size_t i = 0; i < n; ++i) v.push_back(L.rest(i));
  Value d, s = num(ir, 1);
  for (size_t i = 0, j = n - 1; i < n; j = i, ++i) {
    Value di = segment_dist(ir, p, v[i], v[j]);
    d = i == 0 ? di : map(ir, Op::Min, d, di);
    s = mul(ir, s, polygon_edge_flip(ir, p, v[i], v[j]));
  }
  return mark_profile(L, mul(ir, d, s), v);
}
// Marks r exact at the current point when the profile d is a profile
// primitive's exact distance (mark_profile) at the very point q the solid
// evaluated it at; a profile that is moved, scaled or combined, or a 3D
// shape's z = 0 slice (exact in 3D, not in its plane), is left to the
// Lipschitz pass. The solid's own argument must not vary with p.
Value mark_solid(Lowering& L, const Value& d, const Value& q, const Value& arg, const Value& r) {
  Ir& ir = L.ir();
  const std::array<NodeId, 3>* at = ir.exact_point(d[0]);
  if (!at || (*at)[0] != q[0] || (*at)[1] != q[1] || (*at)[2] != Ir::kNoNode || ir.varies(arg[0]) || !ir.varies(r[0]))
    return r;
  Value p = L.point();
  ir.mark_exact(r[0], {p[0], p[1], p[2]});
  return r;
}
// iq's opExtrusion: the profile's distance and |z| - h as a 2D box.
Value extrude(Lowering& L) {
  Frame m;
  if (!frame_arg(L, 2, 2, m)) return Value::error();
  Ir& ir = L.ir();
  Value p = to_frame(ir, m, L.point()), h = L.arg(1);
  Value q = flat(ir, x_of(p), y_of(p));
  Value d = L.arg_at(0, q);
  return mark_solid(L, d, q, h, box_q(ir, v2(d, sub(ir, map(ir, Op::Abs, component(p, 2)), h))));
}
// iq's opRevolution: the profile at (length(p.xz) - offset, p.y).
Value revolve(Lowering& L) {
  Frame m;
  if (!frame_arg(L, 2, 1, m)) return Value::error();
  Ir& ir = L.ir();
  Value w = radial(ir, to_frame(ir, m, L.point())), offset = L.arg(1);
  Value q = flat(ir, sub(ir, x_of(w), offset), y_of(w));
  Value d = L.arg_at(0, q);
  return mark_solid(L, d, q, offset, d);
}

// iq's exact primitives.
Value hex_prism(Lowering& L) {
  Ir& ir = L.ir();
  Value p = map(ir, Op::Abs, L.point()), h = L.arg(0);
  Value k = Value::vec2(num(ir, -0.8660254037844386)[0], num(ir, 0.5)[0]);
  Value k_z = num(ir, 0.5773502691896258);
  Value q = xy(p);
  q = sub(ir, q, mul(ir, k, mul(ir, map(ir, Op::Min, dot(ir, k, q), num(ir, 0)), num(ir, 2))));
  Value hx = x_of(h), edge = mul(ir, k_z, hx);
  Value rim = v2(clamp(ir, x_of(q), neg(ir, edge), edge), hx);
  Value dx = mul(ir, length(ir, sub(ir, q, rim)), map(ir, Op::Sign, sub(ir, y_of(q), hx)));
  return box_q(ir, v2(dx, sub(ir, component(p, 2), y_of(h))));
}
// iq's exact sdEquilateralTriangle with half side r, centred on its incentre,
// its apex up (+y).
Value triangle2(Ir& ir, const Value& p, const Value& r) {
  constexpr double kRoot3 = 1.7320508075688772;
  Value q = v2(sub(ir, map(ir, Op::Abs, x_of(p)), r), add(ir, y_of(p), div(ir, r, num(ir, kRoot3))));
  Value n = Value::vec2(num(ir, 0.5)[0], num(ir, kRoot3 / 2)[0]);
  q = sub(ir, q, mul(ir, n, mul(ir, map(ir, Op::Max, dot(ir, q, n), num(ir, 0)), num(ir, 2))));
  Value qx = sub(ir, x_of(q), clamp(ir, x_of(q), mul(ir, r, num(ir, -2)), num(ir, 0)));
  q = v2(qx, y_of(q));
  return mul(ir, length(ir, q), sign_of(ir, neg(ir, y_of(q))));  // the base line (y = 0) is outside
}
// The solid of iq's sdTriPrism (inradius h.x / 2, half-length h.y along z),
// with the exact distance: the exact triangle extruded.
Value tri_prism(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), h = L.arg(0);
  Value d = triangle2(ir, xy(p), mul(ir, x_of(h), num(ir, 0.8660254037844386)));
  return box_q(ir, v2(d, sub(ir, map(ir, Op::Abs, component(p, 2)), y_of(h))));
}
// iq's sdCappedCone: radius r1 at y = -h, r2 at y = h. The projection on the
// side divides by |k2| twice (as segment_dist), not by dot(k2, k2).
Value capped_cone(Lowering& L) {
  Ir& ir = L.ir();
  Value h = L.arg(0), r1 = L.arg(1), r2 = L.arg(2);
  Value q = radial(ir, L.point());
  Value rr = sel(ir, map(ir, Op::Step, num(ir, 0), y_of(q)), r2, r1);
  Value ca = v2(sub(ir, x_of(q), map(ir, Op::Min, x_of(q), rr)), sub(ir, map(ir, Op::Abs, y_of(q)), h));
  Value k1 = v2(r2, h), k2 = v2(sub(ir, r2, r1), mul(ir, h, num(ir, 2)));
  Value len = at_least(ir, length(ir, k2), kTiny);
  Value t = clamp(ir, div(ir, dot(ir, sub(ir, k1, q), div(ir, k2, len)), len), num(ir, 0), num(ir, 1));
  Value cb = add(ir, sub(ir, q, k1), mul(ir, k2, t));
  Value inside = mul(ir, below(ir, x_of(cb), num(ir, 0)), below(ir, y_of(ca), num(ir, 0)));
  Value s = sub(ir, num(ir, 1), mul(ir, inside, num(ir, 2)));
  return mul(ir, map(ir, Op::Min, length(ir, ca), length(ir, cb)), s);
}
// iq's sdSolidAngle: the ball of radius r cut to the cone of half-angle
// `angle` about +y.
Value solid_angle(Lowering& L) {
  Ir& ir = L.ir();
  Value a = L.arg(0), r = L.arg(1);
  if (ir.range(a[0]).hi > 3.1415927410125732) {  // pi, or pi as a float (rounded up)
    L.error(DiagId::E0501, L.call_span(), "argument 'angle' of solid_angle must be <= pi (a half opening angle, radians)");
    return Value::error();
  }
  Value c = v2(map(ir, Op::Sin, a), map(ir, Op::Cos, a));
  Value q = radial(ir, L.point());
  Value l = sub(ir, length(ir, q), r);
  Value m = length(ir, sub(ir, q, mul(ir, c, clamp(ir, dot(ir, q, c), num(ir, 0), r))));
  Value side = sub(ir, mul(ir, y_of(c), x_of(q)), mul(ir, x_of(c), y_of(q)));
  return map(ir, Op::Max, l, mul(ir, m, map(ir, Op::Sign, side)));
}
// iq's sdLink: a ring of radius r1 in the xy plane stretched by le along y,
// thickened by r2.
Value link(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point();
  Value qy = map(ir, Op::Max, sub(ir, map(ir, Op::Abs, component(p, 1)), L.arg(0)), num(ir, 0));
  Value ring = sub(ir, length(ir, v2(x_of(p), qy)), L.arg(1));
  return sub(ir, length(ir, v2(ring, component(p, 2))), L.arg(2));
}
// iq's exact sdOctahedron; its branches become selections (sel) in the same
// order.
Value octahedron_at(Ir& ir, const Value& q, const Value& s) {
  Value k = clamp(ir, mul(ir, add(ir, sub(ir, component(q, 2), component(q, 1)), s), num(ir, 0.5)), num(ir, 0), s);
  return length(ir, v3(component(q, 0), add(ir, sub(ir, component(q, 1), s), k), sub(ir, component(q, 2), k)));
}
Value octahedron(Lowering& L) {
  Ir& ir = L.ir();
  Value p = map(ir, Op::Abs, L.point()), s = L.arg(0);
  Value m = sub(ir, add(ir, add(ir, component(p, 0), component(p, 1)), component(p, 2)), s);
  Value r = mul(ir, m, num(ir, 0.5773502691896258));
  const int order[3][3] = {{2, 0, 1}, {1, 2, 0}, {0, 1, 2}};  // zxy, yzx, xyz: the last test first
  for (const auto& o : order) {
    Value q = v3(component(p, o[0]), component(p, o[1]), component(p, o[2]));
    Value three = mul(ir, component(p, o[0]), num(ir, 3));
    r = sel(ir, below(ir, three, m), octahedron_at(ir, q, s), r);
  }
  return r;
}
// iq's sdPyramid: a square base of side 1 at y = 0, the apex at (0, h, 0).
// Its formula is the distance to the nearest side face; the nearer of that
// and the base square's distance makes it exact below the base and inside
// near it too. Its squared lengths are taken as lengths (no overflow far
// away), and its sign(max(q.z, -p.y)) takes 0 as outside (the distance is 0
// there or the point is outside).
Value pyramid(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), h = L.arg(0);
  Value half = num(ir, 0.5);
  Value ax = map(ir, Op::Abs, component(p, 0)), az = map(ir, Op::Abs, component(p, 2)), py = component(p, 1);
  Value px = sub(ir, map(ir, Op::Max, ax, az), half), pz = sub(ir, map(ir, Op::Min, ax, az), half);
  Value m2 = add(ir, mul(ir, h, h), num(ir, 0.25)), root = length(ir, v2(h, half));
  Value qx = pz, qy = sub(ir, mul(ir, h, py), mul(ir, half, px)), qz = add(ir, mul(ir, h, px), mul(ir, half, py));
  Value s = map(ir, Op::Max, neg(ir, qx), num(ir, 0));
  Value t = clamp(ir, div(ir, sub(ir, qy, mul(ir, half, pz)), add(ir, m2, num(ir, 0.25))), num(ir, 0), num(ir, 1));
  Value da = length(ir, v3(mul(ir, root, add(ir, qx, s)), qy, qz));
  Value db = length(ir, v3(mul(ir, root, add(ir, qx, mul(ir, half, t))), sub(ir, qy, mul(ir, m2, t)), qz));
  Value over = map(ir, Op::Min, qy, sub(ir, mul(ir, neg(ir, qx), m2), mul(ir, qy, half)));
  Value d = sel(ir, below(ir, num(ir, 0), over), map(ir, Op::Abs, qz), map(ir, Op::Min, da, db));
  Value base = length(ir, v3(map(ir, Op::Max, sub(ir, ax, half), num(ir, 0)), map(ir, Op::Abs, py),
                             map(ir, Op::Max, sub(ir, az, half), num(ir, 0))));
  Value nearest = map(ir, Op::Min, div(ir, d, root), base);
  return mul(ir, nearest, sign_of(ir, map(ir, Op::Max, qz, neg(ir, py))));
}

// ---- conditions ----
// select(cond, a, b): a where cond holds, else b, both computed (the Select
// op); the sides must have one type (no broadcast), and a shape keeps the
// chosen side's material.
Value select_value(Lowering& L) {
  Value c = L.arg(0), a = L.arg(1), b = L.arg(2);
  if (!c.ok() || !a.ok() || !b.ok()) return Value::error();
  if (a.type != b.type) {
    L.error(DiagId::E0423, L.call_span(),
            std::string("the sides of select differ: a is a ") + type_name(a.type) + ", b a " + type_name(b.type) +
                " (give both one type; no broadcast here: write vec3(x) for a vec3 of a float x)");
    return Value::error();
  }
  return choose(L.ir(), L.materials(), c, a, b);
}

// ---- cells ----
// One repeated axis: the local coordinate q (the repeat op, or the clamped
// copy with a count), the copy's whole-number index k, and how to step to a
// neighbour.
struct CellAxis {
  int axis;
  Value c, q, k;
  double count;  // 0: infinite
};
// Infinite: q is the repeat op (precise far from the origin), and k the copy
// it chose, the repeat_cell op: the same whole number, from the same one
// rounding of p / c (0 without repetition). With n copies: k =
// clamp(round(p/c + (n-1)/2), 0, n-1), q = p - c (k - (n-1)/2), where the
// round reads p / c once: repeat_cell(p, c) + (n-1)/2 for an odd n and
// floor(p / c) + n/2 for an even one (the copies' centres fall on half
// periods), so no tie depends on a second rounding of p/c + (n-1)/2.
CellAxis cell_axis(Ir& ir, const Value& p, const Value& c, double count, int i) {
  Value pi = component(p, i), ci = component(c, i);
  if (count != 0) {
    Value mid = num(ir, (count - 1) / 2);
    bool odd = std::fmod(count, 2) == 1;
    Value whole = odd ? map(ir, Op::RepeatCell, pi, ci) : map(ir, Op::Floor, div(ir, pi, ci));
    Value k = clamp(ir, add(ir, whole, num(ir, odd ? (count - 1) / 2 : count / 2)), num(ir, 0), num(ir, count - 1));
    return {i, ci, sub(ir, pi, mul(ir, ci, sub(ir, k, mid))), k, count};
  }
  return {i, ci, map(ir, Op::Repeat, pi, ci), map(ir, Op::RepeatCell, pi, ci), count};
}
// The neighbour o (-1, 0, 1) copies away on the axis: its local coordinate
// and index (with a count, clamped to the copies there are).
void neighbour(Ir& ir, const CellAxis& a, const Value& o, Value& q, Value& k) {
  k = add(ir, a.k, o);
  if (a.count != 0) k = clamp(ir, k, num(ir, 0), num(ir, a.count - 1));
  q = sub(ir, a.q, mul(ir, a.c, sub(ir, k, a.k)));
}
// The offsets per axis that neighbours n asks for: 0 alone, 0 and the side
// the point leans to (the nearer neighbour), or -1, 0 and 1.
std::vector<Value> offsets(Ir& ir, int n, const Value& lean) {
  if (n == 0) return {num(ir, 0)};
  if (n == 1) return {num(ir, 0), sub(ir, mul(ir, map(ir, Op::Step, num(ir, 0), lean), num(ir, 2)), num(ir, 1))};
  return {num(ir, -1), num(ir, 0), num(ir, 1)};
}
Value repeat(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), c = L.arg(1), n = L.arg(2);
  auto nb = static_cast<int>(ir.const_value(L.arg(3)[0]));
  std::vector<CellAxis> axes;
  for (int i = 0; i < 3; ++i)
    if (!ir.is_const(c[i], 0.0)) axes.push_back(cell_axis(ir, p, c, ir.const_value(n[i]), i));
  Value q = p, cell = lm::vec3(ir, 0, 0, 0);
  for (const CellAxis& a : axes) {
    q.c[static_cast<size_t>(a.axis)] = a.q[0];
    cell.c[static_cast<size_t>(a.axis)] = a.k[0];
  }
  // every combination of the axes' offsets, the copy itself first
  std::vector<std::pair<Value, Value>> copies = {{q, cell}};
  for (const CellAxis& a : axes) {
    std::vector<std::pair<Value, Value>> more;
    for (const auto& [cq, ck] : copies)
      for (const Value& o : offsets(ir, nb, a.q)) {
        Value qi, ki;
        if (ir.is_const(o[0], 0.0)) qi = a.q, ki = a.k;
        else neighbour(ir, a, o, qi, ki);
        Value nq = cq, nk = ck;
        nq.c[static_cast<size_t>(a.axis)] = qi[0];
        nk.c[static_cast<size_t>(a.axis)] = ki[0];
        more.push_back({nq, nk});
      }
    copies = std::move(more);
  }
  Value r = L.arg_at(0, copies[0].first, copies[0].second);
  for (size_t j = 1; j < copies.size(); ++j) r = pick(L, Op::Min, r, L.arg_at(0, copies[j].first, copies[j].second));
  return r;
}
// n copies around the y axis, copy 0 centred on +x: the angle a reduced to
// a2 = mod(a + s/2, s) - s/2 in its sector of s = tau / n, whose index is
// mod(floor((a + s/2) / s), n) (the floor that mod takes). A neighbour o
// sectors away is at a2 - o s, index mod(k + o, n).
Value polar(Lowering& L) {
  Frame m;
  if (!frame_arg(L, 3, 1, m)) return Value::error();
  Ir& ir = L.ir();
  Value p = to_frame(ir, m, L.point());
  double n = ir.const_value(L.arg(1)[0]);
  auto nb = static_cast<int>(ir.const_value(L.arg(2)[0]));
  Value sector = num(ir, kTau / n), half = num(ir, kTau / n / 2);
  Value u = add(ir, map(ir, Op::Atan2, component(p, 2), component(p, 0)), half);
  Value a2 = sub(ir, map(ir, Op::Mod, u, sector), half);
  Value k = map(ir, Op::Floor, div(ir, u, sector));
  Value r = length(ir, swz(p, {0, 2}));
  Value d = Value::error();
  for (const Value& o : offsets(ir, nb, a2)) {
    bool self = ir.is_const(o[0], 0.0);
    Value ao = self ? a2 : sub(ir, a2, mul(ir, o, sector));
    Value cell = map(ir, Op::Mod, self ? k : add(ir, k, o), num(ir, n));
    Value q = Value::vec3(mul(ir, r, map(ir, Op::Cos, ao))[0], p[1], mul(ir, r, map(ir, Op::Sin, ao))[0]);
    Value v = L.arg_at(0, from_frame(ir, m, q), cell);
    d = d.ok() ? pick(L, Op::Min, d, v) : v;
  }
  return d;
}
// hash(v, seed) = H(H(v.x, v.y, v.z), seed, 0) with the hash op H (ops.def),
// missing components 0: the same bits on every backend.
Value do_hash(Lowering& L) {
  Ir& ir = L.ir();
  Value v = L.arg(0);
  NodeId zero = ir.constant(0);
  NodeId inner = ir.make(Op::Hash, v[0], v.size() > 1 ? v[1] : zero, v.size() > 2 ? v[2] : zero);
  return Value::scalar(ir.make(Op::Hash, inner, L.arg(1)[0], zero));
}

using P = ParamDecl;
const P kShape{"shape", PType::Shape};
const P kShapes{"shapes", PType::Shape};
const P kNeighbours{"neighbours", PType::Float, Check::Counts, {0}, 2};
const P kAxisY{"axis", PType::Axis, Check::None, {0, 1, 0}};
const P kAxisZ{"axis", PType::Axis, Check::None, {0, 0, 1}};

// ---- iterate (the inverse trigonometry the fractals need) ----
// sqrt(1 - x*x) as sqrt((1 - x) * (1 + x)), x clamped to [-1, 1]: 1 - x is
// exact near 1 (Sterbenz), so the root keeps its digits where acos is steep.
Value unit_cosine(Ir& ir, const Value& x) {
  return map(ir, Op::Sqrt, mul(ir, sub(ir, num(ir, 1), x), add(ir, num(ir, 1), x)));
}
Value do_acos(Lowering& L) {
  Ir& ir = L.ir();
  Value x = clamp(ir, L.arg(0), num(ir, -1), num(ir, 1));
  return map(ir, Op::Atan2, unit_cosine(ir, x), x);
}
Value do_asin(Lowering& L) {
  Ir& ir = L.ir();
  Value x = clamp(ir, L.arg(0), num(ir, -1), num(ir, 1));
  return map(ir, Op::Atan2, x, unit_cosine(ir, x));
}

std::vector<BuiltinDecl> make_builtins() {
  std::vector<BuiltinDecl> b = {
      // math: GLSL's built-ins, componentwise
      {"abs", "math", {{"x", PType::Any}}, "absolute value", unary<Op::Abs>, {.componentwise = true}},
      {"sign", "math", {{"x", PType::Any}}, "-1, 0 or 1", unary<Op::Sign>, {.componentwise = true}},
      {"floor", "math", {{"x", PType::Any}}, "largest integer <= x", unary<Op::Floor>, {.componentwise = true}},
      {"fract", "math", {{"x", PType::Any}}, "x - floor(x)", unary<Op::Fract>, {.componentwise = true}},
      {"sqrt", "math", {{"x", PType::Any}}, "square root", unary<Op::Sqrt>, {.componentwise = true}},
      {"sin", "math", {{"x", PType::Any}}, "sine (radians)", unary<Op::Sin>, {.componentwise = true}},
      {"cos", "math", {{"x", PType::Any}}, "cosine (radians)", unary<Op::Cos>, {.componentwise = true}},
      {"exp", "math", {{"x", PType::Any}}, "e^x", unary<Op::Exp>, {.componentwise = true}},
      {"exp2", "math", {{"x", PType::Any}}, "2^x", unary<Op::Exp2>, {.componentwise = true}},
      {"log", "math", {{"x", PType::Any}}, "natural logarithm", unary<Op::Log>, {.componentwise = true}},
      {"log2", "math", {{"x", PType::Any}}, "base-2 logarithm", unary<Op::Log2>, {.componentwise = true}},
      {"min", "math", {{"x", PType::Any}}, "smallest of its arguments (NaN loses)",
       fold_pick<Op::Min>, {.variadic = true, .componentwise = true}},
      {"max", "math", {{"x", PType::Any}}, "largest of its arguments (NaN loses)",
       fold_pick<Op::Max>, {.variadic = true, .componentwise = true}},
      {"mod", "math", {{"x", PType::Any}, {"y", PType::Any}}, "x - y*floor(x/y), as GLSL",
       binary<Op::Mod>, {.componentwise = true}},
      {"pow", "math", {{"x", PType::Any}, {"y", PType::Any}}, "x^y; NaN for x < 0",
       binary<Op::Pow>, {.componentwise = true}},
      {"step", "math", {{"edge", PType::Any}, {"x", PType::Any}}, "0 if x < edge, else 1",
       binary<Op::Step>, {.componentwise = true}},
      {"atan", "math", {{"y", PType::Any}, {"x", PType::Any, Check::None, {1}}}, "atan(y, x) in [-pi, pi]; atan(0, 0) = 0",
       do_atan, {.componentwise = true}},
      {"clamp", "math", {{"x", PType::Any}, {"lo", PType::Any}, {"hi", PType::Any}}, "min(max(x, lo), hi)", do_clamp,
       {.componentwise = true}},
      {"mix", "math", {{"a", PType::Any}, {"b", PType::Any}, {"f", PType::Any}},
       "a + (b - a) * f; of two shapes, their materials mixed by f", do_mix, {.componentwise = true}},
      {"smoothstep", "math", {{"edge0", PType::Any}, {"edge1", PType::Any}, {"x", PType::Any}},
       "Hermite step from edge0 to edge1", do_smoothstep, {.componentwise = true}},
      {"length", "math", {{"v", PType::Any}}, "Euclidean length", do_length},
      {"distance", "math", {{"a", PType::Any}, {"b", PType::Any}}, "length(a - b)",
       do_distance, {.componentwise = true}},
      {"dot", "math", {{"a", PType::Any}, {"b", PType::Any}}, "dot product", do_dot, {.componentwise = true}},
      {"normalize", "math", {{"v", PType::Any}}, "v / length(v)", do_normalize},
      {"cross", "math", {{"a", PType::Vec3}, {"b", PType::Vec3}}, "cross product", do_cross},
      {"vec2", "math", {{"components", PType::Any}}, "a vec2 from one float or two components",
       construct<2>, {.variadic = true}},
      {"vec3", "math", {{"components", PType::Any}}, "a vec3 from one float or three components",
       construct<3>, {.variadic = true}},
      // primitives: distances from the current point p
      {"sphere", "shape", {{"r", PType::Float, Check::NonNeg}}, "sphere of radius r at the origin",
       sphere, {.exact = true}},
      {"box", "shape", {{"half", PType::Vec3, Check::NonNeg}}, "box with half-extents half", box, {.exact = true}},
      {"round_box", "shape", {{"half", PType::Vec3, Check::NonNeg}, {"r", PType::Float, Check::NonNeg}},
       "box with half-extents half, edges rounded by r", round_box, {.exact = true}},
      {"torus", "shape", {{"R", PType::Float, Check::NonNeg}, {"r", PType::Float, Check::NonNeg}},
       "torus in the xz plane: ring radius R, tube radius r", torus, {.exact = true}},
      {"plane", "shape", {{"n", PType::Vec3, Check::NonZero, {0, 1, 0}}, {"h", PType::Float, Check::None, {0}}},
       "half-space dot(p, normalize(n)) + h <= 0", plane, {.exact = true}},
      {"capsule", "shape", {{"a", PType::Vec3}, {"b", PType::Vec3}, {"r", PType::Float, Check::NonNeg}},
       "segment a-b thickened by r", capsule, {.exact = true}},
      {"segment", "shape", {{"a", PType::Vec3}, {"b", PType::Vec3}}, "distance to the segment a-b",
       segment, {.exact = true}},
      {"axis", "shape", {{"dir", PType::Vec3, Check::NonZero, {1, 0, 0}}},
       "distance to the line through the origin along dir", axis, {.exact = true}},
      {"cylinder", "shape", {{"r", PType::Float, Check::NonNeg}}, "infinite cylinder of radius r along y",
       cylinder, {.exact = true}},
      {"capped_cylinder", "shape", {{"r", PType::Float, Check::NonNeg}, {"h", PType::Float, Check::NonNeg}},
       "cylinder along y of radius r and half-height h", capped_cylinder, {.exact = true}},
      {"cone", "shape", {{"r", PType::Float, Check::NonNeg}, {"h", PType::Float, Check::Positive}},
       "cone with base radius r at y = 0 and apex at y = h", cone, {.exact = true}},
      {"ellipsoid", "shape", {{"radii", PType::Vec3, Check::Positive}},
       "ellipsoid with semi-axes radii (a bound, exact for spheres)", ellipsoid},
      // combination
      {"union", "combine", {kShapes}, "min of the shapes; the material of the nearer one",
       fold_pick<Op::Min>, {.variadic = true}},
      {"intersect", "combine", {kShapes}, "max of the shapes; the material of the farther one (whose surface it is)",
       fold_pick<Op::Max>, {.variadic = true}},
      {"subtract", "combine", {kShapes}, "the first shape minus the others; a carved face has the carving shape's material",
       do_subtract, {.variadic = true}},
      {"smooth_union", "combine", {kShapes, {"k", PType::Float, Check::NonNeg}},
       "union blended over radius k (k = 0: union); materials mixed by the blend factor",
       smooth_union, {.variadic = true}},
      {"smooth_intersect", "combine", {kShapes, {"k", PType::Float, Check::NonNeg}},
       "intersection blended over radius k", smooth_intersect, {.variadic = true}},
      {"smooth_subtract", "combine", {kShapes, {"k", PType::Float, Check::NonNeg}},
       "subtraction blended over radius k", smooth_subtract, {.variadic = true}},
      // instancing: the shape at the inverse-transformed point
      {"translate", "instance", {kShape, {"offset", PType::Vec3}}, "the shape moved by offset", translate},
      {"rotate_x", "instance", {{"shape", PType::Lazy}, {"angle", PType::Float}},
       "a shape (or vec3) turned about x by angle radians", rotate_about<rotate_x>},
      {"rotate_y", "instance", {{"shape", PType::Lazy}, {"angle", PType::Float}},
       "a shape (or vec3) turned about y by angle radians", rotate_about<rotate_y>},
      {"rotate_z", "instance", {{"shape", PType::Lazy}, {"angle", PType::Float}},
       "a shape (or vec3) turned about z by angle radians", rotate_about<rotate_z>},
      {"rotate", "instance", {{"shape", PType::Lazy}, {"axis", PType::Vec3, Check::NonZero}, {"angle", PType::Float}},
       "a shape (or vec3) turned about axis by angle radians", rotate},
      {"scale", "instance", {kShape, {"factor", PType::Any, Check::Positive}},
       "the shape scaled by factor: a float scales uniformly (exact where the shape is); a vec3 per axis, the "
       "distance then multiplied by the smallest factor (a bound, never above the true distance)",
       scale},
      {"mirror", "instance", {kShape, {"n", PType::Vec3, Check::NonZero, {1, 0, 0}}},
       "the half behind the plane through the origin with normal n replaced by a mirror image of the front",
       mirror},
      // repetition
      {"repeat", "repeat",
       {kShape, {"period", PType::Vec3, Check::NonNeg}, {"count", PType::Vec3, Check::Counts, {0}, 1e6}, kNeighbours},
       "copies every period on each axis (period 0: none); count limits the copies per axis (0: infinite); in the "
       "shape, cell is the copy's vec3 index; neighbours 1 or 2: the min over 2^k or 3^k adjacent copies",
       repeat},
      {"polar", "repeat", {kShape, {"n", PType::Float, Check::Count, {}, 1024}, kNeighbours, kAxisY},
       "n copies around the y axis, the first centred on +x; in the shape, cell is the sector index 0..n-1; "
       "neighbours 1 or 2: the min over 2 or 3 adjacent sectors; axis: about another (x, y, z or a constant vec3)",
       polar},
      // distortion
      {"twist", "distort", {kShape, {"k", PType::Float}, kAxisY},
       "the shape at rotate_y(p, k * p.y); axis: about another (x, y, z or a constant vec3)", twist},
      {"bend", "distort", {kShape, {"k", PType::Float}, kAxisZ},
       "the shape at rotate_z(p, k * p.x); axis: about another (x, y, z or a constant vec3)", bend},
      {"warp", "distort", {kShape, {"q", PType::Vec3}}, "the shape at the point q (an expression of p)", warp},
      // modifiers
      {"rounded", "modify", {kShape, {"r", PType::Float, Check::NonNeg}}, "the shape grown by r (offset)", rounded},
      {"shell", "modify", {kShape, {"thickness", PType::Float, Check::NonNeg}},
       "a shell of the given thickness around the surface (onion)", shell},
      // materials
      {"paint", "material", {kShape, {"name", PType::Material}},
       "the shape with the material of the material block named (which must come before)", paint},
      // detail
      {"noise", "detail", {{"q", PType::Vec3}}, "value noise in [-1, 1], integer-hashed", noise},
      {"fbm", "detail",
       {{"q", PType::Vec3},
        {"octaves", PType::Float, Check::Counts, {4}, 16},
        {"lacunarity", PType::Float, Check::None, {2}},
        {"gain", PType::Float, Check::None, {0.5}},
        {"amplitude", PType::Float, Check::None, {1}}},
       "amplitude * sum of gain^i * noise(q * lacunarity^i) over the octaves", fbm},
      // Issue 12 (language): each part adds its rows below its own line.
      // -- cells (hash, per-cell values)
      {"hash", "detail", {{"v", PType::Any}, {"seed", PType::Float, Check::None, {0}}},
       "a value in [0, 1) from v's float bits (integer-hashed: the same on CPU and GPU); for cell ids", do_hash},

      // -- conditions (select)
      {"select", "condition", {{"cond", PType::Bool}, {"a", PType::Any}, {"b", PType::Any}},
       "a where cond holds, else b: both computed, of one type; a shape keeps the chosen side's material",
       select_value},

      // -- loops (sum, product)
      {"sum", "math", {{"values", PType::Any}},
       "the sum of the values (floats or vectors, componentwise); a for loop gives one value per trip",
       fold_loop<Op::Add>, {.variadic = true, .componentwise = true}},
      {"product", "math", {{"values", PType::Any}},
       "the product of the values (floats or vectors, componentwise); a for loop gives one value per trip",
       fold_loop<Op::Mul>, {.variadic = true, .componentwise = true}},

      // -- iterate
      {"acos", "math", {{"x", PType::Any}},
       "arc cosine in [0, pi], x clamped to [-1, 1]; as atan(sqrt((1 - x) * (1 + x)), x), so within the atan op's "
       "tolerance of the exact value (iterate_test: below 1e-6 in float on [-1, 1])",
       do_acos, {.componentwise = true}},
      {"asin", "math", {{"x", PType::Any}},
       "arc sine in [-pi/2, pi/2], x clamped to [-1, 1]; as atan(x, sqrt((1 - x) * (1 + x))), within the atan op's "
       "tolerance (iterate_test: below 1e-6 in float on [-1, 1])",
       do_asin, {.componentwise = true}},

      // -- vocabulary (shapes, 2D profiles, extrude, revolve, elongate)
      {"elongate", "instance", {kShape, {"h", PType::Vec3, Check::NonNeg}},
       "the shape cut at the origin's planes and stretched by h on each side, the gap filled (the shape at "
       "p - clamp(p, -h, h)): exact outside where the shape is, a bound inside",
       elongate},
      {"hex_prism", "shape", {{"h", PType::Vec2, Check::Positive}},
       "hexagonal prism along z: apothem h.x (flat sides at y = +-h.x), half-length h.y", hex_prism, {.exact = true}},
      {"tri_prism", "shape", {{"h", PType::Vec2, Check::Positive}},
       "triangular prism along z: equilateral triangle with inradius h.x / 2 (apex at y = h.x), half-length h.y",
       tri_prism, {.exact = true}},
      {"capped_cone", "shape",
       {{"h", PType::Float, Check::Positive}, {"r1", PType::Float, Check::NonNeg}, {"r2", PType::Float, Check::NonNeg}},
       "truncated cone along y: radius r1 at y = -h, radius r2 at y = h", capped_cone, {.exact = true}},
      {"solid_angle", "shape", {{"angle", PType::Float, Check::Positive}, {"r", PType::Float, Check::NonNeg}},
       "the ball of radius r cut to the cone of half-angle angle (radians, at most pi) about +y",
       solid_angle, {.exact = true}},
      {"link", "shape",
       {{"le", PType::Float, Check::NonNeg}, {"r1", PType::Float, Check::NonNeg}, {"r2", PType::Float, Check::NonNeg}},
       "chain link: a ring of radius r1 in the xy plane stretched by le along y, tube radius r2",
       link, {.exact = true}},
      {"octahedron", "shape", {{"s", PType::Float, Check::NonNeg}},
       "regular octahedron with its vertices at distance s on the axes", octahedron, {.exact = true}},
      {"pyramid", "shape", {{"h", PType::Float, Check::Positive}},
       "square pyramid: base of side 1 in the plane y = 0, apex at (0, h, 0)", pyramid, {.exact = true}},
      // 2D profiles: fields of p.x and p.y (p.z ignored), for extrude and revolve
      {"circle", "profile", {{"r", PType::Float, Check::NonNeg}}, "2D: disc of radius r at the origin", circle},
      {"rect", "profile", {{"half", PType::Vec2, Check::NonNeg}}, "2D: rectangle with half-extents half", rect},
      {"round_rect", "profile", {{"half", PType::Vec2, Check::NonNeg}, {"r", PType::Float, Check::NonNeg}},
       "2D: rectangle with half-extents half, corners rounded by r", round_rect},
      {"polygon", "profile", {{"vertices", PType::Vec2}},
       "2D: polygon through the vertices in order (at least 3; need not be convex; closed back to the first)",
       polygon, {.variadic = true}},
      {"segment2d", "profile", {{"a", PType::Vec2}, {"b", PType::Vec2}}, "2D: distance to the segment a-b", segment2d},
      {"extrude", "from profile", {{"profile", PType::Shape}, {"h", PType::Float, Check::NonNeg}, kAxisZ},
       "the profile (its z = 0 slice) extruded along z to half-length h: exact where the profile is; axis: along "
       "another (x, y, z or a constant vec3)",
       extrude},
      {"revolve", "from profile", {{"profile", PType::Shape}, {"offset", PType::Float, Check::NonNeg}, kAxisY},
       "the profile (its z = 0 slice) turned about the y axis, at (length(p.xz) - offset, p.y): exact where the "
       "profile is; axis: about another (x, y, z or a constant vec3)",
       revolve},

  };
  return b;
}

}  // namespace

const std::vector<BuiltinDecl>& builtins() {
  static const std::vector<BuiltinDecl> table = make_builtins();
  return table;
}

const BuiltinDecl* find_builtin(std::string_view name) {
  for (const BuiltinDecl& d : builtins())
    if (name == d.name) return &d;
  return nullptr;
}

const char* ptype_name(PType t) {
  switch (t) {
    case PType::Float: return "float";
    case PType::Vec2: return "vec2";
    case PType::Vec3: return "vec3";
    case PType::Any: return "float|vec2|vec3";
    case PType::Shape: return "shape";
    case PType::Lazy: return "shape|vec3";
    case PType::Material: return "material name";
    case PType::Bool: return "condition";
    case PType::Axis: return "x|y|z|vec3";
  }
  return "?";
}

// The name of a unit axis default (x, y or z), else its vec3.
static std::string axis_name(const std::vector<double>& def) {
  for (size_t k = 0; k < 3 && def.size() == 3; ++k)
    if (def[k] == 1 && def[(k + 1) % 3] == 0 && def[(k + 2) % 3] == 0) return std::string(1, "xyz"[k]);
  return "vec3(" + number_text(def[0]) + ", " + number_text(def[1]) + ", " + number_text(def[2]) + ")";
}

std::string signature(const BuiltinDecl& d) {
  std::string s = std::string(d.name) + "(";
  for (size_t i = 0; i < d.params.size(); ++i) {
    const ParamDecl& p = d.params[i];
    if (i) s += ", ";
    s += std::string(p.name) + ": " + ptype_name(p.type);
    if (i == 0 && d.flags.variadic) s += "...";
    switch (p.check) {
      case Check::None: break;
      case Check::NonNeg: s += " >= 0"; break;
      case Check::Positive: s += " > 0"; break;
      case Check::NonZero: s += " != 0"; break;
      case Check::Count: s += " in 1.." + number_text(p.hi); break;
      case Check::Counts: s += " in 0.." + number_text(p.hi); break;
      case Check::Const: s += " (constant)"; break;
    }
    if (!p.def.empty()) {
      s += " = ";
      if (p.type == PType::Axis) s += axis_name(p.def);
      else if (p.def.size() == 1) s += number_text(p.def[0]);
      else {
        s += "vec" + std::to_string(p.def.size()) + "(";
        for (size_t k = 0; k < p.def.size(); ++k) s += (k ? ", " : "") + number_text(p.def[k]);
        s += ")";
      }
    }
  }
  return s + ")";
}

}  // namespace sdf
