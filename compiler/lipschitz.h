// Lipschitz bounds: IR and a box of points -> for every node, an enclosure
// of its gradient over the box and a bound on the gradient's length.
//
// A distance field that is a true distance has a gradient of length 1; a
// twist, a bend, a warp, a non-uniform scale or an fbm displacement make it
// longer, and a sphere tracer stepping by such a field overshoots. This pass
// derives, per node n, a number L(n) with |grad n(p)| <= L(n) for every p in
// the box (at any time and param values in their ranges): forward-mode
// differentiation in interval arithmetic, one rule per op (the gradient
// column of ops.def gives the op's partial derivatives over its operands'
// ranges, themselves recomputed over the box with the range rules). Each
// node carries two facts, and the bound is the smaller of what they give:
// the box of its gradient (each component an interval), and a bound on the
// gradient's length propagated directly (the chain rule on lengths), which
// keeps what the box loses: the gradient of length(p) is a unit vector, not
// any vector of the unit cube. Where an op reads several varying operands
// (length, noise), the length bound is |partials| times the largest
// singular value of the operands' gradients (the least of the mid-point
// matrix plus the radii, the matrix of magnitudes and the rows' root sum of
// squares, per block of rows that share no coordinate: a profile's distance
// in (x, y) beside |z| - h is 1, not sqrt(2)), so a length of a rigidly
// moved point is bounded by exactly 1. Before that the rows are reduced to
// the point map they come from: through maps of one row with slope at most 1
// (a flat term added, abs, neg, min or max with a flat operand: mirror's
// fold, a box's max(q, 0)), and a pair turned by an angle, R(t) (u, v), to
// (u, v) itself: exactly, R being orthogonal, for a constant angle or a
// polar fold's piecewise constant one; for a varying angle (twist, bend)
// with the rank-one term of R', whose largest singular value over the
// ranges is taken in closed form ((k r + sqrt(k^2 r^2 + 4)) / 2 for a twist
// by k at the box's radius r). Forms the IR spells with several ops are recognised as what
// they are: sqrt(a*a + b*b + ...), the length a render's ranges turn the
// length op into; iq's smooth min and max and a mix by a flat weight in
// [0, 1], whose gradient is a convex combination of their operands' (so
// they keep the larger bound, as min and max do); iq's box of q, whose
// gradient is the length's outside and the largest q's inside; a polar
// coordinate r cos(atan2(v, u) + f), a turn of (u, v) by a flat angle.
//
// Jumps: floor, sign and step (and anything of zero gradient: "flat") are
// taken as piecewise constant and fract, mod and repeat as slope 1 in their point, so the bound holds where their
// jumps fall where the field is continuous (a repeated shape that stays in
// its cell, a sign that flips where a primitive's distance is 0). sdfc audit
// measures the gradient by sampling and reports where it exceeds the bound.
//
// Exactness (the dump and the step field): a node is exact when the checker
// marked it as a primitive's distance (Ir::exact) at a point moved by a map
// whose bound is 1 and none of whose coordinates contracts over the box (a
// non-uniform scale's does), or a min of exact nodes (exact outside the solid), a
// negation or an offset (a - r) of one; a lower bound of the distance when
// L <= 1; over-estimating by at most L when L > 1; unbounded when L is
// infinite (a coordinate that reaches infinitely far in a twist, a division
// by a range through 0).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "interval.h"
#include "ir.h"

namespace sdf {

// The inputs' ranges: the point's coordinates, and optionally the params'
// (a render knows their values) and the time's; unset ones are the IR's.
struct Box {
  Interval x = Interval::all(), y = Interval::all(), z = Interval::all();
  std::vector<Interval> params = {};  // by param index; missing: Ir::range
  Interval time = Interval::all();
  static Box cube(double half) { return {{-half, half}, {-half, half}, {-half, half}}; }
  Box& with_params(const std::vector<double>& values);
};

struct Gradient {
  Interval g[3] = {{0, 0, false}, {0, 0, false}, {0, 0, false}};
  double norm = 0;  // |grad| <= norm over the box; INFINITY: no bound
};

enum class Exactness : uint8_t { Exact, Bound, Over, Unbounded };
const char* exactness_name(Exactness e);  // "exact", "bound", "over", "unbounded"

// A bound this close to 1 is 1: the rounding of a rotation's cos^2 + sin^2.
inline constexpr double kUnitSlack = 1e-9;

struct Lipschitz {
  std::vector<Interval> range;  // each node's range over the box
  std::vector<Gradient> grad;
  std::vector<Exactness> cls;
  double bound(NodeId id) const { return grad[id].norm; }
};

// The bounds of every node of ir over box (time and params over their
// ranges in ir).
Lipschitz lipschitz(const Ir& ir, const Box& box);

// One bounded part of a field (step_field): node `part` over-estimates by
// at most `bound` inside `box` (the box holds all of the part's surface).
struct BoundedPart {
  NodeId part = 0;
  double bound = 1;
  Box box;      // where the bound holds (the part's surface box, widened by 2 margins)
  double margin = 0;
  // A shell (shell_of): the part is core + h with h >= offset over the box
  // and core bounded by core_bound there, so its surface lies where core +
  // offset <= 0 and (core + offset) / core_bound is a second lower bound of
  // the distance to it, the longer one away from the shell (an exact
  // shape displaced by a bounded fbm steps as the shape until it nears it).
  NodeId core = Ir::kNoNode;
  double offset = 0, core_bound = 1;
  // Local bounds: the box split into grid^3 equal cells (x fastest), cell k
  // bounded by cell_bound[k] over the cell widened by reach on every side.
  // At p in cell k, min(part / cell_bound[k], reach) is a lower bound of the
  // distance (the nearest surface point is either at least reach away, or
  // the segment to it stays in the widened cell); the step takes the larger
  // of it and part / bound. grid 0: none.
  int grid = 0;
  double reach = 0;
  std::vector<double> cell_bound = {};
};

// Whether node n is iq's smooth min of a and b (builtins.cpp smooth): min(a,
// b) - correction, the correction between 0 and k / 4.
bool smooth_min_of(const Ir& ir, NodeId n, NodeId& a, NodeId& b, NodeId& correction);

// The shell of `part` over a box whose bounds are `over` (BoundedPart): for
// part = a + b, a - b (or b + a), the operand with the smaller bound as the
// core when the other's range is finite and the core's bound is below the
// part's; false when there is none.
bool shell_of(const Ir& ir, const Lipschitz& over, BoundedPart& part);

// The distance field for a sphere tracer from `distance`: min and max keep
// their operands (each bounded on its own, so only the parts that
// over-estimate are stepped carefully, and only where they are nearest), a
// negation keeps its operand, and each part of `parts` becomes, inside its
// box shrunk by one margin B1, part / bound (or, with a shell, the larger of
// that and the shell's bound), and outside B1 the distance to
// B1 plus the margin (which never exceeds the distance to the part's
// surface, inside the box), written branch-free with min and max. Nodes are
// added to ir; the new root is returned (distance itself when no part
// needs it).
NodeId step_field(Ir& ir, NodeId distance, const std::vector<BoundedPart>& parts);

// The nodes below `root` that step_field bounds on their own: walking down
// through min, max and neg from the root, the first node whose bound over
// `box` exceeds 1 (those at or below 1 need nothing).
std::vector<NodeId> over_parts(const Ir& ir, NodeId root, const Lipschitz& over);

// One line per node: dump_ir's line, then "L <= 2.5 over" (or "exact",
// "bound", "unbounded"); then each root with its bound and class.
std::string dump_lipschitz(const Ir& ir, const Lipschitz& l, const std::vector<std::string>& param_names);

}  // namespace sdf
