// A bound on how far the float evaluation of a field can be from its double
// evaluation at one point: a forward error analysis over the IR.
//
// Each node carries its double value v and a bound e on |float - double|:
// the error its operands bring, through the op's derivative (add: ea + eb;
// mul: |a| eb + |b| ea + ea eb; sin: min(ea, 2); ...) or, for the ops that
// jump (floor, step, sign, atan2 across its cut), the size of the jump when
// the operands' error can cross it; plus the float rounding of the op's own
// result (half an ULP for the correctly rounded ops, one for libm's, and
// FLT_MIN for a flushed denormal). A hoisted node (hoist.h) is an input of
// the float evaluation, like a param: the float interpreter reads its double
// value rounded to float. The fuzzers and tests check the float
// interpreter against the double one with it.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "checker.h"
#include "ir.h"

namespace sdf {

struct ErrorBound {
  double value;  // the double evaluation
  double error;  // |float evaluation - value| <= error (inf: no bound)
};

// params[i] is the value of param i; x, y, z, t the inputs as doubles (the
// float evaluation sees them rounded to float).
ErrorBound float_error_bound(const Ir& ir, NodeId root, const std::vector<double>& params, double x, double y,
                             double z, double t);

// Evaluates the scene (params at their defaults, t = 0) with the float and the
// double interpreter at each of the points and compares them with the bound.
struct BoundCheck {
  std::string violation;   // the first point beyond the bound, described; "" if none
  double worst_ratio = 0;  // the largest |float - double| / bound seen
  double mean_bound = 0;   // over the points with a finite bound
};
BoundCheck check_float_bound(const Scene& scene, const std::vector<std::array<double, 3>>& points);

}  // namespace sdf
