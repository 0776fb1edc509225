#include "detail.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "interp.h"
#include "lipschitz.h"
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

// Per node, the constant by which the nodes above it scale it before it
// meets a non-constant (detail.h: the outer factor): a root's nodes are
// scaled by 1; a negation, a product or quotient with a constant, a sum with
// a constant or a sum within one fbm pass their own factor on, times the
// constant; any other operand counts from 1. The largest over a node's
// users, so a node used twice keeps the detail its larger use shows.
std::vector<double> outer_factors(const Scene& s) {
  const Ir& ir = s.ir;
  std::vector<char> fbm_sum(ir.size(), 0);  // an octave's term or a sum of them
  for (const Octave& o : s.octaves) fbm_sum[o.term] = 1;
  for (size_t i = 0; i < ir.size(); ++i) {
    const Node& n = ir.node(static_cast<NodeId>(i));
    if (n.op == Op::Add && fbm_sum[n.a] && fbm_sum[n.b]) fbm_sum[i] = 1;
  }
  std::vector<double> f(ir.size(), 0);
  auto give = [&](NodeId n, double v) { f[n] = std::max(f[n], v); };
  for (NodeId r : s.root_nodes()) give(r, 1);
  for (size_t i = ir.size(); i-- > 0;) {
    const Node& n = ir.node(static_cast<NodeId>(i));
    if (f[i] == 0 || n.op == Op::Const) continue;
    int arity = op_info(n.op).arity;
    bool ca = arity >= 2 && ir.is_const(n.a), cb = arity >= 2 && ir.is_const(n.b);
    double v = f[i];
    if (n.op == Op::Neg) give(n.a, v);
    else if (n.op == Op::Mul && (ca || cb)) give(ca ? n.b : n.a, v * std::fabs(ir.const_value(ca ? n.a : n.b)));
    else if (n.op == Op::Div && cb) give(n.a, v / std::fabs(ir.const_value(n.b)));
    else if ((n.op == Op::Add || n.op == Op::Sub) && (ca || cb || fbm_sum[i])) {
      if (!ca) give(n.a, v);
      if (!cb) give(n.b, v);
    } else {
      const NodeId ops[3] = {n.a, n.b, n.c};
      for (int j = 0; j < arity; ++j) give(ops[j], 1);
    }
  }
  return f;
}

// The noise node of an octave's term (amplitude * noise, or noise), or
// kNoNode.
NodeId octave_noise(const Ir& ir, NodeId term) {
  const Node& n = ir.node(term);
  if (n.op == Op::Noise) return term;
  if (n.op != Op::Mul) return Ir::kNoNode;
  if (ir.node(n.b).op == Op::Noise) return n.b;
  return ir.node(n.a).op == Op::Noise ? n.a : Ir::kNoNode;
}

// Per octave, its wavelength in world units: noise's cell (1) over the
// largest stretch of its point, the noise node's Lipschitz bound over
// noise's own (lipschitz.h), over all space and the params' ranges;
// INFINITY where that bound is not finite (a twist's stretch grows without
// bound) or the term is not a noise.
std::vector<double> octave_wavelengths(const Scene& s) {
  Ir unit;
  NodeId n = unit.make(Op::Noise, unit.input(Op::X), unit.input(Op::Y), unit.input(Op::Z));
  double l_unit = lipschitz(unit, Box{}).bound(n);
  Lipschitz l = lipschitz(s.ir, Box{});
  std::vector<double> out;
  for (const Octave& o : s.octaves) {
    NodeId noise = octave_noise(s.ir, o.term);
    double b = noise == Ir::kNoNode ? INFINITY : l.bound(noise);
    out.push_back(b > 0 && b < INFINITY ? l_unit / b : INFINITY);
  }
  return out;
}

// The replay: every node made again, octave terms rewritten.
class Rebuild {
 public:
  Rebuild(const Scene& s, const RenderSettings& settings, int height, double nearest)
      : s_(s), d_(settings.detail), k_(footprint_per_distance(settings, height)), nearest_(nearest),
        ir_(s.ir.limits()), id_(s.ir.size(), 0), octave_(s.ir.size(), -1), outer_(outer_factors(s)),
        wavelength_(d_.lod ? octave_wavelengths(s) : std::vector<double>(s.octaves.size(), INFINITY)) {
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
      if (octave_[i] >= 0) id_[i] = rewrite(static_cast<size_t>(octave_[i]), id_[i]);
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
  NodeId rewrite(size_t j, NodeId term) {
    const Octave& o = s_.octaves[j];
    double lambda = wavelength_[j], outer = outer_[o.term] > 0 ? outer_[o.term] : 1;
    bool constant = o.amplitude == Ir::kNoNode;
    double amplitude = std::fabs(o.amplitude_value) * outer;
    if (o.index >= d_.max_octaves || (d_.lod && constant && !moving_ && fade_at(nearest_, lambda, amplitude) <= 0)) {
      changed_ = true;
      return ir_.constant(0);
    }
    if (!d_.lod || !(lambda < INFINITY)) return term;
    changed_ = true;
    NodeId a = constant ? ir_.constant(amplitude)
                        : ir_.make(Op::Mul, ir_.make(Op::Abs, id_[o.amplitude]), ir_.constant(outer));
    // s = max(f / lambda, min(f, kMinSlope lambda) / a), f = k |p - eye|,
    // and w = clamp(2 - 2 s, 0, 1): linear in the distance, so the fade's
    // slope is bounded (2 k / lambda, 2 k / a) and the step bounds stay
    // finite near the eye (lipschitz.h)
    NodeId f = ir_.make(Op::Mul, ir_.constant(k_), distance());
    NodeId by_wave = ir_.make(Op::Mul, f, ir_.constant(kFullWavelength / 2 / lambda));
    NodeId by_size = ir_.make(Op::Div, ir_.make(Op::Min, f, ir_.constant(kMinSlope * lambda)), a);
    NodeId ratio = ir_.make(Op::Max, by_wave, by_size);
    NodeId fade = ir_.make(Op::Sub, ir_.constant(2), ir_.make(Op::Mul, ratio, ir_.constant(2)));
    NodeId w = ir_.make(Op::Min, ir_.make(Op::Max, fade, ir_.constant(0)), ir_.constant(1));
    return ir_.make(Op::Mul, term, w);
  }

  // The fade's weight at distance `at` from the eye (detail.h), in double.
  double fade_at(double at, double lambda, double amplitude) const {
    if (!(lambda < INFINITY)) return 1;
    double f = k_ * at;
    double ratio = std::max(f * (kFullWavelength / 2 / lambda), std::min(f, kMinSlope * lambda) / amplitude);
    return std::clamp(2 - 2 * ratio, 0.0, 1.0);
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
  std::vector<double> outer_;       // by old node: outer_factors()
  std::vector<double> wavelength_;  // by octave: octave_wavelengths()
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
