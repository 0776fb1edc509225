#include "framing.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <unordered_set>

#include "interp.h"
#include "tape.h"

namespace sdf::render {
namespace {

constexpr int kMaxLevels = 40;  // cells of 2e4 / 2^40, about 2e-8 units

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

struct Search {
  Evaluator<double>& ev;
  size_t evaluations = 0;
  bool any_finite_value = false;  // some sample was not NaN
};

double cell_size(int level) { return 2 * kSearchRadius / std::ldexp(1.0, level); }
double centre(int64_t i, int level) { return -kSearchRadius + (static_cast<double>(i) + 0.5) * cell_size(level); }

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
    x[i] = centre(kids[i].c[0], level);
    y[i] = centre(kids[i].c[1], level);
    z[i] = centre(kids[i].c[2], level);
  }
  s.ev.eval(x.data(), y.data(), z.data(), n, d.data());
  s.evaluations += n;
  double keep = kCellSlack * cell_size(level) * std::sqrt(3.0) / 2;
  std::vector<Cell> kept;
  for (size_t i = 0; i < n; ++i) {
    s.any_finite_value |= !std::isnan(d[i]);
    if (std::fabs(d[i]) <= keep) kept.push_back(kids[i]);  // NaN is never kept
  }
  return kept;
}

// At most `most` cells, those nearest the origin (the others go to
// dropped); true when they fit.
bool truncate(std::vector<Cell>& cells, int level, size_t most, CellSet& dropped) {
  if (cells.size() <= most) return true;
  auto r2 = [level](const Cell& a) {
    double x = centre(a.c[0], level), y = centre(a.c[1], level), z = centre(a.c[2], level);
    return x * x + y * y + z * z;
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

Bounds finite_bounds(const std::vector<Cell>& kept, const std::vector<bool>& inf, int level) {
  Bounds b{{HUGE_VAL, HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
  double h = cell_size(level) / 2;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (inf[i]) {
      ++b.infinite;
      continue;
    }
    ++b.cells;
    for (int a = 0; a < 3; ++a) {
      double c = centre(kept[i].c[a], level);
      b.lo[a] = std::min(b.lo[a], c - h);
      b.hi[a] = std::max(b.hi[a], c + h);
    }
  }
  return b;
}

double extent(const Bounds& b) { return std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]}); }

// Bounds within two cells of the search box's faces: an infinite part the
// run test could not separate (one not along an axis, such as a tilted plane).
bool near_edge(const Bounds& b, int level) {
  double inner = kSearchRadius - 2 * cell_size(level);
  for (int a = 0; a < 3; ++a)
    if (b.lo[a] <= -inner || b.hi[a] >= inner) return true;
  return false;
}

// Once a finite part is found, only cells near it are refined further: an
// infinite part (a plane) costs cells around the finite part, not the
// budget, and its runs stay open where the search stops.
void keep_near(std::vector<Cell>& kept, const Bounds& b, int level, CellSet& dropped) {
  double margin = std::max(extent(b), 4 * cell_size(level));
  std::erase_if(kept, [&](const Cell& cell) {
    for (int a = 0; a < 3; ++a) {
      double c = centre(cell.c[a], level);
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

// The camera on the default's direction at the nearest distance from which
// all eight corners of the bounds lie inside both fields of view.
void place_camera(Framing& f, double aspect, const Camera& defaults) {
  Vec3 w = sub(defaults.eye, defaults.target);  // from the target towards the eye
  w = norm(w) > 0 ? unit(w) : unit({3.0, 2.2, 4.0});
  Vec3 u = cross(defaults.up, w);
  u = norm(u) > 0 ? unit(u) : unit(cross({0.0, 0.0, 1.0}, w));
  Vec3 v = cross(w, u);
  Vec3 c, half;
  for (int a = 0; a < 3; ++a) c[a] = (f.lo[a] + f.hi[a]) / 2, half[a] = (f.hi[a] - f.lo[a]) / 2;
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
// level that had one (cells == 0: none).
struct Found {
  Bounds best;
  int level = 0;
  size_t infinite = 0;  // cells of infinite parts at the last level
  size_t evaluations = 0;
  bool any_finite_value = false;
};

Found search(Evaluator<double>& ev) {
  Search s{ev};
  Found found;
  std::vector<Cell> cells = {{{0, 0, 0}}};
  History history{{CellSet{{{0, 0, 0}}}}, {CellSet{}}};
  for (int level = 1; level <= kMaxLevels && !cells.empty() && s.evaluations < kMaxEvaluations; ++level) {
    std::vector<Cell> kept = refine(s, cells, level);
    Bounds b = finite_bounds(kept, infinite_cells(kept, history, level), level);
    found.infinite = b.infinite;
    CellSet dropped;
    if (b.cells > 0) {
      found.best = b, found.level = level;
      keep_near(kept, b, level, dropped);
    }
    bool fits = truncate(kept, level, b.cells > 0 ? kMaxCells : kMaxSearchCells, dropped);
    if (!fits && b.cells > 0) break;  // finer cells would clip the finite part
    history.refined.emplace_back(kept.begin(), kept.end());
    history.dropped.push_back(std::move(dropped));
    cells = std::move(kept);
    if (b.cells > 0 && cell_size(level) * kMinCellsAcross <= extent(b)) break;
  }
  found.evaluations = s.evaluations;
  found.any_finite_value = s.any_finite_value;
  if (found.best.cells > 0 && near_edge(found.best, found.level)) {
    found.best.cells = 0;
    found.infinite = std::max<size_t>(found.infinite, 1);
  }
  return found;
}

std::string nothing_found(const Found& found) {
  if (!found.any_finite_value) return "the field is NaN at every sample";
  if (found.infinite > 0)
    return "its surface reaches the edge of the search box everywhere (only infinite parts, such as a plane or a repetition)";
  return "no surface was found within " + fmt(kSearchRadius) + " units of the origin";
}

}  // namespace

void fit_settings(const Framing& f, RenderSettings& s) {
  if (!f.found) return;
  s.camera = f.camera;
  s.march.far = std::max(s.march.far, f.far);
  s.background.fog_density /= f.scale * f.scale;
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
  Found found = search(ev);
  Framing f;
  f.camera = defaults;
  f.evaluations = found.evaluations;
  f.infinite = found.infinite > 0;
  if (found.best.cells == 0) {
    f.how = "automatic framing found nothing finite to frame: " + nothing_found(found) + "; the default camera at eye " +
            format_vec(defaults.eye) + ", target " + format_vec(defaults.target) + " (" +
            std::to_string(found.evaluations) + " field evaluations)";
    return f;
  }
  f.found = true;
  f.lo = found.best.lo;
  f.hi = found.best.hi;
  place_camera(f, aspect, defaults);
  f.how = "camera framed automatically at eye " + format_vec(f.camera.eye) + ", target " + format_vec(f.camera.target) +
          ", fov " + fmt(f.camera.fov) + ": the scene's finite part lies within " + format_vec(f.lo) + " to " +
          format_vec(f.hi) + " (sampled on an octree, cells of " + fmt(cell_size(found.level)) + ", " +
          std::to_string(found.evaluations) + " field evaluations" +
          (found.infinite > 0 ? "; surface reaching the search's edge, such as a plane, left out" : "") +
          "), seen from the default camera's direction";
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

void report_stats(const ReportInputs& in, Report& r) {
  const RenderStats& s = *in.stats;
  double mean = s.pixels ? static_cast<double>(s.total_steps) / static_cast<double>(s.pixels) : 0;
  r.info.push_back("pixels: " + percent(s.hit, s.pixels) + " hit, " + percent(s.out_of_steps, s.pixels) +
                   " ran out of steps, " + percent(s.overshoot, s.pixels) + " overshot, " + percent(s.non_finite, s.pixels) +
                   " non-finite; steps per primary ray: mean " + fmt(mean) + ", max " + std::to_string(s.max_steps));
  if (s.pixels > 0 && s.hit == 0 && s.non_finite < s.pixels)
    r.warnings.push_back("the camera sees nothing: no pixel's ray met a surface within the far distance " + fmt(in.far) +
                         " (the scene may be behind the camera, outside the view or beyond the far distance; "
                         "try without --eye/--target to frame it automatically)");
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
