// The Lipschitz bounds (lipschitz.h, the gradient column of ops.def): the
// gradient measured by central differences in double never exceeds a node's
// derived bound, at every node of every example and of random trees;
// primitives at rigidly moved points are exact with a bound of exactly 1;
// smooth unions keep their operands' bound; a twist's bound grows with how
// far its child reaches; the step field is never above the distance where
// the distance over-estimates.
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "audit.h"
#include "detail.h"
#include "interp.h"
#include "lipschitz.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

struct Sampled {
  size_t checked = 0, jumps = 0;
  double worst = 0;  // largest measured / bound
  std::string first;  // the first violation
};

// Central differences at step h and h/4 of every node at each point; a node
// whose estimate grows as the step shrinks is at a jump there (floor, the
// edge of a repeated cell), which a Lipschitz bound does not speak of.
Sampled sample(const Ir& ir, const Lipschitz& l, const std::vector<std::array<double, 3>>& pts, double h,
               const std::vector<double>& params = {}, double time = 0) {
  std::vector<NodeId> ids;
  for (NodeId i = 0; i < ir.size(); ++i) ids.push_back(i);
  Tape tape = make_tape(ir, ids);
  Evaluator<double> ev(tape);
  ev.set_time(time);
  for (size_t i = 0; i < params.size(); ++i) ev.set_param(i, params[i]);
  std::vector<double> lo(ids.size()), hi(ids.size());
  std::vector<double*> plo, phi;
  for (size_t i = 0; i < ids.size(); ++i) plo.push_back(&lo[i]), phi.push_back(&hi[i]);
  auto grad = [&](std::array<double, 3> p, double step, std::vector<double>& g2) {
    g2.assign(ids.size(), 0);
    for (size_t axis = 0; axis < 3; ++axis) {
      std::array<double, 3> a = p, b = p;
      a[axis] += step;
      b[axis] -= step;
      ev.eval_all(&a[0], &a[1], &a[2], 1, phi.data());
      ev.eval_all(&b[0], &b[1], &b[2], 1, plo.data());
      for (size_t n = 0; n < ids.size(); ++n) {
        double d = (hi[n] - lo[n]) / (2 * step);
        g2[n] += d * d;
      }
    }
  };
  Sampled s;
  std::vector<double> coarse, fine;
  for (const auto& p : pts) {
    grad(p, h, coarse);
    grad(p, h / 4, fine);
    for (size_t n = 0; n < ids.size(); ++n) {
      double gc = std::sqrt(coarse[n]), gf = std::sqrt(fine[n]);
      if (!std::isfinite(gc) || !std::isfinite(gf)) continue;
      if (gf > 2 * gc + 1e-6) {
        ++s.jumps;
        continue;
      }
      double g = std::min(gc, gf), bound = l.bound(static_cast<NodeId>(n));
      ++s.checked;
      if (bound > 0) s.worst = std::max(s.worst, g / bound);
      if (g <= bound * (1 + 1e-6) + 1e-5 * (1 + bound)) continue;
      if (s.first.empty())
        s.first = "node %" + std::to_string(n) + " (" + op_info(ir.node(ids[n]).op).name + "): |grad| " +
                  std::to_string(g) + " > bound " + std::to_string(bound) + " at (" + std::to_string(p[0]) + ", " +
                  std::to_string(p[1]) + ", " + std::to_string(p[2]) + ")";
    }
  }
  return s;
}

std::vector<std::array<double, 3>> points_in(std::mt19937& rng, const Box& b, size_t n) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::array<double, 3>> pts;
  auto at = [&](const Interval& i) { return i.lo + (i.hi - i.lo) * u(rng); };
  for (size_t i = 0; i < n; ++i) pts.push_back({at(b.x), at(b.y), at(b.z)});
  return pts;
}

double distance_bound(const std::string& text, double half) {
  Compilation c = compile_ok("scene = " + text);
  Lipschitz l = lipschitz(c.scene->ir, Box::cube(half));
  return l.bound(c.scene->distance());
}

Exactness distance_class(const std::string& text, double half = 4) {
  Compilation c = compile_ok("scene = " + text);
  return lipschitz(c.scene->ir, Box::cube(half)).cls[c.scene->distance()];
}

TEST(Lipschitz, PrimitivesAtRigidlyMovedPointsAreExact) {
  for (const char* text : {"sphere(1)", "box(vec3(1, 2, 0.5))", "torus(1, 0.25)", "round_box(vec3(1), 0.1)",
                           "capsule(vec3(0), vec3(1, 2, 0), 0.3)", "cylinder(0.5)", "capped_cylinder(0.5, 1)",
                           "cone(1, 2)", "plane(vec3(1, 2, 3), 0.5)", "translate(sphere(1), vec3(3, 0, 0))",
                           "rotate_y(box(vec3(1)), 0.7)", "rotate(box(vec3(1)), vec3(1, 2, 3), 1.1)",
                           "union(sphere(1), translate(box(vec3(1)), vec3(2, 0, 0)))"}) {
    EXPECT_NEAR(distance_bound(text, 4), 1.0, 1e-6) << text;
    EXPECT_EQ(distance_class(text), Exactness::Exact) << text;
  }
}

TEST(Lipschitz, BlendsAndScalesKeepTheirOperandsBound) {
  for (const char* text : {"smooth_union(sphere(1), translate(box(vec3(1)), vec3(1.5, 0, 0)), k: 0.5)",
                           "smooth_subtract(box(vec3(1)), sphere(1.2), k: 0.2)", "scale(box(vec3(1)), 2)",
                           "intersect(sphere(1), box(vec3(0.8)))"}) {
    double b = distance_bound(text, 4);
    EXPECT_LE(b, 1 + 1e-6) << text;
    EXPECT_NE(distance_class(text), Exactness::Over) << text;
  }
  EXPECT_EQ(distance_class("intersect(sphere(1), box(vec3(0.8)))"), Exactness::Bound);
  // iq's ellipsoid divides by a length that reaches 0 at its centre: no
  // finite bound from intervals (the render leaves it as it is)
  EXPECT_EQ(distance_class("ellipsoid(vec3(1, 2, 3))"), Exactness::Unbounded);
}

TEST(Lipschitz, DistortionsOverEstimateByABoundThatGrowsWithTheReach) {
  const std::string twist = "twist(box(vec3(0.5, 2, 0.5)), 4)";
  double near = distance_bound(twist, 1), far = distance_bound(twist, 3);
  EXPECT_GT(near, 1.5);
  EXPECT_GT(far, 2 * near);
  EXPECT_EQ(distance_class(twist), Exactness::Over);
  // unbounded when the point reaches infinitely far
  Compilation c = compile_ok("scene = " + twist);
  EXPECT_EQ(lipschitz(c.scene->ir, Box{}).cls[c.scene->distance()], Exactness::Unbounded);
  // displacement by fbm of amplitude a adds a multiple of a
  double plain = distance_bound("sphere(1)", 4);
  double bumpy = distance_bound("sphere(1) + 0.1 * noise(p * 4)", 4);
  EXPECT_GT(bumpy, plain + 0.5);
  EXPECT_LT(bumpy, plain + 0.1 * 4 * 3 * std::sqrt(3.0) + 1e-6);
}

TEST(Lipschitz, BoundsHoldAtEveryNodeOfEveryExample) {
  std::mt19937 rng(3);
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    Compilation c = compile_ok(read_file(path), path.filename().string());
    const Scene& s = *c.scene;
    FrameInputs in;
    in.params = s.param_defaults();
    Box box = render::audit_bounds(s, in).box();  // the framed region and a quarter, as sdfc audit samples
    Lipschitz l = lipschitz(s.ir, box);
    Sampled got = sample(s.ir, l, points_in(rng, box, 300), 1e-5, in.params);
    EXPECT_TRUE(got.first.empty()) << path.filename() << ": " << got.first;
    EXPECT_GT(got.checked, 300u) << path.filename();
    std::printf("%-24s distance L <= %-10.4g %-9s\n", path.filename().c_str(), l.bound(s.distance()),
                exactness_name(l.cls[s.distance()]));
  }
}

// Folds, polar repetition, moved profiles and a mix by a piecewise constant
// weight: slope 1 wherever the field is continuous, so the derived bound is 1 and sdfc audit's sampled gradient
// reaches it (ratio 1 within the sampling's rounding).
// floor is a whole-number step: slope 0 over an operand with a bounded
// gradient, none over one that jumps at every float (a hash of p); in float
// it is the identity beyond 2^23, so a reach past that has slope 1.
TEST(Lipschitz, FloorHasNoZeroSlopeOverAHashOrPastFloatsWholeNumbers) {
  EXPECT_EQ(distance_bound("sphere(1) + 0.1 * floor(4 * hash(p))", 4), INFINITY);
  EXPECT_NEAR(distance_bound("plane(vec3(0, 1, 0), 0) + 0.1 * floor(p.x)", 4), 1.0, 1e-6);
  EXPECT_NEAR(distance_bound("plane(vec3(0, 1, 0), 0) + 0.1 * floor(p.x)", 1e8), std::sqrt(1.01), 1e-6);
}

TEST(Lipschitz, FoldsPolarAndMovedProfilesAreBoundedByOne) {
  for (const char* text : {"polar(translate(sphere(0.2), vec3(1, 0, 0)), 4)",
                           "polar(translate(box(vec3(0.2, 0.5, 0.3)), vec3(1, 0, 0)), 6, neighbours: 1)",
                           "polar(translate(torus(0.3, 0.1), vec3(1, 0, 0)), 5, neighbours: 2)",
                           "mirror(translate(sphere(0.5), vec3(1, 0, 0)), vec3(1, 0, 0))",
                           "mirror(translate(box(vec3(0.3)), vec3(0, 0, 1)), vec3(0, 0, 1))",
                           "repeat(sphere(0.3), vec3(1, 0, 1))", "repeat(box(vec3(0.2)), vec3(1, 1, 1), vec3(3, 3, 3))",
                           "extrude(translate(circle(0.5), vec3(1, 0, 0)), 0.3)",
                           "translate(extrude(rect(vec2(0.5, 0.2)), 0.3), vec3(1, 2, 0))",
                           "revolve(translate(circle(0.25), vec3(0, 0.5, 0)), 1)",
                           "translate(revolve(rect(vec2(0.25, 0.5)), 1), vec3(0, 1, 2))",
                           "repeat(mix(sphere(0.3), box(vec3(0.3)), step(0.5, hash(cell))), vec3(1, 0, 1))"}) {
    Compilation c = compile_ok(std::string("scene = ") + text);
    render::Audit a = render::audit_scene(*c.scene, FrameInputs{}, 4000);
    EXPECT_NEAR(a.derived, 1.0, 1e-9) << text;
    EXPECT_FALSE(a.exceeded()) << text << ": sampled " << a.largest;
    EXPECT_GT(a.largest, 0.999) << text;  // the bound is the field's constant
  }
}

// A product of sinusoids of distinct coordinates is bounded by its
// amplitude times the largest frequency (field.sdf's wobble: 0.1 * 8), not
// per component (sqrt(3) times that); the audit never exceeds it and comes
// close.
TEST(Lipschitz, AProductOfSinusoidsIsBoundedByItsLargestFrequency) {
  EXPECT_NEAR(distance_bound("0.1 * sin(8 * p.x) * sin(8 * p.y) * sin(8 * p.z)", 4), 0.8, 1e-9);
  EXPECT_NEAR(distance_bound("-0.5 * cos(2 * p.x + 1) * sin(3 * p.z)", 4), 1.5, 1e-9);
  // two factors of one coordinate: not the form, the general rule's bound
  EXPECT_GT(distance_bound("sin(2 * p.x) * sin(3 * p.x)", 4), 3.0);
  for (const char* text : {"length(p) - 1 + 0.1 * sin(8 * p.x) * sin(8 * p.y) * sin(8 * p.z)",
                           "0.3 * sin(4 * p.x) * cos(6 * p.y) + 0.2 * p.z"}) {
    Compilation c = compile_ok(std::string("scene = ") + text);
    render::Audit a = render::audit_scene(*c.scene, FrameInputs{}, 4000);
    EXPECT_FALSE(a.exceeded()) << text << ": sampled " << a.largest << " against " << a.derived;
    EXPECT_GT(a.largest, 0.9 * a.derived) << text;
  }
}

// The largest singular value of the Jacobian of f at p (central
// differences, then power iteration on J^T J).
double jacobian_sigma(const std::function<std::array<double, 3>(std::array<double, 3>)>& f, std::array<double, 3> p) {
  double j[3][3];
  for (size_t c = 0; c < 3; ++c) {
    std::array<double, 3> a = p, b = p;
    a[c] += 1e-6, b[c] -= 1e-6;
    std::array<double, 3> fa = f(a), fb = f(b);
    for (size_t r = 0; r < 3; ++r) j[r][c] = (fa[r] - fb[r]) / 2e-6;
  }
  std::array<double, 3> v = {0.6, 0.7, 0.4};
  double lambda = 0;
  for (int it = 0; it < 200; ++it) {
    std::array<double, 3> jv{}, w{};
    for (size_t r = 0; r < 3; ++r)
      for (size_t c = 0; c < 3; ++c) jv[r] += j[r][c] * v[c];
    for (size_t c = 0; c < 3; ++c)
      for (size_t r = 0; r < 3; ++r) w[c] += j[r][c] * jv[r];
    lambda = std::hypot(w[0], w[1], w[2]);
    for (size_t c = 0; c < 3; ++c) v[c] = w[c] / lambda;
  }
  return std::sqrt(lambda);
}

// A twist's and a bend's point maps: the derived bound of a primitive at the
// moved point is the Jacobian's largest singular value over the box, at its
// true radius: (k r + sqrt(k^2 r^2 + 4)) / 2 for the twist, and no less than
// the sampled one for the bend (its largest at the box's corners).
TEST(Lipschitz, TwistAndBendTakeTheJacobiansLargestSingularValue) {
  const double k = 4, a = 0.8, kr = k * std::hypot(a, a);
  Box box{{-a, a}, {-2, 2}, {-a, a}};
  Compilation twist = compile_ok("scene = twist(box(vec3(0.5, 2, 0.5)), 4)");
  double derived = lipschitz(twist.scene->ir, box).bound(twist.scene->distance());
  EXPECT_NEAR(derived, (kr + std::sqrt(kr * kr + 4)) / 2, 1e-9);
  auto twisted = [&](std::array<double, 3> p) {  // rotate_y(p, k p.y)
    double t = k * p[1], c = std::cos(t), s = std::sin(t);
    return std::array<double, 3>{c * p[0] + s * p[2], p[1], c * p[2] - s * p[0]};
  };
  double sampled = 0;
  for (double y = -2; y <= 2; y += 0.01) sampled = std::max(sampled, jacobian_sigma(twisted, {a, y, a}));
  EXPECT_LE(sampled, derived * (1 + 1e-6));
  EXPECT_GT(sampled, derived * 0.999);

  const double kb = 0.5;
  Compilation bend = compile_ok("scene = bend(box(vec3(2, 0.3, 0.3)), 0.5)");
  Box bbox{{-2.5, 2.5}, {-1.3, 1.3}, {-1.3, 1.3}};
  double bent_bound = lipschitz(bend.scene->ir, bbox).bound(bend.scene->distance());
  auto bent = [&](std::array<double, 3> p) {  // rotate_z(p, k p.x)
    double t = kb * p[0], c = std::cos(t), s = std::sin(t);
    return std::array<double, 3>{c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]};
  };
  double worst = 0;
  for (double x : {-2.5, 2.5})
    for (double y : {-1.3, 1.3}) worst = std::max(worst, jacobian_sigma(bent, {x, y, 0}));
  EXPECT_LE(worst, bent_bound * (1 + 1e-6));
  EXPECT_LT(bent_bound, worst * 1.05);
}

// The rules above in combination (a twist of a polar fold, a bend of a
// twist, folds of moved and turned shapes, profiles of unions): the central
// differences never exceed the bound at any node, over a box that holds the
// axis (where atan2 and the turns are worst).
TEST(Lipschitz, FoldsAndTurnsComposedNeverExceedTheirBound) {
  std::mt19937 rng(11);
  for (const char* text : {"twist(polar(translate(box(vec3(0.2, 1, 0.1)), vec3(0.6, 0, 0)), 5, neighbours: 1), 2)",
                           "bend(twist(box(vec3(0.3, 1.5, 0.3)), -3), 0.7)",
                           "polar(twist(translate(box(vec3(0.1, 1, 0.1)), vec3(0.5, 0, 0.2)), 3), 3)",
                           "translate(twist(translate(box(vec3(0.3, 1, 0.2)), vec3(0.4, 0, 0)), 2.5), vec3(0.3, 0, -0.5))",
                           "mirror(bend(translate(box(vec3(0.5, 0.1, 0.2)), vec3(0.7, 0.3, 0)), 1.5), vec3(1, 0, 0))",
                           "twist(mirror(translate(torus(0.4, 0.1), vec3(0.5, 0, 0)), vec3(1, 0, 0)), 1.5)",
                           "rotate_y(twist(capsule(vec3(0, -1, 0.3), vec3(0, 1, -0.3), 0.2), 2), 0.6)",
                           "revolve(union(translate(circle(0.2), vec3(0.3, 0.4, 0)), rect(vec2(0.1, 0.5))), 0.5)",
                           "extrude(translate(polygon(vec2(0, 0), vec2(1, 0), vec2(0, 1)), vec3(-0.3, 0.2, 0)), 0.4)",
                           "twist(extrude(translate(circle(0.3), vec3(0.4, 0, 0)), 1), 2)",
                           "polar(smooth_union(translate(sphere(0.3), vec3(0.8, 0, 0)), translate(box(vec3(0.2)), vec3(1.2, 0.2, 0)), k: 0.2), 7)",
                           "repeat(twist(box(vec3(0.2, 0.5, 0.2)), 3), vec3(1.5, 0, 1.5))"}) {
    Compilation c = compile_ok(std::string("scene = ") + text);
    Box box = Box::cube(1.6);
    Lipschitz l = lipschitz(c.scene->ir, box);
    EXPECT_LT(l.bound(c.scene->distance()), INFINITY) << text;
    Sampled got = sample(c.scene->ir, l, points_in(rng, box, 1500), 1e-6);
    EXPECT_TRUE(got.first.empty()) << text << ": " << got.first << "\n" << dump_lipschitz(c.scene->ir, l, {});
    EXPECT_GT(got.checked, 1500u) << text;
  }
}

// A material's bump never enters the distance's bound: the render's replay
// for fbm's level of detail (detail_scene) keeps the primitives' exact marks,
// so an exact box beside a bumped sphere stays exact with L = 1.
TEST(Lipschitz, AMaterialsBumpLeavesTheDistanceExact) {
  Compilation c = compile_ok(
      "material rough { color = vec3(0.7); bump = 0.02 * fbm(p * 20, octaves: 3) }\n"
      "scene = union(paint(sphere(1), rough), translate(box(vec3(0.5)), vec3(2, 0, 0)))");
  render::RenderSettings settings;
  settings.detail.max_octaves = 2;  // a replay that changes the IR
  Scene d = render::detail_scene(*c.scene, settings, 90, 0.0);
  ASSERT_NE(d.ir.size(), c.scene->ir.size());
  Lipschitz l = lipschitz(d.ir, Box::cube(4));
  EXPECT_NEAR(l.bound(d.distance()), 1.0, 1e-9);
  EXPECT_EQ(l.cls[d.distance()], Exactness::Exact);
}

// Random trees over every op, leaves x, y, z, a param with a range and
// constants, bounded over a box; the central differences agree.
NodeId leaf(Ir& ir, std::mt19937& rng) {
  const double consts[] = {0.0, 1.0, -2.5, 0.5, 3.0, 7.0};
  switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
    case 0: return ir.input(Op::X);
    case 1: return ir.input(Op::Y);
    case 2: return ir.input(Op::Z);
    case 3: return ir.param(0);
    default: return ir.constant(consts[std::uniform_int_distribution<int>(0, 5)(rng)]);
  }
}

TEST(Lipschitz, RandomTreesNeverExceedTheirBound) {
  std::mt19937 rng(29);
  size_t checked = 0, finite = 0;
  std::uniform_real_distribution<double> pv(0.5, 2);
  for (int tree = 0; tree < 400; ++tree) {
    Ir ir;
    ir.set_param_range(0, 0.5, 2);
    std::vector<NodeId> roots{random_op_tree(ir, rng, 5, leaf)};
    Ir small = ir.compact(roots);
    Box box = Box::cube(tree % 2 ? 3 : 0.5);
    Lipschitz l = lipschitz(small, box);
    finite += l.bound(roots[0]) < INFINITY;
    Sampled got = sample(small, l, points_in(rng, box, 24), 1e-6, {pv(rng)});
    EXPECT_TRUE(got.first.empty()) << "tree " << tree << ": " << got.first << "\n" << dump_lipschitz(small, l, {"k"});
    checked += got.checked;
  }
  EXPECT_GT(checked, 20000u);
  EXPECT_GT(finite, 100u);
}

// Points on the surface of twist(box(h), k): the box's faces on a grid,
// turned back by the twist (it keeps y, so the inverse turns by -k y).
std::vector<std::array<double, 3>> twisted_box_surface(const std::array<double, 3>& h, double k, int n) {
  std::vector<std::array<double, 3>> out;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0})
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          std::array<double, 3> q{};
          int u = (axis + 1) % 3, v = (axis + 2) % 3;
          q[axis] = side * h[axis];
          q[u] = h[u] * (2.0 * i / n - 1);
          q[v] = h[v] * (2.0 * j / n - 1);
          double a = -k * q[1], c = std::cos(a), s = std::sin(a);  // rotate_y: (z, x) -> (c z - s x, s z + c x)
          out.push_back({s * q[2] + c * q[0], q[1], c * q[2] - s * q[0]});
        }
  return out;
}

TEST(Lipschitz, TheStepFieldNeverStepsPastTheSurface) {
  const double k = 3;
  const std::array<double, 3> h = {0.5, 1.5, 0.5};
  Compilation c = compile_ok("scene = twist(box(vec3(0.5, 1.5, 0.5)), 3)");
  Ir ir = c.scene->ir;
  NodeId d = c.scene->distance();
  Box box = {{-1.2, 1.2}, {-2.2, 2.2}, {-1.2, 1.2}};
  Lipschitz whole = lipschitz(ir, Box::cube(8));
  std::vector<NodeId> parts = over_parts(ir, d, whole);
  ASSERT_EQ(parts.size(), 1u);
  double local = lipschitz(ir, box).bound(parts[0]);
  EXPECT_LT(local, whole.bound(parts[0]));
  NodeId step = step_field(ir, d, {BoundedPart{.part = parts[0], .bound = local, .box = box, .margin = 0.1}});
  ASSERT_NE(step, d);
  Tape field = make_tape(ir, std::vector<NodeId>{d, step});
  Evaluator<double> ev(field);
  double out_d = 0, out_s = 0;
  double* outs[2] = {&out_d, &out_s};
  auto surface = twisted_box_surface(h, k, 60);
  for (const auto& s : surface) {
    ev.eval_all(&s[0], &s[1], &s[2], 1, outs);
    EXPECT_NEAR(out_d, 0, 1e-9);  // the sampling is right
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4, 4);
  size_t outside = 0, in_box = 0;
  for (int i = 0; i < 1500; ++i) {
    double x = u(rng), y = u(rng), z = u(rng);
    ev.eval_all(&x, &y, &z, 1, outs);
    if (out_d <= 0) {
      EXPECT_LE(out_s, 0) << x << " " << y << " " << z;
      continue;
    }
    double nearest = INFINITY;  // at least the true distance
    for (const auto& s : surface) nearest = std::min(nearest, std::hypot(x - s[0], y - s[1], z - s[2]));
    EXPECT_LE(out_s, nearest) << x << " " << y << " " << z;  // never steps past the surface
    EXPECT_GT(out_s, 0) << x << " " << y << " " << z;       // and never hits before it
    ++outside;
    in_box += box.x.contains(x) && box.y.contains(y) && box.z.contains(z);
  }
  EXPECT_GT(outside, 1000u);
  EXPECT_GT(in_box, 50u);
}

}  // namespace
}  // namespace sdf::test
