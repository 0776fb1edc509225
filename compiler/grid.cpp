// TEMPORARY fallback of branch inst until branch grid's build_grid lands:
// member boxes by shrinking each face of the reach with interval tests of
// slabs, and a uniform grid whose floors are the threshold.
#include "grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sdf {
namespace {

struct SubTree {
  std::vector<NodeId> nodes;  // increasing ids: operands first
};

SubTree subtree(const Ir& ir, NodeId root) {
  std::vector<NodeId> stack = {root}, out;
  std::vector<NodeId> seen;
  while (!stack.empty()) {
    NodeId n = stack.back();
    stack.pop_back();
    if (std::find(seen.begin(), seen.end(), n) != seen.end()) continue;
    seen.push_back(n);
    const Node& d = ir.node(n);
    if (!ir.varies(n) || op_info(d.op).leaf) continue;
    int ar = op_info(d.op).arity;
    if (ar > 0) stack.push_back(d.a);
    if (ar > 1) stack.push_back(d.b);
    if (ar > 2) stack.push_back(d.c);
  }
  std::sort(seen.begin(), seen.end());
  return {seen};
}

double lower_bound_over(const Ir& ir, const SubTree& t, const std::array<float, 3>& lo, const std::array<float, 3>& hi,
                        std::vector<Interval>& iv) {
  auto get = [&](NodeId id) -> const Interval& {
    return iv[static_cast<size_t>(std::lower_bound(t.nodes.begin(), t.nodes.end(), id) - t.nodes.begin())];
  };
  iv.resize(t.nodes.size());
  for (size_t k = 0; k < t.nodes.size(); ++k) {
    NodeId n = t.nodes[k];
    const Node& d = ir.node(n);
    if (d.op == Op::X || d.op == Op::Y || d.op == Op::Z) {
      int a = d.op == Op::X ? 0 : d.op == Op::Y ? 1 : 2;
      iv[k] = {lo[a], hi[a], false};
    } else if (!ir.varies(n) || op_info(d.op).leaf) {
      iv[k] = ir.range(n);
    } else {
      int ar = op_info(d.op).arity;
      Interval A = get(d.a), B = ar > 1 ? get(d.b) : Interval{}, C = ar > 2 ? get(d.c) : Interval{};
      iv[k] = op_range(d.op, A, B, C);
      if (d.op == Op::Mul && d.a == d.b && !A.nan) {  // a square is never negative
        double l = A.lo > 0 ? A.lo * A.lo : A.hi < 0 ? A.hi * A.hi : 0;
        iv[k].lo = std::max(iv[k].lo, l * (1 - 1e-7));
      }
    }
  }
  const Interval& r = iv.back();
  return r.nan ? -INFINITY : r.lo;
}

}  // namespace

std::vector<MemberBox> member_boxes(const Ir& ir, const std::vector<NodeId>& members, const Box& reach,
                                    double threshold, const GridLimits& limits) {
  std::vector<MemberBox> out;
  std::vector<Interval> scratch;
  for (NodeId m : members) {
    SubTree t = subtree(ir, m);
    MemberBox b{{float(reach.x.lo), float(reach.y.lo), float(reach.z.lo)}, {float(reach.x.hi), float(reach.y.hi), float(reach.z.hi)}};
    uint32_t evals = 0;
    // Octree descent while few cells stay below m, then each face shrunk
    // by bisection from the kept cells' hull.
    std::vector<MemberBox> cells = {b};
    while (!cells.empty() && cells.size() <= 64 && evals < limits.max_bisection / 2) {
      std::vector<MemberBox> next;
      for (const MemberBox& c : cells)
        for (int k = 0; k < 8; ++k) {
          MemberBox d = c;
          for (int a = 0; a < 3; ++a) {
            float mid = 0.5f * (c.lo[a] + c.hi[a]);
            (k >> a & 1 ? d.lo[a] : d.hi[a]) = mid;
          }
          ++evals;
          if (lower_bound_over(ir, t, d.lo, d.hi, scratch) < threshold) next.push_back(d);
        }
      if (next.size() > 64) break;
      cells = std::move(next);
    }
    if (cells.empty()) {
      out.push_back({{1, 1, 1}, {0, 0, 0}});
      continue;
    }
    b = cells[0];
    for (const MemberBox& c : cells)
      for (int a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], c.lo[a]), b.hi[a] = std::max(b.hi[a], c.hi[a]);
    for (int pass = 0; pass < 1; ++pass)
      for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
          // the slab between the face and the cut is free of the member below m
          float good = side ? b.hi[axis] : b.lo[axis];
          float bad = side ? b.lo[axis] : b.hi[axis];
          for (int it = 0; it < 24 && evals < limits.max_bisection; ++it, ++evals) {
            float mid = 0.5f * (good + bad);
            MemberBox s = b;
            if (side) s.lo[axis] = mid; else s.hi[axis] = mid;
            if (lower_bound_over(ir, t, s.lo, s.hi, scratch) >= threshold) good = mid;
            else bad = mid;
          }
          if (side) b.hi[axis] = good; else b.lo[axis] = good;
        }
    out.push_back(b);
  }
  return out;
}

std::optional<Grid> build_grid(const std::vector<MemberBox>& boxes, double threshold, const GridLimits& limits) {
  std::array<float, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  size_t live = 0;
  for (const MemberBox& b : boxes) {
    if (b.lo[0] > b.hi[0] || b.lo[1] > b.hi[1] || b.lo[2] > b.hi[2]) continue;
    ++live;
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], b.lo[a]), hi[a] = std::max(hi[a], b.hi[a]);
  }
  if (live == 0) return std::nullopt;
  double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-6f});
  std::vector<float> sizes;
  for (const MemberBox& b : boxes)
    if (b.lo[0] <= b.hi[0]) sizes.push_back(std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]}));
  std::nth_element(sizes.begin(), sizes.begin() + long(sizes.size() / 2), sizes.end());
  double target = sizes[sizes.size() / 2];
  std::optional<Grid> best;
  for (double cell = ext / 2; ; cell /= 1.5) {
    if (best && cell < target) return best;
    Grid g;
    g.lo = lo, g.cell = float(cell), g.threshold = float(threshold);
    size_t cells = 1;
    for (int a = 0; a < 3; ++a) {
      g.dims[a] = std::max(1, int(std::ceil((hi[a] - lo[a]) / cell)) + 0);
      cells *= size_t(g.dims[a]);
    }
    if (cells > limits.max_cells) return best;
    std::vector<std::vector<uint32_t>> lists(cells);
    for (size_t i = 0; i < boxes.size(); ++i) {
      const MemberBox& b = boxes[i];
      if (b.lo[0] > b.hi[0] || b.lo[1] > b.hi[1] || b.lo[2] > b.hi[2]) continue;
      int c0[3], c1[3];
      for (int a = 0; a < 3; ++a) {
        c0[a] = std::clamp(int(std::floor((b.lo[a] - lo[a]) / cell)), 0, g.dims[a] - 1);
        c1[a] = std::clamp(int(std::floor((b.hi[a] - lo[a]) / cell)), 0, g.dims[a] - 1);
      }
      for (int z = c0[2]; z <= c1[2]; ++z)
        for (int y = c0[1]; y <= c1[1]; ++y)
          for (int x = c0[0]; x <= c1[0]; ++x)
            lists[size_t(x) + size_t(g.dims[0]) * (size_t(y) + size_t(g.dims[1]) * size_t(z))].push_back(uint32_t(i));
    }
    size_t longest = 0;
    for (auto& l : lists) longest = std::max(longest, l.size());
    if (longest > limits.max_list) continue;
    g.start.push_back(0);
    bool far = cells * boxes.size() <= 100000000;  // floors from the unlisted boxes, else m
    for (size_t c = 0; c < cells; ++c) {
      const auto& l = lists[c];
      g.list.insert(g.list.end(), l.begin(), l.end());
      g.start.push_back(uint32_t(g.list.size()));
      double floor = INFINITY;
      int ci[3] = {int(c % size_t(g.dims[0])), int(c / size_t(g.dims[0]) % size_t(g.dims[1])), int(c / size_t(g.dims[0] * g.dims[1]))};
      for (size_t i = 0; far && i < boxes.size(); ++i) {
        const MemberBox& b = boxes[i];
        if (b.lo[0] > b.hi[0] || b.lo[1] > b.hi[1] || b.lo[2] > b.hi[2]) continue;
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
          double clo = lo[a] + ci[a] * cell, chi = clo + cell;
          double gap = std::max({0.0, b.lo[a] - chi, clo - b.hi[a]});
          d2 += gap * gap;
        }
        if (d2 > 0) floor = std::min(floor, std::sqrt(d2) * (1 - 1e-6));
      }
      g.floor.push_back(float(std::max(threshold, far && std::isfinite(floor) ? floor : threshold)));
    }
    g.max_list = uint32_t(longest);
    best = std::move(g);
  }
}

std::string dump_grid(const Grid& g, size_t members) {
  size_t nonempty = 0;
  for (size_t c = 0; c < g.cells(); ++c) nonempty += g.start[c + 1] > g.start[c];
  char buf[256];
  std::snprintf(buf, sizeof buf, "grid %dx%dx%d cell %g from (%g, %g, %g), lists <= %u, mean %.2f, members %zu\n", g.dims[0],
                g.dims[1], g.dims[2], double(g.cell), double(g.lo[0]), double(g.lo[1]), double(g.lo[2]), g.max_list,
                nonempty ? double(g.list.size()) / double(nonempty) : 0.0, members);
  return buf;
}

}  // namespace sdf
