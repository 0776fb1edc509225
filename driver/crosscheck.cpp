#include "crosscheck.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <random>

#include "error_bound.h"
#include "hoist.h"
#include "interp.h"
#include "tape.h"

namespace sdf::driver {

double float_ulp(double v) {
  auto f = static_cast<float>(std::fabs(v));
  if (!std::isfinite(f)) return INFINITY;
  return static_cast<double>(std::nextafter(f, INFINITY) - f);
}

double point_scale(double reference, const Point& p) {
  double scale = std::fabs(reference);
  for (double c : p) scale = std::max(scale, std::fabs(c));
  return scale;
}

double cross_tolerance(double reference, const Point& p) {
  return std::max(kCrossAbs, kCrossUlps * float_ulp(point_scale(reference, p)));
}

double pair_difference(double a, double b) {
  if (a == b) return 0;  // equal infinities
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b) ? 0 : INFINITY;
  return std::fabs(a - b);
}

bool CrossReport::passed() const {
  for (const PairWorst& w : pairs)
    if (w.over) return false;
  return true;
}

namespace {

Point to_float(const Point& p) {
  return {double(float(p[0])), double(float(p[1])), double(float(p[2]))};
}

// Newton steps toward the surface on the double field (central differences),
// as tests/unit/gl_test.cpp pulls its points; stops where the gradient
// vanishes or the field is not finite.
Point newton(Evaluator<double>& ev, Point p, double h) {
  for (int step = 0; step < 6; ++step) {
    double d = ev.eval_one(p[0], p[1], p[2]), g[3], gg = 0;
    for (int k = 0; k < 3; ++k) {
      Point q = p;
      q[k] += h;
      double up = ev.eval_one(q[0], q[1], q[2]);
      q[k] -= 2 * h;
      g[k] = (up - ev.eval_one(q[0], q[1], q[2])) / (2 * h);
      gg += g[k] * g[k];
    }
    if (!(gg > 1e-12) || !std::isfinite(d)) break;
    for (int k = 0; k < 3; ++k) p[k] -= d * g[k] / gg;
  }
  return p;
}

}  // namespace

std::vector<Point> surface_points(const Scene& s, const FrameInputs& frame, const render::AuditBounds& box, size_t n) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> ev(tape);
  ev.set_time(frame.time);
  ev.set_params(frame.params);
  double size = 0;
  for (int k = 0; k < 3; ++k) size = std::max(size, box.hi[k] - box.lo[k]);
  std::mt19937 rng(7);
  std::vector<Point> out;
  for (size_t i = 0; i < n; ++i) {
    Point p;
    for (int k = 0; k < 3; ++k) p[k] = std::uniform_real_distribution<double>(box.lo[k], box.hi[k])(rng);
    Point q = newton(ev, p, 1e-4 * size);
    out.push_back(to_float(p));
    out.push_back(to_float(q));
    out.push_back(to_float({q[0] + 1e-3 * size, q[1], q[2]}));
    out.push_back(to_float({q[0] - 1e-3 * size, q[1], q[2]}));
  }
  return out;
}

namespace {

// Every node's value at one point, in double and in float as the
// interpreters compute it: hoisted nodes in double, rounded to float for the
// float side; denormals flushed on the float side, as the float interpreter
// and llvmpipe flush them.
struct NodeValues {
  std::vector<double> d;
  std::vector<float> f;
};

float flush(float v) { return std::fabs(v) < FLT_MIN ? std::copysign(0.0f, v) : v; }

double leaf_value(const Node& n, const Point& p, const FrameInputs& frame) {
  switch (n.op) {
    case Op::Const: return n.value;
    case Op::X: return p[0];
    case Op::Y: return p[1];
    case Op::Z: return p[2];
    case Op::Time: return frame.time;
    case Op::Param: return frame.params[static_cast<size_t>(n.value)];
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
      break;  // not a leaf: the caller applies the op
  }
  return 0;
}

NodeValues walk(const Ir& ir, NodeId root, const std::vector<char>& hoisted, const Point& p, const FrameInputs& frame) {
  NodeValues v{std::vector<double>(root + 1), std::vector<float>(root + 1)};
  for (NodeId i = 0; i <= root; ++i) {
    const Node& n = ir.node(i);
    if (op_info(n.op).leaf) {
      v.d[i] = leaf_value(n, p, frame);
      v.f[i] = flush(static_cast<float>(v.d[i]));
      continue;
    }
    v.d[i] = apply_op<double>(n.op, v.d[n.a], v.d[n.b], v.d[n.c]);
    v.f[i] = hoisted[i] ? static_cast<float>(v.d[i]) : apply_op<float>(n.op, v.f[n.a], v.f[n.b], v.f[n.c]);
    v.f[i] = flush(v.f[i]);
  }
  return v;
}

double rel_error(double f, double d) {
  if (std::isnan(f) && std::isnan(d)) return 0;
  if (std::isnan(f) != std::isnan(d)) return INFINITY;
  if (f == d) return 0;
  return d == 0 ? INFINITY : std::fabs(f - d) / std::fabs(d);
}

// The operands of n that carry a value into it: both sides of most ops, the
// picked one of min, max and select (the other does not reach the result).
std::vector<NodeId> carriers(const Node& n, const NodeValues& v) {
  int arity = op_info(n.op).arity;
  if (n.op == Op::Min || n.op == Op::Max) return {v.d[n.a] == apply_op<double>(n.op, v.d[n.a], v.d[n.b], 0) ? n.a : n.b};
  if (n.op == Op::Select) return {v.d[n.a] != 0 ? n.b : n.c};
  std::vector<NodeId> out{n.a};
  if (arity > 1) out.push_back(n.b);
  if (arity > 2) out.push_back(n.c);
  return out;
}

// From the root down the operand with the largest relative error (ties: the
// first), to a node whose operands are leaves or hoisted; returned bottom up.
std::vector<PathStep> error_path(const Ir& ir, NodeId root, const std::vector<char>& hoisted, const NodeValues& v) {
  std::vector<PathStep> path;
  NodeId n = root;
  for (;;) {
    path.push_back({n, v.d[n], v.f[n], rel_error(v.f[n], v.d[n])});
    const Node& node = ir.node(n);
    if (op_info(node.op).leaf || hoisted[n]) break;
    std::optional<NodeId> next;
    double best = -1;
    for (NodeId k : carriers(node, v)) {
      if (op_info(ir.node(k).op).leaf || hoisted[k]) continue;
      double r = rel_error(v.f[k], v.d[k]);
      if (r > best) best = r, next = k;
    }
    if (!next) break;
    n = *next;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

// The first step, bottom up, whose relative error is kJump times the one
// below it (or float's own half ULP, 2^-24, whichever is larger).
void find_amplifier(CrossReport& r) {
  double below = 0;
  for (size_t i = 0; i < r.path.size(); ++i) {
    double floor = std::max(below, std::ldexp(1.0, -24)), jump = r.path[i].rel / floor;
    if (jump >= kJump) {
      r.amplifier = i;
      r.jump = jump;
      return;
    }
    below = r.path[i].rel;
  }
}

bool finite3(double a, double b, double c) { return std::isfinite(a) && std::isfinite(b) && std::isfinite(c); }

// Ops of the per-point code whose finite operands are outside their GPU
// domain at point k (hoisted nodes are the host's, in double). Nodes of one
// op made from one expression (a function called twice) are one miss.
void find_misses(const Scene& s, const std::vector<char>& per_point, const std::vector<char>& hoisted,
                 const NodeValues& v, size_t k, const Point& p, std::vector<DomainMiss>& misses) {
  for (NodeId i = 0; i < v.d.size(); ++i) {
    const Node& n = s.ir.node(i);
    if (!per_point[i] || hoisted[i] || op_info(n.op).leaf) continue;
    double a = v.d[n.a], b = op_info(n.op).arity > 1 ? v.d[n.b] : 0, c = op_info(n.op).arity > 2 ? v.d[n.c] : 0;
    if (!finite3(a, b, c) || in_gpu_domain(n.op, a, b, c)) continue;
    Span span = i < s.node_span.size() ? s.node_span[i] : Span{};
    auto same = [&](const DomainMiss& m) {
      return s.ir.node(m.node).op == n.op && m.span.begin == span.begin && m.span.end == span.end;
    };
    auto it = std::find_if(misses.begin(), misses.end(), same);
    if (it == misses.end())
      it = misses.insert(misses.end(), {.node = i, .span = span, .count = 0, .at = p, .operands = {a, b, c}});
    if (it->last_point != k) ++it->count;
    it->last_point = k;
  }
}

PairWorst compare(const char* name, const std::vector<Point>& pts, const std::vector<PointValues>& vals,
                  double PointValues::*a, double PointValues::*b) {
  PairWorst w{.name = name};
  double worst = -1;
  for (size_t i = 0; i < pts.size(); ++i) {
    double diff = pair_difference(vals[i].*a, vals[i].*b), ref = vals[i].ref;
    double tol = cross_tolerance(std::isfinite(ref) ? ref : 0, pts[i]), ratio = diff / tol;
    w.over += diff > tol;
    if (ratio > worst) {
      worst = ratio;
      w.index = i, w.diff = diff, w.tolerance = tol, w.ulps = diff / float_ulp(ref);
    }
  }
  return w;
}

void evaluate(const Scene& s, const FrameInputs& frame, CrossReport& r, const std::vector<float>* gpu) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> ed(tape);
  Evaluator<float> ef(tape);
  ed.set_time(frame.time);
  ed.set_params(frame.params);
  ef.set_time(frame.time);
  ef.set_params(frame.params);
  r.values.resize(r.points.size());
  for (size_t i = 0; i < r.points.size(); ++i) {
    const Point& p = r.points[i];
    PointValues& v = r.values[i];
    v.ref = ed.eval_one(p[0], p[1], p[2]);
    v.flt = ef.eval_one(float(p[0]), float(p[1]), float(p[2]));
    v.gpu = gpu && i < gpu->size() ? (*gpu)[i] : NAN;
    v.bound = float_error_bound(s.ir, s.distance(), frame.params, p[0], p[1], p[2], frame.time).error;
    if (std::isinf(v.bound) || std::isnan(v.bound)) {
      ++r.unbounded;
    } else {
      r.max_bound = std::max(r.max_bound, v.bound);
      r.beyond_bound += std::fabs(v.flt - v.ref) > v.bound * 1.0001 + 1e-30;
    }
  }
}

}  // namespace

CrossReport crosscheck(const Scene& s, const FrameInputs& frame, std::vector<Point> points,
                       const std::vector<float>* gpu) {
  CrossReport r;
  for (Point& p : points) p = to_float(p);
  r.points = std::move(points);
  r.has_gpu = gpu != nullptr;
  evaluate(s, frame, r, gpu);
  r.pairs.push_back(compare("float - double", r.points, r.values, &PointValues::flt, &PointValues::ref));
  if (gpu) {
    r.pairs.push_back(compare("gpu - double", r.points, r.values, &PointValues::gpu, &PointValues::ref));
    r.pairs.push_back(compare("gpu - float", r.points, r.values, &PointValues::gpu, &PointValues::flt));
  }
  for (size_t k = 1; k < r.pairs.size(); ++k)
    if (r.pairs[k].ratio() > r.pairs[r.worst_pair].ratio()) r.worst_pair = k;
  NodeId root = s.distance();
  std::vector<NodeId> hoisted_ids = hoisted_nodes(s.ir, {root});
  std::vector<char> hoisted(s.ir.size(), 0);
  for (NodeId h : hoisted_ids) hoisted[h] = 1;
  std::vector<char> per_point = per_point_nodes(s.ir, {root}, hoisted_ids);
  for (size_t k = 0; k < r.points.size(); ++k)
    find_misses(s, per_point, hoisted, walk(s.ir, root, hoisted, r.points[k], frame), k, r.points[k], r.misses);
  std::sort(r.misses.begin(), r.misses.end(), [](const DomainMiss& a, const DomainMiss& b) { return a.node < b.node; });
  if (r.points.empty()) return r;
  NodeValues at_worst = walk(s.ir, root, hoisted, r.points[r.worst().index], frame);
  r.path = error_path(s.ir, root, hoisted, at_worst);
  find_amplifier(r);
  return r;
}

}  // namespace sdf::driver
