#include "lower_math.h"

namespace sdf {

const char* type_name(Type t) {
  switch (t) {
    case Type::Error: return "<error>";
    case Type::Float: return "float";
    case Type::Vec2: return "vec2";
    case Type::Vec3: return "vec3";
    case Type::Bool: return "condition";
  }
  return "?";
}

uint32_t Materials::intern(const Nodes& n) {
  auto [it, fresh] = index_.try_emplace(n, static_cast<uint32_t>(table_.size()));
  if (fresh) table_.push_back(n);
  return it->second;
}

Materials::Nodes Materials::nodes(Ir& ir, uint32_t id) {
  if (id != 0) return table_[id];
  Nodes n;
  for (size_t k = 0; k < n.size(); ++k) n[k] = ir.constant(defaults_[k]);
  return n;
}

uint32_t Materials::mix(Ir& ir, uint32_t a, uint32_t b, const Value& w) {
  if (a == b) return a;
  Nodes na = nodes(ir, a), nb = nodes(ir, b), out;
  NodeId one_minus = ir.make(Op::Sub, ir.constant(1), w[0]);
  for (size_t k = 0; k < out.size(); ++k)
    out[k] = na[k] == nb[k] ? na[k]
                            : ir.make(Op::Add, ir.make(Op::Mul, na[k], one_minus), ir.make(Op::Mul, nb[k], w[0]));
  return intern(out);
}

namespace lm {

Value num(Ir& ir, double v) { return Value::scalar(ir.constant(v)); }
Value vec3(Ir& ir, double x, double y, double z) {
  NodeId a = ir.constant(x), b = ir.constant(y), c = ir.constant(z);
  return Value::vec3(a, b, c);
}

bool is_const(const Ir& ir, const Value& v) {
  if (!v.ok()) return false;
  for (int i = 0; i < v.size(); ++i)
    if (!ir.is_const(v[i])) return false;
  return true;
}

static Type wider(Type a, Type b) { return a > b ? a : b; }
static NodeId at(const Value& v, int i) { return v.size() == 1 ? v[0] : v[i]; }
// A float result keeps the first material among its operands.
static uint32_t kept(Type t, uint32_t a, uint32_t b = 0, uint32_t c = 0) {
  if (t != Type::Float) return 0;
  return a ? a : b ? b : c;
}

Value map(Ir& ir, Op op, const Value& a) {
  Value r{a.type, {}, kept(a.type, a.mat)};
  for (int i = 0; i < a.size(); ++i) r.c[static_cast<size_t>(i)] = ir.make(op, a[i]);
  return r;
}
Value map(Ir& ir, Op op, const Value& a, const Value& b) {
  Type t = wider(a.type, b.type);
  Value r{t, {}, kept(t, a.mat, b.mat)};
  for (int i = 0; i < r.size(); ++i) r.c[static_cast<size_t>(i)] = ir.make(op, at(a, i), at(b, i));
  return r;
}
Value map(Ir& ir, Op op, const Value& a, const Value& b, const Value& c) {
  Type t = wider(wider(a.type, b.type), c.type);
  Value r{t, {}, kept(t, a.mat, b.mat, c.mat)};
  for (int i = 0; i < r.size(); ++i) r.c[static_cast<size_t>(i)] = ir.make(op, at(a, i), at(b, i), at(c, i));
  return r;
}

Value add(Ir& ir, const Value& a, const Value& b) { return map(ir, Op::Add, a, b); }
Value sub(Ir& ir, const Value& a, const Value& b) { return map(ir, Op::Sub, a, b); }
Value mul(Ir& ir, const Value& a, const Value& b) { return map(ir, Op::Mul, a, b); }
Value div(Ir& ir, const Value& a, const Value& b) { return map(ir, Op::Div, a, b); }
Value neg(Ir& ir, const Value& a) { return map(ir, Op::Neg, a); }

Value dot(Ir& ir, const Value& a, const Value& b) {
  NodeId s = ir.make(Op::Mul, at(a, 0), at(b, 0));
  int n = wider(a.type, b.type) == Type::Float ? 1 : static_cast<int>(wider(a.type, b.type));
  for (int i = 1; i < n; ++i) s = ir.make(Op::Add, s, ir.make(Op::Mul, at(a, i), at(b, i)));
  return Value::scalar(s);
}

Value length(Ir& ir, const Value& a) {
  if (a.type == Type::Float) return map(ir, Op::Abs, a);
  NodeId c = a.type == Type::Vec3 ? a[2] : ir.constant(0);
  return Value::scalar(ir.make(Op::Length, a[0], a[1], c));
}

Value at_least(Ir& ir, const Value& v, double floor) {
  Value r = v;
  for (int i = 0; i < v.size(); ++i)
    if (!(ir.range(v[i]).lo >= floor) || ir.range(v[i]).nan) r.c[static_cast<size_t>(i)] = ir.make(Op::Max, v[i], ir.constant(floor));
  return r;
}

Value normalize(Ir& ir, const Value& a) { return div(ir, a, length(ir, a)); }

Value cross(Ir& ir, const Value& a, const Value& b) {
  auto term = [&](int i, int j) {
    return ir.make(Op::Sub, ir.make(Op::Mul, a[i], b[j]), ir.make(Op::Mul, a[j], b[i]));
  };
  return Value::vec3(term(1, 2), term(2, 0), term(0, 1));
}

Value max_component(Ir& ir, const Value& a) {
  NodeId m = a[0];
  for (int i = 1; i < a.size(); ++i) m = ir.make(Op::Max, m, a[i]);
  return Value::scalar(m);
}
Value min_component(Ir& ir, const Value& a) {
  NodeId m = a[0];
  for (int i = 1; i < a.size(); ++i) m = ir.make(Op::Min, m, a[i]);
  return Value::scalar(m);
}

Value clamp(Ir& ir, const Value& x, const Value& lo, const Value& hi) {
  return map(ir, Op::Min, map(ir, Op::Max, x, lo), hi);
}

// a + (b - a) * f: exact at f = 0; GLSL's mix leaves the formula open, so the
// backend spells out this one.
Value mix(Ir& ir, const Value& a, const Value& b, const Value& f) { return add(ir, a, mul(ir, sub(ir, b, a), f)); }

Value smoothstep(Ir& ir, const Value& e0, const Value& e1, const Value& x) {
  Value t = clamp(ir, div(ir, sub(ir, x, e0), sub(ir, e1, e0)), num(ir, 0), num(ir, 1));
  return mul(ir, mul(ir, t, t), sub(ir, num(ir, 3), mul(ir, num(ir, 2), t)));
}


namespace {
struct SinCos {
  NodeId s, c;
};
SinCos sincos(Ir& ir, const Value& angle) {
  NodeId s = ir.make(Op::Sin, angle[0]);
  return {s, ir.make(Op::Cos, angle[0])};
}
// (u, v) -> (c*u - s*v, s*u + c*v)
std::pair<NodeId, NodeId> rot2(Ir& ir, SinCos k, NodeId u, NodeId v) {
  NodeId cu = ir.make(Op::Mul, k.c, u), sv = ir.make(Op::Mul, k.s, v);
  NodeId su = ir.make(Op::Mul, k.s, u), cv = ir.make(Op::Mul, k.c, v);
  return {ir.make(Op::Sub, cu, sv), ir.make(Op::Add, su, cv)};
}
}  // namespace

// A rotation by the constant angle 0 is the identity (and not x*0 + ...,
// which the IR may not fold since inf*0 is NaN).
static bool no_turn(const Ir& ir, const Value& angle) { return ir.is_const(angle[0], 0.0) || ir.is_const(angle[0], -0.0); }

Value rotate_x(Ir& ir, const Value& v, const Value& angle) {
  if (no_turn(ir, angle)) return v;
  auto [y, z] = rot2(ir, sincos(ir, angle), v[1], v[2]);
  return Value::vec3(v[0], y, z);
}
Value rotate_y(Ir& ir, const Value& v, const Value& angle) {
  if (no_turn(ir, angle)) return v;
  auto [z, x] = rot2(ir, sincos(ir, angle), v[2], v[0]);
  return Value::vec3(x, v[1], z);
}
Value rotate_z(Ir& ir, const Value& v, const Value& angle) {
  if (no_turn(ir, angle)) return v;
  auto [x, y] = rot2(ir, sincos(ir, angle), v[0], v[1]);
  return Value::vec3(x, y, v[2]);
}

// v cos + (k x v) sin + k (k . v)(1 - cos)
Value rotate_axis(Ir& ir, const Value& v, const Value& axis, const Value& angle) {
  if (no_turn(ir, angle)) return v;
  Value s = map(ir, Op::Sin, angle), c = map(ir, Op::Cos, angle);
  Value kv = dot(ir, axis, v);
  Value t1 = mul(ir, v, c);
  Value t2 = mul(ir, cross(ir, axis, v), s);
  Value t3 = mul(ir, axis, mul(ir, kv, sub(ir, num(ir, 1), c)));
  return add(ir, add(ir, t1, t2), t3);
}

Value component(const Value& v, int i) { return Value::scalar(v[i]); }

Value swizzle(const Value& v, const int* idx, int n) {
  Value r{static_cast<Type>(n), {}};
  for (int i = 0; i < n; ++i) r.c[static_cast<size_t>(i)] = v[idx[i]];
  return r;
}

// ---- conditions ----
static Value condition(NodeId n) { return {Type::Bool, {n, 0, 0}}; }

Value less(Ir& ir, const Value& a, const Value& b) { return condition(ir.make(Op::Less, a[0], b[0])); }
Value less_eq(Ir& ir, const Value& a, const Value& b) { return condition(ir.make(Op::LessEq, a[0], b[0])); }
Value equal(Ir& ir, const Value& a, const Value& b) { return condition(ir.make(Op::Equal, a[0], b[0])); }
Value both(Ir& ir, const Value& a, const Value& b) { return condition(ir.make(Op::Min, a[0], b[0])); }
Value either(Ir& ir, const Value& a, const Value& b) { return condition(ir.make(Op::Max, a[0], b[0])); }
Value negate(Ir& ir, const Value& c) { return condition(ir.make(Op::Sub, ir.constant(1), c[0])); }

Value select(Ir& ir, const Value& c, const Value& a, const Value& b) {
  Value r{a.type, {}, 0};
  for (int i = 0; i < a.size(); ++i) r.c[static_cast<size_t>(i)] = ir.make(Op::Select, c[0], a[i], b[i]);
  return r;
}

Value choose(Ir& ir, Materials& mats, const Value& c, const Value& a, const Value& b) {
  Value r = select(ir, c, a, b);
  if (r.type != Type::Float) return r;
  Value w = Value::scalar(ir.make(Op::Select, c[0], ir.constant(0), ir.constant(1)));
  r.mat = mats.mix(ir, a.mat, b.mat, w);
  return r;
}

}  // namespace lm
}  // namespace sdf
