#include "host_uniforms.h"

#include <cmath>

#include "interp.h"
#include "tape.h"

namespace sdf {

// Nodes that do not read p, in one tape evaluated once in double at this
// frame's time and params: one value per node, in order.
static std::vector<double> frame_values(const Scene& scene, const std::vector<NodeId>& nodes, const FrameInputs& frame) {
  std::vector<double> values(nodes.size(), 0.0);
  if (nodes.empty()) return values;
  std::vector<double*> outs;
  for (double& v : values) outs.push_back(&v);
  Tape tape = make_tape(scene.ir, nodes);
  Evaluator<double> ev(tape);
  ev.set_time(frame.time);
  for (size_t p = 0; p < frame.params.size(); ++p) ev.set_param(p, frame.params[p]);
  double zero = 0;
  ev.eval_all(&zero, &zero, &zero, 1, outs.data());
  return values;
}

// Every per-frame root in one tape, evaluated once (they do not read p).
std::vector<std::vector<double>> frame_root_values(const Scene& scene, const FrameInputs& frame) {
  std::vector<std::vector<double>> out(scene.roots.size());
  std::vector<NodeId> nodes;
  std::vector<size_t> frame_roots;
  for (size_t i = 1; i < scene.roots.size(); ++i) {
    const Root& r = scene.roots[i];
    if (scene.is_field(r)) continue;
    frame_roots.push_back(i);
    for (int k = 0; k < r.size(); ++k) nodes.push_back(r.nodes[static_cast<size_t>(k)]);
  }
  std::vector<double> values = frame_values(scene, nodes, frame);
  auto next = values.begin();
  for (size_t i : frame_roots) {
    auto n = static_cast<std::ptrdiff_t>(scene.roots[i].size());
    out[i].assign(next, next + n);
    next += n;
  }
  return out;
}

// The hoisted nodes the interface names, in one tape evaluated once: by node id.
static std::vector<std::pair<uint32_t, double>> hoisted_values(const ShaderInterface& iface, const Scene& scene,
                                                              const FrameInputs& frame) {
  std::vector<NodeId> nodes;
  for (const UniformDecl& u : iface.uniforms)
    if (u.source == UniformSource::Hoisted && u.index < scene.ir.size()) nodes.push_back(u.index);
  std::vector<double> values = frame_values(scene, nodes, frame);
  std::vector<std::pair<uint32_t, double>> out;
  for (size_t k = 0; k < nodes.size(); ++k) out.push_back({nodes[k], values[k]});
  return out;
}

std::vector<CoarseTimeRead> coarse_time_reads(const Scene& scene, const std::vector<NodeId>& results,
                                              const FrameInputs& frame) {
  const Ir& ir = scene.ir;
  std::vector<char> live = ir.reached(results), reads_t(ir.size(), 0);
  std::vector<std::pair<NodeId, NodeId>> reads;  // (per-point node, fixed operand of t)
  for (NodeId i = 0; i < ir.size(); ++i) {
    const Node& n = ir.node(i);
    const NodeId ops[3] = {n.a, n.b, n.c};
    int arity = op_info(n.op).arity;
    reads_t[i] = n.op == Op::Time;
    for (int k = 0; k < arity; ++k) reads_t[i] |= reads_t[ops[k]];
    if (!live[i] || !ir.varies(i)) continue;
    for (int k = 0; k < arity; ++k)
      if (reads_t[ops[k]] && !ir.varies(ops[k])) reads.push_back({i, ops[k]});
  }
  std::vector<NodeId> operands;
  for (auto [node, op] : reads) operands.push_back(op);
  std::vector<double> values = frame_values(scene, operands, frame);
  std::vector<CoarseTimeRead> out;
  for (size_t k = 0; k < reads.size(); ++k)
    if (std::fabs(values[k]) >= kCoarseTime) out.push_back({reads[k].first, values[k]});
  return out;
}

std::vector<UniformValue> host_uniforms(const ShaderInterface& iface, const Scene& scene, const FrameInputs& frame) {
  std::vector<UniformValue> out;
  std::vector<std::vector<double>> roots;
  std::vector<std::pair<uint32_t, double>> hoisted;
  bool hoisted_done = false;
  for (const UniformDecl& u : iface.uniforms) {
    switch (u.source) {
      case UniformSource::Resolution:
      case UniformSource::Points:
      case UniformSource::Table: break;  // the GL runtime's
      case UniformSource::Time: out.push_back({.name = u.name, .v = {static_cast<float>(frame.time)}}); break;
      case UniformSource::Param:
        if (u.index < frame.params.size())
          out.push_back({.name = u.name, .v = {static_cast<float>(frame.params[u.index])}});
        break;
      case UniformSource::Root: {
        if (roots.empty()) roots = frame_root_values(scene, frame);
        const std::vector<double>& v = roots[u.index];
        UniformValue val{.name = u.name, .size = static_cast<int>(v.size())};
        for (size_t k = 0; k < v.size(); ++k) val.v[k] = static_cast<float>(v[k]);
        out.push_back(val);
        break;
      }
      case UniformSource::Hoisted:
        if (!hoisted_done) hoisted = hoisted_values(iface, scene, frame);
        hoisted_done = true;
        for (auto [node, v] : hoisted)
          if (node == u.index) out.push_back({.name = u.name, .v = {static_cast<float>(v)}});
        break;
      case UniformSource::Setting:
        if (frame.setting)
          if (auto v = frame.setting(u)) out.push_back(*v);
        break;
    }
  }
  return out;
}

}  // namespace sdf
