// The IR dump: one node per line in topological order, "%7 = add %3 %6".
#include <algorithm>
#include <charconv>

#include "ir.h"
#include "ir_dump.h"

namespace sdf {

static std::string node_line(const Ir& ir, size_t i, const std::vector<std::string>& param_names) {
  const Node& n = ir.nodes()[i];
  const OpInfo& info = op_info(n.op);
  std::string out = "%" + std::to_string(i) + " = " + info.name;
  if (n.op == Op::Const) {
    out += " " + number_text(n.value);
  } else if (n.op == Op::Param) {
    auto index = static_cast<size_t>(n.value);
    out += " " + (index < param_names.size() ? param_names[index] : std::to_string(index));
  }
  const NodeId ops[3] = {n.a, n.b, n.c};
  for (int k = 0; k < info.arity; ++k) out += " %" + std::to_string(ops[k]);
  return out;
}

std::string dump_ir(const Ir& ir, NodeId root, const std::vector<std::string>& param_names) {
  std::string out;
  for (size_t i = 0; i < ir.size(); ++i) out += node_line(ir, i, param_names) + "\n";
  out += "root %" + std::to_string(root) + "\n";
  return out;
}

std::string dump_ranges(const Scene& scene) {
  std::string out;
  std::vector<std::string> names = scene.param_names();
  for (size_t i = 0; i < scene.ir.size(); ++i) {
    std::string line = node_line(scene.ir, i, names);
    const Interval& r = scene.ir.range(static_cast<NodeId>(i));
    line.resize(std::max<size_t>(line.size() + 1, 28), ' ');
    out += line + "in [" + number_text(r.lo) + ", " + number_text(r.hi) + "]" + (r.nan ? " or NaN" : "") + "\n";
  }
  for (const Root& r : scene.roots) {
    out += "root " + r.name;
    for (int k = 0; k < r.size(); ++k) out += " %" + std::to_string(r.nodes[static_cast<size_t>(k)]);
    out += "\n";
  }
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
