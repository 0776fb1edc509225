// Grids for instance groups: the members of a large union and a box of
// points -> where each member can be near, and a uniform grid of cells that
// lists, per cell, the members that can be near it.
//
// A member's box is sound for a threshold m: at every point outside it the
// member's distance (as the float interpreter or a shader computes it) is at
// least m. member_boxes() finds it by interval bisection of the member's
// subtree over the reach (the ranges of ops.def, widened by float rounding
// as Ir's are), so it never misses a point where the member is below m.
//
// build_grid() covers the members' boxes with cells of one size and lists in
// each cell the members whose box meets it. Every other member is at least m
// there (the point is outside its box), and its surface, inside its box, is
// at least the cell's floor away: max(m, a lower bound of the distance from
// the cell to the nearest unlisted member's box).
// A group's accelerated value at p in cell c is then
//     min(floor[c], min over listed members i of member_i(p)),
// and outside the grid max(m, distance from p to the grid's box): equal to
// the plain union's min wherever that min is below m, and never above the
// true distance of the union (its members being lower bounds of theirs), so
// a sphere tracer may step by it. Both hold within the reach the boxes were
// found over (outside it a member's box says nothing).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ir.h"
#include "lipschitz.h"

namespace sdf {

struct MemberBox {
  std::array<float, 3> lo{}, hi{};  // lo > hi on an axis: the member is never below m
};

struct GridLimits {
  uint32_t max_list = 32;        // the longest list a cell may hold (a shader loops over it)
  uint32_t max_cells = 1u << 18; // cells in all
  uint32_t max_bisection = 4096; // interval evaluations per member in member_boxes
};

struct Grid {
  std::array<float, 3> lo{};      // the cells cover [lo, lo + dims * cell)
  float cell = 0;                 // the cells' edge
  std::array<int, 3> dims{};      // cells along x, y, z
  float threshold = 0;            // m
  std::vector<uint32_t> start;    // cells + 1 offsets into list; cell (i, j, k) is i + dims.x * (j + dims.y * k)
  std::vector<uint32_t> list;     // member indices
  std::vector<float> floor;       // per cell: no unlisted member's surface is nearer the cell (>= threshold)
  uint32_t max_list = 0;          // the longest cell list
  size_t cells() const { return static_cast<size_t>(dims[0]) * static_cast<size_t>(dims[1]) * static_cast<size_t>(dims[2]); }
};

// The box of each member (an IR node: a union's operand) over `reach`: outside
// it the member is at least `threshold`. A member whose bisection runs past
// limits.max_bisection gets the reach itself (sound, and useless for a grid).
std::vector<MemberBox> member_boxes(const Ir& ir, const std::vector<NodeId>& members, const Box& reach,
                                    double threshold, const GridLimits& limits = {});

// The grid over the boxes, or nullopt when no cell size keeps every list
// within limits.max_list and the cell count within limits.max_cells (or no
// box is non-empty and finite: the plain union is then all there is to emit).
// Boxes are widened by a margin (2^-17 of the grid's size) for listing, more
// than the rounding of the float cell lookup in grid_value, so a point inside
// a member's box always finds the member in its cell's list.
std::optional<Grid> build_grid(const std::vector<MemberBox>& boxes, double threshold, const GridLimits& limits = {});

// The accelerated value at a point, as the shader computes it; member(i)
// gives member i's value there. For tests and the dump.
// In float, in this order: u = (p - lo) / cell per axis, the cell is
// floor(u) when 0 <= floor(u) < dims on every axis; its value is floor[c],
// then min (cpu::min: a NaN operand drops out, as in the plain union) with
// each listed member in list order. Outside, max(threshold, length of
// max(lo - p, p - (lo + dims * cell), 0)).
template <class F>
float grid_value(const Grid& g, const std::array<float, 3>& p, F&& member) {
  int idx[3];
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    float u = std::floor((p[a] - g.lo[a]) / g.cell);
    inside = inside && u >= 0.0f && u < static_cast<float>(g.dims[a]);
    idx[a] = inside ? static_cast<int>(u) : 0;
  }
  if (!inside) {
    float d[3];
    for (int a = 0; a < 3; ++a) {
      float hi = g.lo[a] + static_cast<float>(g.dims[a]) * g.cell;
      d[a] = std::max(std::max(g.lo[a] - p[a], p[a] - hi), 0.0f);
    }
    return std::max(g.threshold, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
  }
  size_t c = static_cast<size_t>(idx[0]) + static_cast<size_t>(g.dims[0]) * (static_cast<size_t>(idx[1]) + static_cast<size_t>(g.dims[1]) * static_cast<size_t>(idx[2]));
  float v = g.floor[c];
  for (uint32_t k = g.start[c]; k < g.start[c + 1]; ++k) v = cpu::min(v, static_cast<float>(member(g.list[k])));
  return v;
}

// Text for `sdfc dump --stage bounds`: cells, dims, list lengths (max, mean
// over non-empty cells), the share of members a point visits on average.
std::string dump_grid(const Grid& g, size_t members);

}  // namespace sdf
