// Checker: syntax tree -> checked IR.
//
// Resolves names (lexically, in order: a definition is visible after it),
// binds arguments by position and name with defaults, checks types, arity and
// ranges, unrolls for loops, and lowers every construct to core ops by
// evaluating the tree symbolically at the point p = (x, y, z). Domain
// operations evaluate their shape at a transformed point: lets and arguments
// are lazy (evaluated at whatever point they are used), and memoised per
// point, so a shape used twice at one point costs its nodes once.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ast.h"
#include "diagnostics.h"
#include "ir.h"
#include "scene.h"

namespace sdf {

struct CheckLimits {
  int max_eval_depth = 512;    // nesting of definitions referring to each other
  int max_loop_trips = 1024;   // trips of one for loop
  // trips of all loops together, each loop counted every time it unrolls
  // (nested loops multiply, and a loop in a function counts per call)
  long long max_total_trips = 1 << 16;
  // expressions evaluated in all (memoised ones once): the bound on the work
  // of checking, whatever shape the scene has
  long long max_eval_steps = 1 << 20;
  int max_fn_params = 256;  // parameters of one user function
};

std::optional<Scene> check(const ast::Program& prog, const Source& src, DiagSink& sink, CheckLimits limits = {},
                           IrLimits ir_limits = {});
// The names a scene reads without defining them: the point, the time, the
// constants and the cell index ("p", "t", "PI", ...), for the editor grammar.
std::vector<std::string_view> input_names();

}  // namespace sdf
