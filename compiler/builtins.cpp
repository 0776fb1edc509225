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
// exists). Written as (m num - 1) ratio, with p = m q scaled by its largest
// component m, num = |q / r|, den = |q / r^2| and ratio = num / den (between
// the smallest and largest radius), so it neither overflows far away nor
// divides 0 by 0 at the centre, where it is -min(radii), the exact distance.
Value ellipsoid(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), r = L.arg(0);
  Value m = max_component(ir, map(ir, Op::Abs, p));
  Value q = div(ir, p, at_least(ir, m, kTiny));
  Value n1 = length(ir, div(ir, q, r)), n2 = length(ir, div(ir, q, mul(ir, r, r)));
  Value centre = map(ir, Op::Step, n2, num(ir, 0));  // 1 where den = 0 (q = 0)
  Value ratio = div(ir, add(ir, n1, mul(ir, min_component(ir, r), centre)), add(ir, n2, centre));
  return sub(ir, mul(ir, m, mul(ir, n1, ratio)), ratio);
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
Value scale(Lowering& L) {
  Ir& ir = L.ir();
  Value f = L.arg(1);
  return mul(ir, L.arg_at(0, div(ir, L.point(), f)), f);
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
// Infinite: the repeat op of ops.def on each axis (p itself where the period
// is 0, at run time too; the copy at the origin kept for any period).
// Limited to n copies: q = p - c (clamp(round(p/c + (n-1)/2), 0, n-1) - (n-1)/2).
Value repeat(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point(), c = L.arg(1), n = L.arg(2);
  Value q = p;
  for (int i = 0; i < 3; ++i) {
    if (ir.is_const(c[i], 0.0)) continue;
    Value pi = component(p, i), ci = component(c, i);
    double count = ir.const_value(n[i]);
    Value qi;
    if (count == 0) {
      qi = map(ir, Op::Repeat, pi, ci);
    } else {
      Value mid = num(ir, (count - 1) / 2);
      Value cell = clamp(ir, round(ir, add(ir, div(ir, pi, ci), mid)), num(ir, 0), num(ir, count - 1));
      qi = sub(ir, pi, mul(ir, ci, sub(ir, cell, mid)));
    }
    q.c[static_cast<size_t>(i)] = qi[0];
  }
  return L.arg_at(0, q);
}
// n copies around the y axis, copy 0 centred on +x.
Value polar(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point();
  double n = ir.const_value(L.arg(1)[0]);
  Value sector = num(ir, kTau / n), half = num(ir, kTau / n / 2);
  Value a = map(ir, Op::Atan2, component(p, 2), component(p, 0));
  Value a2 = sub(ir, map(ir, Op::Mod, add(ir, a, half), sector), half);
  Value r = length(ir, swz(p, {0, 2}));
  Value q = Value::vec3(mul(ir, r, map(ir, Op::Cos, a2))[0], p[1], mul(ir, r, map(ir, Op::Sin, a2))[0]);
  return L.arg_at(0, q);
}

// ---- distortion ----
Value twist(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point();
  return L.arg_at(0, rotate_y(ir, p, mul(ir, L.arg(1), component(p, 1))));
}
Value bend(Lowering& L) {
  Ir& ir = L.ir();
  Value p = L.point();
  return L.arg_at(0, rotate_z(ir, p, mul(ir, L.arg(1), component(p, 0))));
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

using P = ParamDecl;
const P kShape{"shape", PType::Shape};
const P kShapes{"shapes", PType::Shape};

std::vector<BuiltinDecl> make_builtins() {
  std::vector<BuiltinDecl> b = {
      // math: GLSL's built-ins, componentwise
      {"abs", "math", {{"x", PType::Any}}, "absolute value", unary<Op::Abs>, false, true},
      {"sign", "math", {{"x", PType::Any}}, "-1, 0 or 1", unary<Op::Sign>, false, true},
      {"floor", "math", {{"x", PType::Any}}, "largest integer <= x", unary<Op::Floor>, false, true},
      {"fract", "math", {{"x", PType::Any}}, "x - floor(x)", unary<Op::Fract>, false, true},
      {"sqrt", "math", {{"x", PType::Any}}, "square root", unary<Op::Sqrt>, false, true},
      {"sin", "math", {{"x", PType::Any}}, "sine (radians)", unary<Op::Sin>, false, true},
      {"cos", "math", {{"x", PType::Any}}, "cosine (radians)", unary<Op::Cos>, false, true},
      {"exp", "math", {{"x", PType::Any}}, "e^x", unary<Op::Exp>, false, true},
      {"exp2", "math", {{"x", PType::Any}}, "2^x", unary<Op::Exp2>, false, true},
      {"log", "math", {{"x", PType::Any}}, "natural logarithm", unary<Op::Log>, false, true},
      {"log2", "math", {{"x", PType::Any}}, "base-2 logarithm", unary<Op::Log2>, false, true},
      {"min", "math", {{"x", PType::Any}}, "smallest of its arguments (NaN loses)", fold_pick<Op::Min>, true, true},
      {"max", "math", {{"x", PType::Any}}, "largest of its arguments (NaN loses)", fold_pick<Op::Max>, true, true},
      {"mod", "math", {{"x", PType::Any}, {"y", PType::Any}}, "x - y*floor(x/y), as GLSL", binary<Op::Mod>, false, true},
      {"pow", "math", {{"x", PType::Any}, {"y", PType::Any}}, "x^y; NaN for x < 0", binary<Op::Pow>, false, true},
      {"step", "math", {{"edge", PType::Any}, {"x", PType::Any}}, "0 if x < edge, else 1", binary<Op::Step>, false, true},
      {"atan", "math", {{"y", PType::Any}, {"x", PType::Any, Check::None, {1}}}, "atan(y, x) in [-pi, pi]; atan(0, 0) = 0",
       do_atan, false, true},
      {"clamp", "math", {{"x", PType::Any}, {"lo", PType::Any}, {"hi", PType::Any}}, "min(max(x, lo), hi)", do_clamp, false,
       true},
      {"mix", "math", {{"a", PType::Any}, {"b", PType::Any}, {"f", PType::Any}},
       "a + (b - a) * f; of two shapes, their materials mixed by f", do_mix, false, true},
      {"smoothstep", "math", {{"edge0", PType::Any}, {"edge1", PType::Any}, {"x", PType::Any}},
       "Hermite step from edge0 to edge1", do_smoothstep, false, true},
      {"length", "math", {{"v", PType::Any}}, "Euclidean length", do_length},
      {"distance", "math", {{"a", PType::Any}, {"b", PType::Any}}, "length(a - b)", do_distance, false, true},
      {"dot", "math", {{"a", PType::Any}, {"b", PType::Any}}, "dot product", do_dot, false, true},
      {"normalize", "math", {{"v", PType::Any}}, "v / length(v)", do_normalize},
      {"cross", "math", {{"a", PType::Vec3}, {"b", PType::Vec3}}, "cross product", do_cross},
      {"vec2", "math", {{"components", PType::Any}}, "a vec2 from one float or two components", construct<2>, true},
      {"vec3", "math", {{"components", PType::Any}}, "a vec3 from one float or three components", construct<3>, true},
      // primitives: distances from the current point p
      {"sphere", "shape", {{"r", PType::Float, Check::NonNeg}}, "sphere of radius r at the origin", sphere},
      {"box", "shape", {{"half", PType::Vec3, Check::NonNeg}}, "box with half-extents half", box},
      {"round_box", "shape", {{"half", PType::Vec3, Check::NonNeg}, {"r", PType::Float, Check::NonNeg}},
       "box with half-extents half, edges rounded by r", round_box},
      {"torus", "shape", {{"R", PType::Float, Check::NonNeg}, {"r", PType::Float, Check::NonNeg}},
       "torus in the xz plane: ring radius R, tube radius r", torus},
      {"plane", "shape", {{"n", PType::Vec3, Check::NonZero, {0, 1, 0}}, {"h", PType::Float, Check::None, {0}}},
       "half-space dot(p, normalize(n)) + h <= 0", plane},
      {"capsule", "shape", {{"a", PType::Vec3}, {"b", PType::Vec3}, {"r", PType::Float, Check::NonNeg}},
       "segment a-b thickened by r", capsule},
      {"segment", "shape", {{"a", PType::Vec3}, {"b", PType::Vec3}}, "distance to the segment a-b", segment},
      {"axis", "shape", {{"dir", PType::Vec3, Check::NonZero, {1, 0, 0}}},
       "distance to the line through the origin along dir", axis},
      {"cylinder", "shape", {{"r", PType::Float, Check::NonNeg}}, "infinite cylinder of radius r along y", cylinder},
      {"capped_cylinder", "shape", {{"r", PType::Float, Check::NonNeg}, {"h", PType::Float, Check::NonNeg}},
       "cylinder along y of radius r and half-height h", capped_cylinder},
      {"cone", "shape", {{"r", PType::Float, Check::NonNeg}, {"h", PType::Float, Check::Positive}},
       "cone with base radius r at y = 0 and apex at y = h", cone},
      {"ellipsoid", "shape", {{"radii", PType::Vec3, Check::Positive}},
       "ellipsoid with semi-axes radii (a bound, exact for spheres)", ellipsoid},
      // combination
      {"union", "combine", {kShapes}, "min of the shapes; the material of the nearer one", fold_pick<Op::Min>, true},
      {"intersect", "combine", {kShapes}, "max of the shapes; the material of the farther one (whose surface it is)",
       fold_pick<Op::Max>, true},
      {"subtract", "combine", {kShapes}, "the first shape minus the others; a carved face has the carving shape's material",
       do_subtract, true},
      {"smooth_union", "combine", {kShapes, {"k", PType::Float, Check::NonNeg}},
       "union blended over radius k (k = 0: union); materials mixed by the blend factor", smooth_union, true},
      {"smooth_intersect", "combine", {kShapes, {"k", PType::Float, Check::NonNeg}},
       "intersection blended over radius k", smooth_intersect, true},
      {"smooth_subtract", "combine", {kShapes, {"k", PType::Float, Check::NonNeg}},
       "subtraction blended over radius k", smooth_subtract, true},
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
      {"scale", "instance", {kShape, {"factor", PType::Float, Check::Positive}},
       "the shape scaled uniformly, distance scaled back", scale},
      {"mirror", "instance", {kShape, {"n", PType::Vec3, Check::NonZero, {1, 0, 0}}},
       "the half behind the plane through the origin with normal n replaced by a mirror image of the front",
       mirror},
      // repetition
      {"repeat", "repeat",
       {kShape, {"period", PType::Vec3, Check::NonNeg}, {"count", PType::Vec3, Check::Counts, {0}, 1e6}},
       "copies every period on each axis (period 0: none); count limits the copies per axis (0: infinite)", repeat},
      {"polar", "repeat", {kShape, {"n", PType::Float, Check::Count, {}, 1024}},
       "n copies around the y axis, the first centred on +x", polar},
      // distortion
      {"twist", "distort", {kShape, {"k", PType::Float}}, "the shape at rotate_y(p, k * p.y)", twist},
      {"bend", "distort", {kShape, {"k", PType::Float}}, "the shape at rotate_z(p, k * p.x)", bend},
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

      // -- conditions (select)

      // -- loops (sum, product)
      {"sum", "math", {{"values", PType::Any}},
       "the sum of the values (floats or vectors, componentwise); a for loop gives one value per trip",
       fold_loop<Op::Add>, true, true},
      {"product", "math", {{"values", PType::Any}},
       "the product of the values (floats or vectors, componentwise); a for loop gives one value per trip",
       fold_loop<Op::Mul>, true, true},

      // -- iterate

      // -- vocabulary (shapes, 2D profiles, extrude, revolve, elongate)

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

bool exact_distance(const BuiltinDecl& decl) {
  return std::string_view(decl.group) == "shape" && std::string_view(decl.name) != "ellipsoid";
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
  }
  return "?";
}

std::string signature(const BuiltinDecl& d) {
  std::string s = std::string(d.name) + "(";
  for (size_t i = 0; i < d.params.size(); ++i) {
    const ParamDecl& p = d.params[i];
    if (i) s += ", ";
    s += std::string(p.name) + ": " + ptype_name(p.type);
    if (i == 0 && d.variadic) s += "...";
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
      if (p.def.size() == 1) s += number_text(p.def[0]);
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
