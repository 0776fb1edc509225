#include "relative.h"

#include <algorithm>
#include <cmath>

namespace sdf::render {
namespace {

Vec3 minus(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// The replayed arena and the new id of every node of the old one.
struct Replay {
  Ir ir;
  std::vector<NodeId> id;
};

Replay replay(const Scene& scene, const Vec3& o, double reach) {
  Replay r{Ir(scene.ir.limits()), std::vector<NodeId>(scene.ir.size(), 0)};
  if (reach < 0x1p60) r.ir.set_point_range(reach);
  r.ir.set_affine_folding(o != Vec3{0, 0, 0});  // about the world origin the replay keeps the scene's roundings
  for (size_t i = 0; i < scene.params.size(); ++i)
    r.ir.set_param_range(static_cast<uint32_t>(i), scene.params[i].lo, scene.params[i].hi);
  auto shifted = [&](Op leaf, double offset) { return r.ir.make(Op::Add, r.ir.input(leaf), r.ir.constant(offset)); };
  for (size_t i = 0; i < scene.ir.size(); ++i) {
    const Node& n = scene.ir.node(static_cast<NodeId>(i));
    const std::array<NodeId, 3>* point = scene.ir.exact_point(static_cast<NodeId>(i));
    NodeId& out = r.id[i];
    switch (n.op) {
      case Op::Const: out = r.ir.constant(n.value); break;
      case Op::X: out = shifted(Op::X, o[0]); break;
      case Op::Y: out = shifted(Op::Y, o[1]); break;
      case Op::Z: out = shifted(Op::Z, o[2]); break;
      case Op::Time: out = r.ir.input(Op::Time); break;
      case Op::Param: out = r.ir.param(static_cast<uint32_t>(n.value)); break;
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
        out = r.ir.make(n.op, r.id[n.a], r.id[n.b], r.id[n.c]);
        break;
    }
    if (point) {
      std::array<NodeId, 3> q;
      for (size_t k = 0; k < 3; ++k) q[k] = (*point)[k] == Ir::kNoNode ? Ir::kNoNode : r.id[(*point)[k]];
      r.ir.mark_exact(out, q);
    }
  }
  return r;
}

// Below this the float operand of a noise keeps 2^-13 of a lattice cell.
constexpr double kFarLattice = 1024;

// v = local + w, w what sums and scales by a constant add to local.
struct Offset {
  NodeId local;
  double w;
};

Offset split_offset(Ir& ir, NodeId v) {
  const Node n = ir.node(v);
  if ((n.op != Op::Add && n.op != Op::Sub && n.op != Op::Mul) || !ir.is_const(n.b)) return {v, 0};
  Offset o = split_offset(ir, n.a);
  double c = ir.const_value(n.b);
  if (n.op == Op::Mul) return o.w == 0 ? Offset{v, 0} : Offset{ir.make(Op::Mul, o.local, n.b), o.w * c};
  return {o.local, n.op == Op::Add ? o.w + c : o.w - c};
}

// One axis of a far noise: the lattice coordinates below and above the
// point, and the fade of its fraction (ops.h, cpu::noise).
struct Axis {
  NodeId lo, hi, fade;
};

Axis far_axis(Ir& ir, const Offset& o) {
  double k = static_cast<double>(static_cast<float>(std::floor(o.w)));  // whole, and a float
  NodeId q = ir.make(Op::Add, o.local, ir.constant(o.w - k)), big = ir.constant(k);
  NodeId lo = ir.make(Op::Add, ir.make(Op::Floor, q), big);
  NodeId hi = ir.make(Op::Sub, big, ir.make(Op::Floor, ir.make(Op::Neg, q)));  // K + ceil: no sum for Ir to regroup
  NodeId u = ir.make(Op::Fract, q);
  NodeId fade = ir.make(Op::Mul, ir.make(Op::Mul, u, u), ir.make(Op::Sub, ir.constant(3), ir.make(Op::Mul, ir.constant(2), u)));
  return {lo, hi, fade};
}

// noise(x, y, z) in the new arena through its corners, or kNoNode where
// no operand is far.
NodeId far_noise(Ir& ir, NodeId x, NodeId y, NodeId z) {
  Offset o[3] = {split_offset(ir, x), split_offset(ir, y), split_offset(ir, z)};
  bool far = false, finite = true;
  for (const Offset& a : o) far |= std::fabs(a.w) >= kFarLattice, finite &= std::isfinite(a.w);
  if (!far || !finite) return Ir::kNoNode;
  Axis a = far_axis(ir, o[0]), b = far_axis(ir, o[1]), c = far_axis(ir, o[2]);
  auto lerp = [&](NodeId p, NodeId q, NodeId s) { return ir.make(Op::Add, p, ir.make(Op::Mul, ir.make(Op::Sub, q, p), s)); };
  auto row = [&](NodeId py, NodeId pz) {
    return lerp(ir.make(Op::Corner, a.lo, py, pz), ir.make(Op::Corner, a.hi, py, pz), a.fade);
  };
  NodeId n0 = lerp(row(b.lo, c.lo), row(b.hi, c.lo), b.fade);
  NodeId n1 = lerp(row(b.lo, c.hi), row(b.hi, c.hi), b.fade);
  return lerp(n0, n1, c.fade);
}

}  // namespace

Scene far_noise_scene(const Scene& scene) {
  Ir ir(scene.ir.limits());
  for (NodeId i = 0; i < scene.ir.size(); ++i)  // the point's range, as relative_scene set it
    if (scene.ir.node(i).op == Op::X && scene.ir.range(i).hi < 0x1p60) ir.set_point_range(scene.ir.range(i).hi);
  for (size_t i = 0; i < scene.params.size(); ++i)
    ir.set_param_range(static_cast<uint32_t>(i), scene.params[i].lo, scene.params[i].hi);
  std::vector<NodeId> id(scene.ir.size(), 0);
  bool changed = false;
  for (size_t i = 0; i < scene.ir.size(); ++i) {
    const Node& n = scene.ir.node(static_cast<NodeId>(i));
    if (op_info(n.op).leaf) id[i] = n.op == Op::Const ? ir.constant(n.value) : n.op == Op::Param ? ir.param(static_cast<uint32_t>(n.value)) : ir.input(n.op);
    else if (NodeId f = n.op == Op::Noise ? far_noise(ir, id[n.a], id[n.b], id[n.c]) : Ir::kNoNode; f != Ir::kNoNode)
      id[i] = f, changed = true;
    else id[i] = ir.make(n.op, id[n.a], id[n.b], id[n.c]);
    if (const std::array<NodeId, 3>* point = scene.ir.exact_point(static_cast<NodeId>(i))) {
      std::array<NodeId, 3> q;
      for (size_t k = 0; k < 3; ++k) q[k] = (*point)[k] == Ir::kNoNode ? Ir::kNoNode : id[(*point)[k]];
      ir.mark_exact(id[i], q);
    }
  }
  if (!changed || ir.overflowed()) return scene;
  return replayed_scene(scene, ir, id);
}

Vec3 render_origin(const RenderSettings& first) {
  Vec3 o{};
  for (size_t i = 0; i < 3; ++i) {
    double e = first.camera.eye[i];
    o[i] = std::isfinite(e) ? std::round(e / kOriginGrid) * kOriginGrid : 0.0;
  }
  return o;
}

double render_reach(const RenderSettings& world, const Vec3& origin) {
  auto dist = [&](const Vec3& p) { return std::hypot(std::hypot(p[0] - origin[0], p[1] - origin[1]), p[2] - origin[2]); };
  double lights = 0;
  for (const Light& l : world.lights)
    if (l.kind == Light::Kind::Point) lights = std::max(lights, dist(l.position));
  double r = 4 * (dist(world.camera.eye) + 2 * world.march.far + lights + 16);
  return std::isfinite(r) ? r : INFINITY;
}

Scene relative_scene(const Scene& scene, const Vec3& origin, double reach) {
  if (origin == Vec3{0, 0, 0} && !(reach < 0x1p60)) return scene;
  Replay r = replay(scene, origin, reach);
  if (r.ir.overflowed()) return scene;
  return replayed_scene(scene, r.ir, r.id);
}

Scene replayed_scene(const Scene& scene, const Ir& ir, const std::vector<NodeId>& id, NodeId distance) {
  // Compacted from the roots, as the checker does: what the replay left
  // unreached goes, and the numbering is canonical again.
  Scene out{.ir = Ir(), .roots = scene.roots, .params = scene.params, .node_span = {}};
  std::vector<NodeId> ids, remap;
  for (const Root& root : out.roots)
    for (int k = 0; k < root.size(); ++k) ids.push_back(id[root.nodes[static_cast<size_t>(k)]]);
  if (distance != Ir::kNoNode) ids[0] = distance;
  out.ir = ir.compact(ids, &remap);
  // the loop marks, through the replay's table and the compaction (Ir::LoopMark)
  for (Ir::LoopMark& m : Ir::mapped_marks(Ir::mapped_marks(scene.ir.loop_marks(), id), remap)) out.ir.mark_loop(std::move(m));
  size_t next = 0;
  for (Root& root : out.roots)
    for (int k = 0; k < root.size(); ++k) root.nodes[static_cast<size_t>(k)] = ids[next++];
  out.node_span.assign(out.ir.size(), Span{0, 0});
  std::vector<char> spanned(out.ir.size(), 0);
  for (size_t old = 0; old < id.size() && old < scene.node_span.size(); ++old) {
    NodeId now = remap[id[old]];
    if (now == Ir::kNoNode || spanned[now]) continue;  // the first node that made it names it
    out.node_span[now] = scene.node_span[old];
    spanned[now] = 1;
  }
  out.octaves = remap_octaves(remap_octaves(scene.octaves, id), remap);
  return out;
}

double world_scale(const Scene& scene) {
  // gain[i] > 0: node i is an affine map of the point with constant
  // coefficients (what Ir's affine folding gathers), gain[i] its largest
  // coefficient; a constant c added to one that the distance reads is a
  // position the field computes with, c / gain in the point's own units
  // (scale(s, 1e-20) reads x / 1e-20 - 0.9: a position of 9e-21).
  const Ir& ir = scene.ir;
  std::vector<char> live = ir.reached({scene.distance()});
  std::vector<double> gain(ir.size(), 0);
  double w = 0;
  for (size_t i = 0; i < ir.size(); ++i) {
    const Node& n = ir.node(static_cast<NodeId>(i));
    switch (n.op) {
      case Op::X: case Op::Y: case Op::Z: gain[i] = 1; break;
      case Op::Neg: gain[i] = gain[n.a]; break;
      case Op::Mul: case Op::Div: {
        double k = ir.is_const(n.b) ? std::fabs(ir.const_value(n.b)) : 0;
        gain[i] = n.op == Op::Mul ? gain[n.a] * k : (k > 0 ? gain[n.a] / k : 0);
        if (!std::isfinite(gain[i])) gain[i] = 0;
        break;
      }
      case Op::Add: case Op::Sub: {
        bool ka = ir.is_const(n.a), kb = ir.is_const(n.b);
        bool affine = (gain[n.a] > 0 || ka) && (gain[n.b] > 0 || kb) && !(ka && kb);
        gain[i] = affine ? std::max(gain[n.a], gain[n.b]) : 0;
        if (affine && live[i] && (ka || kb)) w = std::max(w, std::fabs(ir.const_value(ka ? n.a : n.b)) / gain[i]);
        break;
      }
      default: break;
    }
  }
  return w;
}

RenderSettings relative_settings(const RenderSettings& settings, const Vec3& origin, const Scene& relative) {
  RenderSettings s = settings;
  s.world_scale = world_scale(relative);
  if (s.march.lipschitz >= 1) s.march.step_scale /= s.march.lipschitz;  // the override of the derived bounds
  s.camera.eye = minus(settings.camera.eye, origin);
  s.camera.target = minus(settings.camera.target, origin);
  for (Light& l : s.lights) l.position = minus(l.position, origin);
  return s;
}

}  // namespace sdf::render
