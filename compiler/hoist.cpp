#include "hoist.h"

namespace sdf {
namespace {

bool hoistable(const Ir& ir, NodeId id) {
  return !ir.varies(id) && !op_info(ir.node(id).op).leaf;  // a Const is a leaf
}

}  // namespace

std::vector<NodeId> hoisted_nodes(const Ir& ir, const std::vector<NodeId>& results) {
  std::vector<char> live = ir.reached(results);
  std::vector<char> hoist(ir.size(), 0);
  for (NodeId r : results) hoist[r] = hoistable(ir, r);
  for (NodeId i = 0; i < ir.size(); ++i) {
    if (!live[i] || !ir.varies(i)) continue;
    const Node& n = ir.node(i);
    const NodeId ops[3] = {n.a, n.b, n.c};
    for (int k = 0; k < op_info(n.op).arity; ++k)
      if (hoistable(ir, ops[k])) hoist[ops[k]] = 1;
  }
  std::vector<NodeId> out;
  for (NodeId i = 0; i < ir.size(); ++i)
    if (hoist[i]) out.push_back(i);
  return out;
}

std::vector<char> per_point_nodes(const Ir& ir, const std::vector<NodeId>& results,
                                  const std::vector<NodeId>& hoisted) {
  std::vector<char> stop(ir.size(), 0);
  for (NodeId h : hoisted) stop[h] = 1;
  return ir.reached(results, &stop);
}

}  // namespace sdf
