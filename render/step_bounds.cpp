#include "step_bounds.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "detail.h"
#include "framing.h"
#include "interp.h"
#include "relative.h"
#include "source.h"
#include "tape.h"

namespace sdf::render {
namespace {

constexpr int kGrid = 4;            // cells per axis of a part's local bounds
constexpr double kLocalFrom = 1.5;  // a part's box bound from which they are worth their selects
constexpr double kWiden = 0.5;      // each cell widened by this many cells: the step's cap there

Scene part_scene(const Scene& scene, NodeId part) {
  Scene sub{.ir = scene.ir, .roots = {Root{.name = "distance", .type = Type::Float, .nodes = {part, 0, 0}}},
            .params = scene.params, .node_span = scene.node_span};
  return sub;
}

double value_at(const Scene& scene, NodeId part, const FrameInputs& frame, const Vec3& p) {
  Tape tape = make_tape(scene.ir, part);
  Evaluator<double> ev(tape);
  ev.set_time(frame.time);
  for (size_t i = 0; i < frame.params.size(); ++i) ev.set_param(i, frame.params[i]);
  double x = p[0], y = p[1], z = p[2], d = 0;
  ev.eval(&x, &y, &z, 1, &d);
  return d;
}

// The distance less `off` as the march may step it: mins, maxes and
// negations kept, and a smooth min of a and b read as the min of a - c and
// b - c, c the largest value of its correction (its surface lies where
// min(a, b) <= c, so the union of those two surfaces' insides holds it,
// and a step to the nearer of them is sound), or by the smooth min's own
// bound, whichever is larger; a smooth min bounded by 1 needs neither, and
// one with no finite bound is a part.
// Other nodes are parts: n - off. Below kMaxSkeletonDepth nothing is
// opened (a union of thousands of members is a chain of mins that deep).
constexpr int kMaxSkeletonDepth = 256;

// Whether n is a smooth min the skeleton opens.
bool opens(const Ir& ir, const Lipschitz& l, NodeId n, NodeId& a, NodeId& b, NodeId& corr) {
  return n < l.range.size() && l.bound(n) > 1 + kUnitSlack && l.bound(n) < INFINITY && smooth_min_of(ir, n, a, b, corr) &&
         l.range[corr].finite() && l.range[corr].hi >= 0;
}

// Whether the spine below root (mins, maxes, negations, walked without
// recursion) has a smooth min to open.
bool has_opening(const Ir& ir, const Lipschitz& l, NodeId root) {
  std::vector<NodeId> stack{root};
  std::vector<char> seen(ir.size(), 0);
  NodeId a = 0, b = 0, corr = 0;
  while (!stack.empty()) {
    NodeId id = stack.back();
    stack.pop_back();
    if (seen[id]) continue;
    seen[id] = 1;
    const Node& n = ir.node(id);
    if (n.op == Op::Min || n.op == Op::Max) stack.insert(stack.end(), {n.a, n.b});
    else if (n.op == Op::Neg) stack.push_back(n.a);
    else if (opens(ir, l, id, a, b, corr)) return true;
  }
  return false;
}

NodeId skeleton(Ir& ir, const Lipschitz& l, NodeId n, double off, int depth = 0) {
  Node node = ir.node(n);
  NodeId a = 0, b = 0, corr = 0;
  auto self = [&] { return off == 0 ? n : ir.make(Op::Sub, n, ir.constant(off)); };
  if (depth > kMaxSkeletonDepth) return self();
  if (node.op == Op::Min || node.op == Op::Max) {
    NodeId x = skeleton(ir, l, node.a, off, depth + 1), y = skeleton(ir, l, node.b, off, depth + 1);
    return x == node.a && y == node.b && off == 0 ? n : ir.make(node.op, x, y);
  }
  if (node.op == Op::Neg) {
    NodeId x = skeleton(ir, l, node.a, -off, depth + 1);
    return x == node.a && off == 0 ? n : ir.make(Op::Neg, x);
  }
  if (opens(ir, l, n, a, b, corr)) {
    double c = off + l.range[corr].hi;
    NodeId opened = ir.make(Op::Min, skeleton(ir, l, a, c, depth + 1), skeleton(ir, l, b, c, depth + 1));
    // within c of an operand's surface the opened bound is 0 or less: there
    // the smooth min's own bound (its gradient is a convex combination of
    // its operands') keeps the march moving
    return ir.make(Op::Max, opened, ir.make(Op::Mul, self(), ir.constant(1 / std::max(1.0, l.bound(n)))));
  }
  return self();
}

// Where the part came from in the scene: its own span, or (a part the
// skeleton made, n - c) its operand's.
Span span_of(const Scene& s, NodeId n) {
  Span at = n < s.node_span.size() ? s.node_span[n] : Span{0, 0};
  if (at.end > at.begin || s.ir.node(n).op != Op::Sub) return at;
  NodeId a = s.ir.node(n).a;
  return a < s.node_span.size() ? s.node_span[a] : at;
}

// The part's bounds over kGrid^3 cells of its box, each widened by kWiden
// of the largest cell side (BoundedPart::grid), when some cell's is well
// below the box's.
void local_bounds(const Ir& ir, const FrameInputs& frame, BoundedPart& b) {
  if (b.bound < kLocalFrom) return;
  const Interval* axes[3] = {&b.box.x, &b.box.y, &b.box.z};
  double cell[3], reach = 0;
  for (int a = 0; a < 3; ++a) reach = std::max(reach, (cell[a] = (axes[a]->hi - axes[a]->lo) / kGrid) * kWiden);
  std::vector<double> bounds;
  double least = INFINITY;
  for (int z = 0; z < kGrid; ++z)
    for (int y = 0; y < kGrid; ++y)
      for (int x = 0; x < kGrid; ++x) {
        int at[3] = {x, y, z};
        Interval side[3];
        for (int a = 0; a < 3; ++a)
          side[a] = {axes[a]->lo + cell[a] * at[a] - reach, axes[a]->lo + cell[a] * (at[a] + 1) + reach};
        Box box{side[0], side[1], side[2]};
        box.with_params(frame.params);
        bounds.push_back(std::min(b.bound, lipschitz(ir, box).bound(b.part)));
        least = std::min(least, bounds.back());
      }
  if (!(least < 0.8 * b.bound)) return;
  b.grid = kGrid;
  b.reach = reach;
  b.cell_bound = std::move(bounds);
}

// The least offset the part adds to the coordinate `axis` where it reads
// it, in the point's units: x + k and s x + s k (Ir's affine folding
// spreads a scale over a translation, fbm's p * 3) read k, x - k and
// s x - s k read -k, any other read (x or s x as an operand of anything
// else) 0; 0 when the part never reads it.
double read_offset(const Ir& ir, NodeId part, Op axis) {
  std::vector<char> live = ir.reached({part});
  // scale[v]: s where node v is the axis times the constant s (through
  // products, quotients and negations: fbm's octaves scale a scaled point),
  // else 0.
  std::vector<double> scale(ir.size(), 0.0);
  for (size_t i = 0; i < ir.size(); ++i) {
    const Node& m = ir.node(static_cast<NodeId>(i));
    double k = m.op == Op::Mul || m.op == Op::Div ? (ir.is_const(m.b) ? ir.const_value(m.b) : 0) : 0;
    if (m.op == axis) scale[i] = 1;
    if (m.op == Op::Neg) scale[i] = -scale[m.a];
    if (m.op == Op::Mul) scale[i] = scale[m.a] * k;
    if (m.op == Op::Div && k != 0) scale[i] = scale[m.a] / k;
    if (!std::isfinite(scale[i])) scale[i] = 0;
  }
  auto scale_of = [&](NodeId v) { return scale[v]; };
  double least = INFINITY;
  for (size_t i = 0; i < live.size(); ++i) {
    if (!live[i] || scale_of(static_cast<NodeId>(i)) != 0) continue;  // a scaled read is read by its users
    const Node& n = ir.node(static_cast<NodeId>(i));
    const NodeId ops[3] = {n.a, n.b, n.c};
    for (int j = 0; j < op_info(n.op).arity; ++j) {
      double s = scale_of(ops[j]);
      if (s == 0) continue;
      NodeId other = j == 0 ? n.b : n.a;
      double k = 0;
      if (n.op == Op::Add && ir.is_const(other)) k = ir.const_value(other) / s;
      if (n.op == Op::Sub && j == 0 && ir.is_const(n.b)) k = -ir.const_value(n.b) / s;
      if (std::isfinite(k)) least = std::min(least, k);
    }
  }
  return std::isfinite(least) ? least : 0.0;
}

// The part's surface found by the framing search with the part's own
// offsets taken out: the search runs on part(q - c), c its read_offset per
// axis, and its box is moved back by c. A part moved by D (and the render
// origin with it) reads the same offsets each plus D, so the part searched,
// its offsets less c, is the same wherever it is, and so is the box found,
// moved with it: the step does not depend on where the scene is. (The
// search's octree is fixed about 0, and a box found on the part as it is
// would follow the part's place among the octree's cells.)
Framing part_surface(const Scene& scene, NodeId part, const FrameInputs& frame) {
  Vec3 c{read_offset(scene.ir, part, Op::X), read_offset(scene.ir, part, Op::Y), read_offset(scene.ir, part, Op::Z)};
  Vec3 minus_c{-c[0], -c[1], -c[2]};
  Framing f = frame_scene(relative_scene(part_scene(scene, part), minus_c), frame, 1.0);
  for (size_t i = 0; i < 3; ++i) {
    f.lo[i] -= c[i];
    f.hi[i] -= c[i];
  }
  return f;
}

// The part bounded over the reach (no box), with its shell.
BoundedPart over_reach(const Ir& ir, NodeId part, const Lipschitz& whole) {
  BoundedPart b{.part = part, .bound = whole.bound(part), .box = {}, .margin = 0};
  shell_of(ir, whole, b);
  return b;
}

// The part bounded in the box around its surface (a margin > 0), with its
// shell and local bounds, or over the reach (no box).
BoundedPart bound_part(const Scene& scene, NodeId part, const Lipschitz& whole, const FrameInputs& frame) {
  BoundedPart b = over_reach(scene.ir, part, whole);
  // Outside its box the guard answers for the part: not where it may be NaN
  // (sdfc's NaN rule shows that as an error, which the box would hide).
  if (whole.range[part].nan) return b;
  Framing f = part_surface(scene, part, frame);
  if (!f.found || f.infinite) return b;  // the box would not hold all of its surface
  double size = 0;
  for (size_t i = 0; i < 3; ++i) size = std::max(size, f.hi[i] - f.lo[i]);
  double margin = 0.02 * size + 1e-3, widen = 0.04 * size + 2 * margin;
  Vec3 lo{}, hi{}, away{};
  for (size_t i = 0; i < 3; ++i) {
    lo[i] = f.lo[i] - widen;
    hi[i] = f.hi[i] + widen;
    away[i] = hi[i] + 4 * size + 1;
  }
  if (!(value_at(scene, part, frame, away) > 0)) return b;  // a solid that is outside its surface's box
  Box box{{lo[0], hi[0]}, {lo[1], hi[1]}, {lo[2], hi[2]}};
  box.with_params(frame.params);
  Lipschitz near = lipschitz(scene.ir, box);
  if (!(near.bound(part) < INFINITY)) return b;
  BoundedPart in{.part = part, .bound = std::max(1.0, near.bound(part)), .box = box, .margin = margin};
  shell_of(scene.ir, near, in);
  local_bounds(scene.ir, frame, in);
  return in;
}

}  // namespace

Scene bounded_scene(const Scene& relative, const RenderSettings& settings, const FrameInputs& frame, double reach,
                    StepReport* report) {
  StepReport local;
  StepReport& r = report ? *report : local;
  r = StepReport{};
  if (settings.march.lipschitz >= 1) {
    r.overridden = true;
    return relative;
  }
  NodeId d = relative.distance();
  Box over_reach_box = Box::cube(std::min(reach, 1e30)).with_params(frame.params);
  Lipschitz whole = lipschitz(relative.ir, over_reach_box);
  r.whole = whole.bound(d);
  r.cls = whole.cls[d];
  // The march's own spine (skeleton): the scene's, its smooth unions opened.
  Scene work = relative;
  NodeId spine = has_opening(work.ir, whole, d) ? skeleton(work.ir, whole, d, 0) : d;
  if (spine != d) {
    work.node_span.resize(work.ir.size(), Span{0, 0});
    whole = lipschitz(work.ir, over_reach_box);
  }
  const Ir& ir = work.ir;
  std::vector<NodeId> over = over_parts(ir, spine, whole);
  if (over.empty() && spine == d) return relative;
  std::vector<BoundedPart> parts;
  for (size_t i = 0; i < over.size(); ++i) {
    BoundedPart b = i < kMaxBoundedParts ? bound_part(work, over[i], whole, frame) : over_reach(ir, over[i], whole);
    StepPart said{.span = span_of(work, over[i]), .bound = b.bound, .guarded = b.margin > 0,
                  .unbounded = !(b.bound < INFINITY), .lo = {b.box.x.lo, b.box.y.lo, b.box.z.lo},
                  .hi = {b.box.x.hi, b.box.y.hi, b.box.z.hi}, .shell = b.core != Ir::kNoNode, .core_bound = b.core_bound, .grid = b.grid};
    if (b.grid) {
      said.cell_lo = *std::min_element(b.cell_bound.begin(), b.cell_bound.end());
      said.cell_hi = *std::max_element(b.cell_bound.begin(), b.cell_bound.end());
    }
    r.parts.push_back(said);
    if (!said.unbounded) parts.push_back(b);
  }
  Ir grown = ir;
  NodeId root = step_field(grown, spine, parts);
  if (root == d) return relative;
  Scene marched = relative;
  marched.roots.push_back(Root{.name = kMarchRoot, .type = Type::Vec2, .nodes = {d, root, 0}});
  std::vector<NodeId> id(grown.size());
  for (NodeId i = 0; i < grown.size(); ++i) id[i] = i;
  return replayed_scene(marched, grown, id);
}

Scene drawn_scene(const Scene& world, const RenderSettings& settings, const FrameInputs& frame, int height,
                  const Vec3& origin, double reach, StepReport* report) {
  Scene rel = relative_scene(detail_scene(world, settings, height, frame), origin, reach);
  return far_noise_scene(bounded_scene(rel, settings, frame, reach, report));
}

const Root* march_root(const Scene& drawn) { return drawn.find_root(kMarchRoot); }

namespace {
// "at bytes B..E": a span as trace names it (the driver's located() spells
// it FILE:LINE:COL 'text').
std::string where(Span s) { return "at bytes " + std::to_string(s.begin) + ".." + std::to_string(s.end); }

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Two parts of one expression (the copies of a repeat's neighbours, the
// sides of a mirror) as one: the weaker of each claim, the union of the boxes.
void merge_into(StepPart& a, const StepPart& b) {
  a.bound = std::max(a.bound, b.bound), a.core_bound = std::max(a.core_bound, b.core_bound);
  a.unbounded |= b.unbounded, a.guarded &= b.guarded, a.shell &= b.shell;
  for (int k = 0; k < 3; ++k) a.lo[k] = std::min(a.lo[k], b.lo[k]), a.hi[k] = std::max(a.hi[k], b.hi[k]);
  a.cell_lo = a.grid && b.grid ? std::min(a.cell_lo, b.cell_lo) : 0, a.cell_hi = std::max(a.cell_hi, b.cell_hi);
  a.grid = a.grid && b.grid ? std::max(a.grid, b.grid) : 0;
}

// The report's parts with one entry per span of the scene, in first-seen
// order, and how many parts each stands for.
std::vector<std::pair<StepPart, size_t>> parts_by_span(const std::vector<StepPart>& parts) {
  std::vector<std::pair<StepPart, size_t>> out;
  for (const StepPart& p : parts) {
    auto same = std::find_if(out.begin(), out.end(), [&](const auto& q) {
      return q.first.span.begin == p.span.begin && q.first.span.end == p.span.end;
    });
    if (same == out.end()) out.push_back({p, 1});
    else merge_into(same->first, p), ++same->second;
  }
  return out;
}
}  // namespace

std::vector<std::string> step_report_lines(const StepReport& r) {
  std::vector<std::string> out;
  if (r.overridden) return {"step bounds: render.lipschitz overrides the derived bounds"};
  if (r.parts.empty()) {
    out.push_back(std::string("step bounds: the distance is ") +
                  (r.cls == Exactness::Exact ? "exact" : "a lower bound of the distance") + " (L <= 1): plain steps");
    return out;
  }
  std::vector<std::pair<StepPart, size_t>> parts = parts_by_span(r.parts);
  out.push_back("step bounds: the distance over-estimates by up to " + short_number(r.whole) + " over the reach; " +
                std::to_string(parts.size()) + " part(s) stepped on their own:");
  for (const auto& [p, copies] : parts) {
    std::string line = "  " + where(p.span) + (copies > 1 ? " (" + std::to_string(copies) + " copies)" : "") + ": ";
    if (p.unbounded)
      line += "no finite bound: left as it is (it may overshoot; measure it with sdfc audit and set render.lipschitz)";
    else if (p.guarded) line += "L <= " + short_number(p.bound) + " in " + format_vec(p.lo) + " .. " + format_vec(p.hi);
    else line += "L <= " + short_number(p.bound) + " over the reach (its surface is not finite)";
    if (p.shell) line += "; away from its shell, L <= " + short_number(p.core_bound);
    if (p.grid)
      line += "; over " + std::to_string(p.grid) + "^3 cells of its box, L <= " + short_number(p.cell_lo) + " to " +
              short_number(p.cell_hi);
    out.push_back(line);
  }
  return out;
}

std::vector<std::string> out_of_steps_lines(const StepReport& r, const RenderStats& s) {
  if (s.out_of_steps * 10 <= s.pixels) return {};
  std::string parts;
  for (const auto& [p, copies] : parts_by_span(r.parts))
    if (!p.unbounded && p.bound > 1 + kUnitSlack)
      parts += std::string(parts.empty() ? "" : "; ") + where(p.span) + " by L <= " + short_number(p.bound);
  if (parts.empty()) return {};
  return {"the march is stepped by the parts' own bounds (sound, and L times slower near them): " + parts +
          "; raise render.steps, or loosen the part (a smaller twist, bend or displacement)"};
}

}  // namespace sdf::render
