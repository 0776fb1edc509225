// Uniform hoisting: which nodes of a field are computed once per frame.
//
// Takes a compacted IR and the results a backend computes (the components of
// field roots, or of any roots); gives the hoisted nodes: every node that
// does not read the point (x, y, z), is neither a constant nor a leaf, and is
// used by a node that reads the point or is itself a result. They depend only
// on t and the params, so a host computes them once per frame in double and
// hands their values, rounded to float, to the shader (a uniform each) and to
// the interpreter (a register each): a large t keeps its digits (sin(t) at
// t = 1e9 is the double sin rounded to float, not the sin of a float t), the
// per-point code does less work, and the float interpreter and the shader see
// the same bits. The tape, the GLSL emitter, the host uniforms and the error
// bound all call this one function, so they agree on the set.
#pragma once
#include <vector>

#include "ir.h"

namespace sdf {

// The hoisted nodes that results reach, in increasing id order.
std::vector<NodeId> hoisted_nodes(const Ir& ir, const std::vector<NodeId>& results);

// mask[i] is 1 when per-point code for results needs node i: a node reached
// from the results without passing below a hoisted node (a hoisted node
// itself is marked: it is an input of the per-point code; what it reads is
// not, unless something else reaches it).
std::vector<char> per_point_nodes(const Ir& ir, const std::vector<NodeId>& results,
                                  const std::vector<NodeId>& hoisted);

}  // namespace sdf
