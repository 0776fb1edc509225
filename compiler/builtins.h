// Built-in functions: one declaration each, read by the checker (arity, names,
// defaults, types, ranges), the diagnostics and the docs (`sdfc builtins`).
//
// A built-in lowers a call to core ops through the Lowering interface the
// checker provides: arguments come checked and converted to the declared type
// (a float is broadcast where a vector is declared). Shape parameters are
// lazy: the built-in may evaluate them at a transformed point, which is how
// translate, rotate, repeat, twist and the rest inverse-transform the domain.
#pragma once
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "diagnostics.h"
#include "lower_math.h"

namespace sdf {

enum class PType : uint8_t {
  Float,
  Vec2,
  Vec3,
  Any,    // float, vec2 or vec3; componentwise built-ins broadcast a float
  Shape,  // a float field, lazy: evaluated wherever the built-in asks
  Lazy,   // a field of any type, lazy (rotate: a shape or a vec3)
  Material,  // the name of a material block (paint), not evaluated
  Bool,      // a condition (a comparison, and/or/not): select's
  Axis,      // a direction known at compile time: the name x, y or z, or a constant vec3 (not evaluated as a name)
};

enum class Check : uint8_t {
  None,
  NonNeg,    // every component >= 0
  Positive,  // every component > 0
  NonZero,   // not the zero vector
  Count,     // a compile-time integer in [1, hi]
  Counts,    // compile-time integers in [0, hi] per component (0: unlimited)
  Const,     // known at compile time
};

struct ParamDecl {
  const char* name;
  PType type;
  Check check = Check::None;
  std::vector<double> def = {};  // empty: required; one value or one per component
  double hi = 0;                 // upper bound for Count/Counts
};

// What the checker offers a built-in while it lowers one call.
class Lowering {
 public:
  virtual ~Lowering() = default;
  virtual Ir& ir() = 0;
  virtual Value point() = 0;                       // the current point p
  virtual Value arg(size_t i) = 0;                 // parameter i at the current point
  virtual Value arg_at(size_t i, const Value& p) = 0;  // a lazy parameter at point p
  // A lazy parameter at point p in a cell: `cell` is the given index there
  // (repeat: a vec3, polar: a float), the innermost such call's.
  virtual Value arg_at(size_t i, const Value& p, const Value& cell) = 0;
  virtual Type arg_type(size_t i) = 0;             // the type of parameter i (types do not depend on p)
  virtual size_t rest_count() = 0;                 // variadic: how many values param 0 got
  virtual Value rest(size_t j) = 0;                // variadic: value j of param 0
  // variadic: the call's arguments are exactly one for loop, so rest(j) is
  // the value of trip j (sum and product then record the loop: Ir::mark_loop).
  virtual bool one_loop() { return false; }
  virtual Span call_span() = 0;
  virtual void error(DiagId id, Span span, std::string message) = 0;
  // The checker's materials, for combinations that choose or mix them.
  virtual Materials& materials() = 0;
  // A Material parameter: the material it names, evaluated at the current
  // point; false (reported) when it names none.
  virtual bool material_arg(size_t i, uint32_t& out) = 0;
  // An Axis parameter: its direction as a unit vector (the declared default
  // where the call leaves it out); false (reported) where it is not x, y, z
  // or a constant, finite, non-zero vec3. A definition named x, y or z
  // shadows the axis of that name, as any definition shadows a built-in.
  virtual bool axis_arg(size_t i, std::array<double, 3>& out) = 0;
  // Records octave `index` of an fbm: its term's node and its amplitude's.
  virtual void octave(NodeId term, NodeId amplitude, int index) = 0;
};

using LowerFn = Value (*)(Lowering&);

// What a built-in is, beyond its parameters: a row sets the ones that hold by
// name, as in {.variadic = true}, so a new flag cannot shift a row's meaning.
struct BuiltinFlags {
  bool variadic = false;       // params[0] takes one or more values (and for loops)
  bool componentwise = false;  // Any parameters must agree in size (floats broadcast)
  // The result is the shape's exact signed distance where its arguments do
  // not vary with the point: every "shape" but the ellipsoid (iq's bound).
  // The checker marks such results (Ir::mark_exact); the 2D "profile"s mark
  // themselves, at (p.x, p.y) alone, and are not flagged.
  bool exact = false;
};

struct BuiltinDecl {
  const char* name;
  const char* group;  // for the docs: "math", "shape", "combine", ...
  std::vector<ParamDecl> params;
  const char* doc;
  LowerFn lower;
  BuiltinFlags flags = {};
};

const std::vector<BuiltinDecl>& builtins();
const BuiltinDecl* find_builtin(std::string_view name);
std::string signature(const BuiltinDecl& decl);  // "sphere(r: float >= 0)"
const char* ptype_name(PType t);

}  // namespace sdf
