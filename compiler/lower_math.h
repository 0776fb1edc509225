// Vector maths over the scalar IR, for the checker and the built-ins.
//
// A Value is what a language expression lowers to: a float, vec2 or vec3 as
// one to three IR nodes, or Error (poison: an error was already reported, and
// whatever consumes it stays quiet). A float (a shape) also carries its
// material: an id in the checker's Materials, 0 for the default material of
// unpainted shapes. The componentwise helpers keep the material of their
// operands when the result is a float (the first operand's when both have
// one); combinations choose or mix materials themselves (builtins.cpp).
// Every helper here builds core ops only, so the backends can differ only on
// the ops of ops.def.
#pragma once
#include <array>
#include <map>
#include <string>
#include <vector>

#include "ir.h"

namespace sdf {

// A Bool is a condition: one node whose value is 1 (true) or 0 (false), made
// by the comparison ops of ops.def and combined by and/or/not over 0 and 1.
// It is not a number: the checker lets it only into conditions. Float, Vec2
// and Vec3 are numbered by their component counts, which size() reads.
enum class Type : uint8_t { Error = 0, Float = 1, Vec2 = 2, Vec3 = 3, Bool = 4 };
const char* type_name(Type t);

struct Value {
  Type type = Type::Error;
  std::array<NodeId, 3> c{};
  uint32_t mat = 0;  // a float's material (Materials), 0: unpainted
  int size() const { return type == Type::Bool ? 1 : static_cast<int>(type); }
  bool ok() const { return type != Type::Error; }
  NodeId operator[](int i) const { return c[static_cast<size_t>(i)]; }
  static Value scalar(NodeId n) { return {Type::Float, {n, 0, 0}}; }
  static Value vec2(NodeId x, NodeId y) { return {Type::Vec2, {x, y, 0}}; }
  static Value vec3(NodeId x, NodeId y, NodeId z) { return {Type::Vec3, {x, y, z}}; }
  static Value error() { return {}; }
};

// Materials as IR nodes: colour (3 components), specular, roughness and
// bump, interned so that one material evaluated at one point is one id.
// Id 0 stands for the default material; its nodes (constants) are made only
// when it meets a painted one.
class Materials {
 public:
  static constexpr int kSize = 6;
  using Nodes = std::array<NodeId, kSize>;
  explicit Materials(const std::array<double, kSize>& defaults) : defaults_(defaults) {}
  uint32_t intern(const Nodes& n);
  Nodes nodes(Ir& ir, uint32_t id);
  // The material that is a where w = 0 and b where w = 1, each component
  // a * (1 - w) + b * w (exactly a or b there); a itself when a == b.
  uint32_t mix(Ir& ir, uint32_t a, uint32_t b, const Value& w);

 private:
  std::array<double, kSize> defaults_;
  std::vector<Nodes> table_{Nodes{}};  // [0]: the default, made on demand
  std::map<Nodes, uint32_t> index_;
};

namespace lm {

Value num(Ir& ir, double v);
Value vec3(Ir& ir, double x, double y, double z);
bool is_const(const Ir& ir, const Value& v);

// Componentwise op; a float operand is broadcast against a vector one. The
// operands' sizes must agree otherwise (the checker checks before calling).
Value map(Ir& ir, Op op, const Value& a);
Value map(Ir& ir, Op op, const Value& a, const Value& b);
Value map(Ir& ir, Op op, const Value& a, const Value& b, const Value& c);

Value add(Ir& ir, const Value& a, const Value& b);
Value sub(Ir& ir, const Value& a, const Value& b);
Value mul(Ir& ir, const Value& a, const Value& b);
Value div(Ir& ir, const Value& a, const Value& b);
Value neg(Ir& ir, const Value& a);

Value dot(Ir& ir, const Value& a, const Value& b);
// The length op of ops.def (robust: no overflow or flush where the length is
// representable); abs for a float.
Value length(Ir& ir, const Value& a);
// max(v, floor) per component, only where v's range can go below floor (or
// be NaN): a divisor guard that costs nothing where it cannot fire.
Value at_least(Ir& ir, const Value& v, double floor);
Value normalize(Ir& ir, const Value& a);
Value cross(Ir& ir, const Value& a, const Value& b);
Value max_component(Ir& ir, const Value& a);
Value min_component(Ir& ir, const Value& a);

Value clamp(Ir& ir, const Value& x, const Value& lo, const Value& hi);
Value mix(Ir& ir, const Value& a, const Value& b, const Value& f);
Value smoothstep(Ir& ir, const Value& e0, const Value& e1, const Value& x);

// Rotations of a vector by an angle (radians, right-handed, counter-clockwise
// looking down the axis towards the origin).
Value rotate_x(Ir& ir, const Value& v, const Value& angle);
Value rotate_y(Ir& ir, const Value& v, const Value& angle);
Value rotate_z(Ir& ir, const Value& v, const Value& angle);
// Rodrigues' rotation about a unit axis.
Value rotate_axis(Ir& ir, const Value& v, const Value& axis, const Value& angle);

// Conditions (Type::Bool, 1 or 0): comparisons of two floats (a NaN
// operand makes every comparison false, so != is true), and and/or/not of
// conditions (min, max and 1 - c over 0 and 1: exact).
Value less(Ir& ir, const Value& a, const Value& b);
Value less_eq(Ir& ir, const Value& a, const Value& b);
Value equal(Ir& ir, const Value& a, const Value& b);
Value both(Ir& ir, const Value& a, const Value& b);    // a and b
Value either(Ir& ir, const Value& a, const Value& b);  // a or b
Value negate(Ir& ir, const Value& c);                   // not c
// The Select op per component: a where the condition c holds, else b.
// Branch-free: both a and b are computed. a and b must have the same type
// (the checker says so first, no broadcast). select keeps no material;
// choose gives a float (a shape) a's material where c holds and b's where
// not (Materials::mix with the weight select(c, 0, 1)).
Value select(Ir& ir, const Value& c, const Value& a, const Value& b);
Value choose(Ir& ir, Materials& mats, const Value& c, const Value& a, const Value& b);

// Component access and construction.
Value component(const Value& v, int i);
Value swizzle(const Value& v, const int* idx, int n);

}  // namespace lm
}  // namespace sdf
