// The CPU renderer in double (RenderSettings::precision), the ground truth of
// --quality reference and sdfc tradeoff, and the ray view both backends write
// for the tradeoff's depth metrics:
// - on every example the double image agrees with the float one (hit mask
//   and PSNR, the figures printed);
// - the double path really computes in double: a march to a threshold float
//   cannot reach ends where the analytic intersection is;
// - the ray view decodes to the t and class the CPU renderer gives directly,
//   on the CPU (float and double) and on GL.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "cpu.h"
#include "render_test_util.h"
#include "scene_settings.h"
#include "shader.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// The scene's own settings, or for a scene without a camera the default one
// moved towards its target until a fifth of the pixels hit (as the parity
// test of render_cpu_test.cpp does).
render::RenderSettings framed(const Scene& s) {
  render::RenderSettings st;
  render::apply_scene_blocks(s, {}, st);
  render::RenderSettings stats = st;
  stats.view = render::View::Stats;
  for (int k = 0; k < 4 && !st.camera_given && render::stats_of(cpu_image(s, stats, 40, 24).rgba).hit < 40 * 24 / 5; ++k) {
    for (int i = 0; i < 3; ++i) st.camera.eye[size_t(i)] *= 0.5;
    stats.camera = st.camera;
  }
  return st;
}

render::RenderSettings in(render::RenderSettings s, render::Precision p, render::View v = render::View::Shaded) {
  s.precision = p;
  s.view = v;
  return s;
}

// The CPU render of the scene as the driver draws it, with the direct ray
// output.
Image cpu_rays(const Scene& world, const render::RenderSettings& world_settings, int w, int h,
               std::vector<render::RayPixel>& rays) {
  auto [s, settings] = as_drawn(world, world_settings, true);
  auto img = render::render_cpu(s, settings, frame_of(s, settings), {.width = w, .height = h, .rays = &rays});
  EXPECT_TRUE(img);
  return img ? *img : Image{};
}

class DoubleRender : public testing::TestWithParam<std::filesystem::path> {};

// Measured at 160x90 on this machine (the figures printed): the hit masks
// agree on 100% of the pixels of every example, and the PSNR on both-hit
// pixels is 79.3 dB at the lowest (field; 80 to 95 dB on the others): a few
// dozen channel values one level apart. The bound asserted is 70 dB, some
// 9 dB under the lowest measured: eight times that squared error, a margin
// for another CPU's libm (pow, exp, sin in the field and the shading differ
// in their last bits there, and an edge pixel's hit can flip); the mask
// bound is the 99%.
TEST_P(DoubleRender, AgreesWithTheFloatRender) {
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  render::RenderSettings st = framed(s);
  // Plain steps: the accelerated march (the default) steps by the
  // difference of consecutive distances, so a float and a double ray part
  // ways within the hit threshold (50-67 dB on columns_repeated,
  // columns_detail, twisted_column); this compares the two arithmetics.
  st.march.relax = 1;
  st.march.method = render::MarchMethod::Relaxed;
  using render::Precision, render::View;
  Image fs = cpu_image(s, in(st, Precision::Float, View::Stats), 160, 90);
  Image ds = cpu_image(s, in(st, Precision::Double, View::Stats), 160, 90);
  Image fi = cpu_image(s, in(st, Precision::Float), 160, 90), di = cpu_image(s, in(st, Precision::Double), 160, 90);
  Comparison cmp = compare(fs, ds, fi, di);
  std::printf("[ double ] %-18s hit mask agrees on %.3f%% of pixels (%zu hit), PSNR %.1f dB on both-hit pixels\n",
              GetParam().stem().c_str(), 100.0 * cmp.mask_agree, render::stats_of(ds.rgba).hit, cmp.psnr);
  EXPECT_GE(cmp.mask_agree, 0.99);
  EXPECT_GE(cmp.psnr, 70.0);
}

INSTANTIATE_TEST_SUITE_P(Examples, DoubleRender,
                         testing::ValuesIn(files_under(std::filesystem::path(source_dir()) / "examples", ".sdf")),
                         [](const testing::TestParamInfo<std::filesystem::path>& i) { return i.param.stem().string(); });

// A hit threshold of 1e-13 of the distance, which float cannot resolve: the
// double march ends within that of the analytic intersection of the ray
// (camera basis and pixel direction recomputed here, in double) with the
// sphere; the float march ends some 1e-7 away, as float can.
TEST(DoubleRender, MarchesInDouble) {
  Compilation c = compile_ok("scene = sphere(1)\n");
  ASSERT_TRUE(c.scene);
  render::RenderSettings st;
  st.camera_given = true;
  st.march.hit_eps = 1e-13;
  st.march.hit_floor = 1;
  st.march.max_steps = 4000;
  const int w = 64, h = 36, x = 34, y = 16;  // a pixel off the centre: the march converges geometrically
  auto t_of = [&](render::Precision p) {
    std::vector<render::RayPixel> rays;
    render::RenderSettings s = in(st, p, render::View::Ray);
    EXPECT_TRUE(render::render_cpu(*c.scene, s, frame_of(*c.scene, s), {.width = w, .height = h, .rays = &rays}));
    return rays.at(size_t(y * w + x));
  };
  render::MarchValuesOf<double> m = render::march_values_double(st);
  double ux = (2.0 * (x + 0.5) - w) / h, uy = (2.0 * (h - 1 - y + 0.5) - h) / h;
  double rd[3], len = 0, b = 0, cc = -1;
  for (int i = 0; i < 3; ++i) rd[i] = ux * m.right[size_t(i)] + uy * m.up[size_t(i)] + m.forward[size_t(i)], len += rd[i] * rd[i];
  for (int i = 0; i < 3; ++i) {
    rd[i] /= std::sqrt(len);
    b += m.eye[size_t(i)] * rd[i];
    cc += m.eye[size_t(i)] * m.eye[size_t(i)];
  }
  double exact = -b - std::sqrt(b * b - cc);  // |eye + t rd| = 1, the nearer root
  render::RayPixel d = t_of(render::Precision::Double), f = t_of(render::Precision::Float);
  std::printf("[ double ] analytic t %.17g, double march %.17g (%.2g off), float march %.9g (%.2g off)\n", exact, d.t,
              d.t - exact, f.t, f.t - exact);
  EXPECT_TRUE(d.cls & render::kPixelHit);
  EXPECT_LE(std::fabs(d.t - exact), 1e-12 * exact);
  EXPECT_GE(std::fabs(f.t - exact), 1e-9 * exact);
  // trace_pixel follows the precision: its step count is the double
  // render's (the stats view's), which is not the float render's
  auto steps_of = [&](render::Precision p) {
    render::RenderSettings s = in(st, p, render::View::Stats);
    auto img = render::render_cpu(*c.scene, s, frame_of(*c.scene, s), {.width = w, .height = h});
    size_t px = size_t(y * w + x) * 4;
    return img ? img->rgba[px] | (img->rgba[px + 1] << 8) : -1;
  };
  int double_steps = steps_of(render::Precision::Double), float_steps = steps_of(render::Precision::Float);
  render::RenderSettings sd = in(st, render::Precision::Double);
  std::string trace = render::trace_pixel(*c.scene, sd, frame_of(*c.scene, sd), w, h, x, y);
  EXPECT_NE(double_steps, float_steps);
  EXPECT_NE(trace.find("  " + std::to_string(double_steps) + " steps, t"), std::string::npos) << double_steps << "\n" << trace;
}

// The ray view's decoded t is the direct t within `steps` steps of far /
// 2^24 (one for the encoding: it floors a float or double t / far, and a
// float division may round across a step), and its class is the direct
// class, on at least `share` of the pixels.
void expect_rays_match(const std::vector<render::RayPixel>& decoded, const std::vector<render::RayPixel>& direct,
                       double far, double share, const char* what, double steps = 1) {
  ASSERT_EQ(decoded.size(), direct.size());
  size_t same = 0;
  double worst = 0;
  for (size_t i = 0; i < direct.size(); ++i) {
    double err = std::fabs(decoded[i].t - std::min(direct[i].t, far));
    bool ok = decoded[i].cls == direct[i].cls && err <= steps * far / render::kRayUnit * (1 + 1e-6);
    same += ok;
    if (decoded[i].cls == direct[i].cls) worst = std::max(worst, err);
  }
  double agree = double(same) / double(direct.size());
  std::printf("[ ray ] %s: %.3f%% of pixels decode to the direct t and class; worst t error %.3g of far "
              "(1/2^24 = %.3g)\n", what, 100.0 * agree, worst / far, 1.0 / render::kRayUnit);
  EXPECT_GE(agree, share) << what;
}

const char* const kRayScenes[] = {"columns.sdf", "twisted_column.sdf", "monster.sdf"};

TEST(RayView, DecodesToTheCpuRenderersDirectOutput) {
  for (const char* name : kRayScenes) {
    Compilation c = compile_ok(read_file(std::filesystem::path(source_dir()) / "examples" / name));
    ASSERT_TRUE(c.scene);
    render::RenderSettings st = framed(*c.scene);
    for (render::Precision p : {render::Precision::Float, render::Precision::Double}) {
      std::vector<render::RayPixel> direct;
      Image img = cpu_rays(*c.scene, in(st, p, render::View::Ray), 96, 54, direct);
      std::string what = std::string(name) + (p == render::Precision::Double ? " (CPU, double)" : " (CPU, float)");
      expect_rays_match(render::rays_of(img.rgba, 96, 54, st.march.far), direct, st.march.far, 1.0, what.c_str());
    }
  }
  EXPECT_TRUE(render::rays_of(std::vector<uint8_t>(4 * 6), 2, 2, 1.0).empty());
}

// The GL image of the ray view against the float CPU renderer's direct
// output. The two marches take the same steps but not always to the bit
// (llvmpipe's division and square root, and on the examples the last bits
// of sin, pow, exp: NOTES.md), so a hit's t moves by a few ulps of t:
// measured, 1.9% of the pixels of sphere-and-plane more than one step of
// far / 2^24 off, 5.2 steps at worst (3.6 on the examples); asserted, 8
// steps on 99.9% of the pixels with the same class. A wrong byte order or
// scale in either encoder would be off by thousands of steps.
TEST(GpuRayView, DecodesToTheCpuRenderersDirectOutput) {
  REQUIRE_RENDER_GL();
  auto check = [](const Scene& s, const render::RenderSettings& world, double steps, const std::string& what) {
    render::RenderSettings st = in(world, render::Precision::Float, render::View::Ray);
    std::vector<render::RayPixel> direct;
    cpu_rays(s, st, 96, 54, direct);
    Image g = gpu_image(s, st, 96, 54);
    expect_rays_match(render::rays_of(g.rgba, 96, 54, st.march.far), direct, st.march.far, 0.999, what.c_str(), steps);
  };
  Compilation plain = compile_ok("scene = union(sphere(0.6), plane(vec3(0, 1, 0), 0.6))\n");
  ASSERT_TRUE(plain.scene);
  check(*plain.scene, render::RenderSettings{}, 8, "sphere and plane (GL)");
  for (const char* name : kRayScenes) {
    Compilation c = compile_ok(read_file(std::filesystem::path(source_dir()) / "examples" / name));
    ASSERT_TRUE(c.scene);
    check(*c.scene, framed(*c.scene), 8, std::string(name) + " (GL)");
  }
}

// sdfc render --precision: double needs the CPU backend, anything else but
// float is a usage error (exit 2, nothing drawn).
TEST(RenderCliPrecision, DoubleNeedsTheCpuBackend) {
  std::filesystem::path d = std::filesystem::temp_directory_path() / ("sdfc_dbl_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  write_file((d / "s.sdf").string(), "scene = sphere(1)\n");
  std::string r = "render " + (d / "s.sdf").string() + " -o " + (d / "x.png").string() + " --size 8x8 ";
  auto usage = [&](const std::string& args, const std::string& says) {
    std::string err;
    EXPECT_EQ(run_sdfc(r + args, nullptr, &err), 2) << args << "\n" << err;
    EXPECT_NE(err.find(says), std::string::npos) << args << "\n" << err;
  };
  usage("--precision double", "--precision double needs --backend cpu: the GL renderer draws in float");
  usage("--backend osmesa --precision double", "--precision double needs --backend cpu");
  usage("--backend cpu --precision quad", "--precision must be float or double, got 'quad'");
  EXPECT_FALSE(std::filesystem::exists(d / "x.png"));
  std::filesystem::remove_all(d);
}

// The flag reaches the renderer: the ray view (t to 24 bits) of the same
// scene in double differs from float's, and each is deterministic. Named
// Gpu as the tests that run a drawing sdfc are (it needs no GL itself).
TEST(GpuRenderCliPrecision, DoubleRendersOnTheCpuBackend) {
  std::filesystem::path d = std::filesystem::temp_directory_path() / ("sdfc_dblr_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  write_file((d / "s.sdf").string(), "scene = union(sphere(1), torus(2, 0.25))\n");
  auto draw = [&](const std::string& precision, const std::string& out) {
    std::string err;
    EXPECT_EQ(run_sdfc("render " + (d / "s.sdf").string() + " -o " + (d / out).string() +
                           " --size 64x36 --view ray --backend cpu --precision " + precision, nullptr, &err), 0) << err;
    return read_file(d / out);
  };
  std::string f1 = draw("float", "f1.png"), f2 = draw("float", "f2.png"), d1 = draw("double", "d1.png"),
              d2 = draw("double", "d2.png");
  EXPECT_FALSE(f1.empty());
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(d1, d2);
  EXPECT_NE(f1, d1);
  std::filesystem::remove_all(d);
}

}  // namespace
}  // namespace sdf::test
