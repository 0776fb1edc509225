// The issue-12 shape vocabulary: iq's further primitives, the 2D profiles,
// extrude, revolve, elongate and the non-uniform scale, each against an
// independent implementation written here with GLM by another route than
// iq's formulas (a convex polytope's faces, a profile in the half-plane of a
// solid of revolution, a winding number), at thousands of random points in
// float and double; then exactness (brute-force surface samples, the
// gradient's length), the bound of the non-uniform scale and the awkward
// points (origin, axes, 1e30) where no value may be NaN or infinite.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <glm/glm.hpp>
#include <random>

#include "lipschitz.h"
#include "render_test_util.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

using glm::dvec2;
using glm::dvec3;
using Closed = std::function<double(dvec3)>;

constexpr double kPi = 3.141592653589793;

std::vector<dvec3> random_points(int n, double extent, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<dvec3> pts;
  for (int i = 0; i < n; ++i) pts.push_back({u(rng), u(rng), u(rng)});
  return pts;
}

template <class V> double seg(V p, V a, V b) {
  V ab = b - a;
  double t = glm::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

double box_closed(dvec3 p, dvec3 b) {
  dvec3 c = glm::clamp(p, -b, b);
  if (c != p) return glm::length(p - c);
  dvec3 gap = b - glm::abs(p);
  return -std::min({gap.x, gap.y, gap.z});
}
double rect_closed(dvec2 p, dvec2 b) { return box_closed(dvec3(p, 0), dvec3(b, 1e300)); }

// A convex polytope as its faces (vertex loops): the distance to the nearest
// face polygon, negative inside (behind every face's plane).
using Face = std::vector<dvec3>;
double polytope_closed(dvec3 p, const std::vector<Face>& faces, dvec3 centre) {
  double d = INFINITY;
  bool inside = true;
  for (const Face& f : faces) {
    dvec3 n = glm::normalize(glm::cross(f[1] - f[0], f[2] - f[0]));
    if (glm::dot(n, f[0] - centre) < 0) n = -n;  // outward
    double h = glm::dot(p - f[0], n);
    inside = inside && h <= 0;
    dvec3 foot = p - h * n;
    bool within = true;
    for (size_t i = 0; i < f.size(); ++i) {
      dvec3 a = f[i], b = f[(i + 1) % f.size()];
      dvec3 out = glm::cross(b - a, n);  // pointing away from the face's inside (either winding)
      if (glm::dot(out, centre - a) > 0) out = -out;
      within = within && glm::dot(foot - a, out) <= 0;
      d = std::min(d, seg(p, a, b));
    }
    if (within) d = std::min(d, std::fabs(h));
  }
  return inside ? -d : d;
}
std::vector<Face> prism_faces(const std::vector<dvec2>& loop, double hz) {
  std::vector<Face> faces(2);
  for (size_t i = 0; i < loop.size(); ++i) {
    faces[0].push_back(dvec3(loop[i], -hz));
    faces[1].push_back(dvec3(loop[i], hz));
    dvec2 a = loop[i], b = loop[(i + 1) % loop.size()];
    faces.push_back({dvec3(a, -hz), dvec3(b, -hz), dvec3(b, hz), dvec3(a, hz)});
  }
  return faces;
}
std::vector<Face> hex_faces(double apothem, double hz) {
  std::vector<dvec2> loop;
  double r = apothem / std::cos(kPi / 6);
  for (int i = 0; i < 6; ++i) loop.push_back(r * dvec2(std::cos(i * kPi / 3), std::sin(i * kPi / 3)));
  return prism_faces(loop, hz);
}
std::vector<Face> tri_faces(double hx, double hz) {
  return prism_faces({{0, hx}, {-hx * std::sqrt(3.0) / 2, -hx / 2}, {hx * std::sqrt(3.0) / 2, -hx / 2}}, hz);
}
std::vector<Face> octahedron_faces(double s) {
  std::vector<Face> faces;
  for (double x : {-s, s})
    for (double y : {-s, s})
      for (double z : {-s, s}) faces.push_back({{x, 0, 0}, {0, y, 0}, {0, 0, z}});
  return faces;
}
std::vector<Face> pyramid_faces(double h) {
  dvec3 apex(0, h, 0), a(-0.5, 0, -0.5), b(0.5, 0, -0.5), c(0.5, 0, 0.5), d(-0.5, 0, 0.5);
  return {{a, b, c, d}, {a, b, apex}, {b, c, apex}, {c, d, apex}, {d, a, apex}};
}

// Solids of revolution about y: w = (length(p.xz), p.y) in the half-plane.
dvec2 half_plane(dvec3 p) { return {glm::length(dvec2(p.x, p.z)), p.y}; }
double capped_cone_closed(dvec3 p, double h, double r1, double r2) {
  dvec2 w = half_plane(p);
  dvec2 b0(0, -h), b1(r1, -h), t1(r2, h), t0(0, h);
  double d = std::min({seg(w, b0, b1), seg(w, b1, t1), seg(w, t1, t0)});
  double rim = r1 + (r2 - r1) * (w.y + h) / (2 * h);
  bool inside = std::fabs(w.y) <= h && w.x <= rim;
  return inside ? -d : d;
}
double solid_angle_closed(dvec3 p, double angle, double r) {
  dvec2 w = half_plane(p);
  double theta = std::atan2(w.x, w.y);  // from +y, in [0, pi]
  dvec2 rim(r * std::sin(angle), r * std::cos(angle));
  double arc = theta <= angle ? std::fabs(glm::length(w) - r) : glm::length(w - rim);
  double d = std::min(arc, seg(w, dvec2(0), rim));
  bool inside = glm::length(w) <= r && theta <= angle;
  return inside ? -d : d;
}
// The link's centre curve: two half circles and two straight sides.
double link_closed(dvec3 p, double le, double r1, double r2) {
  double d = std::min(seg(p, dvec3(r1, -le, 0), dvec3(r1, le, 0)), seg(p, dvec3(-r1, -le, 0), dvec3(-r1, le, 0)));
  for (double s : {-1.0, 1.0}) {
    dvec2 u(p.x, s * (p.y - s * le));  // the half circle on the far side of y = s le
    if (u.y >= 0) d = std::min(d, std::hypot(glm::length(u) - r1, p.z));
  }
  return d - r2;
}
// A polygon: nearest edge, inside by the winding number (sum of angles).
double polygon_closed(dvec2 p, const std::vector<dvec2>& v) {
  double d = INFINITY, turn = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    dvec2 a = v[i] - p, b = v[(i + 1) % v.size()] - p;
    d = std::min(d, seg(p, v[i], v[(i + 1) % v.size()]));
    turn += std::atan2(a.x * b.y - a.y * b.x, glm::dot(a, b));
  }
  return std::fabs(turn) > kPi ? -d : d;
}
const std::vector<dvec2> kStar = {{0, 1.2}, {0.3, 0.3}, {1.1, 0.2}, {0.4, -0.3}, {0.7, -1.1}, {0, -0.5}, {-0.8, -1}, {-0.5, -0.2}, {-1.1, 0.4}, {-0.3, 0.4}};
std::string polygon_text(const std::vector<dvec2>& v) {
  std::string s = "polygon(";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", vec2(" : "vec2(") + std::to_string(v[i].x) + ", " + std::to_string(v[i].y) + ")";
  return s + ")";
}
double torus_closed(dvec3 p, double R, double r) {
  dvec2 xz(p.x, p.z);
  dvec2 c = glm::length(xz) > 0 ? glm::normalize(xz) : dvec2(1, 0);
  return glm::length(p - dvec3(R * c.x, 0, R * c.y)) - r;
}

struct Case {
  std::string scene;
  Closed closed;
  double extent;
};

std::vector<Case> cases() {
  return {
      {"hex_prism(vec2(0.8, 0.5))", [](dvec3 p) { return polytope_closed(p, hex_faces(0.8, 0.5), {}); }, 2},
      {"tri_prism(vec2(1, 0.4))", [](dvec3 p) { return polytope_closed(p, tri_faces(1, 0.4), {}); }, 2},
      {"octahedron(1.2)", [](dvec3 p) { return polytope_closed(p, octahedron_faces(1.2), {}); }, 2},
      {"pyramid(1.5)", [](dvec3 p) { return polytope_closed(p, pyramid_faces(1.5), {0, 0.3, 0}); }, 2},
      {"capped_cone(0.8, 0.9, 0.3)", [](dvec3 p) { return capped_cone_closed(p, 0.8, 0.9, 0.3); }, 2},
      {"capped_cone(0.5, 0.2, 0.7)", [](dvec3 p) { return capped_cone_closed(p, 0.5, 0.2, 0.7); }, 2},
      {"solid_angle(0.6, 1.2)", [](dvec3 p) { return solid_angle_closed(p, 0.6, 1.2); }, 2},
      {"solid_angle(2.2, 1)", [](dvec3 p) { return solid_angle_closed(p, 2.2, 1); }, 2},
      {"link(0.5, 0.6, 0.2)", [](dvec3 p) { return link_closed(p, 0.5, 0.6, 0.2); }, 2},
      {"circle(0.7)", [](dvec3 p) { return glm::length(dvec2(p)) - 0.7; }, 2},
      {"rect(vec2(0.5, 1))", [](dvec3 p) { return rect_closed(dvec2(p), {0.5, 1}); }, 2},
      {"round_rect(vec2(0.5, 1), 0.2)", [](dvec3 p) { return rect_closed(dvec2(p), {0.3, 0.8}) - 0.2; }, 2},
      {"segment2d(vec2(-1, 0.5), vec2(1, -0.2))", [](dvec3 p) { return seg(dvec2(p), {-1, 0.5}, {1, -0.2}); }, 2},
      {polygon_text(kStar), [](dvec3 p) { return polygon_closed(dvec2(p), kStar); }, 1.5},
      {"extrude(rect(vec2(0.5, 0.7)), 0.3)", [](dvec3 p) { return box_closed(p, {0.5, 0.7, 0.3}); }, 2},
      {"extrude(circle(0.6), 0.4)",
       [](dvec3 p) { return rect_closed({glm::length(dvec2(p)), p.z}, {0.6, 0.4}); }, 2},
      {"extrude(" + polygon_text(kStar) + ", 0.25)",
       [](dvec3 p) {
         dvec2 w(polygon_closed(dvec2(p), kStar), std::fabs(p.z) - 0.25);
         return std::min(std::max(w.x, w.y), 0.0) + glm::length(glm::max(w, 0.0));
       },
       1.5},
      {"revolve(circle(0.3), 1)", [](dvec3 p) { return torus_closed(p, 1, 0.3); }, 2},
      {"revolve(rect(vec2(0.2, 0.5)), 0.8)",
       [](dvec3 p) { return rect_closed(half_plane(p) - dvec2(0.8, 0), {0.2, 0.5}); }, 2},
      {"elongate(sphere(0.4), vec3(0.5, 0, 0.2))",
       [](dvec3 p) { return box_closed(p, {0.5, 0, 0.2}) - 0.4; },  // a flat box: every point is outside it
       2},
  };
}

double eval_d(const Tape& t, dvec3 p) { return Evaluator<double>(t).eval_one(p.x, p.y, p.z); }

Tape tape_of(const std::string& scene, Compilation& comp) {
  comp = compile_ok("scene = " + scene + "\n");
  EXPECT_TRUE(comp.scene) << scene;
  return make_tape(comp.scene->ir, comp.scene->distance());
}

TEST(Vocabulary, MatchIndependentImplementationsAtRandomPoints) {
  for (const Case& c : cases()) {
    Compilation comp;
    Tape tape = tape_of(c.scene, comp);
    Evaluator<double> ed(tape);
    Evaluator<float> ef(tape);
    double worst_d = 0, worst_f = 0;
    for (dvec3 p : random_points(4000, c.extent, 42)) {
      double want = c.closed(p);
      double d = ed.eval_one(p.x, p.y, p.z);
      float f = ef.eval_one(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
      worst_d = std::max(worst_d, std::fabs(d - want));
      worst_f = std::max(worst_f, std::fabs(f - want));
    }
    EXPECT_LT(worst_d, 1e-12) << c.scene;
    EXPECT_LT(worst_f, 2e-6) << c.scene;
  }
}

// Exact distances have a gradient of length 1 wherever they are smooth: at
// all but a few random points (those within the difference step of a ridge
// of the medial axis) and never longer.
TEST(Vocabulary, ExactShapesHaveUnitGradients) {
  for (const Case& c : cases()) {
    if (c.scene.rfind("elongate", 0) == 0) continue;  // a bound inside: below
    Compilation comp;
    Tape tape = tape_of(c.scene, comp);
    Evaluator<double> ev(tape);
    int unit = 0, n = 2000;
    double longest = 0, e = 1e-6;
    for (dvec3 p : random_points(n, c.extent, 5)) {
      dvec3 g(ev.eval_one(p.x + e, p.y, p.z) - ev.eval_one(p.x - e, p.y, p.z),
              ev.eval_one(p.x, p.y + e, p.z) - ev.eval_one(p.x, p.y - e, p.z),
              ev.eval_one(p.x, p.y, p.z + e) - ev.eval_one(p.x, p.y, p.z - e));
      double len = glm::length(g) / (2 * e);
      longest = std::max(longest, len);
      unit += std::fabs(len - 1) < 1e-4;
    }
    EXPECT_GT(unit, n * 97 / 100) << c.scene;
    EXPECT_LT(longest, 1 + 1e-4) << c.scene;
  }
}

// The value is the distance to a dense sample of the surface, from outside
// and inside (the samples' spacing bounds how much nearer a surface point
// between them can be).
void expect_matches_samples(const std::string& scene, const std::vector<dvec3>& surface, double spacing,
                            double extent) {
  Compilation comp;
  Tape tape = tape_of(scene, comp);
  Evaluator<double> ev(tape);
  for (dvec3 p : random_points(300, extent, 11)) {
    double nearest = INFINITY;
    for (dvec3 s : surface) nearest = std::min(nearest, glm::length(p - s));
    double d = ev.eval_one(p.x, p.y, p.z);
    EXPECT_LE(std::fabs(d), nearest + 1e-9) << scene << " at " << p.x << " " << p.y << " " << p.z;
    EXPECT_GE(std::fabs(d), nearest - spacing) << scene << " at " << p.x << " " << p.y << " " << p.z;
  }
}

TEST(Vocabulary, SolidAngleAndLinkEqualTheDistanceToSurfaceSamples) {
  std::vector<dvec3> cone_surface, link_surface;
  const int n = 160;
  double angle = 0.9, r = 1;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < n; ++j) {
      double phi = 2 * kPi * j / n, u = static_cast<double>(i) / n;
      dvec3 around(std::cos(phi), 0, std::sin(phi));
      double th = angle * u;  // the cap, then the cone's side
      cone_surface.push_back(r * (std::sin(th) * around + dvec3(0, std::cos(th), 0)));
      cone_surface.push_back(r * u * (std::sin(angle) * around + dvec3(0, std::cos(angle), 0)));
      // link(0.4, 0.5, 0.15): the tube around its centre curve
      double t = 4 * static_cast<double>(i) / n;  // 0..1, 1..2: sides; 2..3, 3..4: half circles
      dvec3 c, tangent;
      if (t <= 2) {
        double x = t <= 1 ? 0.5 : -0.5, y = -0.4 + 0.8 * (t <= 1 ? t : t - 1);
        c = {x, y, 0};
        tangent = {0, 1, 0};
      } else {
        double s = t <= 3 ? 1 : -1, a = kPi * (t <= 3 ? t - 2 : t - 3);
        c = {0.5 * std::cos(a), s * (0.4 + 0.5 * std::sin(a)), 0};
        tangent = {-std::sin(a), s * std::cos(a), 0};
      }
      dvec3 nrm = glm::normalize(glm::cross(tangent, dvec3(0, 0, 1)));
      link_surface.push_back(c + 0.15 * (std::cos(phi) * nrm + std::sin(phi) * dvec3(0, 0, 1)));
    }
  expect_matches_samples("solid_angle(0.9, 1)", cone_surface, 0.03, 1.5);
  expect_matches_samples("link(0.4, 0.5, 0.15)", link_surface, 0.03, 1.2);
}

// The ellipsoid x^2/4 + y^2 + 4 z^2 = 1, densely sampled: its distance is at
// most that to the nearest sample.
std::vector<dvec3> ellipsoid_samples(dvec3 radii) {
  std::vector<dvec3> s;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j < 400; ++j) {
      double th = kPi * i / 200, ph = 2 * kPi * j / 400;
      s.push_back(radii * dvec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
    }
  return s;
}

TEST(Vocabulary, NonUniformScaleIsNeverAboveTheDistance) {
  Compilation comp;
  Tape tape = tape_of("scale(sphere(1), vec3(2, 1, 0.5))", comp);
  Evaluator<double> ev(tape);
  Evaluator<float> ef(tape);
  std::vector<dvec3> surface = ellipsoid_samples({2, 1, 0.5});
  int below = 0;
  for (dvec3 p : random_points(400, 3, 3)) {
    double nearest = INFINITY;
    for (dvec3 s : surface) nearest = std::min(nearest, glm::length(p - s));
    double d = ev.eval_one(p.x, p.y, p.z);
    double k = glm::length(p / dvec3(2, 1, 0.5));
    EXPECT_EQ(d < 0, k < 1);
    EXPECT_LE(std::fabs(d), nearest + 1e-9);
    EXPECT_LE(std::fabs(ef.eval_one(float(p.x), float(p.y), float(p.z))), nearest + 1e-5);
    below += std::fabs(d) < nearest - 0.05;  // strictly a bound: well below somewhere
  }
  EXPECT_GT(below, 0);
  // A box scaled per axis is the box with those half-extents, its distance
  // bounded by the true one (and equal to it along the smallest factor's axis).
  Tape box = tape_of("scale(box(vec3(1)), vec3(2, 1, 0.5))", comp);
  for (dvec3 p : random_points(4000, 4, 4)) {
    double want = box_closed(p, {2, 1, 0.5}), d = eval_d(box, p);
    EXPECT_EQ(d < 0, want < 0);
    EXPECT_LE(std::fabs(d), std::fabs(want) + 1e-12);
  }
  EXPECT_DOUBLE_EQ(eval_d(box, {0, 0, 3}), 2.5);
  // A float factor stays uniform and exact.
  Tape uniform = tape_of("scale(sphere(1), 2)", comp);
  for (dvec3 p : random_points(100, 4, 6)) EXPECT_NEAR(eval_d(uniform, p), glm::length(p) - 2, 1e-12);
}

// The Lipschitz analysis bounds the non-uniform scale by 1 and classes it as
// a bound, never exact; iq's primitives and the profiles are classed exact.
TEST(Vocabulary, LipschitzClassesTheNonUniformScaleAsABound) {
  auto cls = [](const std::string& scene, double most = 1) {
    Compilation c = compile_ok("scene = " + scene + "\n");
    Lipschitz l = lipschitz(c.scene->ir, Box::cube(3));
    EXPECT_LE(l.bound(c.scene->distance()), most + 1e-9) << scene;
    return l.cls[c.scene->distance()];
  };
  EXPECT_EQ(cls("scale(sphere(1), vec3(2, 1, 0.5))"), Exactness::Bound);
  EXPECT_EQ(cls("scale(octahedron(1), vec3(1, 3, 1))"), Exactness::Bound);
  // elongate's p - clamp(p, -h, h): slope 0 or 1 along the axis, so the
  // bound is 1 (the matrix of magnitudes), and never a claim of exactness
  EXPECT_NE(cls("elongate(sphere(1), vec3(1, 0, 0))"), Exactness::Exact);
  for (const char* s : {"hex_prism(vec2(0.8, 0.5))", "tri_prism(vec2(1, 0.4))", "capped_cone(0.8, 0.9, 0.3)",
                        "solid_angle(0.6, 1.2)", "link(0.5, 0.6, 0.2)", "octahedron(1.2)", "pyramid(1.5)",
                        "circle(1)", "rect(vec2(1, 2))", "round_rect(vec2(1), 0.2)", "segment2d(vec2(0), vec2(1))",
                        "polygon(vec2(0), vec2(1, 0), vec2(0, 1))", "extrude(circle(1), 0.5)",
                        "revolve(rect(vec2(0.2, 0.5)), 1)", "translate(extrude(segment2d(vec2(0), vec2(1)), 1), vec3(1))"})
    EXPECT_EQ(cls(s), Exactness::Exact) << s;
  // a solid of a profile that is not a primitive's distance at its point is
  // left to the analysis: never exact from a scaled profile
  EXPECT_NE(cls("extrude(scale(circle(1), vec3(1, 2, 1)), 0.5)", 3), Exactness::Exact);
  EXPECT_NE(cls("revolve(scale(circle(0.3), vec3(1, 2, 1)), 1)", 3), Exactness::Exact);
  // nor from a 3D shape's z = 0 slice (here empty: the capsule lies above it)
  EXPECT_NE(cls("extrude(capsule(vec3(0, 0, 1), vec3(0, 0, 2), 0.5), 1)", 3), Exactness::Exact);
  EXPECT_NE(cls("revolve(capsule(vec3(0, 0, 1), vec3(0, 0, 2), 0.5), 1)", 3), Exactness::Exact);
}

// Elongation is exact outside the stretched shape and a bound inside: the
// sphere stretched on two axes is a rounded box.
TEST(Vocabulary, ElongateIsExactOutsideAndABoundInside) {
  Compilation comp;
  Tape tape = tape_of("elongate(sphere(0.4), vec3(0.5, 0.3, 0))", comp);
  int inside = 0;
  for (dvec3 p : random_points(4000, 2, 8)) {
    double want = box_closed(p, {0.5, 0.3, 0}) - 0.4, d = eval_d(tape, p);
    if (want >= 0) {
      EXPECT_NEAR(d, want, 1e-12);
    } else {
      ++inside;
      EXPECT_LT(d, 0);
      EXPECT_LE(-d, -want + 1e-12);
    }
  }
  EXPECT_GT(inside, 0);
}

// No NaN or infinity at the origin, on the axes, at vertices, tiny and 1e30
// away, in float and double, for every new built-in.
TEST(Vocabulary, NoNanOrInfinityAtAwkwardPoints) {
  std::vector<std::string> scenes;
  for (const Case& c : cases()) scenes.push_back(c.scene);
  for (const char* s : {"scale(torus(1, 0.2), vec3(1e-3, 2, 1e3))", "capped_cone(1, 0, 0)", "capped_cone(1, 1, 1)",
                        "solid_angle(3.141592653589793, 1)", "octahedron(0)", "link(0, 0, 0)", "circle(0)",
                        "rect(vec2(0))", "polygon(vec2(0), vec2(0), vec2(0))", "polygon(vec2(0), vec2(1, 0), vec2(2, 0))",
                        "segment2d(vec2(1), vec2(1))", "extrude(circle(1), 0)", "revolve(circle(0), 0)",
                        "hex_prism(vec2(1e-30))", "pyramid(1e-3)", "pyramid(1e3)", "tri_prism(vec2(1e-30, 1))"})
    scenes.push_back(s);
  std::vector<dvec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0.5, 0, 0.5}, {0, 0.5, 0}};
  for (double big : {1e30, -1e30, 1e-30})
    for (dvec3 d : {dvec3(1, 0, 0), dvec3(0, 1, 0), dvec3(0, 0, 1), dvec3(1, 1, 1), dvec3(-1, 1, -1), dvec3(1, -1, 0)})
      pts.push_back(big * d);
  for (const std::string& s : scenes) {
    Compilation comp;
    Tape tape = tape_of(s, comp);
    Evaluator<double> ed(tape);
    Evaluator<float> ef(tape);
    for (dvec3 p : pts) {
      double d = ed.eval_one(p.x, p.y, p.z);
      float f = ef.eval_one(float(p.x), float(p.y), float(p.z));
      EXPECT_TRUE(std::isfinite(d)) << s << " at " << p.x << " " << p.y << " " << p.z << ": " << d;
      EXPECT_FALSE(std::isnan(f)) << s << " at " << p.x << " " << p.y << " " << p.z;
      EXPECT_TRUE(std::isfinite(f)) << s << " at " << p.x << " " << p.y << " " << p.z << ": " << f;
    }
  }
}

TEST(Vocabulary, ErrorsAreLocated) {
  auto codes = [](const std::string& text) { return diag_codes(compile("test.sdf", text)); };
  EXPECT_EQ(codes("scene = polygon(vec2(0), vec2(1, 0))\n"), std::vector<std::string>{"E0540"});
  EXPECT_EQ(codes("scene = solid_angle(3.5, 1)\n"), std::vector<std::string>{"E0501"});
  EXPECT_EQ(codes("param a = 1 in [0.1, 4]\nscene = solid_angle(a, 1)\n"), std::vector<std::string>{"E0501"});
  EXPECT_EQ(codes("scene = scale(sphere(1), vec2(1, 2))\n"), std::vector<std::string>{"E0405"});
  EXPECT_EQ(codes("scene = scale(sphere(1), vec3(1, 0, 2))\n"), std::vector<std::string>{"E0501"});
  EXPECT_EQ(codes("scene = elongate(sphere(1), vec3(1, -1, 0))\n"), std::vector<std::string>{"E0501"});
}

// The shader (the GPU probe, llvmpipe here) agrees with the float
// interpreter on every case, at random points and the awkward ones.
TEST(VocabularyGpu, TheShaderAgreesWithTheInterpreter) {
  REQUIRE_RENDER_GL();
  for (const Case& c : cases()) {
    Compilation comp = compile_ok("scene = " + c.scene + "\n");
    ASSERT_TRUE(comp.scene);
    std::vector<float> xyz;
    for (dvec3 p : random_points(2000, c.extent, 9)) xyz.insert(xyz.end(), {float(p.x), float(p.y), float(p.z)});
    for (float v : {0.0f, 1.0f, -1.0f, 1e30f, -1e30f})
      for (int axis = 0; axis < 3; ++axis) {
        float q[3] = {0, 0, 0};
        q[axis] = v;
        xyz.insert(xyz.end(), q, q + 3);
      }
    std::vector<float> gpu = gpu_probe(*comp.scene, xyz);
    ASSERT_EQ(gpu.size() * 3, xyz.size()) << c.scene;
    Tape tape = make_tape(comp.scene->ir, comp.scene->distance());
    Evaluator<float> ef(tape);
    int bad = 0;
    for (size_t i = 0; i < gpu.size(); ++i) {
      float f = ef.eval_one(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      bad += !(std::fabs(gpu[i] - f) <= 1e-5f * std::max(1.0f, std::fabs(f)));
    }
    EXPECT_EQ(bad, 0) << c.scene;
  }
}

}  // namespace
}  // namespace sdf::test
