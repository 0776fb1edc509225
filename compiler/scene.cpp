#include "scene.h"

namespace sdf {

const Root* Scene::find_root(std::string_view name) const {
  for (const Root& r : roots)
    if (r.name == name) return &r;
  return nullptr;
}

bool Scene::is_field(const Root& root) const {
  // Operands have smaller ids than their users: one backward sweep marks
  // everything the root reaches.
  const auto& nodes = ir.nodes();
  std::vector<char> live(nodes.size(), 0);
  for (int k = 0; k < root.size(); ++k) live[root.nodes[static_cast<size_t>(k)]] = 1;
  for (size_t i = nodes.size(); i-- > 0;) {
    if (!live[i]) continue;
    const Node& n = nodes[i];
    if (n.op == Op::X || n.op == Op::Y || n.op == Op::Z) return true;
    int arity = op_info(n.op).arity;
    if (arity > 0) live[n.a] = 1;
    if (arity > 1) live[n.b] = 1;
    if (arity > 2) live[n.c] = 1;
  }
  return false;
}

std::vector<NodeId> Scene::root_nodes() const {
  std::vector<NodeId> out;
  for (const Root& r : roots)
    for (int k = 0; k < r.size(); ++k) out.push_back(r.nodes[static_cast<size_t>(k)]);
  return out;
}

std::vector<std::string> Scene::param_names() const {
  std::vector<std::string> names;
  for (const ParamInfo& p : params) names.push_back(p.name);
  return names;
}

bool Scene::uses_time() const {
  for (const Node& n : ir.nodes())
    if (n.op == Op::Time) return true;
  return false;
}

}  // namespace sdf
