#include "framing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <unordered_map>
#include <unordered_set>

#include "interp.h"
#include "tape.h"

namespace sdf::render {
namespace {

constexpr int kMaxLevels = 40;  // cells of 2e4 / 2^40, about 2e-8 units, in the first search
constexpr int kMaxZooms = 8;         // searches inside a finite part too small for the last one's cells
constexpr int kTightLevels = 4;      // the faces of the bounds refined to 1/512 of a 32-cell part
constexpr size_t kTightCells = 384;  // cells split a level at each face, about

struct Cell {
  int64_t c[3];
};

// Cells by their integer coordinates at one level (40 levels need more than
// 21 bits a coordinate, so the key is a hash, compared exactly).
struct CellHash {
  size_t operator()(const Cell& a) const {
    uint64_t h = static_cast<uint64_t>(a.c[0]) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<uint64_t>(a.c[1]) * 0xC2B2AE3D27D4EB4Full + (h >> 29);
    h ^= static_cast<uint64_t>(a.c[2]) * 0x165667B19E3779F9ull + (h >> 31);
    return static_cast<size_t>(h);
  }
};
struct CellEq {
  bool operator()(const Cell& a, const Cell& b) const { return a.c[0] == b.c[0] && a.c[1] == b.c[1] && a.c[2] == b.c[2]; }
};
using CellSet = std::unordered_set<Cell, CellHash, CellEq>;

// The cube an octree covers: [centre - radius, centre + radius]^3.
struct SearchBox {
  Vec3 centre{};
  double radius = kSearchRadius;
};

double cell_size(const SearchBox& box, int level) { return 2 * box.radius / std::ldexp(1.0, level); }

struct Search {
  Evaluator<double>& ev;
  SearchBox box{};
  size_t evaluations = 0;
  bool any_finite_value = false;  // some sample was not NaN
  double cell_size(int level) const { return render::cell_size(box, level); }
  double centre(int64_t i, int level, int axis) const {
    return box.centre[axis] - box.radius + (static_cast<double>(i) + 0.5) * cell_size(level);
  }
};

// The children of the parents at `level`, evaluated; the kept ones returned.
std::vector<Cell> refine(Search& s, const std::vector<Cell>& parents, int level) {
  std::vector<Cell> kids;
  kids.reserve(parents.size() * 8);
  for (const Cell& p : parents)
    for (int k = 0; k < 8; ++k)
      kids.push_back({{2 * p.c[0] + (k & 1), 2 * p.c[1] + ((k >> 1) & 1), 2 * p.c[2] + ((k >> 2) & 1)}});
  size_t n = kids.size();
  std::vector<double> x(n), y(n), z(n), d(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = s.centre(kids[i].c[0], level, 0);
    y[i] = s.centre(kids[i].c[1], level, 1);
    z[i] = s.centre(kids[i].c[2], level, 2);
  }
  s.ev.eval(x.data(), y.data(), z.data(), n, d.data());
  s.evaluations += n;
  double keep = kCellSlack * s.cell_size(level) * std::sqrt(3.0) / 2;
  std::vector<Cell> kept;
  for (size_t i = 0; i < n; ++i) {
    s.any_finite_value |= !std::isnan(d[i]);
    if (std::fabs(d[i]) <= keep) kept.push_back(kids[i]);  // NaN is never kept
  }
  return kept;
}

// At most `most` cells, those nearest the box's centre (the origin, but
// for a zoomed search; the others go to dropped); true when they fit.
bool truncate(const Search& s, std::vector<Cell>& cells, int level, size_t most, CellSet& dropped) {
  if (cells.size() <= most) return true;
  auto r2 = [&](const Cell& a) {
    double r = 0;
    for (int k = 0; k < 3; ++k) r += (s.centre(a.c[k], level, k) - s.box.centre[k]) * (s.centre(a.c[k], level, k) - s.box.centre[k]);
    return r;
  };
  std::nth_element(cells.begin(), cells.begin() + static_cast<long>(most), cells.end(),
                   [&](const Cell& a, const Cell& b) { return r2(a) < r2(b); });
  dropped.insert(cells.begin() + static_cast<long>(most), cells.end());
  cells.resize(most);
  return false;
}

// Each level's cells that were refined, and those kept near the surface but
// not refined (dropped to stay within the budget or away from a finite part).
struct History {
  std::vector<CellSet> refined, dropped;  // by level
};

// Whether a run of kept cells that ends before cell c (at `level`) is open:
// c lies outside the box, or in a region the search dropped. The nearest
// ancestor of c that was refined or dropped decides: one refined (so c's
// line of descent was evaluated and found far from the surface) closes it.
bool open_end(const History& h, const Cell& c, int level) {
  int64_t n = int64_t{1} << level;
  for (int a = 0; a < 3; ++a)
    if (c.c[a] < 0 || c.c[a] >= n) return true;
  for (int l = level - 1; l >= 0; --l) {
    int shift = level - l;
    Cell up = {{c.c[0] >> shift, c.c[1] >> shift, c.c[2] >> shift}};
    if (h.dropped[static_cast<size_t>(l)].count(up)) return true;
    if (h.refined[static_cast<size_t>(l)].count(up)) return false;
  }
  return false;
}

// Marks the kept cells of an infinite part: along some axis, their run of
// kept cells has an open end (open_end above).
std::vector<bool> infinite_cells(const std::vector<Cell>& kept, const History& history, int level) {
  std::vector<bool> inf(kept.size(), false);
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<size_t> order(kept.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    int u = (axis + 1) % 3, v = (axis + 2) % 3;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      const Cell &p = kept[a], &q = kept[b];
      if (p.c[u] != q.c[u]) return p.c[u] < q.c[u];
      if (p.c[v] != q.c[v]) return p.c[v] < q.c[v];
      return p.c[axis] < q.c[axis];
    });
    for (size_t i = 0; i < order.size();) {
      size_t j = i + 1;  // the run is order[i, j)
      while (j < order.size() && kept[order[j]].c[u] == kept[order[i]].c[u] && kept[order[j]].c[v] == kept[order[i]].c[v] &&
             kept[order[j]].c[axis] == kept[order[j - 1]].c[axis] + 1)
        ++j;
      Cell before = kept[order[i]], after = kept[order[j - 1]];
      before.c[axis] -= 1;
      after.c[axis] += 1;
      if (open_end(history, before, level) || open_end(history, after, level))
        for (size_t k = i; k < j; ++k) inf[order[k]] = true;
      i = j;
    }
  }
  return inf;
}

struct Bounds {
  Vec3 lo{}, hi{};
  size_t cells = 0, infinite = 0;
};

Bounds finite_bounds(const Search& s, const std::vector<Cell>& kept, const std::vector<bool>& inf, int level) {
  Bounds b{{HUGE_VAL, HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
  double h = s.cell_size(level) / 2;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (inf[i]) {
      ++b.infinite;
      continue;
    }
    ++b.cells;
    for (int a = 0; a < 3; ++a) {
      double c = s.centre(kept[i].c[a], level, a);
      b.lo[a] = std::min(b.lo[a], c - h);
      b.hi[a] = std::max(b.hi[a], c + h);
    }
  }
  return b;
}

double extent(const Bounds& b) { return std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]}); }

// Bounds within two cells of the search box's faces: an infinite part the
// run test could not separate (one not along an axis, such as a tilted plane).
bool near_edge(const Search& s, const Bounds& b, int level) {
  double inner = s.box.radius - 2 * s.cell_size(level);
  for (int a = 0; a < 3; ++a)
    if (b.lo[a] <= s.box.centre[a] - inner || b.hi[a] >= s.box.centre[a] + inner) return true;
  return false;
}

// The axes along which this level's kept cells reach both faces of the
// search box, a bit each (none below level 3, where the cells are too large
// to tell); a row reaches both faces along one axis only (a repetition along
// it, an infinite cylinder).
unsigned spanned_axes(const std::vector<Cell>& kept, int level) {
  int64_t n = int64_t{1} << level;
  bool low[3] = {}, high[3] = {};
  for (const Cell& c : kept)
    for (int a = 0; a < 3; ++a) low[a] |= c.c[a] == 0, high[a] |= c.c[a] == n - 1;
  unsigned mask = 0;
  for (int a = 0; a < 3; ++a) mask |= (level >= 3 && low[a] && high[a]) ? 1u << a : 0u;
  return mask;
}
int row_axis(unsigned spans) { return spans == 1 ? 0 : spans == 2 ? 1 : spans == 4 ? 2 : -1; }

// Whether this level's kept cells are a ground: a layer that reaches the
// four edges of the search box along `up` (its corner columns: a plane, a
// displaced terrain; not rods or a row through the centre, which meet the
// side faces away from their corners) and neither its top nor its bottom
// face (not the walls of a room, nor a column through the whole box).
bool is_ground(const std::vector<Cell>& kept, int level, int up) {
  int64_t n = int64_t{1} << level;
  int u = (up + 1) % 3, v = (up + 2) % 3;
  unsigned corners = 0;
  for (const Cell& c : kept) {
    if (c.c[up] == 0 || c.c[up] == n - 1) return false;
    bool eu = c.c[u] == 0 || c.c[u] == n - 1, ev = c.c[v] == 0 || c.c[v] == n - 1;
    if (eu && ev) corners |= 1u << ((c.c[u] != 0) + 2 * (c.c[v] != 0));
  }
  return level >= 3 && corners == 15;
}

// Which part each cell belongs to (26-neighbours joined), numbered from 0;
// the number of parts is one more than the largest.
std::vector<size_t> label_parts(const std::vector<Cell>& cells) {
  std::unordered_map<Cell, size_t, CellHash, CellEq> index;
  for (size_t i = 0; i < cells.size(); ++i) index.emplace(cells[i], i);
  std::vector<size_t> part(cells.size(), SIZE_MAX);
  size_t parts = 0;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (part[i] != SIZE_MAX) continue;
    std::vector<size_t> todo = {i};
    part[i] = parts;
    while (!todo.empty()) {
      const Cell c = cells[todo.back()];
      todo.pop_back();
      for (int k = 0; k < 27; ++k) {
        auto it = index.find({{c.c[0] + k % 3 - 1, c.c[1] + (k / 3) % 3 - 1, c.c[2] + k / 9 - 1}});
        if (it != index.end() && part[it->second] == SIZE_MAX) part[it->second] = parts, todo.push_back(it->second);
      }
    }
    ++parts;
  }
  return part;
}

// The ground's height at one level, read in the columns (along `up`) of
// the kept cells far from their centre: those in the outer quarter of their
// range across `up`, where nothing stands in a framed scene (what the
// search refines lies in the middle). A column's lowest cell lies about the
// slack below the ground's surface there, whatever stands on it (columns on
// a floor, the whole height of a repetition of them, fill their columns of
// cells above the floor). `top` is the surface at the 90th percentile of
// those lowest cells; `above` adds their spread from the 10th (a terrain's
// relief seen near the edges), the slack and a cell: a part with a cell
// wholly above `above` stands on the ground. lo..hi: the range of the outer
// columns' cells (the slab a ground alone is seen across).
struct GroundHeight {
  bool seen = false;
  double lo = HUGE_VAL, hi = -HUGE_VAL, top = 0, above = 0;
};
GroundHeight ground_height(const Search& s, const std::vector<Cell>& kept, int level, int up) {
  int u = (up + 1) % 3, v = (up + 2) % 3;
  int64_t lo[2] = {INT64_MAX, INT64_MAX}, hi[2] = {INT64_MIN, INT64_MIN};
  for (const Cell& c : kept)
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], c.c[k ? v : u]), hi[k] = std::max(hi[k], c.c[k ? v : u]);
  auto outer = [&](const Cell& c) {
    for (int k = 0; k < 2; ++k) {
      int64_t q = (hi[k] - lo[k]) / 4, x = c.c[k ? v : u];
      if (x < lo[k] + q || x > hi[k] - q) return true;
    }
    return false;
  };
  std::unordered_map<Cell, int64_t, CellHash, CellEq> lowest;  // a column (its cell at up = 0) to its lowest cell
  GroundHeight g;
  double h = s.cell_size(level) / 2, slack = kCellSlack * s.cell_size(level) * std::sqrt(3.0) / 2;
  for (const Cell& c : kept) {
    if (!outer(c)) continue;
    Cell column = c;
    column.c[up] = 0;
    auto [it, added] = lowest.emplace(column, c.c[up]);
    if (!added) it->second = std::min(it->second, c.c[up]);
    g.lo = std::min(g.lo, s.centre(c.c[up], level, up) - h), g.hi = std::max(g.hi, s.centre(c.c[up], level, up) + h);
  }
  if (lowest.empty()) return g;
  std::vector<int64_t> heights;
  for (const auto& [column, low] : lowest) heights.push_back(low);
  std::sort(heights.begin(), heights.end());
  double p10 = s.centre(heights[heights.size() / 10], level, up), p90 = s.centre(heights[heights.size() * 9 / 10], level, up);
  g.seen = true;
  g.top = p90 + slack;
  g.above = g.top + (p90 - p10) + slack + 2 * h;
  return g;
}

// Marks the finite cells that do not stand on the ground (when `mark`):
// a cell stands where its column (along `up`) holds a cell of its part
// wholly above the ground's `above` (ground_height), so that an object on a
// flat plane keeps all its cells, its foot too, as the run test alone finds
// them, while the hills and dips of a terrain (whose runs close between
// them), even those joined to the foot of a thing on it, join the ground.
// Returns whether any finite cell does not stand.
bool mark_ground_parts(const Search& s, const std::vector<Cell>& kept, std::vector<bool>& inf, int level, int up,
                       const GroundHeight& g, bool mark) {
  std::vector<size_t> which;
  std::vector<Cell> finite;
  for (size_t i = 0; i < kept.size(); ++i)
    if (!inf[i]) which.push_back(i), finite.push_back(kept[i]);
  std::vector<size_t> part = label_parts(finite);
  auto column = [&](size_t i) {  // the cell's part, and its column across up
    Cell c = finite[i];
    c.c[up] = static_cast<int64_t>(part[i]);
    return c;
  };
  CellSet standing;  // (part, column) holding a cell above the ground
  double h = s.cell_size(level) / 2;
  for (size_t i = 0; i < finite.size(); ++i)
    if (s.centre(finite[i].c[up], level, up) - h > g.above) standing.insert(column(i));
  bool any = false;
  for (size_t i = 0; i < finite.size(); ++i)
    if (!standing.count(column(i))) {
      any = true;
      if (mark) inf[which[i]] = true;
    }
  return any;
}

// Once a finite part is found, only cells near it are refined further: an
// infinite part (a plane) costs cells around the finite part, not the
// budget, and its runs stay open where the search stops.
void keep_near(const Search& s, std::vector<Cell>& kept, const Bounds& b, int level, CellSet& dropped) {
  double margin = std::max(extent(b), 4 * s.cell_size(level));
  std::erase_if(kept, [&](const Cell& cell) {
    for (int a = 0; a < 3; ++a) {
      double c = s.centre(cell.c[a], level, a);
      if (c < b.lo[a] - margin || c > b.hi[a] + margin) return dropped.insert(cell), true;
    }
    return false;
  });
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 unit(const Vec3& a) {
  double n = norm(a);
  return {a[0] / n, a[1] / n, a[2] / n};
}

// The axis nearest the camera's up (the up axis of a ground).
int up_axis(const Camera& c) {
  int up = 0;
  for (int a = 1; a < 3; ++a)
    if (std::fabs(c.up[a]) > std::fabs(c.up[up])) up = a;
  return up;
}

// The direction from the target towards the eye: the default camera's, but
// across a row (bounds whose longest side is at least kRowRatio times each
// of the others, and not along up: a tall column fills the frame's height
// from any side): that direction with its part along the row taken out, so
// that the row lies across the frame and fills its width.
int long_axis(const Vec3& half, int up) {
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (half[k] > half[a]) a = k;
  for (int k = 0; k < 3; ++k)
    if (k != a && !(half[a] >= kRowRatio * half[k])) return -1;
  return a == up ? -1 : a;
}
Vec3 view_direction(const Vec3& half, const Camera& defaults) {
  Vec3 w = sub(defaults.eye, defaults.target);
  w = norm(w) > 0 ? unit(w) : unit({3.0, 2.2, 4.0});
  int a = long_axis(half, up_axis(defaults));
  if (a < 0) return w;
  Vec3 across = w;
  across[a] = 0;
  return norm(across) > 1e-3 ? unit(across) : w;
}

// The camera on view_direction at the nearest distance from which all eight
// corners of the view bounds lie inside both fields of view.
void place_camera(Framing& f, double aspect, const Camera& defaults) {
  Vec3 c, half;
  for (int a = 0; a < 3; ++a) c[a] = (f.view_lo[a] + f.view_hi[a]) / 2, half[a] = (f.view_hi[a] - f.view_lo[a]) / 2;
  Vec3 w = view_direction(half, defaults);
  Vec3 u = cross(defaults.up, w);
  u = norm(u) > 0 ? unit(u) : unit(cross({0.0, 0.0, 1.0}, w));
  Vec3 v = cross(w, u);
  double tv = std::tan(defaults.fov * M_PI / 360), th = tv * aspect, dist = 0;
  for (int k = 0; k < 8; ++k) {
    Vec3 p = {(k & 1) ? half[0] : -half[0], (k & 2) ? half[1] : -half[1], (k & 4) ? half[2] : -half[2]};
    double z = dot(p, w);
    dist = std::max({dist, z + std::fabs(dot(p, u)) / th, z + std::fabs(dot(p, v)) / tv});
  }
  f.camera = defaults;
  f.camera.target = c;
  for (int a = 0; a < 3; ++a) f.camera.eye[a] = c[a] + w[a] * dist;
  f.far = dist + 2 * norm(half);
  f.scale = dist / norm(sub(Camera{}.eye, Camera{}.target));
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// What the octree search found: the finite part's bounds at the finest
// level that had one (cells == 0: none), and that level's finite cells.
struct Found {
  SearchBox box{};
  Bounds best;
  int level = 0;
  std::vector<Cell> finite;
  size_t infinite = 0;  // cells of infinite parts at the last level
  bool ground = false;  // the last level that reached the search's side faces was a ground (is_ground)
  int row = -1;         // the axis of a row (row_axis) seen at some level, or -1
  bool hills = false;   // at the best level, some finite part did not rise above the ground (a terrain's hills)
  GroundHeight height;  // the ground's height at the best level (else the last that saw one), when there is a ground
  std::vector<Cell> last;  // the cells kept at the last level, and that level
  int last_level = 0;
  size_t evaluations = 0;
  bool any_finite_value = false;
};

// The octree search. With `absorb` (for the camera only), the finite parts
// that do not rise above a ground join it (mark_ground_parts) at every
// level, so the search goes on to what stands on a terrain; without, the
// run test alone decides, as sdfc mesh, sdfc audit and the step bounds read.
Found search(Evaluator<double>& ev, const SearchBox& box, int up, bool absorb) {
  Search s{ev, box};
  Found found;
  found.box = box;
  std::vector<Cell> cells = {{{0, 0, 0}}};
  History history{{CellSet{{{0, 0, 0}}}}, {CellSet{}}};
  bool whole = true;  // no cell dropped yet: the kept cells are all of the surface at this level
  for (int level = 1; level <= kMaxLevels && !cells.empty() && s.evaluations < kMaxEvaluations; ++level) {
    std::vector<Cell> kept = refine(s, cells, level);
    std::vector<bool> inf = infinite_cells(kept, history, level);
    unsigned spans = spanned_axes(kept, level);
    if (whole && spans != 0) found.ground = is_ground(kept, level, up);  // the finest level that saw all of the box decides
    if (found.row < 0) found.row = row_axis(spans);
    bool hills = false;
    GroundHeight height;
    if (found.ground) {
      height = ground_height(s, kept, level, up);
      if (height.seen) hills = mark_ground_parts(s, kept, inf, level, up, height, absorb);
    }
    found.last = kept, found.last_level = level;
    Bounds b = finite_bounds(s, kept, inf, level);
    found.infinite = b.infinite;
    if (height.seen && (b.cells > 0 || found.best.cells == 0)) found.height = height;
    CellSet dropped;
    if (b.cells > 0) {
      found.best = b, found.level = level, found.hills = hills;
      found.finite.clear();
      for (size_t i = 0; i < kept.size(); ++i)
        if (!inf[i]) found.finite.push_back(kept[i]);
      keep_near(s, kept, b, level, dropped);
    }
    bool fits = truncate(s, kept, level, b.cells > 0 ? kMaxCells : kMaxSearchCells, dropped);
    if (!fits && b.cells > 0) break;  // finer cells would clip the finite part
    history.refined.emplace_back(kept.begin(), kept.end());
    whole = whole && dropped.empty();
    history.dropped.push_back(std::move(dropped));
    cells = std::move(kept);
    if (b.cells > 0 && s.cell_size(level) * kMinCellsAcross <= extent(b)) break;
  }
  found.evaluations = s.evaluations;
  found.any_finite_value = s.any_finite_value;
  if (cells.empty()) found.best.cells = 0;  // a level kept no cell: no surface, only a field that dips near it
  if (found.best.cells > 0 && near_edge(s, found.best, found.level)) {
    found.best.cells = 0;
    found.infinite = std::max<size_t>(found.infinite, 1);
  }
  return found;
}

// A finite part that the deepest level still saw fewer than kMinCellsAcross
// cells across (a scene far smaller than the search box): a further search
// inside its bounds resolves it. None where double cannot split the box.
std::optional<SearchBox> zoom_box(const Found& f) {
  if (f.best.cells == 0 || f.level < kMaxLevels || cell_size(f.box, f.level) * kMinCellsAcross <= extent(f.best))
    return std::nullopt;
  SearchBox z{.centre = {}, .radius = extent(f.best)};
  double far = 0;
  for (int a = 0; a < 3; ++a) z.centre[a] = (f.best.lo[a] + f.best.hi[a]) / 2, far = std::max(far, std::fabs(z.centre[a]));
  if (!(z.radius > 1e-12 * far && z.radius > 1e-290)) return std::nullopt;
  return z;
}

// The search, widened where the first found nothing finite and the origin
// lies deep inside a large solid or far from any surface (|d(0)| above a
// hundredth of the search radius: a box of 16 |d(0)| holds the nearest
// surface), then zoomed into a finite part too small for its cells.
Found search_scene(Evaluator<double>& ev, int up, bool absorb) {
  Found found = search(ev, SearchBox{}, up, absorb);
  size_t spent = found.evaluations;
  double d0 = std::fabs(ev.eval_one(0, 0, 0));
  if (found.best.cells == 0 && d0 > kSearchRadius / 100 && d0 < 1e300 / 16) {
    found = search(ev, SearchBox{.centre = {}, .radius = 16 * d0}, up, absorb);
    spent += found.evaluations;
  }
  for (int pass = 0; pass < kMaxZooms; ++pass) {
    std::optional<SearchBox> z = zoom_box(found);
    if (!z) break;
    Found inner = search(ev, *z, up, absorb);
    spent += inner.evaluations;
    if (inner.best.cells == 0) break;
    found = std::move(inner);
  }
  found.evaluations = spent;
  return found;
}

// What the camera frames, from the search that found the finite part
// (`found`, whose bounds sdfc mesh and audit read and which stay as they
// are): the same, but for a ground whose finite parts include hills (a
// terrain: searched again, absorbing them, for what stands on it), and a
// field that keeps no cell of the large box and reaches no edge (a
// fractal's estimate log(r) r / dr overestimates far out: smaller boxes
// around the origin, in turn).
Found camera_search(Evaluator<double>& ev, const Found& found, int up) {
  if (found.ground && found.best.cells > 0 && found.hills) {
    Found absorbed = search_scene(ev, up, true);
    absorbed.evaluations += found.evaluations;
    return absorbed;
  }
  Found f = found;
  for (double r = kSearchRadius / 10; f.best.cells == 0 && f.infinite == 0 && !f.ground && r >= 0.1; r /= 10) {
    Found small = search(ev, SearchBox{.centre = {}, .radius = r}, up, false);
    small.evaluations += f.evaluations;
    if (small.best.cells > 0) f = std::move(small);
    else f.evaluations = small.evaluations;
  }
  return f;
}

// How far cell c (at `level`) reaches out along `side` of `axis`, signed so
// that farther out is larger.
double reach(const Search& s, const Cell& c, int level, int axis, int side) {
  return side * s.centre(c.c[axis], level, axis) + s.cell_size(level) / 2;
}

// The cells of `near` in the columns along `axis` that reach farthest out,
// whole columns, until at least `most` cells (or all).
std::vector<Cell> outer_columns(const Search& s, std::vector<Cell> near, int level, int axis, int side, size_t most) {
  if (near.size() <= most) return near;
  int u = (axis + 1) % 3, v = (axis + 2) % 3;
  std::sort(near.begin(), near.end(), [&](const Cell& a, const Cell& b) {
    return a.c[u] != b.c[u] ? a.c[u] < b.c[u] : a.c[v] != b.c[v] ? a.c[v] < b.c[v] : a.c[axis] < b.c[axis];
  });
  std::vector<std::pair<double, size_t>> columns;  // (-reach, first cell), a column's cells contiguous
  for (size_t i = 0; i < near.size(); ++i) {
    bool first = i == 0 || near[i].c[u] != near[i - 1].c[u] || near[i].c[v] != near[i - 1].c[v];
    double r = reach(s, near[i], level, axis, side);
    if (first) columns.push_back({-r, i});
    else columns.back().first = std::min(columns.back().first, -r);
  }
  std::stable_sort(columns.begin(), columns.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Cell> out;
  for (size_t k = 0; k < columns.size() && out.size() < most; ++k)
    for (size_t i = columns[k].second; i < near.size() && (i == columns[k].second || (near[i].c[u] == near[i - 1].c[u] && near[i].c[v] == near[i - 1].c[v])); ++i)
      out.push_back(near[i]);
  return out;
}

// One face of the finite part's bounds (side +1: hi, -1: lo along axis),
// from the cells the search ended with, refined kTightLevels levels
// further. Each level the cells within three cells of the face are split,
// at most about kTightCells of them: whole columns across the face, those
// reaching farthest out first (whole, because at a flat face the outermost
// cells may all be kept by the slack alone). The face moves in to the reach
// of the kids kept, never inside the reach of a cell outside the band, and
// stays where no kid is kept. Columns left unsplit are taken to be like
// those split: the face is for the camera, not a bound the surface is held to.
double tight_face(Search& s, std::vector<Cell> cells, int level, int axis, int side) {
  double best = -HUGE_VAL, below = -HUGE_VAL;
  for (const Cell& c : cells) best = std::max(best, reach(s, c, level, axis, side));
  for (int end = level + kTightLevels; level < end; ++level) {
    double band = best - 3 * s.cell_size(level);
    std::vector<Cell> near;
    for (const Cell& c : cells)
      if (reach(s, c, level, axis, side) >= band) near.push_back(c);
      else below = std::max(below, reach(s, c, level, axis, side));
    std::vector<Cell> kids = refine(s, outer_columns(s, std::move(near), level, axis, side, kTightCells), level + 1);
    if (kids.empty()) break;
    double out = -HUGE_VAL;
    for (const Cell& c : kids) out = std::max(out, reach(s, c, level + 1, axis, side));
    best = std::max(out, below);
    if (below >= out) break;
    cells = std::move(kids);
  }
  return side * best;
}

// The finite part's bounds with every face refined (tight_face), so that a
// scene framed at any scale is framed alike: the octree's bounds are whole
// cells, and the cells fall differently on a scaled copy.
Bounds tight_bounds(Evaluator<double>& ev, Found& found) {
  Search s{ev, found.box};
  Bounds b = found.best;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = tight_face(s, found.finite, found.level, a, -1);
    b.hi[a] = tight_face(s, found.finite, found.level, a, +1);
  }
  found.evaluations += s.evaluations;
  return b;
}

// The number of separate parts among the cells (26-neighbours joined).
size_t count_parts(const std::vector<Cell>& cells) {
  std::vector<size_t> part = label_parts(cells);
  return part.empty() ? 0 : *std::max_element(part.begin(), part.end()) + 1;
}

// The view of a ground with nothing standing on it: a square of the ground
// around the search's centre, as wide as four of the thickness of its
// outer columns' cells (a terrain's relief, ground_height's lo..hi) or the
// default scene's few units, whichever is larger.
void ground_view(Framing& f, const Found& found, int up) {
  double half = std::max(4 * (found.height.hi - found.height.lo), 2.0);
  for (int a = 0; a < 3; ++a) f.view_lo[a] = found.box.centre[a] - half, f.view_hi[a] = found.box.centre[a] + half;
  f.view_lo[up] = found.height.lo, f.view_hi[up] = found.height.hi;
}

// The view of an infinite row along `axis` with nothing finite beside it:
// its cross-section where the search ended, and along it a few periods
// around the search's centre (the period: the spacing of the gaps between
// the last level's cells along the axis; none, for a cylinder).
void row_view(Framing& f, Evaluator<double>& ev, const Found& found, int axis) {
  Search s{ev, found.box};
  Bounds b = finite_bounds(s, found.last, std::vector<bool>(found.last.size(), false), found.last_level);
  std::vector<int64_t> at;
  for (const Cell& c : found.last) at.push_back(c.c[axis]);
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  std::vector<int64_t> starts;
  for (size_t i = 0; i < at.size(); ++i)
    if (i == 0 || at[i] > at[i - 1] + 1) starts.push_back(at[i]);
  double cross = 0, period = 0;
  for (int a = 0; a < 3; ++a)
    if (a != axis) cross = std::max(cross, b.hi[a] - b.lo[a]);
  if (starts.size() >= 3) period = s.cell_size(found.last_level) * static_cast<double>(starts[starts.size() / 2] - starts[starts.size() / 2 - 1]);
  double half = std::max(2 * period, 2 * cross);
  f.view_lo = b.lo, f.view_hi = b.hi;
  f.view_lo[axis] = found.box.centre[axis] - half, f.view_hi[axis] = found.box.centre[axis] + half;
}

std::string nothing_found(const Found& found) {
  if (!found.any_finite_value) return "the field is NaN at every sample";
  std::string where = "within " + fmt(found.box.radius) + " units of the origin";
  if (found.infinite > 0)
    return "every surface found " + where + " reaches the edge of the search box (only infinite parts, such as a plane or a repetition)";
  return "no surface was found " + where;
}

}  // namespace

void fit_settings(const Framing& f, RenderSettings& s) {
  if (!f.framed) return;
  s.camera = f.camera;
  // Every length of the settings in the scene's units, so that a scene S
  // times the size is drawn as at size 1: the far distance (at least the
  // framing's; the fog the scene does not set follows it, settings.h), and
  // the lengths the shading measures from a hit (the occlusion sums
  // lengths, so its strength goes over the scale).
  s.march.far = std::max(s.march.far * f.scale, f.far);
  for (double* length : {&s.lighting.ao_delta, &s.lighting.shadow_start, &s.lighting.shadow_min_step,
                         &s.lighting.shadow_max_step, &s.march.min_step})
    *length *= f.scale;
  s.lighting.ao_strength /= f.scale;
  if (f.scale < 1) {
    s.march.hit_eps *= f.scale;
    s.lighting.normal_eps *= f.scale;
  }
}

std::string format_vec(const Vec3& v) { return "(" + fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]) + ")"; }

Framing frame_scene(const Scene& scene, const FrameInputs& frame, double aspect, const Camera& defaults) {
  Tape tape = make_tape(scene.ir, scene.distance());
  Evaluator<double> ev(tape);
  ev.set_time(frame.time);
  for (size_t i = 0; i < frame.params.size(); ++i) ev.set_param(i, frame.params[i]);
  int up = up_axis(defaults);
  Found found = search_scene(ev, up, false);
  Framing f;
  f.camera = defaults;
  f.infinite = found.infinite > 0;
  f.found = found.best.cells > 0;
  if (f.found) f.lo = found.best.lo, f.hi = found.best.hi;
  Found cam = camera_search(ev, found, up);
  f.evaluations = cam.evaluations;
  // A ground thick next to the search box is not one: a tilted plane, which
  // reaches the box's four edges too, seen only with coarse cells.
  f.ground = cam.ground && cam.height.seen && cam.height.hi - cam.height.lo < cam.box.radius / 16;
  std::string at = "camera framed automatically at eye ";
  if (cam.best.cells == 0 && (f.ground || (cam.row >= 0 && cam.infinite > 0))) {
    std::string axis(1, static_cast<char>('x' + (f.ground ? up : cam.row)));
    if (f.ground) ground_view(f, cam, up);
    else row_view(f, ev, cam, cam.row);
    place_camera(f, aspect, defaults);
    f.framed = true;
    f.how = at + format_vec(f.camera.eye) + ", target " + format_vec(f.camera.target) + ", fov " + fmt(f.camera.fov) + ": " +
            (f.ground ? "no bounded part, only a ground (a surface spanning the search's sides, " + axis + " from " +
                            fmt(cam.height.lo) + " to " + fmt(cam.height.hi) + " here), seen across from a bit above"
                      : "nothing finite, only a row along " + axis +
                            " reaching the search's edge (a repetition or a cylinder), a few periods of it framed") +
            " (" + std::to_string(cam.evaluations) + " field evaluations); choose the view with --eye/--target or a camera block";
    return f;
  }
  if (cam.best.cells == 0) {
    f.how = "automatic framing found nothing finite to frame: " + nothing_found(cam) + "; the default camera at eye " +
            format_vec(defaults.eye) + ", target " + format_vec(defaults.target) + " (" +
            std::to_string(cam.evaluations) + " field evaluations)";
    return f;
  }
  f.framed = true;
  Bounds tight = tight_bounds(ev, cam);
  f.view_lo = tight.lo, f.view_hi = tight.hi;
  f.evaluations = cam.evaluations;
  place_camera(f, aspect, defaults);
  size_t parts = f.ground ? count_parts(cam.finite) : 0;
  f.how = at + format_vec(f.camera.eye) + ", target " + format_vec(f.camera.target) + ", fov " + fmt(f.camera.fov) + ": " +
          (f.ground ? "framed " + std::to_string(parts) + (parts == 1 ? " object" : " objects") +
                          " standing on a ground (a surface spanning the search's sides), within "
                    : "the scene's finite part lies within ") +
          format_vec(f.view_lo) + " to " + format_vec(f.view_hi) + " (sampled on an octree, cells of " +
          fmt(cell_size(cam.box, cam.level)) + ", " + std::to_string(cam.evaluations) + " field evaluations" +
          (cam.infinite > 0 && !f.ground ? "; surface reaching the search's edge, such as a plane, left out" : "") + ")" +
          (long_axis(sub(f.view_hi, f.view_lo), up) < 0 ? ", seen from the default camera's direction"
                                                    : ", a row, seen from across it");
  return f;
}

}  // namespace sdf::render

namespace sdf::render {
namespace {

std::string percent(size_t n, size_t of) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", of ? 100.0 * static_cast<double>(n) / static_cast<double>(of) : 0.0);
  return buf;
}

void report_camera(const ReportInputs& in, Report& r) {
  if (in.framing) {
    r.info.push_back(in.framing->how);
  } else {
    r.info.push_back(std::string("camera at eye ") + format_vec(in.camera.eye) + ", target " + format_vec(in.camera.target) +
                     ", up " + format_vec(in.camera.up) + ", fov " + fmt(in.camera.fov) +
                     (in.camera_given ? " (as given)" : " (the default)"));
  }
  if (std::isnan(in.field_at_eye))
    r.warnings.push_back("the field is NaN at the camera's eye " + format_vec(in.camera.eye));
  else if (in.field_at_eye < 0)
    r.warnings.push_back("the camera is inside a solid: the field at the eye " + format_vec(in.camera.eye) + " is " +
                         fmt(in.field_at_eye) + " < 0, so every ray starts inside (move it with --eye)");
}

// What to do when nothing is seen, true to where the camera came from.
std::string nothing_seen_advice(const ReportInputs& in) {
  if (in.camera_given)
    return "the scene may be behind the camera, outside the view or beyond the far distance; "
           "without a camera (the scene's or --eye/--target) the scene is framed automatically";
  if (in.framing && in.framing->framed)
    return "the camera was framed automatically on what the search found; give one with --eye and --target";
  return "automatic framing found nothing finite, so this is the default camera; give one with --eye and --target";
}

void report_stats(const ReportInputs& in, Report& r) {
  const RenderStats& s = *in.stats;
  double mean = s.pixels ? static_cast<double>(s.total_steps) / static_cast<double>(s.pixels) : 0;
  r.info.push_back("pixels: " + percent(s.hit, s.pixels) + " hit, " + percent(s.out_of_steps, s.pixels) +
                   " ran out of steps, " + percent(s.overshoot, s.pixels) + " overshot, " + percent(s.non_finite, s.pixels) +
                   " non-finite; steps per primary ray: mean " + fmt(mean) + ", max " + std::to_string(s.max_steps));
  if (s.pixels > 0 && s.hit == 0 && s.non_finite < s.pixels)
    r.warnings.push_back("the camera sees nothing: no pixel's ray met a surface within the far distance " + fmt(in.far) +
                         " (" + nothing_seen_advice(in) + ")");
  else if (s.hit * 100 < s.pixels && !in.camera_given && in.framing && in.framing->found)
    r.warnings.push_back("the picture is nearly empty: only " + percent(s.hit, s.pixels) +
                         " of the pixels meet a surface, though automatic framing found a finite part within " +
                         format_vec(in.framing->view_lo) + " to " + format_vec(in.framing->view_hi) +
                         " (thin parts, or parts far apart); choose the view with --eye/--target or a camera block");
  if (s.out_of_steps * 10 > s.pixels)
    r.warnings.push_back(percent(s.out_of_steps, s.pixels) +
                         " of the pixels ran out of steps before a hit or the far distance (view them with --view steps)");
}

// Non-finite pixels are counted in the image itself (magenta), with or
// without the stats view: a field that is NaN everywhere is said, not shown
// as sky.
void report_non_finite(const ReportInputs& in, Report& r) {
  if (in.magenta == 0) return;
  if (in.magenta == in.pixels)
    r.warnings.push_back("every pixel is non-finite (magenta): the field is NaN or infinite along every ray "
                         "(check it with sdfc eval at a few points)");
  else
    r.warnings.push_back(std::to_string(in.magenta) + " pixels (" + percent(in.magenta, in.pixels) +
                         ") are non-finite (magenta): the field is NaN or infinite along their rays");
}

}  // namespace

Report render_report(const ReportInputs& in) {
  Report r;
  report_camera(in, r);
  if (in.stats) report_stats(in, r);
  else r.info.push_back("pixel statistics: the renderer has no stats view yet");
  report_non_finite(in, r);
  return r;
}

}  // namespace sdf::render
