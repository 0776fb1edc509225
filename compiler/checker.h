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
#include <vector>

#include "ast.h"
#include "diagnostics.h"
#include "ir.h"

namespace sdf {

struct ParamInfo {
  std::string name;
  double value = 0;  // the default
  double lo = 0, hi = 0;
  Span span;
};

// A checked scene: the compacted IR of its field and its params. The IR holds
// only what the field uses; params keep their declared index even if unused.
struct Scene {
  Ir ir;
  NodeId root = 0;
  std::vector<ParamInfo> params;
  // node_span[id]: the innermost expression whose value first made node id,
  // so a backend can point a problem in its output back at the scene.
  std::vector<Span> node_span;
  std::vector<std::string> param_names() const;
  bool uses_time() const;
};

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

}  // namespace sdf
