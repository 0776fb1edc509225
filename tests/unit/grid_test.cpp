// Grids for instance groups (compiler/grid.h): member boxes are sound (the
// float interpreter's value of each member is at least the threshold at
// points sampled outside its box, at any param value and time in their
// ranges); the grid's value equals the plain union's bit for bit wherever the
// plain one is below the threshold and never exceeds the exact distance of a
// union of spheres; lists hold every member whose box meets their cell and
// stay within max_list; max_list, max_cells and max_bisection are held just
// under and just over; a union of 10,000 members gets its boxes and grid in
// bounded time.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <ctime>
#include <random>

#include "grid.h"
#include "interp.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

constexpr double kThreshold = 0.05;

// The operands of the scene's top union: down through min nodes whose two
// operands both read the point (a box's own min(.., 0) is not a union).
std::vector<NodeId> union_members(const Scene& s) {
  std::vector<NodeId> out, stack{s.distance()};
  while (!stack.empty()) {
    NodeId id = stack.back();
    stack.pop_back();
    const Node& n = s.ir.node(id);
    if (n.op == Op::Min && s.ir.varies(n.a) && s.ir.varies(n.b)) {
      stack.push_back(n.b);
      stack.push_back(n.a);
    } else {
      out.push_back(id);
    }
  }
  return out;
}

Box reach_of(const Scene& s, double half) {
  Box b = Box::cube(half);
  for (const ParamInfo& p : s.params) b.params.push_back({p.lo, p.hi, false});
  b.time = {-100, 100, false};
  return b;
}

bool inside(const MemberBox& b, const std::array<float, 3>& p) {
  for (int a = 0; a < 3; ++a)
    if (p[a] < b.lo[a] || p[a] > b.hi[a]) return false;
  return true;
}

// Points outside box b within the reach: half uniform, half on a shell just
// outside one of its faces (where a loose box would first show).
std::vector<std::array<float, 3>> outside_points(const MemberBox& b, float half, size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> any(-half, half), unit(0, 1);
  std::vector<std::array<float, 3>> out;
  while (out.size() < n) {
    std::array<float, 3> p{any(rng), any(rng), any(rng)};
    if (out.size() % 2) {
      int axis = static_cast<int>(unit(rng) * 3) % 3;
      for (int a = 0; a < 3; ++a) p[a] = b.lo[a] + (b.hi[a] - b.lo[a]) * (1.2f * unit(rng) - 0.1f);
      bool up = unit(rng) < 0.5f;
      float face = up ? b.hi[axis] : b.lo[axis];
      p[axis] = std::nextafter(face, up ? INFINITY : -INFINITY) + (up ? 1 : -1) * 0.01f * unit(rng);
    }
    if (!inside(b, p)) out.push_back(p);
  }
  return out;
}

// Every member's float value at the points is at least the threshold, at the
// params' ends and middle and at a few times.
void expect_sound(const Scene& s, const std::vector<NodeId>& members, const std::vector<MemberBox>& boxes, float half) {
  std::mt19937 rng(7);
  for (size_t i = 0; i < members.size(); ++i) {
    Tape tape = make_tape(s.ir, members[i]);
    Evaluator<float> ev(tape);
    for (double share : {0.0, 0.5, 1.0}) {
      for (size_t k = 0; k < s.params.size(); ++k) ev.set_param(k, s.params[k].lo + share * (s.params[k].hi - s.params[k].lo));
      ev.set_time(share * 7 - 3);
      for (const auto& p : outside_points(boxes[i], half, 4000, rng)) {
        float v = ev.eval_one(p[0], p[1], p[2]);
        ASSERT_GE(v, kThreshold) << "member " << i << " at " << p[0] << ", " << p[1] << ", " << p[2];
      }
    }
  }
}

float edge(const MemberBox& b) { return std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]}); }

TEST(GridBoxes, SoundForMovedTurnedAndParamShapes) {
  Compilation c = compile_ok(
      "param r = 0.3 in [0.1, 0.6]\n"
      "scene = union(translate(sphere(0.5), vec3(3, 4, -5)),\n"
      "  translate(rotate_y(rotate_x(box(vec3(0.4, 0.2, 0.1)), 0.7), 0.3), vec3(-7, 1, 2)),\n"
      "  translate(rotate_z(torus(0.6, 0.15), 1.1), vec3(1, -2, 9)),\n"
      "  smooth_union(translate(sphere(0.3), vec3(-3, 0, 0)), translate(sphere(0.3), vec3(-2.5, 0, 0)), k: 0.2),\n"
      "  translate(sphere(r), vec3(0, 12, 0)),\n"
      "  translate(sphere(0.2), vec3(sin(t), 0, 20)))\n");
  const Scene& s = *c.scene;
  std::vector<NodeId> members = union_members(s);
  ASSERT_EQ(members.size(), 6u);
  std::vector<MemberBox> boxes = member_boxes(s.ir, members, reach_of(s, 30), kThreshold);
  expect_sound(s, members, boxes, 30);
  for (const MemberBox& b : boxes) {
    EXPECT_GT(edge(b), 0.3f);  // holds the shape
    EXPECT_LT(edge(b), 4.5f);  // small against the reach of 60
  }
}

// A sphere of radius 0.5 in reaches of 16 to 100: its box holds the sphere's
// neighbourhood of m (1.1 wide) and is at most 10% wider.
TEST(GridBoxes, TightAroundASphere) {
  Compilation c = compile_ok("scene = union(translate(sphere(0.5), vec3(3, 4, -5)), sphere(1))\n");
  for (double half : {8.0, 30.0, 50.0}) {
    std::vector<MemberBox> boxes = member_boxes(c.scene->ir, union_members(*c.scene), Box::cube(half), kThreshold);
    for (const MemberBox& b : boxes) {
      float e = edge(b);
      bool small = e < 1.5f;
      EXPECT_GE(e, small ? 1.1f : 2.1f) << half;
      EXPECT_LE(e, small ? 1.1f * 1.1f : 2.1f * 1.1f) << half;
    }
  }
}

TEST(GridBoxes, EmptyWhereNeverBelowThreshold) {
  Compilation c = compile_ok("scene = union(translate(sphere(1), vec3(100, 0, 0)), translate(sphere(1), vec3(0, 0, 0)))\n");
  std::vector<NodeId> members = union_members(*c.scene);
  std::vector<MemberBox> boxes = member_boxes(c.scene->ir, members, Box::cube(10), kThreshold);
  int empty = 0;
  for (const MemberBox& b : boxes) empty += b.lo[0] > b.hi[0];
  EXPECT_EQ(empty, 1);
  EXPECT_FALSE(build_grid({boxes[0].lo[0] > boxes[0].hi[0] ? boxes[0] : boxes[1]}, kThreshold).has_value());
}

// A union of n random spheres, boxes and tori (or spheres only) of size
// 0.1 to 1 in a cube of half `half`.
std::string random_union(size_t n, double half, bool spheres_only, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-half, half), size(0.1, 1), angle(0, 3);
  std::string text = "scene = union(";
  char buf[256];
  for (size_t i = 0; i < n; ++i) {
    int kind = spheres_only ? 0 : static_cast<int>(i % 3);
    double sx = size(rng), sy = size(rng), a = angle(rng), x = pos(rng), y = pos(rng), z = pos(rng);
    if (kind == 0) std::snprintf(buf, sizeof buf, "translate(sphere(%.4f), vec3(%.4f, %.4f, %.4f))", sx * 0.5, x, y, z);
    if (kind == 1)
      std::snprintf(buf, sizeof buf, "translate(rotate_y(box(vec3(%.4f, %.4f, %.4f)), %.3f), vec3(%.4f, %.4f, %.4f))", sx * 0.5,
                    sy * 0.5, sx * 0.3, a, x, y, z);
    if (kind == 2)
      std::snprintf(buf, sizeof buf, "translate(rotate_x(torus(%.4f, %.4f), %.3f), vec3(%.4f, %.4f, %.4f))", sx * 0.4,
                    sx * 0.1, a, x, y, z);
    text += (i ? ",\n  " : "") + std::string(buf);
  }
  return text + ")\n";
}

struct Values {
  std::vector<float> plain;                 // the union at each point
  std::vector<std::vector<float>> member;   // member[i][k]: member i at point k
};

Values evaluate(const Scene& s, const std::vector<NodeId>& members, const std::vector<std::array<float, 3>>& pts) {
  std::vector<NodeId> results{s.distance()};
  results.insert(results.end(), members.begin(), members.end());
  Tape tape = make_tape(s.ir, results);
  Evaluator<float> ev(tape);
  std::vector<float> x, y, z;
  for (const auto& p : pts) x.push_back(p[0]), y.push_back(p[1]), z.push_back(p[2]);
  Values v;
  v.plain.resize(pts.size());
  v.member.assign(members.size(), std::vector<float>(pts.size()));
  std::vector<float*> outs{v.plain.data()};
  for (auto& m : v.member) outs.push_back(m.data());
  ev.eval_all(x.data(), y.data(), z.data(), pts.size(), outs.data());
  return v;
}

// Points over the reach, and as many close to the members' surfaces.
std::vector<std::array<float, 3>> sample_points(const std::vector<MemberBox>& boxes, float half, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> any(-half, half), unit(-0.1f, 1.1f);
  std::vector<std::array<float, 3>> pts;
  for (size_t k = 0; k < n; ++k) {
    if (k % 2) {
      const MemberBox& b = boxes[rng() % boxes.size()];
      if (b.lo[0] > b.hi[0]) continue;
      pts.push_back({b.lo[0] + (b.hi[0] - b.lo[0]) * unit(rng), b.lo[1] + (b.hi[1] - b.lo[1]) * unit(rng),
                     b.lo[2] + (b.hi[2] - b.lo[2]) * unit(rng)});
    } else {
      pts.push_back({any(rng), any(rng), any(rng)});
    }
  }
  return pts;
}

// At the tests' threshold and at the one proposed for renders (AO's reach
// plus the hit test's and the normal's epsilon at the far plane).
TEST(GridValue, EqualsPlainUnionBelowThreshold) {
  Compilation c = compile_ok(random_union(300, 8, false, 3));
  const Scene& s = *c.scene;
  std::vector<NodeId> members = union_members(s);
  ASSERT_EQ(members.size(), 300u);
  for (double m : {kThreshold, 0.536}) {
    std::vector<MemberBox> boxes = member_boxes(s.ir, members, Box::cube(10), m);
    std::optional<Grid> g = build_grid(boxes, m);
    ASSERT_TRUE(g.has_value());
    std::vector<std::array<float, 3>> pts = sample_points(boxes, 10, 40000, 5);
    Values v = evaluate(s, members, pts);
    size_t below = 0;
    for (size_t k = 0; k < pts.size(); ++k) {
      float a = grid_value(*g, pts[k], [&](uint32_t i) { return v.member[i][k]; });
      if (v.plain[k] < m) {
        ++below;
        ASSERT_EQ(std::bit_cast<uint32_t>(a), std::bit_cast<uint32_t>(v.plain[k])) << "point " << k << ", m " << m;
      } else {
        ASSERT_GE(a, g->threshold);
      }
    }
    EXPECT_GT(below, 2000u);  // the comparison saw many points near surfaces
  }
}

TEST(GridValue, NeverAboveTheDistanceOfSpheres) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-8, 8), radius(0.05, 0.5);
  std::vector<std::array<double, 4>> spheres(200);
  std::string text = "scene = union(";
  for (size_t i = 0; i < spheres.size(); ++i) {
    spheres[i] = {pos(rng), pos(rng), pos(rng), radius(rng)};
    char buf[160];
    std::snprintf(buf, sizeof buf, "%stranslate(sphere(%.17g), vec3(%.17g, %.17g, %.17g))", i ? ", " : "", spheres[i][3],
                  spheres[i][0], spheres[i][1], spheres[i][2]);
    text += buf;
  }
  Compilation c = compile_ok(text + ")\n");
  const Scene& s = *c.scene;
  std::vector<NodeId> members = union_members(s);
  std::vector<MemberBox> boxes = member_boxes(s.ir, members, Box::cube(10), kThreshold);
  std::optional<Grid> g = build_grid(boxes, kThreshold);
  ASSERT_TRUE(g.has_value());
  std::vector<std::array<float, 3>> pts = sample_points(boxes, 10, 20000, 9);
  Values v = evaluate(s, members, pts);
  for (size_t k = 0; k < pts.size(); ++k) {
    double exact = INFINITY;
    for (const auto& q : spheres)
      exact = std::min(exact, std::hypot(pts[k][0] - q[0], pts[k][1] - q[1], pts[k][2] - q[2]) - q[3]);
    float a = grid_value(*g, pts[k], [&](uint32_t i) { return v.member[i][k]; });
    ASSERT_LE(a, exact + 1e-6 * (1 + std::fabs(exact) + 10)) << "point " << k;
  }
}

// Every member whose box meets a cell (by the same widening build_grid
// documents) is in its list, and no list is longer than max_list.
TEST(GridLists, HoldEveryMeetingBoxWithinMaxList) {
  Compilation c = compile_ok(random_union(200, 6, false, 21));
  std::vector<NodeId> members = union_members(*c.scene);
  std::vector<MemberBox> boxes = member_boxes(c.scene->ir, members, Box::cube(8), kThreshold);
  GridLimits limits{.max_list = 6};
  std::optional<Grid> g = build_grid(boxes, kThreshold, limits);
  ASSERT_TRUE(g.has_value());
  EXPECT_LE(g->max_list, 6u);
  ASSERT_EQ(g->start.size(), g->cells() + 1);
  for (int k = 0; k < g->dims[2]; ++k)
    for (int j = 0; j < g->dims[1]; ++j)
      for (int i = 0; i < g->dims[0]; ++i) {
        size_t cell = i + static_cast<size_t>(g->dims[0]) * (j + static_cast<size_t>(g->dims[1]) * k);
        std::vector<uint32_t> listed(g->list.begin() + g->start[cell], g->list.begin() + g->start[cell + 1]);
        ASSERT_LE(listed.size(), 6u);
        ASSERT_GE(g->floor[cell], g->threshold);
        const int idx[3] = {i, j, k};
        for (uint32_t m = 0; m < boxes.size(); ++m) {
          bool meets = true;
          for (int a = 0; a < 3; ++a) {
            float lo = g->lo[a] + static_cast<float>(idx[a]) * g->cell, hi = lo + g->cell;
            meets = meets && boxes[m].lo[a] <= hi && boxes[m].hi[a] >= lo;
          }
          if (meets) {
            ASSERT_NE(std::find(listed.begin(), listed.end(), m), listed.end()) << "member " << m;
          }
        }
      }
}

// k members around one point share a cell at any cell size: max_list = k
// builds, k - 1 cannot.
TEST(GridLimits, MaxListJustUnderAndOver) {
  std::string text = "scene = union(";
  for (int i = 0; i < 5; ++i) text += (i ? ", " : "") + std::string("translate(sphere(0.") + std::to_string(2 + i) + "), vec3(1, 2, 3))";
  Compilation c = compile_ok(text + ", translate(sphere(0.3), vec3(-4, 0, 0)))\n");
  std::vector<NodeId> members = union_members(*c.scene);
  ASSERT_EQ(members.size(), 6u);
  std::vector<MemberBox> boxes = member_boxes(c.scene->ir, members, Box::cube(8), kThreshold);
  std::optional<Grid> g = build_grid(boxes, kThreshold, {.max_list = 5});
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->max_list, 5u);
  EXPECT_FALSE(build_grid(boxes, kThreshold, {.max_list = 4}).has_value());
}

// Two spheres 10 apart, one member per cell: two cells are enough, one is not.
TEST(GridLimits, MaxCellsJustUnderAndOver) {
  Compilation c = compile_ok("scene = union(translate(sphere(0.5), vec3(-5, 0, 0)), translate(sphere(0.5), vec3(5, 0, 0)))\n");
  std::vector<NodeId> members = union_members(*c.scene);
  std::vector<MemberBox> boxes = member_boxes(c.scene->ir, members, Box::cube(8), kThreshold);
  std::optional<Grid> g = build_grid(boxes, kThreshold, {.max_list = 1, .max_cells = 2});
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->cells(), 2u);
  EXPECT_EQ(g->max_list, 1u);
  EXPECT_FALSE(build_grid(boxes, kThreshold, {.max_list = 1, .max_cells = 1}).has_value());
  // the default limits keep cells about the spheres' size
  std::optional<Grid> fine = build_grid(boxes, kThreshold);
  ASSERT_TRUE(fine.has_value());
  EXPECT_GT(fine->cells(), 8u);
  EXPECT_LE(fine->cells(), GridLimits{}.max_cells);
}

bool same(const MemberBox& a, const MemberBox& b) { return a.lo == b.lo && a.hi == b.hi; }

// The fewest evaluations that bisect a torus to its box: one fewer leaves
// the reach itself.
TEST(GridLimits, MaxBisectionJustUnderAndOver) {
  Compilation c = compile_ok("scene = union(translate(rotate_x(torus(0.5, 0.1), 0.4), vec3(2, 3, 1)), sphere(1))\n");
  std::vector<NodeId> members = union_members(*c.scene);
  Box reach = Box::cube(20);
  MemberBox whole{{-20, -20, -20}, {20, 20, 20}};
  MemberBox tight = member_boxes(c.scene->ir, {members[0]}, reach, kThreshold)[0];
  ASSERT_FALSE(same(tight, whole));
  uint32_t lo = 1, hi = GridLimits{}.max_bisection;  // box(lo) is the reach, box(hi) is tight
  while (hi - lo > 1) {
    uint32_t mid = (lo + hi) / 2;
    (same(member_boxes(c.scene->ir, {members[0]}, reach, kThreshold, {.max_bisection = mid})[0], whole) ? lo : hi) = mid;
  }
  EXPECT_TRUE(same(member_boxes(c.scene->ir, {members[0]}, reach, kThreshold, {.max_bisection = hi})[0], tight));
  EXPECT_TRUE(same(member_boxes(c.scene->ir, {members[0]}, reach, kThreshold, {.max_bisection = hi - 1})[0], whole));
  std::printf("[ torus ] %u interval evaluations to its box\n", hi);
}

TEST(GridDump, ReportsCellsAndLists) {
  Compilation c = compile_ok(random_union(50, 5, true, 4));
  std::vector<NodeId> members = union_members(*c.scene);
  std::vector<MemberBox> boxes = member_boxes(c.scene->ir, members, Box::cube(6), kThreshold);
  std::optional<Grid> g = build_grid(boxes, kThreshold);
  ASSERT_TRUE(g.has_value());
  std::string text = dump_grid(*g, members.size());
  EXPECT_NE(text.find(std::to_string(g->cells()) + " cells"), std::string::npos) << text;
  EXPECT_NE(text.find("longest " + std::to_string(g->max_list)), std::string::npos) << text;
  EXPECT_NE(text.find("of 50 members"), std::string::npos) << text;
}

// 10,000 spheres, boxes and tori of size 0.1 to 1 over a reach of 50: the
// boxes and the grid in bounded time, and the grid's value still the plain
// union's below the threshold at points near the surfaces.
TEST(GridScale, TenThousandMembersInBoundedTime) {
  CompileOptions big;
  big.ir.max_nodes = 1u << 20;  // 10,000 boxes and tori pass the default 250,000
  Compilation c = compile("scale.sdf", random_union(10000, 45, false, 17), big);
  ASSERT_TRUE(c.scene.has_value());
  const Scene& s = *c.scene;
  std::vector<NodeId> members = union_members(s);
  ASSERT_EQ(members.size(), 10000u);
  std::clock_t c0 = std::clock();
  std::vector<MemberBox> boxes = member_boxes(s.ir, members, Box::cube(50), kThreshold);
  std::clock_t c1 = std::clock();
  std::optional<Grid> g = build_grid(boxes, kThreshold);
  std::clock_t c2 = std::clock();
  ASSERT_TRUE(g.has_value());
  // CPU time (of all threads): steady on a loaded machine, unlike wall time.
  double boxes_s = static_cast<double>(c1 - c0) / CLOCKS_PER_SEC, grid_s = static_cast<double>(c2 - c1) / CLOCKS_PER_SEC;
  std::printf("[ 10k members ] member_boxes %.3f s CPU (all threads), build_grid %.3f s CPU\n%s", boxes_s, grid_s,
              dump_grid(*g, members.size()).c_str());
  EXPECT_LT(boxes_s + grid_s, 30.0 * kSlowdown);
  std::vector<std::array<float, 3>> pts = sample_points(boxes, 50, 4000, 2);
  Values v = evaluate(s, members, pts);
  size_t below = 0;
  for (size_t k = 0; k < pts.size(); ++k) {
    float a = grid_value(*g, pts[k], [&](uint32_t i) { return v.member[i][k]; });
    if (v.plain[k] < kThreshold) {
      ++below;
      ASSERT_EQ(std::bit_cast<uint32_t>(a), std::bit_cast<uint32_t>(v.plain[k])) << "point " << k;
    }
  }
  EXPECT_GT(below, 100u);
}

}  // namespace
}  // namespace sdf::test
