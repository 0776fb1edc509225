#include "detail.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "interp.h"
#include "relative.h"
#include "tape.h"

namespace sdf::render {
namespace {

// The scene's camera.eye root when it reads the time (an animated camera).
const Root* moving_eye(const Scene& scene) {
  const Root* r = scene.find_root("camera.eye");
  if (!r || r->type != Type::Vec3 || scene.is_field(*r)) return nullptr;
  std::vector<char> live = scene.ir.reached(std::vector<NodeId>(r->nodes.begin(), r->nodes.end()));
  for (size_t i = 0; i < live.size(); ++i)
    if (live[i] && scene.ir.node(static_cast<NodeId>(i)).op == Op::Time) return r;
  return nullptr;
}

// The replay: every node made again, octave terms rewritten.
class Rebuild {
 public:
  Rebuild(const Scene& s, const RenderSettings& settings, int height, double nearest)
      : s_(s), d_(settings.detail), k_(footprint_per_distance(settings, height)), nearest_(nearest),
        ir_(s.ir.limits()), id_(s.ir.size(), 0), octave_(s.ir.size(), -1) {
    for (size_t i = 0; i < s.params.size(); ++i) ir_.set_param_range(static_cast<uint32_t>(i), s.params[i].lo, s.params[i].hi);
    for (size_t j = 0; j < s.octaves.size(); ++j) {
      Op op = s.ir.node(s.octaves[j].term).op;
      if (op == Op::Mul || op == Op::Noise) octave_[s.octaves[j].term] = static_cast<int>(j);  // never a shared leaf
    }
    eye_ = settings.camera.eye;
    moving_ = moving_eye(s);
    // A moving eye's nodes first: the octaves read them, whatever their ids.
    if (!moving_) return;
    std::vector<char> live = s.ir.reached(std::vector<NodeId>(moving_->nodes.begin(), moving_->nodes.end()));
    for (size_t i = 0; i < live.size(); ++i)
      if (live[i]) id_[i] = copy(s.ir.node(static_cast<NodeId>(i)));
  }

  // The rebuilt scene; nullopt when nothing changed or the IR overflowed.
  std::optional<Scene> run() {
    for (size_t i = 0; i < s_.ir.size(); ++i) {
      const Node& n = s_.ir.node(static_cast<NodeId>(i));
      id_[i] = copy(n);
      if (octave_[i] >= 0) id_[i] = rewrite(s_.octaves[static_cast<size_t>(octave_[i])], id_[i]);
      keep_exact_mark(static_cast<NodeId>(i));
    }
    if (!changed_ || ir_.overflowed()) return std::nullopt;
    return replayed_scene(s_, ir_, id_);
  }

 private:
  NodeId copy(const Node& n) {
    switch (n.op) {
      case Op::Const: return ir_.constant(n.value);
      case Op::X:
      case Op::Y:
      case Op::Z:
      case Op::Time: return ir_.input(n.op);
      case Op::Param: return ir_.param(static_cast<uint32_t>(n.value));
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
        break;
    }
    return ir_.make(n.op, id_[n.a], id_[n.b], id_[n.c]);
  }

  // A primitive's exact mark (Ir::mark_exact) on its copy, as the relative
  // replay keeps it: without it the Lipschitz pass bounds a box or a torus
  // by its formula alone (up to 2), so a scene whose material bumps by fbm
  // would step its exact primitives carefully.
  void keep_exact_mark(NodeId old) {
    const std::array<NodeId, 3>* point = s_.ir.exact_point(old);
    if (!point) return;
    std::array<NodeId, 3> q;
    for (size_t k = 0; k < 3; ++k) q[k] = (*point)[k] == Ir::kNoNode ? Ir::kNoNode : id_[(*point)[k]];
    ir_.mark_exact(id_[old], q);
  }

  // An octave's term: dropped by the cap or out of the fade's reach, else
  // faded (detail.h).
  NodeId rewrite(const Octave& o, NodeId term) {
    bool constant = o.amplitude == Ir::kNoNode;
    if (o.index >= d_.max_octaves || (d_.lod && constant && !moving_ && std::fabs(o.amplitude_value) <= k_ * nearest_)) {
      changed_ = true;
      return ir_.constant(0);
    }
    if (!d_.lod) return term;
    changed_ = true;
    NodeId a = ir_.make(Op::Abs, constant ? ir_.constant(o.amplitude_value) : id_[o.amplitude]);
    // footprints per amplitude, s = k |p - eye| / a; w = clamp(2 - 2 s, 0, 1):
    // linear in the distance, so the fade's slope is bounded (2 k / a) and
    // the step bounds stay finite near the eye (lipschitz.h)
    NodeId ratio = ir_.make(Op::Div, ir_.make(Op::Mul, ir_.constant(k_), distance()), a);
    NodeId fade = ir_.make(Op::Sub, ir_.constant(2), ir_.make(Op::Mul, ratio, ir_.constant(2)));
    NodeId w = ir_.make(Op::Min, ir_.make(Op::Max, fade, ir_.constant(0)), ir_.constant(1));
    return ir_.make(Op::Mul, term, w);
  }

  // |p - eye|: one node for every octave.
  NodeId distance() {
    if (dist_ != Ir::kNoNode) return dist_;
    const Op axes[3] = {Op::X, Op::Y, Op::Z};
    NodeId c[3];
    for (size_t i = 0; i < 3; ++i) {
      NodeId e = moving_ ? id_[moving_->nodes[i]] : ir_.constant(eye_[i]);
      c[i] = ir_.make(Op::Sub, ir_.input(axes[i]), e);
    }
    return dist_ = ir_.make(Op::Length, c[0], c[1], c[2]);
  }

  const Scene& s_;
  const Detail& d_;
  double k_, nearest_;
  Ir ir_;
  std::vector<NodeId> id_;
  std::vector<int> octave_;  // by old node: the octave whose term it is, or -1
  Vec3 eye_{};
  const Root* moving_ = nullptr;
  NodeId dist_ = Ir::kNoNode;
  bool changed_ = false;
};

}  // namespace

double footprint_per_distance(const RenderSettings& settings, int height) {
  double rows = std::max(1, height) * std::max(1, settings.aa);
  return 2.0 * std::tan(settings.camera.fov * M_PI / 360.0) / rows;
}

double nearest_distance(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame) {
  if (moving_eye(scene)) return 0;
  Tape tape = make_tape(scene.ir, scene.distance());
  Evaluator<double> field(tape);
  field.set_time(frame.time);
  for (size_t i = 0; i < frame.params.size() && i < scene.params.size(); ++i) field.set_param(i, frame.params[i]);
  const Vec3& e = settings.camera.eye;
  double d = field.eval_one(e[0], e[1], e[2]);
  return std::isfinite(d) && d > 0 ? d / 2 : 0;
}

Scene detail_scene(const Scene& scene, const RenderSettings& settings, int height, double nearest) {
  if (scene.octaves.empty()) return scene;
  std::optional<Scene> out = Rebuild(scene, settings, height, nearest).run();
  return out ? std::move(*out) : scene;
}

Scene detail_scene(const Scene& scene, const RenderSettings& settings, int height, const FrameInputs& frame) {
  if (scene.octaves.empty()) return scene;
  return detail_scene(scene, settings, height, nearest_distance(scene, settings, frame));
}

}  // namespace sdf::render
