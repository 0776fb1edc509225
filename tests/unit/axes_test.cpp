// axis: on extrude, revolve, polar, twist and bend (builtins.cpp, axes):
// each operation about x, y, z or a vector is the default operation turned
// by the frame the docs state (its own axis on the new one, a second axis of
// it kept near a world direction), checked by evaluating the default scene,
// its shape turned back by warp, at the turned point: bit for bit for the
// named axes (a permutation with signs), to rounding for vectors. Then the
// bounds: the Lipschitz bound, the range and the step parts of a scene about
// x or z are the default's, a vector axis's twist stays as tight (sampled
// gradients never above it), and the shader agrees with the interpreter.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>

#include "gl_util.h"
#include "ir_dump.h"
#include "lipschitz.h"
#include "render_test_util.h"
#include "scene_settings.h"
#include "step_bounds.h"
#include "test_util.h"

namespace sdf::test {
namespace {

using Dir = std::array<double, 3>;
using Frame = std::array<Dir, 3>;  // the columns of M

// The frame the docs state, written here by its rule: column `own` the
// axis, column `kept` the world direction `near` across it (else column
// `kept2` `near2`), the third making it right-handed.
Frame frame(size_t own, Dir a, size_t kept, Dir near, size_t kept2, Dir near2) {
  auto dot = [](const Dir& u, const Dir& v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  double n = std::sqrt(dot(a, a));
  for (double& c : a) c /= n;
  Frame m{};
  m[own] = a;
  Dir u = near;
  for (size_t k = 0; k < 3; ++k) u[k] -= dot(near, a) * a[k];
  if (dot(u, u) < 1e-12) {
    kept = kept2;
    u = near2;
    for (size_t k = 0; k < 3; ++k) u[k] -= dot(near2, a) * a[k];
  }
  double l = std::sqrt(dot(u, u));
  for (size_t k = 0; k < 3; ++k) m[kept][k] = u[k] / l;
  size_t t = 3 - own - kept;
  const Dir &b = m[(t + 1) % 3], &c = m[(t + 2) % 3];
  m[t] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
  return m;
}
// Own axis y (revolve, polar, twist): x kept near world x, else on y; own
// axis z (extrude, bend): y kept near world y, else x on x.
Frame frame_y(Dir a) { return frame(1, a, 0, {1, 0, 0}, 0, {0, 1, 0}); }
Frame frame_z(Dir a) { return frame(2, a, 1, {0, 1, 0}, 0, {1, 0, 0}); }

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
// M r as a vec3 expression of p (+-p.x and the like where M's entries are 0 and +-1).
std::string turned(const Frame& m) {
  std::string s = "vec3(";
  for (size_t i = 0; i < 3; ++i) {
    std::string e;
    for (size_t j = 0; j < 3; ++j) {
      double w = m[j][i];
      if (w == 0) continue;
      std::string term = std::string("p.") + "xyz"[j];
      e += (e.empty() ? "" : " + ") + (w == 1 ? term : w == -1 ? "-" + term : "(" + num(w) + ") * " + term);
    }
    s += (i ? ", " : "") + e;
  }
  return s + ")";
}
Dir back(const Frame& m, const Dir& p) {  // M^T p
  Dir q{};
  for (size_t i = 0; i < 3; ++i) q[i] = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2];
  return q;
}

struct Case {
  std::string with_axis;  // the scene with the argument
  std::string turned;     // the default scene, shape turned back where the op turns it
  Frame m;
};

// Every operation about `axis` (a language spelling) with direction a.
std::vector<Case> cases(const std::string& axis, const Dir& a) {
  Frame y = frame_y(a), z = frame_z(a);
  std::string ax = ", axis: " + axis + ")";
  const std::string box = "translate(box(vec3(0.3, 1.2, 0.5)), vec3(0.4, 0.2, 0.1))";
  const std::string off = "translate(box(vec3(0.2, 0.3, 0.25)), vec3(1, 0.3, 0.2))";
  auto in = [](const Frame& m, const std::string& s) { return "warp(" + s + ", " + turned(m) + ")"; };
  return {
      {"extrude(round_rect(vec2(0.8, 0.4), 0.1), 0.6" + ax, "extrude(round_rect(vec2(0.8, 0.4), 0.1), 0.6)", z},
      {"revolve(translate(circle(0.3), vec3(0.2, 0.4, 0)), 0.9" + ax,
       "revolve(translate(circle(0.3), vec3(0.2, 0.4, 0)), 0.9)", y},
      {"polar(" + off + ", 5" + ax, "polar(" + in(y, off) + ", 5)", y},
      {"polar(" + off + ", 7, neighbours: 1" + ax, "polar(" + in(y, off) + ", 7, neighbours: 1)", y},
      {"twist(" + box + ", 1.3" + ax, "twist(" + in(y, box) + ", 1.3)", y},
      {"bend(" + box + ", 0.7" + ax, "bend(" + in(z, box) + ", 0.7)", z},
  };
}

std::vector<Dir> sample_points(size_t n, double extent, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Dir> pts;
  for (size_t i = 0; i < n; ++i) pts.push_back({u(rng), u(rng), u(rng)});
  return pts;
}

// The largest |with_axis(p) - turned(M^T p)| over the samples, in float or double.
double worst_difference(const Case& c, bool use_double) {
  Compilation a = compile_ok("scene = " + c.with_axis + "\n"), b = compile_ok("scene = " + c.turned + "\n");
  if (!a.scene || !b.scene) return INFINITY;
  double worst = 0;
  for (const Dir& p : sample_points(1500, 2.5, 7)) {
    Dir q = back(c.m, p);
    double x = eval_at(*a.scene, p[0], p[1], p[2], use_double), y = eval_at(*b.scene, q[0], q[1], q[2], use_double);
    worst = std::max(worst, std::isnan(x) != std::isnan(y) ? INFINITY : std::fabs(x - y));
  }
  return worst;
}

TEST(Axes, NamedAxesAreTheDefaultAtThePermutedPointBitForBit) {
  const std::pair<const char*, Dir> named[] = {{"x", {1, 0, 0}}, {"y", {0, 1, 0}}, {"z", {0, 0, 1}}};
  for (const auto& [name, a] : named)
    for (const Case& c : cases(name, a)) {
      EXPECT_EQ(worst_difference(c, true), 0) << c.with_axis << "\n vs " << c.turned;
      EXPECT_EQ(worst_difference(c, false), 0) << c.with_axis << "\n vs " << c.turned;
    }
}

TEST(Axes, TheDefaultAxisGivesTheDefaultIr) {
  for (const auto& [op, own] : {std::pair{"extrude(circle(1), 0.5", "z"}, {"revolve(circle(0.3), 1", "y"},
                                {"polar(translate(sphere(0.2), vec3(1, 0, 0)), 4", "y"}, {"twist(box(vec3(1)), 2", "y"},
                                {"bend(box(vec3(1)), 0.5", "z"}}) {
    Compilation plain = compile_ok(std::string("scene = ") + op + ")\n");
    std::string vec = own == std::string("y") ? "vec3(0, 3, 0)" : "vec3(0, 0, 0.5)";
    for (const std::string& axis : {std::string(own), vec}) {
      Compilation given = compile_ok(std::string("scene = ") + op + ", axis: " + axis + ")\n");
      ASSERT_TRUE(plain.scene && given.scene);
      EXPECT_EQ(dump_ir(*given.scene), dump_ir(*plain.scene)) << op << " " << axis;
    }
  }
}

TEST(Axes, VectorAxesAreTheDefaultAtTheTurnedPoint) {
  const std::pair<const char*, Dir> vectors[] = {{"vec3(1, 1, 0)", {1, 1, 0}},
                                                 {"vec3(0.3, -0.5, 0.8)", {0.3, -0.5, 0.8}},
                                                 {"vec3(0, -1, 0)", {0, -1, 0}},
                                                 {"vec3(-2, 0.1, -0.4)", {-2, 0.1, -0.4}}};
  for (const auto& [name, a] : vectors)
    for (const Case& c : cases(name, a)) {
      EXPECT_LE(worst_difference(c, true), 1e-12) << c.with_axis << "\n vs " << c.turned;
      EXPECT_LE(worst_difference(c, false), 2e-5) << c.with_axis << "\n vs " << c.turned;
    }
}

Lipschitz bounds_of(const std::string& text, const Box& box, NodeId& root) {
  Compilation c = compile_ok("scene = " + text + "\n");
  root = c.scene->distance();
  return lipschitz(c.scene->ir, box);
}

TEST(Axes, BoundsAndRangesAboutXAndZAreTheDefaults) {
  const Box cube = Box::cube(2.5);
  for (const auto& [name, a] : {std::pair<const char*, Dir>{"x", {1, 0, 0}}, {"z", {0, 0, 1}}})
    for (const Case& c : cases(name, a)) {
      NodeId ra, rb;
      Lipschitz la = bounds_of(c.with_axis, cube, ra), lb = bounds_of(c.turned, cube, rb);
      EXPECT_EQ(la.bound(ra), lb.bound(rb)) << c.with_axis;
      EXPECT_EQ(la.cls[ra], lb.cls[rb]) << c.with_axis;
      EXPECT_EQ(la.range[ra].lo, lb.range[rb].lo) << c.with_axis;
      EXPECT_EQ(la.range[ra].hi, lb.range[rb].hi) << c.with_axis;
    }
}

// The largest |grad| of the field at random points of the box (central
// differences in double).
double sampled_slope(const std::string& text, double half) {
  Compilation c = compile_ok("scene = " + text + "\n");
  const double h = 1e-6;
  double worst = 0;
  for (const Dir& p : sample_points(3000, half, 11)) {
    auto f = [&](double dx, double dy, double dz) { return eval_at(*c.scene, p[0] + dx, p[1] + dy, p[2] + dz, true); };
    double gx = (f(h, 0, 0) - f(-h, 0, 0)) / (2 * h), gy = (f(0, h, 0) - f(0, -h, 0)) / (2 * h);
    double gz = (f(0, 0, h) - f(0, 0, -h)) / (2 * h);
    worst = std::max(worst, std::sqrt(gx * gx + gy * gy + gz * gz));
  }
  return worst;
}

TEST(Axes, AVectorAxisKeepsTheTwistsAndBendsBoundSoundAndTight) {
  // the default's bound at the reach of the cube's corner, sqrt(3) times its
  // half-size: what a frame turned anyhow reaches of the axis at most
  for (const char* op : {"twist(box(vec3(0.3, 1.2, 0.5)), 1.3", "bend(box(vec3(0.3, 1.2, 0.5)), 0.7",
                         "polar(translate(box(vec3(0.2, 0.3, 0.25)), vec3(1, 0.3, 0.2)), 5"}) {
    NodeId rd, rv;
    double own = bounds_of(std::string(op) + ")", Box::cube(2 * std::sqrt(3.0)), rd).bound(rd);
    Lipschitz lv = bounds_of(std::string(op) + ", axis: vec3(0.3, -0.5, 0.8))", Box::cube(2), rv);
    double turned_bound = lv.bound(rv), slope = sampled_slope(std::string(op) + ", axis: vec3(0.3, -0.5, 0.8))", 2);
    std::printf("[ axes ] %s: vector axis L <= %.4g over cube(2), sampled %.4g; default over cube(2 sqrt 3) %.4g\n", op,
                turned_bound, slope, own);
    EXPECT_LE(slope, turned_bound * (1 + 1e-6)) << op;
    EXPECT_LE(turned_bound, own * (1 + 1e-9)) << op;
    EXPECT_NE(lv.cls[rv], Exactness::Unbounded) << op;
  }
}

TEST(Axes, StepPartsAboutXAreTheDefaults) {
  for (const Case& c : cases("x", {1, 0, 0})) {
    if (c.with_axis.rfind("twist", 0) != 0 && c.with_axis.rfind("bend", 0) != 0) continue;
    render::StepReport ra, rb;
    for (auto [text, report] : {std::pair{&c.with_axis, &ra}, {&c.turned, &rb}}) {
      Compilation s = compile_ok("scene = " + *text + "\n");
      render::RenderSettings st;
      render::bounded_scene(*s.scene, st, frame_of(*s.scene, st), 6, report);
    }
    EXPECT_EQ(ra.whole, rb.whole) << c.with_axis;
    ASSERT_EQ(ra.parts.size(), rb.parts.size()) << c.with_axis;
    ASSERT_GE(ra.parts.size(), 1u) << c.with_axis;
    for (size_t k = 0; k < ra.parts.size(); ++k) EXPECT_NEAR(ra.parts[k].bound, rb.parts[k].bound, 1e-9 * rb.parts[k].bound) << c.with_axis;
  }
}

TEST(AxesGpu, TheShaderAgreesWithTheInterpreter) {
  ASSERT_TRUE(context()) << "no GL context";
  std::vector<float> xyz;
  for (const Dir& p : sample_points(2000, 2.5, 3))
    xyz.insert(xyz.end(), {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
  for (const auto& [name, a] : {std::pair<const char*, Dir>{"x", {1, 0, 0}}, {"vec3(0.3, -0.5, 0.8)", {0.3, -0.5, 0.8}}})
    for (const Case& c : cases(name, a)) {
      Compilation s = compile_ok("scene = " + c.with_axis + "\n");
      std::vector<float> gpu = gpu_distances(*s.scene, xyz), cpu = cpu_distances(*s.scene, xyz);
      ASSERT_EQ(gpu.size(), cpu.size());
      size_t differ = 0;
      for (size_t k = 0; k < gpu.size(); ++k)
        differ += std::fabs(static_cast<double>(gpu[k]) - cpu[k]) > 4e-6 + 64 * std::fabs(cpu[k]) * FLT_EPSILON;
      EXPECT_EQ(differ, 0u) << c.with_axis;
    }
}

}  // namespace
}  // namespace sdf::test
