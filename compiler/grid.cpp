#include "grid.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>

#include "parallel.h"

namespace sdf {
namespace {

using Vec = std::array<double, 3>;

constexpr int kMaxPasses = 12;
constexpr double kZoomLeaf = 1.0 / 4;    // zooming passes: cells a quarter of the box on each axis
constexpr double kZoomed = 0.25;         // zooming ends once no axis shrinks by this share
constexpr double kAlong = 1.0 / 32;      // the pass by faces: cells a 32nd of the box along the face's axis,
constexpr double kAcross = 1.0 / 4;      // and a quarter across it
constexpr size_t kMembersPerThread = 256;  // a worker for every 256 members (parallel.h worker_count)

// The float at or below v, and at or above it: a float box that holds the
// double one.
float float_down(double v) {
  auto f = static_cast<float>(v);
  return static_cast<double>(f) > v ? std::nextafter(f, -INFINITY) : f;
}
float float_up(double v) {
  auto f = static_cast<float>(v);
  return static_cast<double>(f) < v ? std::nextafter(f, INFINITY) : f;
}
Interval float_hull(const Interval& r) { return {float_down(r.lo), float_up(r.hi), r.nan}; }

struct Cell {
  Vec lo, hi;
};

// The hull of the cells kept so far.
struct Hull {
  Vec lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  bool empty() const { return lo[0] > hi[0]; }
  void add(const Cell& c) {
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c.lo[a]), hi[a] = std::max(hi[a], c.hi[a]);
  }
  bool holds(const Cell& c) const {
    for (int a = 0; a < 3; ++a)
      if (c.lo[a] < lo[a] || c.hi[a] > hi[a]) return false;
    return true;
  }
};

// A member's subtree as a straight-line program over intervals: the nodes
// that do not read the point are evaluated once (over the reach's params and
// time), the others per cell, in the arena's (topological) order.
class MemberProgram {
 public:
  MemberProgram(const Ir& ir, NodeId member, const Box& reach, std::vector<uint32_t>& slot_of);
  Interval eval(const Cell& c) {
    for (int a = 0; a < 3; ++a) r_[point_[a]] = {c.lo[a], c.hi[a], false};
    for (const Step& s : steps_) r_[s.out] = apply(s);
    return r_[result_];
  }

 private:
  struct Step {
    Op op;
    bool square;  // x * x, which is never negative (iv::mul cannot see it)
    uint32_t a, b, c, out;
  };
  Interval apply(const Step& s) const {
    if (s.op == Op::Length) return length(r_[s.a], r_[s.b], r_[s.c]);
    if (s.square) {
      Interval v = iv::abs(r_[s.a]);
      return op_range(Op::Mul, v, v, v);
    }
    return op_range(s.op, r_[s.a], r_[s.b], r_[s.c]);
  }
  Interval leaf(const Ir& ir, NodeId id, const Box& reach, uint32_t slot);
  static Interval length(const Interval& a, const Interval& b, const Interval& c);

  std::vector<Interval> r_;   // slot 0 is a dummy operand; 1, 2, 3 are x, y, z
  std::vector<Step> steps_;
  uint32_t point_[3] = {1, 2, 3};
  uint32_t result_ = 0;
};

// op_range's length without its hypot calls (most of bisection's time):
// where the squares can neither overflow nor vanish, the square root of the
// sums of squares, nudged outward by 2^-50 (far more than their rounding),
// widened by op_range as a length is (both are rounded ops).
Interval MemberProgram::length(const Interval& a, const Interval& b, const Interval& c) {
  Interval x = iv::abs(a), y = iv::abs(b), z = iv::abs(c);
  double top = std::max({x.hi, y.hi, z.hi});
  if (!(top < 0x1p500) || (top > 0 && top < 0x1p-500)) return op_range(Op::Length, a, b, c);
  double lo = x.lo * x.lo + y.lo * y.lo + z.lo * z.lo, hi = x.hi * x.hi + y.hi * y.hi + z.hi * z.hi;
  Interval squares{lo * (1 - 0x1p-50), hi * (1 + 0x1p-50), a.nan || b.nan || c.nan};
  return op_range(Op::Sqrt, squares, squares, squares);
}

Interval MemberProgram::leaf(const Ir& ir, NodeId id, const Box& reach, uint32_t slot) {
  const Node& n = ir.node(id);
  switch (n.op) {
    case Op::X: point_[0] = slot; return reach.x;
    case Op::Y: point_[1] = slot; return reach.y;
    case Op::Z: point_[2] = slot; return reach.z;
    case Op::Const: return ir.range(id);  // the float constant's hull
    case Op::Time: return reach.time.finite() ? float_hull(reach.time) : ir.range(id);
    case Op::Param: {
      auto i = static_cast<size_t>(n.value);
      return i < reach.params.size() ? float_hull(reach.params[i]) : ir.range(id);
    }
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
      break;
  }
  return ir.range(id);
}

// The nodes below member, in arena (topological) order; each is marked 0
// in slot_of, which must be all kNoNode for them on entry.
std::vector<NodeId> subtree(const Ir& ir, NodeId member, std::vector<uint32_t>& slot_of) {
  std::vector<NodeId> nodes, stack{member};
  while (!stack.empty()) {
    NodeId id = stack.back();
    stack.pop_back();
    if (slot_of[id] != Ir::kNoNode) continue;
    slot_of[id] = 0;
    nodes.push_back(id);
    const Node& n = ir.node(id);
    const NodeId ops[3] = {n.a, n.b, n.c};
    for (int k = 0; k < op_info(n.op).arity; ++k) stack.push_back(ops[k]);
  }
  std::sort(nodes.begin(), nodes.end());
  return nodes;
}

// slot_of: scratch as large as the arena, all kNoNode on entry and on exit.
MemberProgram::MemberProgram(const Ir& ir, NodeId member, const Box& reach, std::vector<uint32_t>& slot_of) {
  std::vector<NodeId> nodes = subtree(ir, member, slot_of);
  r_.assign(4 + nodes.size(), Interval{0, 0, false});
  for (size_t i = 0; i < nodes.size(); ++i) {
    NodeId id = nodes[i];
    auto slot = static_cast<uint32_t>(4 + i);
    slot_of[id] = slot;
    const Node& n = ir.node(id);
    const OpInfo& info = op_info(n.op);
    if (info.leaf) {
      r_[slot] = leaf(ir, id, reach, slot);
      continue;
    }
    Step s{n.op, n.op == Op::Mul && n.a == n.b, slot_of[n.a], info.arity > 1 ? slot_of[n.b] : 0,
           info.arity > 2 ? slot_of[n.c] : 0, slot};
    if (ir.varies(id)) steps_.push_back(s);
    else r_[slot] = apply(s);
  }
  result_ = slot_of[member];
  for (NodeId id : nodes) slot_of[id] = Ir::kNoNode;
}

// What a search does with a cell: discard it (the member is at least m
// everywhere in it), keep it whole (entirely below m, or within `leaf` on
// every axis), or split it along `axis`, where it is longest against leaf.
enum class Verdict { Discard, Keep, Split };
Verdict judge(MemberProgram& prog, const Cell& c, const Vec& leaf, double m, int& axis) {
  Interval r = prog.eval(c);
  if (!(r.lo < m) && !r.nan) return Verdict::Discard;
  double worst = 0;
  for (int a = 0; a < 3; ++a) {
    double ratio = (c.hi[a] - c.lo[a]) / leaf[a];
    if (ratio > worst) worst = ratio, axis = a;
  }
  return (r.hi < m && !r.nan) || worst <= 1 ? Verdict::Keep : Verdict::Split;
}

// The two halves of c across `axis`.
std::pair<Cell, Cell> halves(const Cell& c, int axis) {
  Cell lo = c, hi = c;
  double mid = 0.5 * (c.lo[axis] + c.hi[axis]);
  lo.hi[axis] = mid;
  hi.lo[axis] = mid;
  return {lo, hi};
}

// One pass of bisection over `start`: cells whose interval may be below m
// (or NaN) are kept, split until their edges are within `leaf` or their
// interval is entirely below m; a cell inside the hull of those kept so far
// is skipped (it cannot widen it). False when the budget runs out.
bool bisect(MemberProgram& prog, const Cell& start, const Vec& leaf, double m, uint32_t& used, uint32_t budget,
            Hull& hull) {
  std::vector<Cell> stack{start};
  while (!stack.empty()) {
    Cell c = stack.back();
    stack.pop_back();
    if (!hull.empty() && hull.holds(c)) continue;
    if (++used > budget) return false;
    int axis = 0;
    Verdict v = judge(prog, c, leaf, m, axis);
    if (v == Verdict::Discard) continue;
    if (v == Verdict::Keep) {
      hull.add(c);
      continue;
    }
    auto [lo, hi] = halves(c, axis);
    stack.push_back(hi);
    stack.push_back(lo);
  }
  return true;
}

// The farthest face, along `axis` towards `dir` (+1 or -1), of the cells of
// `box` whose interval may be below m: best-first by that face, splitting
// the popped cell along the axis where it is longest against `leaf`, until
// a cell is kept whole (small enough, or entirely below m). Every point
// beyond the face lies in a discarded cell. False when the budget runs out;
// `found` false when no cell is kept.
bool extreme(MemberProgram& prog, const Cell& box, int axis, int dir, const Vec& leaf, double m, uint32_t& used,
             uint32_t budget, double& face, bool& found) {
  auto key = [&](const Cell& c) { return dir > 0 ? c.hi[axis] : -c.lo[axis]; };
  auto later = [&](const Cell& p, const Cell& q) { return key(p) < key(q); };
  std::vector<Cell> heap{box};
  found = false;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    Cell c = heap.back();
    heap.pop_back();
    if (++used > budget) return false;
    int split = 0;
    Verdict v = judge(prog, c, leaf, m, split);
    if (v == Verdict::Discard) continue;
    if (v == Verdict::Keep) {
      face = dir > 0 ? c.hi[axis] : c.lo[axis];
      found = true;
      return true;
    }
    auto [lo, hi] = halves(c, split);
    heap.push_back(lo);
    std::push_heap(heap.begin(), heap.end(), later);
    heap.push_back(hi);
    std::push_heap(heap.begin(), heap.end(), later);
  }
  return true;
}

// One pass by faces: the box's six extremes.
bool bisect_faces(MemberProgram& prog, const Cell& box, double m, uint32_t& used, uint32_t budget, Hull& hull) {
  for (int axis = 0; axis < 3; ++axis) {
    Vec leaf;
    for (int a = 0; a < 3; ++a) leaf[a] = (box.hi[a] - box.lo[a]) * (a == axis ? kAlong : kAcross);
    for (int dir : {-1, 1}) {
      double face = 0;
      bool found = false;
      if (!extreme(prog, box, axis, dir, leaf, m, used, budget, face, found)) return false;
      if (!found) return true;
      (dir > 0 ? hull.hi : hull.lo)[axis] = face;
    }
  }
  return true;
}

MemberBox to_member_box(const Vec& lo, const Vec& hi) {
  MemberBox b;
  for (int a = 0; a < 3; ++a) b.lo[a] = float_down(lo[a]), b.hi[a] = float_up(hi[a]);
  return b;
}
MemberBox empty_box() {
  MemberBox b;
  b.lo = {INFINITY, INFINITY, INFINITY};
  b.hi = {-INFINITY, -INFINITY, -INFINITY};
  return b;
}

// Zooming passes of bisection, each over the previous pass's hull with
// cells a quarter of it, while the hull shrinks by a quarter on some axis;
// then one pass by faces, fine along each face's axis: cells end small
// against the member wherever it sits in the reach.
MemberBox member_box(MemberProgram& prog, const Cell& reach, double m, uint32_t budget) {
  Cell box = reach;
  uint32_t used = 0;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    Vec leaf;
    for (int a = 0; a < 3; ++a) leaf[a] = (box.hi[a] - box.lo[a]) * kZoomLeaf;
    Hull hull;
    if (!bisect(prog, box, leaf, m, used, budget, hull)) return to_member_box(reach.lo, reach.hi);
    if (hull.empty()) return empty_box();
    bool shrunk = false;
    for (int a = 0; a < 3; ++a) shrunk |= (hull.hi[a] - hull.lo[a]) < (1 - kZoomed) * (box.hi[a] - box.lo[a]);
    box = {hull.lo, hull.hi};
    if (!shrunk) break;
  }
  Hull hull;
  if (!bisect_faces(prog, box, m, used, budget, hull)) return to_member_box(reach.lo, reach.hi);
  return hull.empty() ? empty_box() : to_member_box(hull.lo, hull.hi);
}

}  // namespace

// Members are independent: they are shared among the workers in interleaved
// order (so each gets as many large and small ones), and each
// worker keeps its own scratch.
std::vector<MemberBox> member_boxes(const Ir& ir, const std::vector<NodeId>& members, const Box& reach,
                                    double threshold, const GridLimits& limits) {
  Cell all{{reach.x.lo, reach.y.lo, reach.z.lo}, {reach.x.hi, reach.y.hi, reach.z.hi}};
  std::vector<MemberBox> out(members.size(), to_member_box(all.lo, all.hi));
  if (!(reach.x.finite() && reach.y.finite() && reach.z.finite())) return out;
  size_t threads = worker_count(members.size() / kMembersPerThread);
  run_parallel(threads, [&](size_t first) {
    std::vector<uint32_t> slot_of(ir.size(), Ir::kNoNode);
    for (size_t i = first; i < members.size(); i += threads) {
      MemberProgram prog(ir, members[i], reach, slot_of);
      out[i] = member_box(prog, all, threshold, limits.max_bisection);
    }
  });
  return out;
}

namespace {

bool non_empty(const MemberBox& b) { return b.lo[0] <= b.hi[0] && b.lo[1] <= b.hi[1] && b.lo[2] <= b.hi[2]; }

// What every cell size shares: the non-empty members, their hull, and the
// margin by which boxes are widened for listing (more than the float
// rounding of a shader's cell lookup, floor((p - lo) / cell)).
struct Plan {
  std::vector<uint32_t> members;
  Vec lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  double pad = 0;
};

Plan plan(const std::vector<MemberBox>& boxes) {
  Plan p;
  for (uint32_t i = 0; i < boxes.size(); ++i) {
    if (!non_empty(boxes[i])) continue;
    p.members.push_back(i);
    for (int a = 0; a < 3; ++a) p.lo[a] = std::min<double>(p.lo[a], boxes[i].lo[a]), p.hi[a] = std::max<double>(p.hi[a], boxes[i].hi[a]);
  }
  double size = 0;
  for (int a = 0; a < 3; ++a) size = std::max({size, std::fabs(p.lo[a]), std::fabs(p.hi[a]), p.hi[a] - p.lo[a]});
  p.pad = std::max(size * 0x1p-17, 0x1p-100);
  return p;
}

// The median of the members' longest edges: cells about a member's size.
double first_cell(const std::vector<MemberBox>& boxes, const Plan& p) {
  std::vector<double> edges;
  for (uint32_t i : p.members) {
    const MemberBox& b = boxes[i];
    edges.push_back(std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]}));
  }
  std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
  double e = edges[edges.size() / 2];
  double hull = std::max({p.hi[0] - p.lo[0], p.hi[1] - p.lo[1], p.hi[2] - p.lo[2]});
  return e > 0 ? e : hull > 0 ? hull : 1;
}

enum class Fit { Ok, TooManyCells, TooLong };
constexpr int kSizeTries = 160;  // halvings or doublings (from any float size to any other)
constexpr int kBisections = 10;  // then bisection steps between a size too small and one too large

// The cells a box meets along each axis, widened by the plan's margin.
struct Span3 {
  std::array<int, 3> lo, hi;
  size_t count() const {
    size_t n = 1;
    for (int a = 0; a < 3; ++a) n *= static_cast<size_t>(hi[a] - lo[a] + 1);
    return n;
  }
};

Span3 cells_of(const Grid& g, const MemberBox& b, double pad) {
  Span3 s;
  for (int a = 0; a < 3; ++a) {
    double l = std::floor((b.lo[a] - pad - g.lo[a]) / g.cell), h = std::floor((b.hi[a] + pad - g.lo[a]) / g.cell);
    s.lo[a] = static_cast<int>(std::clamp(l, 0.0, g.dims[a] - 1.0));
    s.hi[a] = static_cast<int>(std::clamp(h, 0.0, g.dims[a] - 1.0));
  }
  return s;
}

template <class F>
void for_cells(const Grid& g, const Span3& s, F&& f) {
  for (int k = s.lo[2]; k <= s.hi[2]; ++k)
    for (int j = s.lo[1]; j <= s.hi[1]; ++j)
      for (int i = s.lo[0]; i <= s.hi[0]; ++i) f(i + static_cast<size_t>(g.dims[0]) * (j + static_cast<size_t>(g.dims[1]) * k));
}

Fit place(Grid& g, const Plan& p, double cell, const GridLimits& limits) {
  g.cell = static_cast<float>(cell);
  for (int a = 0; a < 3; ++a) {
    g.lo[a] = float_down(p.lo[a] - p.pad);
    double n = std::max(1.0, std::ceil((p.hi[a] + p.pad - g.lo[a]) / g.cell));
    if (!(n <= limits.max_cells)) return Fit::TooManyCells;
    g.dims[a] = static_cast<int>(n);
  }
  if (g.cells() > limits.max_cells) return Fit::TooManyCells;
  return Fit::Ok;
}

// Lists each member in the cells its box meets: counts first (giving up as
// soon as the entries cannot fit), then the offsets and the lists.
Fit fill_lists(Grid& g, const std::vector<MemberBox>& boxes, const Plan& p, const GridLimits& limits) {
  std::vector<Span3> spans;
  size_t entries = 0;
  for (uint32_t i : p.members) {
    spans.push_back(cells_of(g, boxes[i], p.pad));
    entries += spans.back().count();
    if (entries > static_cast<size_t>(limits.max_list) * g.cells()) return Fit::TooLong;
  }
  g.start.assign(g.cells() + 1, 0);
  for (const Span3& s : spans) for_cells(g, s, [&](size_t c) { ++g.start[c + 1]; });
  g.max_list = 0;
  for (size_t c = 0; c < g.cells(); ++c) {
    g.max_list = std::max(g.max_list, g.start[c + 1]);
    g.start[c + 1] += g.start[c];
  }
  if (g.max_list > limits.max_list) return Fit::TooLong;
  g.list.resize(entries);
  std::vector<uint32_t> next(g.start.begin(), g.start.end() - 1);
  for (size_t k = 0; k < spans.size(); ++k) for_cells(g, spans[k], [&](size_t c) { g.list[next[c]++] = p.members[k]; });
  return Fit::Ok;
}

using Index = std::array<int, 3>;

Index index_of(const Grid& g, size_t c) {
  auto nx = static_cast<size_t>(g.dims[0]), ny = static_cast<size_t>(g.dims[1]);
  return {static_cast<int>(c % nx), static_cast<int>(c / nx % ny), static_cast<int>(c / nx / ny)};
}

// The 3x3x3 block of cells around cell i, clipped to the grid.
Span3 block(const Grid& g, const Index& i) {
  Span3 s;
  for (int a = 0; a < 3; ++a) s.lo[a] = std::max(i[a] - 1, 0), s.hi[a] = std::min(i[a] + 1, g.dims[a] - 1);
  return s;
}

// Cell i's box, widened by the margin.
Cell cell_box(const Grid& g, const Index& i, double pad) {
  Cell c;
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = g.lo[a] + i[a] * double(g.cell) - pad;
    c.hi[a] = g.lo[a] + (i[a] + 1) * double(g.cell) + pad;
  }
  return c;
}

// Chebyshev distance, in cells, from each cell to the nearest cell with a
// list (0 for those): a breadth-first sweep over the 26 neighbours.
std::vector<int> occupied_distance(const Grid& g) {
  std::vector<int> d(g.cells(), -1);
  std::vector<size_t> queue;
  for (size_t c = 0; c < g.cells(); ++c)
    if (g.start[c + 1] > g.start[c]) d[c] = 0, queue.push_back(c);
  for (size_t q = 0; q < queue.size(); ++q) {
    size_t c = queue[q];
    for_cells(g, block(g, index_of(g, c)), [&](size_t n) {
      if (d[n] < 0) d[n] = d[c] + 1, queue.push_back(n);
    });
  }
  return d;
}

double gap(const Cell& c, const MemberBox& b) {
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    double d = std::max({0.0, b.lo[a] - c.hi[a], c.lo[a] - b.hi[a]});
    s += d * d;
  }
  return std::sqrt(s);
}

// Each cell's floor: members listed in a neighbour but not here are as far
// as the gap between their box and the cell (widened by the margin); all
// others lie beyond the 3x3x3 block around it, at least max(1, d - 1) cells
// away, d the distance to the nearest listed cell.
void fill_floors(Grid& g, const std::vector<MemberBox>& boxes, double pad) {
  std::vector<int> d = occupied_distance(g);
  std::vector<size_t> seen(boxes.size(), SIZE_MAX);  // seen[m] == c: member m is counted for cell c
  g.floor.assign(g.cells(), g.threshold);
  for (size_t c = 0; c < g.cells(); ++c) {
    double near = INFINITY, far = double(g.cell) * std::max(1, d[c] - 1);
    for (uint32_t e = g.start[c]; e < g.start[c + 1]; ++e) seen[g.list[e]] = c;
    Index i = index_of(g, c);
    Cell box = cell_box(g, i, pad);
    if (d[c] <= 1)
      for_cells(g, block(g, i), [&](size_t n) {
        for (uint32_t e = g.start[n]; e < g.start[n + 1]; ++e)
          if (seen[g.list[e]] != c) seen[g.list[e]] = c, near = std::min(near, gap(box, boxes[g.list[e]]));
      });
    g.floor[c] = std::max(g.threshold, float_down(std::min(near, far)));
  }
}

}  // namespace

// The search over cell sizes: from about a member's size, halving while
// lists are too long or doubling while cells are too many, until a size
// fits or the other limit is hit; then geometric bisection between a size
// with too many cells and one with too long lists.
std::optional<Grid> build_grid(const std::vector<MemberBox>& boxes, double threshold, const GridLimits& limits) {
  Plan p = plan(boxes);
  if (p.members.empty()) return std::nullopt;
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(p.lo[a]) || !std::isfinite(p.hi[a])) return std::nullopt;
  Grid g;
  g.threshold = float_down(threshold);
  auto fits = [&](double cell) {
    Fit f = place(g, p, cell, limits);
    return f == Fit::Ok ? fill_lists(g, boxes, p, limits) : f;
  };
  double cell = first_cell(boxes, p), small = 0, big = 0;  // too many cells at small, too long lists at big
  for (int tries = 0, bisections = 0; tries < kSizeTries && bisections < kBisections; ++tries) {
    Fit f = fits(cell);
    if (f == Fit::Ok) {
      fill_floors(g, boxes, p.pad);
      return g;
    }
    (f == Fit::TooLong ? big : small) = cell;
    bisections += small > 0 && big > 0;
    cell = small > 0 && big > 0 ? std::sqrt(small * big) : big > 0 ? cell / 2 : cell * 2;
  }
  return std::nullopt;
}

std::string dump_grid(const Grid& g, size_t members) {
  size_t occupied = 0;
  double floor_sum = 0;
  for (size_t c = 0; c < g.cells(); ++c) occupied += g.start[c + 1] > g.start[c], floor_sum += g.floor[c];
  double entries = static_cast<double>(g.list.size()), cells = static_cast<double>(g.cells()),
         filled = static_cast<double>(occupied), all = static_cast<double>(members);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "grid: %d x %d x %d = %zu cells of %g from (%g, %g, %g), threshold %g\n"
                "lists: %zu entries, longest %u, mean %.3g over %zu non-empty cells\n"
                "visits: a point in the grid lists %.3g of %zu members on average (%.3g%%)\n"
                "floors: mean %.3g\n",
                g.dims[0], g.dims[1], g.dims[2], g.cells(), g.cell, g.lo[0], g.lo[1], g.lo[2], g.threshold,
                g.list.size(), g.max_list, occupied ? entries / filled : 0.0, occupied, entries / cells, members,
                members ? 100 * entries / cells / all : 0.0, floor_sum / cells);
  return buf;
}

}  // namespace sdf
