// Automatic framing (render/framing.h): the bounds it finds contain
// the true bounds of shapes with known extents, infinite parts are left out,
// and a scene moved 50 units away or scaled by 1e-2 or 1e2 fills the frame,
// on the CPU (rays marched by the interpreter) and on GL. The render report
// is a pure function, tested here without GL.
#include <gtest/gtest.h>

#include <cmath>

#include "frame.h"
#include "framing.h"
#include "gl_context.h"
#include "render_test_util.h"
#include "renderer.h"
#include "shader.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

using render::Framing;
using render::Vec3;

Framing frame(const Scene& s, double aspect = 16.0 / 9.0) { return render::frame_scene(s, {}, aspect); }

// The bounds contain [lo, hi] and are at most `slack` times its largest side
// larger on each side.
void expect_bounds(const Framing& f, Vec3 lo, Vec3 hi, double slack = 0.15) {
  ASSERT_TRUE(f.found) << f.how;
  double size = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(f.lo[a], lo[a]) << "axis " << a << ": " << f.how;
    EXPECT_GE(f.hi[a], hi[a]) << "axis " << a << ": " << f.how;
    EXPECT_GE(f.lo[a], lo[a] - slack * size) << "axis " << a << ": " << f.how;
    EXPECT_LE(f.hi[a], hi[a] + slack * size) << "axis " << a << ": " << f.how;
  }
}

TEST(Framing, BoundsContainTheTrueBoundsOfPrimitives) {
  expect_bounds(frame(compile_ok("scene = sphere(1)\n").scene.value()), {-1, -1, -1}, {1, 1, 1});
  expect_bounds(frame(compile_ok("scene = translate(box(vec3(1, 2, 3)), vec3(5, 0, -2))\n").scene.value()),
                {4, -2, -5}, {6, 2, 1});
  expect_bounds(frame(compile_ok("scene = torus(2, 0.5)\n").scene.value()), {-2.5, -0.5, -2.5}, {2.5, 0.5, 2.5});
  expect_bounds(frame(compile_ok("scene = capsule(vec3(-3, 0, 0), vec3(3, 1, 0), 0.25)\n").scene.value()),
                {-3.25, -0.25, -0.25}, {3.25, 1.25, 0.25});
  expect_bounds(frame(compile_ok("scene = union(sphere(0.5), translate(sphere(0.5), vec3(0, 0, 20)))\n").scene.value()),
                {-0.5, -0.5, -0.5}, {0.5, 0.5, 20.5});
}

TEST(Framing, AGroundPlaneIsLeftOutAndAGroundAloneIsSeenAcross) {
  Framing f = frame(compile_ok("scene = union(translate(sphere(1), vec3(3, 1, 0)), plane(vec3(0, 1, 0), 0))\n").scene.value());
  ASSERT_TRUE(f.found) << f.how;
  EXPECT_LE(f.lo[0], 2.0);
  EXPECT_GE(f.hi[0], 4.0);
  EXPECT_GE(f.lo[0], 1.0) << "the plane is not in the bounds: " << f.how;
  EXPECT_LE(f.hi[0], 5.0) << f.how;
  EXPECT_GE(f.hi[1], 2.0);
  EXPECT_LE(f.hi[1], 3.0) << f.how;

  EXPECT_NE(f.how.find("framed 1 object standing on a ground"), std::string::npos) << f.how;

  // On a terrain the camera frames the ball, but the finite part that sdfc
  // mesh, sdfc audit and the step bounds read stays the run test's: the
  // terrain's hills, whose runs close between them, with the ball.
  Framing terrain = frame(compile_ok("scene = union(p.y + 1 - 0.3 * noise(p * vec3(1, 0, 1)), sphere(0.5))\n").scene.value());
  ASSERT_TRUE(terrain.found && terrain.ground) << terrain.how;
  EXPECT_GT(terrain.hi[0] - terrain.lo[0], 100) << terrain.how;
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(terrain.view_lo[a], -1.0) << a << ": " << terrain.how;
    EXPECT_LE(terrain.view_hi[a], 1.0) << a << ": " << terrain.how;
  }

  // A ground alone (issue 27): looked across from a bit above, at its height.
  for (double y : {0.0, -50.0}) {
    Framing plane = frame(compile_ok("scene = plane(vec3(0, 1, 0), " + std::to_string(-y) + ")\n").scene.value());
    EXPECT_FALSE(plane.found);
    EXPECT_TRUE(plane.framed && plane.ground) << plane.how;
    EXPECT_NE(plane.how.find("only a ground"), std::string::npos) << plane.how;
    EXPECT_NEAR(plane.camera.target[1], y, 0.5) << plane.how;
    EXPECT_GT(plane.camera.eye[1], y + 0.5) << plane.how;
  }
  // A tilted plane is not along an axis: it reaches the search box's edges.
  Framing tilted = frame(compile_ok("scene = plane(vec3(0.3, 1, 0.2), 0)\n").scene.value());
  EXPECT_FALSE(tilted.found) << tilted.how;
}

TEST(Framing, NothingToFrameSaysWhy) {
  Framing nan = frame(compile_ok("scene = sphere(1) + log(-1 - abs(p.x))\n").scene.value());
  EXPECT_FALSE(nan.found);
  EXPECT_NE(nan.how.find("NaN at every sample"), std::string::npos) << nan.how;
  Framing empty = frame(compile_ok("scene = sphere(1) + 1e9\n").scene.value());
  EXPECT_FALSE(empty.found);
  EXPECT_NE(empty.how.find("no surface was found within 1.6e+10 units"), std::string::npos) << empty.how;
}

// A lone object far from the origin (issue 27: one at the search box's
// edge was called "only infinite parts") is found by the widened search.
TEST(Framing, ALoneFarObjectIsFramed) {
  for (double x : {1e4, 1e6}) {
    std::string text = "scene = translate(sphere(1), vec3(" + std::to_string(x) + ", 0, 0))\n";
    Framing f = frame(compile_ok(text).scene.value());
    expect_bounds(f, {x - 1, -1, -1}, {x + 1, 1, 1});
    EXPECT_NEAR(f.camera.target[0], x, 0.1) << f.how;
    EXPECT_EQ(f.how.find("infinite"), std::string::npos) << f.how;
  }
}

TEST(Framing, TheCameraLooksFromTheDefaultDirectionAndKeepsUpAndFov) {
  render::Camera d;
  d.fov = 30;
  d.up = {0, 0, 1};
  d.eye = {0, -5, 0};
  Framing f = render::frame_scene(compile_ok("scene = translate(sphere(1), vec3(10, 0, 0))\n").scene.value(), {}, 1.0, d);
  ASSERT_TRUE(f.found);
  EXPECT_EQ(f.camera.fov, 30);
  EXPECT_EQ(f.camera.up, d.up);
  EXPECT_NEAR(f.camera.target[0], 10, 0.3);
  EXPECT_NEAR(f.camera.eye[0], f.camera.target[0], 1e-9);
  EXPECT_LT(f.camera.eye[1], -2);
  EXPECT_GT(f.far, -f.camera.eye[1]);
}

// The scenes of the test: moved 50 units away, scaled by 1e-2 and 1e2.
const char* const kFarAndScaled[] = {
    "scene = translate(union(box(vec3(1, 0.5, 0.7)), translate(sphere(0.6), vec3(0, 0.8, 0))), vec3(50, 0, 0))\n",
    "scene = scale(union(box(vec3(1, 0.5, 0.7)), translate(sphere(0.6), vec3(0, 0.8, 0))), 0.01)\n",
    "scene = scale(union(box(vec3(1, 0.5, 0.7)), translate(sphere(0.6), vec3(0, 0.8, 0))), 100)\n",
};
constexpr double kMinHit = 0.05, kMaxHit = 0.80;  // the share of pixels that must hit
constexpr int kW = 64, kH = 36;

// The shares of a kW x kH image's primary rays that hit, marched by the
// interpreter in double with the march of march.glsl: any surface, and the
// surface of `object` (a part of the scene: a hit where its field is the
// scene's, the part nearest).
struct Shares {
  double hit = 0, object = 0;
};
Shares cpu_shares(const Scene& s, const render::RenderSettings& st, const Scene* object) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> ev(tape);
  std::optional<Tape> object_tape;
  if (object) object_tape.emplace(make_tape(object->ir, object->distance()));
  std::optional<Evaluator<double>> part;
  if (object_tape) part.emplace(*object_tape);
  const render::Camera& c = st.camera;
  auto sub = [](Vec3 a, Vec3 b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto unit = [](Vec3 a) {
    double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return Vec3{a[0] / n, a[1] / n, a[2] / n};
  };
  auto cross = [](Vec3 a, Vec3 b) { return Vec3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; };
  Vec3 ww = unit(sub(c.target, c.eye)), uu = unit(cross(ww, c.up)), vv = cross(uu, ww);
  double focal = 1 / std::tan(c.fov * M_PI / 360);
  int hits = 0, on_object = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      double u = (2.0 * (x + 0.5) - kW) / kH, v = (2.0 * (y + 0.5) - kH) / kH;
      Vec3 rd = unit({u * uu[0] + v * vv[0] + focal * ww[0], u * uu[1] + v * vv[1] + focal * ww[1],
                      u * uu[2] + v * vv[2] + focal * ww[2]});
      double t = 0;
      for (int i = 0; i < st.march.max_steps && t < st.march.far; ++i) {
        Vec3 q = {c.eye[0] + rd[0] * t, c.eye[1] + rd[1] * t, c.eye[2] + rd[2] * t};
        double d = ev.eval_one(q[0], q[1], q[2]);
        if (d < st.march.hit_eps * std::max(t, 1.0)) {
          ++hits;
          on_object += part && part->eval_one(q[0], q[1], q[2]) <= d + 1e-9 * std::max(t, 1.0);
          break;
        }
        t += d;
      }
    }
  return {static_cast<double>(hits) / (kW * kH), static_cast<double>(on_object) / (kW * kH)};
}
double cpu_hit_share(const Scene& s, const render::RenderSettings& st) { return cpu_shares(s, st, nullptr).hit; }

render::RenderSettings framed_settings(const Scene& s, Framing* out = nullptr) {
  render::RenderSettings st;
  Framing f = render::frame_scene(s, {}, static_cast<double>(kW) / kH, st.camera);
  render::fit_settings(f, st);
  if (out) *out = f;
  return st;
}

TEST(Framing, FarAndScaledScenesFillTheFrameOnTheCpu) {
  for (const char* text : kFarAndScaled) {
    Compilation c = compile_ok(text);
    Framing f;
    render::RenderSettings st = framed_settings(*c.scene, &f);
    ASSERT_TRUE(f.found) << text << f.how;
    double share = cpu_hit_share(*c.scene, st);
    EXPECT_GE(share, kMinHit) << text << f.how;
    EXPECT_LE(share, kMaxHit) << text << f.how;
    std::printf("[ framing  ] hit share %.1f%% (CPU): %s", 100 * share, text);
  }
}

// Issue 27's scenes, framed as a newcomer writes them: a ground with a ball
// (the objects standing on a ground are framed, the ground below them), a
// ground alone (seen across from a bit above), rows along one axis (framed
// along their length), a lone far sphere. `object` is the part that must
// fill the frame ("" where that is the whole scene).
struct FramedCase {
  const char* scene;
  const char* object;
  double min_object, max_hit;
};
const FramedCase kNewcomerScenes[] = {
    {"union(p.y + 1 - 0.3 * noise(p * vec3(1, 0, 1)), sphere(0.5))", "sphere(0.5)", 0.08, 0.999},
    {"union(p.y + 20 - 6 * noise(p * vec3(0.05, 0, 0.05)), translate(sphere(8), vec3(0, -8, 0)), "
     "translate(box(vec3(4, 12, 4)), vec3(25, -8, -10)))",
     "union(translate(sphere(8), vec3(0, -8, 0)), translate(box(vec3(4, 12, 4)), vec3(25, -8, -10)))", 0.08, 0.999},
    {"union(plane(vec3(0, 1, 0), 0), translate(sphere(1), vec3(3, 1, 0)), translate(sphere(1), vec3(-3, 1, 2)))",
     "union(translate(sphere(1), vec3(3, 1, 0)), translate(sphere(1), vec3(-3, 1, 2)))", 0.04, 0.999},
    {"p.y + 1 - 0.3 * noise(p * vec3(1, 0, 1))", "", 0.30, 0.999},

    {"repeat(sphere(0.5), vec3(1.5, 0, 0), count: vec3(20, 0, 0))", "", 0.03, 0.60},
    {"translate(sphere(1), vec3(10000, 0, 0))", "", 0.05, 0.80},
};

// The union of 20 spheres along x, as a loop would write it out.
std::string twenty_spheres() {
  std::string s = "union(";
  for (int i = 0; i < 20; ++i) s += (i ? ", " : "") + std::string("translate(sphere(0.5), vec3(") + std::to_string(1.5 * i) + ", 0, 0))";
  return s + ")";
}

void expect_framed(const std::string& scene, const std::string& object, double min_object, double max_hit) {
  Compilation c = compile_ok("scene = " + scene + "\n");
  std::optional<Compilation> part;
  if (!object.empty()) part.emplace(compile_ok("scene = " + object + "\n"));
  Framing f;
  render::RenderSettings st = framed_settings(*c.scene, &f);
  Shares sh = cpu_shares(*c.scene, st, part ? &*part->scene : c.scene.operator->());
  EXPECT_GE(sh.object, min_object) << scene << "\n" << f.how;
  EXPECT_LE(sh.hit, max_hit) << scene << "\n" << f.how;
  std::printf("[ framing  ] hit %.1f%%, object %.1f%%: %s\n             %s\n", 100 * sh.hit, 100 * sh.object,
              scene.c_str(), f.how.c_str());
}

TEST(Framing, NewcomerScenesFillTheFrame) {
  for (const FramedCase& k : kNewcomerScenes) expect_framed(k.scene, k.object, k.min_object, k.max_hit);
  expect_framed(twenty_spheres(), "", 0.03, 0.60);
}

// What the verbose line must say was found for these examples without
// their camera (issue 27): columns on a floor and the objects on a plane are
// framed as objects standing on a ground, not absorbed into it; rods through
// the origin are not a ground (they meet the search's sides away from its
// corners) but infinite parts, which keep the default camera.
const std::pair<const char*, const char*> kExampleKinds[] = {
    {"twisted_column.sdf", "framed 1 object standing on a ground"},
    {"columns_detail.sdf", "objects standing on a ground"},
    {"columns_repeated.sdf", "objects standing on a ground"},
    {"soft_shadows.sdf", "objects standing on a ground"},
    {"arms.sdf", "found nothing finite to frame: every surface found within 1e+04 units of the origin reaches the edge"},
};
const char* example_kind(const std::string& name) {
  for (const auto& [file, kind] : kExampleKinds)
    if (name == file) return kind;
  return nullptr;
}

// Every example with its camera block taken out of the text is framed
// automatically with its objects filling a share of the frame (the
// infinite ones keep the default camera, which sees them).
TEST(Framing, ExamplesWithoutTheirCameraFillTheFrame) {
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    std::string text = read_file(path);
    size_t at = text.find("\ncamera {");
    ASSERT_NE(at, std::string::npos) << path;
    text.erase(at + 1, text.find('}', at) - at);
    Compilation c = compile_ok(text, path.filename().string());
    Framing f;
    render::RenderSettings st = framed_settings(*c.scene, &f);
    const char* kind = example_kind(path.filename().string());
    if (kind) EXPECT_NE(f.how.find(kind), std::string::npos) << path << "\n" << f.how;
    EXPECT_TRUE(f.framed || f.how.find("reaches the edge of the search box") != std::string::npos) << path << f.how;
    Shares sh = cpu_shares(*c.scene, st, nullptr);
    EXPECT_GE(sh.hit, 0.03) << path << "\n" << f.how;
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(std::isfinite(st.camera.eye[a]) && std::isfinite(st.camera.target[a])) << path;
    std::printf("[ framing  ] hit %.1f%%: %s\n             %s\n", 100 * sh.hit, path.filename().c_str(), f.how.c_str());
  }
}

// Whether the renderer's shader reads this difference between two settings
// (a template that does not may hard-code the value).
bool shader_reads(const render::RenderSettings& a, const render::RenderSettings& b) {
  ShaderMain x = render::march_main(a), y = render::march_main(b);
  if (x.defines != y.defines || std::string_view(x.text) != std::string_view(y.text)) return true;
  for (const UniformDecl& d : x.uniforms) {
    auto p = render::setting_value(a, d), q = render::setting_value(b, d);
    if (p.has_value() != q.has_value() || (p && p->v != q->v)) return true;
  }
  return false;
}

// As `sdfc render` draws the scene (frame.h) at these settings as they are.
std::optional<Image> draw(const gl::Context& ctx, const Scene& s, const render::RenderSettings& st) {
  render::FramePlan plan = render::plan_frame(s, {.width = kW, .height = kH, .settings = st, .frame_camera = false});
  render::GlRenderer r(plan, {.scene_name = "framing", .shader_budget = 0});
  r.attach(ctx);
  auto img = r.draw(plan.first, plan.inputs(0));
  EXPECT_TRUE(img.has_value()) << r.failure().message;
  return img;
}

// On GL the hit share is the share of pixels that differ from the same
// camera's view of an empty scene (sky only): it reads no view the template
// may not have yet.
TEST(Framing, GpuFarAndScaledScenesFillTheFrame) {
  std::string why;
  auto ctx = gl::make_context(gl::Backend::Auto, why);
  ASSERT_TRUE(ctx) << why;
  Compilation empty = compile_ok("scene = sphere(1) + 1e9\n");
  for (const char* text : kFarAndScaled) {
    Compilation c = compile_ok(text);
    render::RenderSettings st = framed_settings(*c.scene);
    render::RenderSettings fogless = st;
    fogless.background.fog_density = 0;
    if (!shader_reads(st, fogless) && std::string(text).find(", 100)") != std::string::npos) {
      std::printf("[ framing  ] not on GL: this template hard-codes the fog, which hides a 1e2 scene at its distance: %s",
                  text);
      continue;
    }
    auto img = draw(*ctx, *c.scene, st), sky = draw(*ctx, *empty.scene, st);
    ASSERT_TRUE(img && sky);
    size_t differ = 0;
    for (size_t i = 0; i < img->rgba.size(); i += 4)
      differ += img->rgba[i] != sky->rgba[i] || img->rgba[i + 1] != sky->rgba[i + 1] || img->rgba[i + 2] != sky->rgba[i + 2];
    double share = static_cast<double>(differ) / (kW * kH);
    EXPECT_GE(share, kMinHit) << text;
    EXPECT_LE(share, kMaxHit) << text;
    std::printf("[ framing  ] hit share %.1f%% (GL): %s", 100 * share, text);
  }
}

// README's "a scene 100 times larger or smaller renders the same", held at
// scales from 1e-20 to 1e20 (issue 25, N6): four primitives scale(S)d and
// framed automatically draw the image of scale 1, on the CPU renderer in
// double (float has no room for a scene of 1e-20 or 1e20 at the origin),
// but for a small share of pixels (cells fall differently on a scaled copy).
const char* const kFour =
    "union(box(vec3(1, 0.5, 0.7)), translate(sphere(0.6), vec3(0, 0.8, 0)), translate(torus(0.5, 0.15), vec3(0.9, 0.6, 0.2)), "
    "capsule(vec3(-1, 0.5, 0), vec3(-0.6, 1.4, 0.3), 0.2))";
constexpr double kMaxScaledDiffer = 0.005;  // the share of pixels that may differ from scale 1's

Image framed_cpu_image(double scale, int w, int h) {
  char text[400];
  std::snprintf(text, sizeof text, "scene = scale(%s, %.17g)\n", kFour, scale);
  Compilation c = compile_ok(text);
  render::RenderSettings st;
  st.precision = render::Precision::Double;
  Framing f = render::frame_scene(*c.scene, {}, static_cast<double>(w) / h, st.camera);
  EXPECT_TRUE(f.found) << text << f.how;
  render::fit_settings(f, st);
  return cpu_image(*c.scene, st, w, h);
}

// Pixels whose colour differs visibly: by more than 24 of 255 in some
// channel (the hit and normal epsilons have floors in absolute units, which
// framing scales only below scale 1, so the shading differs by a few levels
// on many pixels).
size_t pixels_differing(const Image& a, const Image& b) {
  size_t n = 0;
  for (size_t i = 0; i + 3 < a.rgba.size() && i + 3 < b.rgba.size(); i += 4) {
    int most = 0;
    for (size_t k = 0; k < 3; ++k) most = std::max(most, std::abs(int(a.rgba[i + k]) - int(b.rgba[i + k])));
    n += most > 24;
  }
  return n;
}

TEST(Framing, ScaledScenesRenderAsAtScaleOne) {
  constexpr int w = 96, h = 54;
  Image one = framed_cpu_image(1, w, h);
  for (double scale : {1e-20, 1e-10, 1e-2, 1e2, 1e4, 1e20}) {
    double share = static_cast<double>(pixels_differing(framed_cpu_image(scale, w, h), one)) / (w * h);
    EXPECT_LE(share, kMaxScaledDiffer) << "scale " << scale;
    std::printf("[ framing  ] scale %g: %.2f%% of the pixels differ from scale 1's\n", scale, 100 * share);
  }
}

TEST(RenderReport, SaysWhereTheCameraIsAndWarnsWhereItMatters) {
  render::Camera cam;
  render::Report r = render::render_report({.camera = cam, .camera_given = true, .field_at_eye = 1.0});
  ASSERT_FALSE(r.info.empty());
  EXPECT_NE(r.info[0].find("camera at eye (3, 2.2, 4), target (0, 0, 0)"), std::string::npos) << r.info[0];
  EXPECT_NE(r.info[0].find("(as given)"), std::string::npos);
  EXPECT_TRUE(r.warnings.empty());

  render::Report inside = render::render_report({.camera = cam, .field_at_eye = -0.5});
  ASSERT_EQ(inside.warnings.size(), 1u);
  EXPECT_NE(inside.warnings[0].find("the camera is inside a solid"), std::string::npos) << inside.warnings[0];
  EXPECT_NE(inside.warnings[0].find("-0.5 < 0"), std::string::npos) << inside.warnings[0];

  Framing f;
  f.how = "camera framed automatically at ...";
  render::Report framed = render::render_report({.camera = cam, .framing = &f, .field_at_eye = 2});
  EXPECT_EQ(framed.info[0], f.how);
}

TEST(RenderReport, PixelSharesAndTheNothingHitWarning) {
  render::Camera cam;
  render::RenderStats none{.pixels = 100, .hit = 0, .total_steps = 500, .max_steps = 9};
  render::Report r = render::render_report({.camera = cam, .field_at_eye = 1, .stats = &none, .pixels = 100, .far = 40});
  ASSERT_GE(r.info.size(), 2u);
  EXPECT_NE(r.info[1].find("0.0% hit"), std::string::npos) << r.info[1];
  EXPECT_NE(r.info[1].find("mean 5, max 9"), std::string::npos) << r.info[1];
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("the camera sees nothing"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("far distance 40"), std::string::npos) << r.warnings[0];
  // No advice about --eye/--target being dropped where none was given (issue 27).
  EXPECT_EQ(r.warnings[0].find("without a camera"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("the default camera"), std::string::npos) << r.warnings[0];
  render::Report given = render::render_report({.camera = cam, .camera_given = true, .field_at_eye = 1, .stats = &none, .pixels = 100});
  ASSERT_EQ(given.warnings.size(), 1u);
  EXPECT_NE(given.warnings[0].find("without a camera (the scene's or --eye/--target)"), std::string::npos) << given.warnings[0];

  render::RenderStats some{.pixels = 200, .hit = 50, .out_of_steps = 30, .overshoot = 2, .non_finite = 1};
  render::Report s = render::render_report({.camera = cam, .field_at_eye = 1, .stats = &some, .pixels = 200});
  EXPECT_NE(s.info[1].find("25.0% hit, 15.0% ran out of steps, 1.0% overshot, 0.5% non-finite"), std::string::npos)
      << s.info[1];
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("ran out of steps"), std::string::npos);
}

// Issue 27: a framed picture nearly empty says what was found and what to do.
TEST(RenderReport, ANearlyEmptyFramedPictureSaysWhatToDo) {
  render::Camera cam;
  Framing f;
  f.found = f.framed = true;
  f.view_lo = {-10, -0.5, -0.5}, f.view_hi = {10, 0.5, 0.5};
  render::RenderStats sparse{.pixels = 1000, .hit = 5};
  render::Report r = render::render_report({.camera = cam, .framing = &f, .field_at_eye = 1, .stats = &sparse, .pixels = 1000});
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("nearly empty: only 0.5%"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("(-10, -0.5, -0.5) to (10, 0.5, 0.5)"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("--eye/--target or a camera block"), std::string::npos) << r.warnings[0];
  render::RenderStats filled{.pixels = 1000, .hit = 20};
  EXPECT_TRUE(render::render_report({.camera = cam, .framing = &f, .field_at_eye = 1, .stats = &filled, .pixels = 1000})
                  .warnings.empty());
  EXPECT_TRUE(render::render_report({.camera = cam, .camera_given = true, .field_at_eye = 1, .stats = &sparse, .pixels = 1000})
                  .warnings.empty());
}

TEST(RenderReport, NonFinitePixelsAreReportedNotShownAsSky) {
  render::Camera cam;
  render::Report all = render::render_report({.camera = cam, .field_at_eye = NAN, .magenta = 64, .pixels = 64});
  ASSERT_EQ(all.warnings.size(), 2u);
  EXPECT_NE(all.warnings[0].find("NaN at the camera's eye"), std::string::npos);
  EXPECT_NE(all.warnings[1].find("every pixel is non-finite"), std::string::npos);
  render::Report some = render::render_report({.camera = cam, .field_at_eye = 1, .magenta = 3, .pixels = 64});
  ASSERT_EQ(some.warnings.size(), 1u);
  EXPECT_NE(some.warnings[0].find("3 pixels (4.7%) are non-finite"), std::string::npos) << some.warnings[0];
}

// stats_of reads the stats view's encoding of settings.h.
TEST(RenderReport, StatsOfDecodesTheStatsView) {
  std::vector<uint8_t> rgba = {
      10, 0, render::kPixelHit, 255,                                 // 10 steps, hit
      0, 1, render::kPixelOutOfSteps | render::kPixelOvershoot, 255,  // 256 steps
      3, 0, render::kPixelNonFinite, 255,
  };
  render::RenderStats s = render::stats_of(rgba);
  EXPECT_EQ(s.pixels, 3u);
  EXPECT_EQ(s.hit, 1u);
  EXPECT_EQ(s.out_of_steps, 1u);
  EXPECT_EQ(s.overshoot, 1u);
  EXPECT_EQ(s.non_finite, 1u);
  EXPECT_EQ(s.total_steps, 269u);
  EXPECT_EQ(s.max_steps, 256);
}

}  // namespace
}  // namespace sdf::test
