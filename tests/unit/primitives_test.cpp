// Every primitive against its exact closed form, computed here with GLM by a
// different route than the lowering takes, at thousands of random points;
// then the algebraic identities of the combinators and domain operations.
#include <gtest/gtest.h>

#include <functional>
#include <glm/glm.hpp>
#include <array>
#include <random>

#include "builtins.h"
#include "error_bound.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

using glm::dvec2;
using glm::dvec3;
using Closed = std::function<double(dvec3)>;

std::vector<dvec3> random_points(int n, double extent, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<dvec3> pts;
  for (int i = 0; i < n; ++i) pts.push_back({u(rng), u(rng), u(rng)});
  return pts;
}

// Distance to an axis-aligned box by clamping (outside) and by the nearest
// face (inside).
double box_closed(dvec3 p, dvec3 b) {
  dvec3 c = glm::clamp(p, -b, b);
  if (c != p) return glm::length(p - c);
  dvec3 gap = b - glm::abs(p);
  return -std::min({gap.x, gap.y, gap.z});
}
double box2_closed(dvec2 p, dvec2 b) { return box_closed(dvec3(p, 0), dvec3(b, 1e300)); }

double segment2(dvec2 p, dvec2 a, dvec2 b) {
  dvec2 ab = b - a;
  double t = glm::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

// A cone in the (radius, height) half-plane is a triangle.
double cone_closed(dvec3 p, double r, double h) {
  dvec2 w(glm::length(dvec2(p.x, p.z)), p.y);
  dvec2 v0(0, 0), v1(r, 0), v2(0, h);
  double d = std::min(segment2(w, v0, v1), segment2(w, v1, v2));  // the axis is not a surface
  bool inside = w.y >= 0 && w.y <= h && w.x <= r * (1 - w.y / h);
  return inside ? -d : d;
}

struct Case {
  std::string scene;
  Closed closed;
  double extent;
};

std::vector<Case> cases() {
  return {
      {"sphere(0.8)", [](dvec3 p) { return glm::length(p) - 0.8; }, 2},
      {"box(vec3(0.5, 1, 1.5))", [](dvec3 p) { return box_closed(p, {0.5, 1, 1.5}); }, 3},
      {"round_box(vec3(0.5, 1, 1.5), 0.2)", [](dvec3 p) { return box_closed(p, dvec3(0.3, 0.8, 1.3)) - 0.2; }, 3},
      {"torus(1, 0.3)",
       [](dvec3 p) {
         dvec2 xz(p.x, p.z);
         dvec2 c = glm::length(xz) > 0 ? glm::normalize(xz) : dvec2(1, 0);
         return glm::length(p - dvec3(c.x, 0, c.y)) - 0.3;
       },
       2},
      {"plane(vec3(1, 2, 2), -0.5)", [](dvec3 p) { return glm::dot(p, dvec3(1, 2, 2) / 3.0) - 0.5; }, 3},
      {"capsule(vec3(-1, 0, 0), vec3(1, 1, 0), 0.25)",
       [](dvec3 p) {
         dvec3 a(-1, 0, 0), b(1, 1, 0), ab = b - a;
         double t = glm::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
         return glm::length(p - (a + t * ab)) - 0.25;
       },
       2},
      {"axis(vec3(0, 0, 2))", [](dvec3 p) { return glm::length(dvec2(p.x, p.y)); }, 2},
      {"cylinder(0.5)", [](dvec3 p) { return glm::length(dvec2(p.x, p.z)) - 0.5; }, 2},
      {"capped_cylinder(0.5, 1)",
       [](dvec3 p) { return box2_closed(dvec2(glm::length(dvec2(p.x, p.z)), p.y), dvec2(0.5, 1)); }, 2},
      {"cone(0.7, 1.3)", [](dvec3 p) { return cone_closed(p, 0.7, 1.3); }, 2},
      {"ellipsoid(vec3(0.9))", [](dvec3 p) { return glm::length(p) - 0.9; }, 2},
  };
}

TEST(Primitives, MatchTheirClosedFormsAtRandomPoints) {
  for (const Case& c : cases()) {
    Compilation comp = compile_ok("scene = " + c.scene + "\n");
    ASSERT_TRUE(comp.scene) << c.scene;
    Tape tape = make_tape(comp.scene->ir, comp.scene->distance());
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

TEST(Primitives, EllipsoidHasTheRightSignAndZeroOnItsSurface) {
  Compilation comp = compile_ok("scene = ellipsoid(vec3(1.5, 0.5, 1))\n");
  Tape tape = make_tape(comp.scene->ir, comp.scene->distance());
  Evaluator<double> ev(tape);
  for (dvec3 p : random_points(4000, 2, 7)) {
    double k = glm::length(p / dvec3(1.5, 0.5, 1));
    double d = ev.eval_one(p.x, p.y, p.z);
    if (std::fabs(k - 1) > 1e-9) {
      EXPECT_EQ(d < 0, k < 1) << p.x << " " << p.y << " " << p.z;
    }
    dvec3 s = p / k;  // on the surface
    EXPECT_NEAR(ev.eval_one(s.x, s.y, s.z), 0, 1e-12);
  }
}

// A call of built-in d with every parameter given a sample of its type that
// differs from parameter to parameter (a capsule's ends apart, a torus's
// tube thinner than its ring, a rounding below the half-extents), in sizes
// about the unit. Not the defaults: plane's would be the bare input p.y.
std::string sample_call(const BuiltinDecl& d) {
  std::string call = std::string(d.name) + "(";
  for (size_t i = 0; i < d.params.size(); ++i) {
    std::string a = number_text(0.9 - 0.25 * static_cast<double>(i)), v;
    switch (d.params[i].type) {
      case PType::Float: v = a; break;
      case PType::Vec2: v = "vec2(" + a + ", 0.8)"; break;
      case PType::Vec3: v = i == 0 ? "vec3(0.8, 0.9, 1)" : "vec3(-0.4, 0.3, 0.6)"; break;
      case PType::Any:
      case PType::Shape:
      case PType::Lazy:
      case PType::Material:
      case PType::Axis:
      case PType::Bool: ADD_FAILURE() << d.name << ": no sample for a " << ptype_name(d.params[i].type);
    }
    call += (i ? ", " : "") + v;
  }
  return call + ")";
}

// The share of random points where the field behaves as an exact signed
// distance there: its gradient (central differences) has length 1, and the
// point p - f(p) * grad lies on the surface. A bound (the ellipsoid's) fails
// both away from its surface; an exact field fails only within the step of
// a kink.
double exact_share(const Tape& tape) {
  Evaluator<double> ev(tape);
  auto f = [&](dvec3 p) { return ev.eval_one(p.x, p.y, p.z); };
  const double h = 1e-6;
  int exact = 0, n = 0;
  for (dvec3 p : random_points(2000, 2, 5)) {
    dvec3 g = dvec3(f(p + dvec3(h, 0, 0)) - f(p - dvec3(h, 0, 0)), f(p + dvec3(0, h, 0)) - f(p - dvec3(0, h, 0)),
                    f(p + dvec3(0, 0, h)) - f(p - dvec3(0, 0, h))) / (2 * h);
    bool unit = std::fabs(glm::length(g) - 1) < 1e-5;
    exact += unit && std::fabs(f(p - f(p) * g)) < 1e-5;
    ++n;
  }
  return static_cast<double>(exact) / n;
}

// The exact column of the built-in table, walked: every "shape" the table
// calls exact is an exact distance where measured and is marked so by the
// checker (Ir::mark_exact, which lipschitz.h trusts), and every other shape
// is neither. A shape flagged wrongly, or one whose flag the checker
// ignores, fails here.
TEST(Primitives, TheExactColumnIsWhatTheFieldsMeasure) {
  int exact = 0;
  for (const BuiltinDecl& d : builtins()) {
    if (std::string_view(d.group) != "shape") {
      EXPECT_FALSE(d.flags.exact) << d.name << ": only a shape of p is marked by the checker";
      continue;
    }
    std::string call = sample_call(d);
    Compilation comp = compile_ok("scene = " + call + "\n");
    ASSERT_TRUE(comp.scene) << call;
    bool marked = comp.scene->ir.exact_point(comp.scene->distance()) != nullptr;
    double share = exact_share(make_tape(comp.scene->ir, comp.scene->distance()));
    EXPECT_EQ(marked, d.flags.exact) << call;
    if (d.flags.exact) EXPECT_GT(share, 0.95) << call;
    else EXPECT_LT(share, 0.5) << call;
    exact += d.flags.exact;
    std::printf("%-50s exact at %5.1f%% of the points%s\n", call.c_str(), 100 * share, d.flags.exact ? " (flagged)" : "");
  }
  EXPECT_GE(exact, 18);  // the shapes flagged when the column was made
}

// Evaluates two scenes at the same random points.
void compare(const std::string& a, const std::string& b, double tol, double extent = 3, bool float_too = true) {
  Compilation ca = compile_ok("scene = " + a + "\n"), cb = compile_ok("scene = " + b + "\n");
  ASSERT_TRUE(ca.scene && cb.scene);
  Tape ta = make_tape(ca.scene->ir, ca.scene->distance()), tb = make_tape(cb.scene->ir, cb.scene->distance());
  Evaluator<double> da(ta), db(tb);
  Evaluator<float> fa(ta), fb(tb);
  for (dvec3 p : random_points(3000, extent, 11)) {
    double x = da.eval_one(p.x, p.y, p.z), y = db.eval_one(p.x, p.y, p.z);
    if (tol == 0) {
      ASSERT_EQ(x, y) << a << " vs " << b;
    } else {
      ASSERT_NEAR(x, y, tol) << a << " vs " << b;
    }
    if (!float_too) continue;
    auto q = glm::vec3(p);
    float u = fa.eval_one(q.x, q.y, q.z), v = fb.eval_one(q.x, q.y, q.z);
    if (tol == 0) {
      ASSERT_EQ(u, v) << a << " vs " << b << " (float)";
    } else {
      ASSERT_NEAR(u, v, 1e-5) << a << " vs " << b << " (float)";
    }
  }
}

TEST(Identities, UnionAndIntersectCommute) {
  compare("union(box(vec3(1)), sphere(1.2))", "union(sphere(1.2), box(vec3(1)))", 0);
  compare("intersect(box(vec3(1)), torus(1, 0.3))", "intersect(torus(1, 0.3), box(vec3(1)))", 0);
  compare("smooth_union(box(vec3(1)), sphere(1.2), k: 0.3)", "smooth_union(sphere(1.2), box(vec3(1)), k: 0.3)", 1e-12);
}

TEST(Identities, TranslateThereAndBackIsTheIdentity) {
  compare("translate(translate(torus(1, 0.3), vec3(0.3, -1.7, 2.1)), vec3(-0.3, 1.7, -2.1))", "torus(1, 0.3)", 1e-12);
  compare("rotate_y(rotate_y(box(vec3(1, 0.5, 0.2)), 0.7), -0.7)", "box(vec3(1, 0.5, 0.2))", 1e-12);
  compare("scale(scale(box(vec3(1, 0.5, 0.2)), 2), 0.5)", "box(vec3(1, 0.5, 0.2))", 1e-12);
}

TEST(Identities, SmoothOpsWithZeroRadiusAreTheHardOnesBitForBit) {
  compare("smooth_union(box(vec3(1)), sphere(1.2), k: 0)", "union(box(vec3(1)), sphere(1.2))", 0);
  compare("smooth_intersect(box(vec3(1)), sphere(1.2), k: 0)", "intersect(box(vec3(1)), sphere(1.2))", 0);
  compare("smooth_subtract(box(vec3(1)), sphere(1.2), k: 0)", "subtract(box(vec3(1)), sphere(1.2))", 0);
  // and with k a param set to 0 at run time: the guard keeps it exact, never NaN
  Compilation s = compile_ok("param k = 0.5 in [0, 1]\nscene = smooth_union(box(vec3(1)), sphere(1.2), k: k)\n");
  Compilation h = compile_ok("scene = union(box(vec3(1)), sphere(1.2))\n");
  Tape ts = make_tape(s.scene->ir, s.scene->distance()), th = make_tape(h.scene->ir, h.scene->distance());
  Evaluator<float> es(ts), eh(th);
  es.set_param(0, 0.0);
  for (dvec3 p : random_points(3000, 3, 5)) {
    auto q = glm::vec3(p);
    ASSERT_EQ(es.eval_one(q.x, q.y, q.z), eh.eval_one(q.x, q.y, q.z));
  }
}

TEST(Identities, RepeatIsPeriodic) {
  Compilation c = compile_ok("scene = repeat(torus(0.3, 0.1), vec3(1.5, 0, 2))\n");
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<double> ed(tape);
  Evaluator<float> ef(tape);
  for (dvec3 p : random_points(3000, 5, 3)) {
    for (dvec3 shift : {dvec3(1.5, 0, 0), dvec3(0, 0, 2), dvec3(-3, 0, 4)}) {
      dvec3 q = p + shift;
      EXPECT_NEAR(ed.eval_one(p.x, p.y, p.z), ed.eval_one(q.x, q.y, q.z), 1e-12);
      EXPECT_NEAR(ef.eval_one(float(p.x), float(p.y), float(p.z)), ef.eval_one(float(q.x), float(q.y), float(q.z)), 1e-5);
    }
  }
}

TEST(Identities, DomainOpsAreSubstitutions) {
  compare("twist(box(vec3(0.5, 2, 0.3)), 0.8)", "warp(box(vec3(0.5, 2, 0.3)), rotate_y(p, 0.8 * p.y))", 0);
  compare("translate(sphere(1), vec3(1, 2, 3))", "length(p - vec3(1, 2, 3)) - 1", 0);
  compare("mirror(translate(sphere(0.5), vec3(1, 0, 0)))", "warp(translate(sphere(0.5), vec3(1, 0, 0)), abs(p.x) * vec3(1, 0, 0) + vec3(0, p.y, p.z))", 1e-12);
  compare("polar(translate(sphere(0.2), vec3(1, 0, 0)), 6)", "union(for i in 0..6 { rotate_y(translate(sphere(0.2), vec3(1, 0, 0)), TAU * i / 6) })", 1e-5, 2, false);
}

}  // namespace
}  // namespace sdf::test

namespace sdf::test {
namespace {

// The float interpreter stays within the forward error bound of the double
// one on every example, at random points and on the axes.
TEST(ErrorBound, FloatStaysWithinTheBoundOnEveryExample) {
  std::vector<std::array<double, 3>> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (dvec3 p : random_points(2000, 3, 9)) points.push_back({p.x, p.y, p.z});
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    Compilation c = compile_ok(read_file(path));
    ASSERT_TRUE(c.scene);
    const Scene& s = *c.scene;
    std::vector<double> params = s.param_defaults();
    ErrorBound b = float_error_bound(s.ir, s.distance(), params, 0.3, -0.2, 0.1, 0);
    EXPECT_NEAR(b.value, eval_at(s, 0.3, -0.2, 0.1, true), 1e-12) << path;  // the bound walks the same field
    BoundCheck check = check_float_bound(s, points);
    EXPECT_EQ(check.violation, "") << path;
    EXPECT_GT(check.worst_ratio, 0.0) << path;  // the check compared something
    std::printf("[ error bound ] %s: mean bound %.3g, largest |f - d| / bound %.3f\n", path.filename().c_str(),
                check.mean_bound, check.worst_ratio);
  }
}

}  // namespace
}  // namespace sdf::test
