#include "scene.h"

namespace sdf {

const Root* Scene::find_root(std::string_view name) const {
  for (const Root& r : roots)
    if (r.name == name) return &r;
  return nullptr;
}

bool Scene::is_field(const Root& root) const {
  std::vector<char> live = ir.reached(std::vector<NodeId>(root.nodes.begin(), root.nodes.begin() + root.size()));
  for (size_t i = 0; i < live.size(); ++i) {
    Op op = ir.node(static_cast<NodeId>(i)).op;
    if (live[i] && (op == Op::X || op == Op::Y || op == Op::Z)) return true;
  }
  return false;
}

std::vector<NodeId> Scene::root_nodes() const {
  std::vector<NodeId> out;
  for (const Root& r : roots)
    for (int k = 0; k < r.size(); ++k) out.push_back(r.nodes[static_cast<size_t>(k)]);
  return out;
}

std::vector<double> Scene::param_defaults() const {
  std::vector<double> values;
  for (const ParamInfo& p : params) values.push_back(p.value);
  return values;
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

std::vector<Octave> remap_octaves(const std::vector<Octave>& octaves, const std::vector<NodeId>& remap) {
  std::vector<Octave> out;
  auto moved = [&](NodeId n) { return n < remap.size() ? remap[n] : Ir::kNoNode; };
  for (Octave o : octaves) {
    o.term = moved(o.term);
    bool node_amplitude = o.amplitude != Ir::kNoNode;
    if (node_amplitude) o.amplitude = moved(o.amplitude);
    if (o.term == Ir::kNoNode || (node_amplitude && o.amplitude == Ir::kNoNode)) continue;
    out.push_back(o);
  }
  return out;
}

}  // namespace sdf
