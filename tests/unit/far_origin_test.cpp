// Far from the origin (issue 9, item 4): a repeated scene seen 1e3, 1e5 and
// 4e7 units along its repeat axis renders as it does at the origin, on GL
// and on the CPU, because both draw the camera-relative scene
// (render/relative.h); the plain scene seen from 4e7 is wrong (the
// remedy matters). And the march's extremes: a camera inside a solid, rays
// parallel to a plane, rays that never hit give no non-finite pixel and end
// within the step budget. Real GL on llvmpipe (render_test_util.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "interp.h"
#include "cpu_steps.h"
#include "relative.h"
#include "render_test_util.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

constexpr int kW = 160, kH = 90;

// Columns every 2 units along x, a floor; the eye 6 in front of a column.
const char* kColumns =
    "scene = union(repeat(capsule(vec3(0, -1, 0), vec3(0, 1, 0), 0.3), vec3(2, 0, 0)), plane(vec3(0, 1, 0), 1))\n";

render::RenderSettings seen_from(double x) {
  render::RenderSettings s;
  s.camera = {.eye = {x, 0.5, 6}, .target = {x, 0, 0}, .up = {0, 1, 0}, .fov = 60};
  s.camera_given = true;
  return s;
}

using Draw = Image (*)(const Scene&, const render::RenderSettings&, bool relative);
Image on_gpu(const Scene& s, const render::RenderSettings& st, bool relative) { return gpu_image(s, st, kW, kH, relative); }
Image on_cpu(const Scene& s, const render::RenderSettings& st, bool relative) {
  return cpu_image(s, st, kW, kH, nullptr, relative);
}

void far_matches_origin(Draw draw, const char* name) {
  Compilation c = compile_ok(kColumns);
  ASSERT_TRUE(c.scene);
  Image origin = draw(*c.scene, seen_from(0), true);
  ASSERT_GT(render::stats_of(draw(*c.scene, [] { auto s = seen_from(0); s.view = render::View::Stats; return s; }(), true).rgba).hit,
            size_t(kW * kH / 3));
  for (double x : {1e3, 1e5, 4e7}) {
    double share = differing(origin, draw(*c.scene, seen_from(x), true));
    std::printf("[ far ] %s at %g: %.3f%% of pixels differ from the origin render\n", name, x, 100 * share);
    EXPECT_LE(share, 0.001) << name << " at " << x;
  }
  // The remedy matters: the plain scene from 4e7 is another picture.
  double plain = differing(origin, draw(*c.scene, seen_from(4e7), false));
  std::printf("[ far ] %s at 4e7 without the remedy: %.3f%% of pixels differ\n", name, 100 * plain);
  EXPECT_GE(plain, 0.2) << name;
}

TEST(FarOrigin, GpuRenderMatchesTheOriginRender) {
  REQUIRE_RENDER_GL();
  far_matches_origin(on_gpu, "GL");
}

TEST(FarOrigin, CpuRenderMatchesTheOriginRender) { far_matches_origin(on_cpu, "CPU"); }

// Not only repeats: a shape placed 4e7 away and seen from 6 units renders
// as the same shape at the origin (its translation meets the origin in
// double), on both backends.
TEST(FarOrigin, GpuAndCpuAShapePlacedFarAwayRendersAsAtTheOrigin) {
  const char* floor = "plane(vec3(0, 1, 0), 1)";
  Compilation here = compile_ok(std::string("scene = union(sphere(1), ") + floor + ")\n");
  Compilation there = compile_ok(std::string("scene = union(translate(sphere(1), vec3(40000000, 0, 0)), ") + floor + ")\n");
  ASSERT_TRUE(here.scene && there.scene);
  for (Draw draw : {on_cpu, on_gpu}) {
    if (draw == on_gpu && !render_context()) continue;
    double share = differing(draw(*here.scene, seen_from(0), true), draw(*there.scene, seen_from(4e7), true));
    EXPECT_LE(share, 0.001) << (draw == on_gpu ? "GL" : "CPU");
    double plain = differing(draw(*here.scene, seen_from(0), true), draw(*there.scene, seen_from(4e7), false));
    EXPECT_GE(plain, 0.05) << (draw == on_gpu ? "GL" : "CPU");
    std::printf("[ far ] sphere at 4e7 on %s: %.3f%% differ, %.3f%% without the remedy\n", draw == on_gpu ? "GL" : "CPU",
                100 * share, 100 * plain);
  }
}

// The relative scene is the same field moved: at q it is the scene's
// distance at q + O (in double), the repeat's offset is reduced at compile
// time (no constant near 4e7 is left), and roots, params and spans survive.
TEST(FarOrigin, RelativeSceneIsTheFieldAboutTheOrigin) {
  Compilation c = compile_ok(
      "param r = 0.3 in [0.1, 0.9]\n"
      "scene = union(repeat(capsule(vec3(0, -1, 0), vec3(0, 1, 0), r), vec3(2, 0, 0)), "
      "translate(sphere(1), vec3(40000001, 0, 0)))\n");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  render::Vec3 o = {4e7, 0.5, 6};
  Scene rel = render::relative_scene(s, o);
  ASSERT_EQ(rel.roots.size(), s.roots.size());
  for (size_t i = 0; i < s.roots.size(); ++i) EXPECT_EQ(rel.roots[i].name, s.roots[i].name);
  ASSERT_EQ(rel.params.size(), 1u);
  EXPECT_EQ(rel.node_span.size(), rel.ir.size());
  size_t spanned = 0;
  for (size_t i = 0; i < rel.ir.size(); ++i) {
    const Node& n = rel.ir.node(NodeId(i));
    if (n.op == Op::Const) {
      EXPECT_LT(std::fabs(n.value), 1e3) << "constant " << n.value << " left unreduced";
    }
    if (n.op == Op::Param) {
      EXPECT_EQ(rel.ir.range(NodeId(i)).hi, 0.9);
    }
    spanned += rel.node_span[i].end > rel.node_span[i].begin;
  }
  size_t spanned_before = 0;
  for (const Span& sp : s.node_span) spanned_before += sp.end > sp.begin;
  EXPECT_GE(spanned + 2, spanned_before);  // x + O.x's own leaves may go unnamed
  EXPECT_EQ(rel.node_span[rel.distance()].begin, s.node_span[s.distance()].begin);
  EXPECT_EQ(rel.node_span[rel.distance()].end, s.node_span[s.distance()].end);
  Tape world_tape = make_tape(s.ir, s.distance()), about_tape = make_tape(rel.ir, rel.distance());
  Evaluator<double> world(world_tape), about(about_tape);
  world.set_param(0, 0.3);
  about.set_param(0, 0.3);
  for (double qx : {-3.0, -0.7, 0.0, 0.4, 1.0, 2.5})
    for (double qy : {-1.0, 0.0, 0.8}) {
      double want = world.eval_one(o[0] + qx, o[1] + qy, o[2] - 5.5);
      EXPECT_NEAR(about.eval_one(qx, qy, -5.5), want, 1e-6) << qx << "," << qy;
    }
  // The origin 0 changes nothing, and a camera near the origin gets it.
  EXPECT_EQ(render::relative_scene(s, {0, 0, 0}).ir.size(), s.ir.size());
  render::RenderSettings near;
  near.camera.eye = {31.9, -31.9, 4};
  EXPECT_EQ(render::render_origin(near), (render::Vec3{0, 0, 0}));
  near.camera.eye = {4e7 + 3, 0.5, -40};
  EXPECT_EQ(render::render_origin(near), (render::Vec3{4e7, 0, -64}));
}

// Stats view: no non-finite pixel, no ray past the step budget; shaded: no
// magenta. At the origin and 4e7 away (camera-relative).
void sound_march(const std::string& text, render::Camera camera, const char* what) {
  Compilation c = compile_ok(text);
  ASSERT_TRUE(c.scene);
  for (double x : {0.0, 4e7}) {
    render::RenderSettings st;
    st.camera = camera;
    st.camera.eye[0] += x;
    st.camera.target[0] += x;
    st.camera_given = true;
    render::RenderSettings stats = st;
    stats.view = render::View::Stats;
    for (bool gpu : {false, true}) {
      if (gpu && !render_context()) continue;
      Image si = gpu ? gpu_image(*c.scene, stats, kW, kH) : cpu_image(*c.scene, stats, kW, kH);
      Image img = gpu ? gpu_image(*c.scene, st, kW, kH) : cpu_image(*c.scene, st, kW, kH);
      render::RenderStats r = render::stats_of(si.rgba);
      size_t magenta = 0;
      for (size_t i = 0; i + 3 < img.rgba.size(); i += 4)
        magenta += img.rgba[i] == 255 && img.rgba[i + 1] == 0 && img.rgba[i + 2] == 255;
      std::printf("[ far ] %s at %g on %s: %zu hit, %zu inside, %zu out of steps, %zu non-finite, max %d steps\n", what, x,
                  gpu ? "GL" : "CPU", r.hit, r.inside, r.out_of_steps, r.non_finite, r.max_steps);
      EXPECT_EQ(r.pixels, size_t(kW * kH));
      EXPECT_EQ(r.non_finite, 0u) << what;
      EXPECT_EQ(magenta, 0u) << what;
      EXPECT_LE(r.max_steps, st.march.max_steps) << what;
    }
  }
}

TEST(FarOrigin, GpuAndCpuCameraInsideASolid) {
  sound_march("scene = repeat(sphere(3), vec3(8, 0, 0))\n", {.eye = {0.5, 0.2, 1}, .target = {0, 0, -1}}, "inside a sphere");
}

TEST(FarOrigin, GpuAndCpuRaysParallelToAPlane) {
  sound_march("scene = plane(vec3(0, 1, 0), 0)\n", {.eye = {0, 0.5, 0}, .target = {0, 0.5, -1}}, "parallel to a plane");
}

TEST(FarOrigin, GpuAndCpuRaysThatNeverHit) {
  sound_march("scene = translate(sphere(1), vec3(0, 0, 10))\n", {.eye = {0, 0, 0}, .target = {0, 0, -1}}, "never hit");
}

}  // namespace
}  // namespace sdf::test

namespace sdf::test {
namespace {

// Parts of a field that read the point non-affinely (a length about the
// world origin) still see p + origin in float: the normal's step must stay
// above the ULP of the world position, not of the small relative one.
// (sin(p.x) no longer does: Ir::make reduces its fixed phase modulo 2 pi.)
TEST(FarOrigin, TheNormalStepCountsWhatTheFieldStillReads) {
  render::RenderSettings s;
  s.camera.eye = {1e5 + 3, 1, 0};
  s.camera.target = {1e5, 0, 0};
  render::Vec3 o = render::render_origin(s);
  // the length reads x + 1e5 in float; a repeat and a translation fold away
  Compilation wavy = compile_ok("scene = plane(vec3(0, 1, 0), 0) + 0.1 * sin(length(p.xz))\n");
  Compilation cols = compile_ok("scene = repeat(translate(sphere(0.4), vec3(0.3, 0, 0)), vec3(2, 0, 0))\n");
  Scene wr = render::relative_scene(*wavy.scene, o), cr = render::relative_scene(*cols.scene, o);
  EXPECT_EQ(render::world_scale(wr), o[0]);
  EXPECT_LT(render::world_scale(cr), 2.0);
  render::MarchValues m = render::march_values(render::relative_settings(s, o, wr));
  float e = render::steps::normal_step({0.5f, 0.0f, 0.0f}, 1.0f, m);
  EXPECT_GE(e, 4.8e-7f * 1e5f);  // four ULPs of 1e5, where the length is evaluated
  m = render::march_values(render::relative_settings(s, o, cr));
  EXPECT_LT(render::steps::normal_step({0.5f, 0.0f, 0.0f}, 1.0f, m), 1e-3f);  // the columns keep a fine step
}

}  // namespace
}  // namespace sdf::test

namespace sdf::test {
namespace {

// The share of pixels whose colour jumps by more than 40/255 in a channel
// from the pixel at their left: speckle, on a smooth surface.
double speckle(const Image& img) {
  size_t jumps = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 1; x < img.width; ++x) {
      size_t i = 4 * (static_cast<size_t>(y) * static_cast<size_t>(img.width) + static_cast<size_t>(x));
      int d = 0;
      for (size_t c = 0; c < 3; ++c) d = std::max(d, std::abs(int(img.rgba[i + c]) - int(img.rgba[i + c - 4])));
      jumps += d > 40;
    }
  return double(jumps) / double(img.width * img.height);
}

// A floor rippled about the world origin seen 1e5 away: length(p.xz) still
// reads x + 1e5 in float, whose ULP (0.008) is above the normal's usual
// step: without counting it the normals speckle.
TEST(FarOrigin, GpuAndCpuNonAffineFieldsKeepSmoothNormals) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok("scene = plane(vec3(0, 1, 0), 0) + 0.1 * sin(3 * length(p.xz))\n");
  render::RenderSettings s;
  s.camera = {.eye = {1e5 + 3, 1, 0}, .target = {1e5, 0, 0}, .up = {0, 1, 0}, .fov = 60};
  s.camera_given = true;
  s.view = render::View::Normals;
  for (bool gpu : {true, false}) {
    Image with = gpu ? gpu_image(*c.scene, s, kW, kH) : cpu_image(*c.scene, s, kW, kH);
    render::Vec3 o = render::render_origin(s);
    Scene rel = render::relative_scene(*c.scene, o);
    render::RenderSettings rs = render::relative_settings(s, o, rel);
    rs.world_scale = 0;  // the step of a field that reads only relative positions
    Image without = gpu ? gpu_image(rel, rs, kW, kH, false) : cpu_image(rel, rs, kW, kH, nullptr, false);
    std::printf("[ far ] rippled floor at 1e5 on %s: %.2f%% speckled normals, %.2f%% without the world scale\n",
                gpu ? "GL" : "CPU", 100 * speckle(with), 100 * speckle(without));
    EXPECT_LE(speckle(with), 0.002);
    EXPECT_GE(speckle(without), 0.01);
  }
}

}  // namespace
}  // namespace sdf::test

namespace sdf::test {
namespace {

// The far-from-origin table (issue 25): four classes of scene, each moved D
// away with the camera moved along, render as at the origin on GL and the
// CPU (at most 0.1% of pixels differ, by differing() above). A class is a
// world placed by a rigid motion: translated by (D, 0, 0), and for the
// rotated class then turned about the world origin's y axis, so the
// camera, its target and the lights turn with it.
struct FarClass {
  const char* name;
  const char* world;  // the scene at the origin, a shape expression
  double turn;        // the angle it turns by about the world's y axis
};

constexpr double kDistances[] = {1e2, 1e3, 1e5, 1e6, 4e7};
constexpr int kTableW = 96, kTableH = 54;

// rotate_y's own turn (compiler/lower_math.cpp): (x, z) -> (c x + s z, c z - s x).
render::Vec3 turned(const render::Vec3& v, double a) {
  double c = std::cos(a), s = std::sin(a);
  return {c * v[0] + s * v[2], v[1], c * v[2] - s * v[0]};
}

render::RenderSettings moved(double d, double turn) {
  render::RenderSettings s = seen_from(0);
  s.camera.eye = turned({d, 0.5, 6}, turn);
  s.camera.target = turned({d, 0, 0}, turn);
  s.lights = render::default_lights();
  for (render::Light& l : s.lights) {
    l.direction = turned(l.direction, turn);
    l.position = turned({l.position[0] + d, l.position[1], l.position[2]}, turn);
  }
  return s;
}

std::string moved_scene(const FarClass& k, double d) {
  char offset[64];
  std::snprintf(offset, sizeof offset, "vec3(%.17g, 0, 0)", d);
  std::string placed = "translate(" + std::string(k.world) + ", " + offset + ")";
  if (k.turn == 0) return "scene = " + placed + "\n";
  char angle[32];
  std::snprintf(angle, sizeof angle, "%.17g", k.turn);
  return "scene = rotate_y(" + placed + ", " + angle + ")\n";
}

// The row of the table for one class on one renderer: the share of pixels
// differing from the origin render at each distance, printed.
std::vector<double> far_row(const FarClass& k, bool gpu) {
  Compilation here = compile_ok(std::string("scene = ") + k.world + "\n");
  EXPECT_TRUE(here.scene);
  if (!here.scene) return {};
  auto draw = [&](const Scene& s, const render::RenderSettings& st) {
    return gpu ? gpu_image(s, st, kTableW, kTableH) : cpu_image(s, st, kTableW, kTableH);
  };
  Image origin = draw(*here.scene, moved(0, 0));
  std::vector<double> row;
  std::string line = std::string("[ far table ] ") + (gpu ? "GL " : "CPU") + " " + k.name + ":";
  for (double d : kDistances) {
    Compilation there = compile_ok(moved_scene(k, d));
    EXPECT_TRUE(there.scene);
    if (!there.scene) return {};
    row.push_back(differing(origin, draw(*there.scene, moved(d, k.turn))));
    char cell[48];
    std::snprintf(cell, sizeof cell, " %g: %.3f%%", d, 100 * row.back());
    line += cell;
  }
  std::printf("%s\n", line.c_str());
  return row;
}

const FarClass kPlain = {"plain primitives",
                         "union(sphere(1), translate(box(vec3(0.4)), vec3(1.6, -0.3, 0.5)), plane(vec3(0, 1, 0), 1))", 0};
const FarClass kRepeated = {"repeated columns",
                            "union(repeat(capsule(vec3(0, -1, 0), vec3(0, 1, 0), 0.3), vec3(2, 0, 0)), plane(vec3(0, 1, 0), 1))", 0};
const FarClass kRotated = {"rotated about the world origin",
                           "union(box(vec3(0.5)), translate(sphere(0.6), vec3(1.5, 0, -0.5)), plane(vec3(0, 1, 0), 1))", 0.5};
const FarClass kNoise = {"fbm/noise displaced", "union(sphere(1) + 0.25 * fbm(4 * p), plane(vec3(0, 1, 0), 1))", 0};

void table_row_holds(const FarClass& k, bool gpu) {
  std::vector<double> row = far_row(k, gpu);
  ASSERT_EQ(row.size(), std::size(kDistances));
  for (size_t i = 0; i < row.size(); ++i) EXPECT_LE(row[i], 0.001) << k.name << " at " << kDistances[i];
}

TEST(FarOriginTable, GpuAndCpuPlainPrimitives) {
  table_row_holds(kPlain, false);
  if (render_context()) table_row_holds(kPlain, true);
}

TEST(FarOriginTable, GpuAndCpuRepeatedColumns) {
  table_row_holds(kRepeated, false);
  if (render_context()) table_row_holds(kRepeated, true);
}

TEST(FarOriginTable, GpuAndCpuRotatedAboutTheWorldOrigin) {
  table_row_holds(kRotated, false);
  if (render_context()) table_row_holds(kRotated, true);
}

// The rotated class turned by a param (or any fixed expression with a
// finite range) instead of a constant: the turn's cos(a) and sin(a) spread
// over x + O as a constant factor does (Ir::set_affine_folding), their
// products with O are hoisted and computed on the host in double, so the
// row holds as the constant turn's does.
TEST(FarOrigin, GpuAndCpuATurnByAParamFoldsAsAConstantTurn) {
  Compilation here = compile_ok(std::string("scene = ") + kRotated.world + "\n");
  ASSERT_TRUE(here.scene);
  for (bool gpu : {false, true}) {
    if (gpu && !render_context()) continue;
    auto draw = [&](const Scene& s, const render::RenderSettings& st) {
      return gpu ? gpu_image(s, st, kTableW, kTableH) : cpu_image(s, st, kTableW, kTableH);
    };
    Image origin = draw(*here.scene, moved(0, 0));
    for (double d : {1e5, 1e6, 4e7}) {
      char text[512];
      std::snprintf(text, sizeof text, "param a = 0.5 in [0, 1]\nscene = rotate_y(translate(%s, vec3(%.17g, 0, 0)), a)\n",
                    kRotated.world, d);
      Compilation there = compile_ok(text);
      ASSERT_TRUE(there.scene);
      double share = differing(origin, draw(*there.scene, moved(d, kRotated.turn)));
      std::printf("[ far ] turned by a param on %s at %g: %.3f%% differ\n", gpu ? "GL" : "CPU", d, 100 * share);
      EXPECT_LE(share, 0.001) << (gpu ? "GL" : "CPU") << " at " << d;
    }
  }
}

// The fbm-displaced class failed through the step-bound part boxes, found
// about the render origin (N3, render/step_bounds.cpp now finds them with
// the part's own offsets taken out); far_noise_test.cpp holds noise read at
// world coordinates far away (the corner split).
TEST(FarOriginTable, GpuAndCpuFbmDisplaced) {
  table_row_holds(kNoise, false);
  if (render_context()) table_row_holds(kNoise, true);
}

}  // namespace
}  // namespace sdf::test

namespace sdf::test {
namespace {

// N1: a box turned about the world origin's y axis 1e6 away. About its
// position the relative scene folds the turn of x + O into one constant per
// coordinate (Ir::set_affine_folding), so float evaluates it on small
// numbers: it matches the world field in double where float at 1e6 (ULP
// 0.06) could not, and no constant near 1e6 is left.
TEST(FarOrigin, ATurnAboutAFarPointFoldsIntoTheOrigin) {
  Compilation c = compile_ok("scene = union(rotate_y(translate(box(vec3(0.5)), vec3(1e6, 0, 0)), 0.5), plane(vec3(0, 1, 0), 0.5))\n");
  ASSERT_TRUE(c.scene);
  render::RenderSettings s;
  s.camera.eye = turned({1e6, 0.5, 3}, 0.5);
  render::Vec3 o = render::render_origin(s);
  Scene rel = render::relative_scene(*c.scene, o, render::render_reach(s, o));
  for (const Node& n : rel.ir.nodes())
    if (n.op == Op::Const) EXPECT_LT(std::fabs(n.value), 1e3) << "constant " << n.value << " left unfolded";
  Tape world_tape = make_tape(c.scene->ir, c.scene->distance()), about_tape = make_tape(rel.ir, rel.distance());
  Evaluator<double> world(world_tape);
  Evaluator<float> about(about_tape);
  render::Vec3 box = turned({1e6, 0, 0}, 0.5);
  for (double dx : {-0.7, -0.2, 0.0, 0.3, 0.6})
    for (double dz : {-0.6, 0.1, 0.45}) {
      double qx = box[0] - o[0] + dx, qz = box[2] - o[2] + dz;
      double want = world.eval_one(o[0] + qx, 0.2, o[2] + qz);
      EXPECT_NEAR(about.eval_one(float(qx), 0.2f, float(qz)), want, 1e-5) << dx << "," << dz;
    }
  EXPECT_LT(render::world_scale(rel), 1e3);  // the normal keeps its fine step
}

// Mirror planes through the world origin, seen 1e5 away on one side of
// them: the point range decides the abs (an axis plane) and the min (any
// other), so each mirrored shape's translation folds as a plain one and the
// field matches the world field in double.
TEST(FarOrigin, AMirrorNoPointCrossesIsDecided) {
  Compilation c = compile_ok(
      "scene = union(mirror(translate(sphere(1), vec3(100000, 0, 0)), vec3(1, 0, 0)), "
      "mirror(translate(box(vec3(0.5)), vec3(-27997.24, 0, 95997.68)), vec3(0.6, 0, 0.8)))\n");
  ASSERT_TRUE(c.scene);
  render::RenderSettings s;
  s.camera.eye = {-100003, 0.5, 4};
  render::Vec3 o = render::render_origin(s);
  Scene rel = render::relative_scene(*c.scene, o, render::render_reach(s, o));
  for (const Node& n : rel.ir.nodes())
    if (n.op == Op::Const) EXPECT_LT(std::fabs(n.value), 1e3) << "constant " << n.value << " left unfolded";
  Tape world_tape = make_tape(c.scene->ir, c.scene->distance()), about_tape = make_tape(rel.ir, rel.distance());
  Evaluator<double> world(world_tape);
  Evaluator<float> about(about_tape);
  for (double qx : {30.5, 32.0, 34.25, 35.5})  // the sphere's image is at x = 32, the box's at (35, 0, -2)
    for (double qz : {-3.0, -2.25, 0.0}) {
      double want = world.eval_one(o[0] + qx, 0.3, o[2] + qz);
      EXPECT_NEAR(about.eval_one(float(qx), 0.3f, float(qz)), want, 1e-5) << qx << "," << qz;
    }
}

// Normals far away: the columns example's world warped by whole periods
// (p + (1e5, 0, 0)), camera at the origin. The repeat reduces the offset
// away, and only the floor's material still reads x + 1e5; the normal's
// step counts what the distance reads, so the normals are the unshifted
// scene's.
TEST(FarOrigin, GpuAndCpuNormalsOfAReducedOffsetMatchTheUnshiftedScene) {
  std::string text = read_file(source_dir() + "/examples/columns_repeated.sdf");
  size_t at = text.find("scene = ");
  ASSERT_NE(at, std::string::npos);
  std::string shifted = text.substr(0, at) + "let world = " + text.substr(at + 8) +
                        "scene = warp(world, p + vec3(100000, 0, 0))\n";
  Compilation here = compile_ok(text), there = compile_ok(shifted);
  ASSERT_TRUE(here.scene && there.scene);
  render::RenderSettings s;
  s.camera = {.eye = {0.5, 1.6, 3.0}, .target = {0, -0.2, -1.5}, .up = {0, 1, 0}, .fov = 60};
  s.camera_given = true;
  s.view = render::View::Normals;
  render::Vec3 o = render::render_origin(s);
  auto scale = [&](const Scene& sc) { return render::world_scale(render::relative_scene(sc, o, render::render_reach(s, o))); };
  EXPECT_EQ(scale(*there.scene), scale(*here.scene));  // the floor's plane, not the material's 1e5
  for (bool gpu : {false, true}) {
    if (gpu && !render_context()) continue;
    auto draw = [&](const Scene& sc) { return gpu ? gpu_image(sc, s, kW, kH) : cpu_image(sc, s, kW, kH); };
    double share = differing(draw(*here.scene), draw(*there.scene));
    std::printf("[ far ] columns warped by 1e5 on %s: %.3f%% of normals differ\n", gpu ? "GL" : "CPU", 100 * share);
    EXPECT_LE(share, 0.001) << (gpu ? "GL" : "CPU");
  }
}

}  // namespace
}  // namespace sdf::test

namespace sdf::test {
namespace {

// An animation whose camera crosses a mirror plane far from the first
// frame's origin: the replay about that origin decides the plane by the
// reach (Ir's affine folding), so the reach must hold every frame's camera,
// not only the first's (FrameRequest::later_times), or the mirrored copy
// is missing from the later frame.
TEST(FarOrigin, GpuAndCpuAnimationKeepsWhatLaterFramesSee) {
  Compilation c = compile_ok(
      "camera { eye = vec3(100000 - 200000 * t, 0.5, 6); target = vec3(100000 - 200000 * t, 0, 0) }\n"
      "scene = mirror(translate(sphere(1), vec3(100000, 0, 0)), vec3(1, 0, 0))\n");
  ASSERT_TRUE(c.scene);
  auto hits_at_1 = [&](const std::vector<double>& later_times, bool gpu) {
    render::FramePlan plan = render::plan_frame(*c.scene, {.width = kW, .height = kH, .time = 0, .later_times = later_times});
    FrameInputs later = plan.inputs(1);
    render::RenderSettings seen = plan.settings(later);
    seen.view = render::View::Stats;
    if (!later_times.empty()) EXPECT_GE(plan.reach, render::render_reach(seen, plan.origin));
    return render::stats_of(draw_frame(plan, seen, later, gpu).rgba).hit;
  };
  for (bool gpu : {false, true}) {
    if (gpu && !render_context()) continue;
    size_t with = hits_at_1({1}, gpu), without = hits_at_1({}, gpu);
    std::printf("[ far ] %s: the mirrored sphere at the later frame covers %zu of %d pixels (%zu with the first frame's reach)\n",
                gpu ? "GL" : "CPU", with, kW * kH, without);
    EXPECT_GT(with, size_t(kW * kH / 50)) << (gpu ? "GL" : "CPU");
    EXPECT_LT(without, with / 10) << "the remedy matters";
  }
}

}  // namespace
}  // namespace sdf::test
