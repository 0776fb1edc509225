// The IR dump: one node per line in topological order, "%7 = add %3 %6".
#include <charconv>

#include "ir.h"
#include "ir_dump.h"

namespace sdf {

std::string dump_ir(const Ir& ir, NodeId root, const std::vector<std::string>& param_names) {
  std::string out;
  const auto& nodes = ir.nodes();
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    const OpInfo& info = op_info(n.op);
    out += "%" + std::to_string(i) + " = " + info.name;
    if (n.op == Op::Const) {
      out += " " + number_text(n.value);
    } else if (n.op == Op::Param) {
      auto index = static_cast<size_t>(n.value);
      out += " " + (index < param_names.size() ? param_names[index] : std::to_string(index));
    }
    const NodeId ops[3] = {n.a, n.b, n.c};
    for (int k = 0; k < info.arity; ++k) out += " %" + std::to_string(ops[k]);
    out += "\n";
  }
  out += "root %" + std::to_string(root) + "\n";
  return out;
}

std::string dump_ir(const Scene& scene) {
  std::string out = dump_ir(scene.ir, scene.distance(), scene.param_names());
  for (size_t i = 1; i < scene.roots.size(); ++i) {
    const Root& r = scene.roots[i];
    out += "root " + r.name;
    for (int k = 0; k < r.size(); ++k) out += " %" + std::to_string(r.nodes[static_cast<size_t>(k)]);
    out += "\n";
  }
  return out;
}

}  // namespace sdf
