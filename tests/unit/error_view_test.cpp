// sdfc render --view error end to end: the real binary, the hit points from
// the CPU renderer in double, the GPU probe on a real GL context (llvmpipe
// here and in CI) or the float interpreter (--backend cpu), and the heat map
// read back from the PNG. A cancellation shows where it is written and not
// elsewhere; a clean example stays within crosscheck's tolerance at every
// pixel; bad input gets a clear message and no file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "cpu_steps.h"
#include "gl_util.h"
#include "test_util.h"

namespace sdf::test {
namespace {

#define REQUIRE_GL() \
  if (!context()) GTEST_SKIP() << "no GL context can be made on this machine"

constexpr double kDecades = 7;  // the legend's right end (error_view.h)
constexpr double kMiss = -1, kNan = -2, kLegend = -3;

// Each pixel's e read back from its colour: the nearest of the heat map's
// colours (render/cpu_steps.h heat, 0 to kDecades), kMiss for black, kNan for
// the NaN colour, kLegend in the legend strip along the bottom.
std::vector<double> decades_of(const Image& img) {
  std::vector<std::array<int, 3>> palette;
  for (int k = 0; k <= 700; ++k) {
    render::steps::V3 c = render::steps::heat(float(k) / 700.0f);
    palette.push_back({render::steps::unorm8(c.x), render::steps::unorm8(c.y), render::steps::unorm8(c.z)});
  }
  int strip = std::max(2, img.height / 16);
  std::vector<double> out;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* px = &img.rgba[(size_t(y) * size_t(img.width) + size_t(x)) * 4];
      if (y >= img.height - strip) out.push_back(kLegend);
      else if (px[0] == 0 && px[1] == 0 && px[2] == 0) out.push_back(kMiss);
      else if (px[0] == 255 && px[1] == 0 && px[2] == 255) out.push_back(kNan);
      else {
        auto dist = [&](const std::array<int, 3>& c) {
          return (c[0] - px[0]) * (c[0] - px[0]) + (c[1] - px[1]) * (c[1] - px[1]) + (c[2] - px[2]) * (c[2] - px[2]);
        };
        auto best = std::min_element(palette.begin(), palette.end(), [&](auto& a, auto& b) { return dist(a) < dist(b); });
        out.push_back(double(best - palette.begin()) / 700.0 * kDecades);
      }
    }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The hit pixels' e in the left and the right half of the image.
struct Halves {
  std::vector<double> left, right;
  size_t nan = 0;
};
Halves halves(const Image& img) {
  Halves h;
  std::vector<double> e = decades_of(img);
  for (size_t i = 0; i < e.size(); ++i) {
    if (e[i] == kNan) ++h.nan;
    if (e[i] < 0) continue;
    (int(i % size_t(img.width)) < img.width / 2 ? h.left : h.right).push_back(e[i]);
  }
  return h;
}

// Two spheres side by side; the right one adds 1e4 and takes it away again,
// (p.y + big) - big - p.y: zero in exact arithmetic, float's spacing at 1e4
// (about 1e-3, 1e4 ULPs of the point) in float. The left one is clean. big
// is a param, a uniform, so that no GL compiler can regroup the constants.
const char* kTwoSpheres =
    "param big = 1e4 in [0, 1e5]\n"
    "let right = translate(sphere(0.5), vec3(1, 0, 0)) + (p.y + big) - big - p.y\n"
    "scene = union(translate(sphere(0.5), vec3(-1, 0, 0)), right)\n";
const char* kFacing = " --size 160x90 --view error --eye 0,0,4 --target 0,0,0";

// The summary's worst difference in ULPs: "worst D (U ULPs".
double worst_ulps(const std::string& err) {
  size_t at = err.find("ULPs, worst ");
  if (at == std::string::npos) return -1;
  at = err.find(" (", at);
  return std::strtod(err.c_str() + at + 2, nullptr);
}

void expect_cancellation_on_the_right(const std::string& backend) {
  TempDir d("error_view");
  write_file(d / "two.sdf", kTwoSpheres);
  std::string err;
  ASSERT_EQ(run_sdfc("render " + (d / "two.sdf") + " -o " + (d / "e.png") + kFacing + backend, nullptr, &err), 0) << err;
  auto img = read_png(d / "e.png");
  ASSERT_TRUE(img);
  Halves h = halves(*img);
  ASSERT_GT(h.left.size(), 200u);
  ASSERT_GT(h.right.size(), 200u);
  EXPECT_LT(median(h.left), 1.0);   // within 10 ULPs: one rounding or so
  EXPECT_GT(median(h.right), 3.0);  // 1e3 ULPs and more: float's spacing at 1e4
  EXPECT_LT(*std::max_element(h.left.begin(), h.left.end()), 1.8);  // crosscheck's 64 ULPs
  EXPECT_EQ(h.nan, 0u);
  // The summary names the worst pixel on the right, and the note the sub.
  EXPECT_GT(worst_ulps(err), 1e3) << err;
  size_t px = err.find("at pixel (");
  ASSERT_NE(px, std::string::npos) << err;
  EXPECT_GE(std::atoi(err.c_str() + px + 10), 80) << err;
  EXPECT_NE(err.find("two.sdf:2:13: note[N0070]"), std::string::npos) << err;
  // The float evaluation's forward error bound at the worst pixel holds the
  // float's difference there (on the CPU the drawn one).
  size_t b = err.find("forward error bound "), w = err.find("ULPs, worst ");
  ASSERT_NE(b, std::string::npos) << err;
  if (backend.find("cpu") != std::string::npos)
    EXPECT_GE(std::strtod(err.c_str() + b + 20, nullptr), std::strtod(err.c_str() + w + 12, nullptr)) << err;
}

TEST(ErrorView, ACancellationShowsWhereItIsOnTheCpu) {
  expect_cancellation_on_the_right(" --backend cpu");
}

TEST(ErrorView, ACancellationShowsWhereItIsGpu) {
  REQUIRE_GL();
  expect_cancellation_on_the_right("");
}

// A clean example: every hit pixel within crosscheck's tolerance (64 ULPs,
// e = 1.8), no NaN; the summary's worst under it too.
void expect_clean(const std::string& backend) {
  TempDir d("error_view");
  std::string err;
  std::string args = "render " + source_dir() + "/examples/arms.sdf -o " + (d / "e.png") + " --size 160x90 --view error";
  ASSERT_EQ(run_sdfc(args + backend, nullptr, &err), 0) << err;
  auto img = read_png(d / "e.png");
  ASSERT_TRUE(img);
  Halves h = halves(*img);
  std::vector<double> all = h.left;
  all.insert(all.end(), h.right.begin(), h.right.end());
  ASSERT_GT(all.size(), 500u);
  EXPECT_LT(*std::max_element(all.begin(), all.end()), 1.8);
  EXPECT_EQ(h.nan, 0u);
  EXPECT_GE(worst_ulps(err), 0) << err;
  EXPECT_LT(worst_ulps(err), 64) << err;
  EXPECT_EQ(err.find("N0070"), std::string::npos) << err;
}

TEST(ErrorView, ACleanExampleIsSmallEverywhereOnTheCpu) { expect_clean(" --backend cpu"); }

TEST(ErrorView, ACleanExampleIsSmallEverywhereGpu) {
  REQUIRE_GL();
  expect_clean("");
}

// The legend strip: the heat map from e = 0 at the left to 7 at the right.
TEST(ErrorView, TheLegendRunsFromZeroToSevenDecades) {
  TempDir d("error_view");
  write_file(d / "two.sdf", kTwoSpheres);
  ASSERT_EQ(run_sdfc("render " + (d / "two.sdf") + " -o " + (d / "e.png") + kFacing + " --backend cpu"), 0);
  auto img = read_png(d / "e.png");
  ASSERT_TRUE(img);
  auto at = [&](int x) { return &img->rgba[(size_t(img->height - 1) * size_t(img->width) + size_t(x)) * 4]; };
  const uint8_t *left = at(img->width / 8), *right = at(img->width - 1 - img->width / 8);
  EXPECT_GT(left[2], left[0]);   // blue end
  EXPECT_GT(right[0], right[2]);  // red end
}

// A 2D profile is a prism along z: its error view is drawn like any other.
TEST(ErrorView, AProfileSceneIsAPrism) {
  TempDir d("error_view");
  write_file(d / "c.sdf", "scene = circle(1)\n");
  std::string err;
  EXPECT_EQ(run_sdfc("render " + (d / "c.sdf") + " -o " + (d / "e.png") + " --size 64x48 --view error --backend cpu",
                     nullptr, &err), 0) << err;
  EXPECT_NE(err.find("error view: float - double at "), std::string::npos) << err;
  EXPECT_TRUE(read_png(d / "e.png"));
}

TEST(ErrorView, BadInputGetsAClearMessageAndNoFile) {
  TempDir d("error_view");
  write_file(d / "s.sdf", "scene = sphere(1)\n");
  write_file(d / "bad.sdf", "scene = spehre(1)\n");
  std::string r = "render " + (d / "s.sdf") + " -o " + (d / "e.png") + " --size 64x48 --view error --backend cpu", err;
  EXPECT_EQ(run_sdfc(r + " --eye 0,0,5 --target 0,0,10", nullptr, &err), 1);
  EXPECT_NE(err.find("--view error: no pixel's ray meets the surface within the far distance"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("render " + (d / "s.sdf") + " -o " + (d / "f_%d.png") + " --view error --frames 2", nullptr, &err), 2);
  EXPECT_NE(err.find("--view error draws one image"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc(r + " --precision double", nullptr, &err), 2);
  EXPECT_NE(err.find("--view error compares float with double itself"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("render " + (d / "bad.sdf") + " -o " + (d / "e.png") + " --view error", nullptr, &err), 1);
  EXPECT_NE(err.find("bad.sdf:1:9: error[E0302]"), std::string::npos) << err;
  EXPECT_EQ(d.names(), (std::vector<std::string>{"bad.sdf", "s.sdf"}));
}

// render --help and its usage error list the view beside views.def's.
TEST(ErrorView, HelpAndUsageNameTheView) {
  std::string out, err;
  ASSERT_EQ(run_sdfc("render --help", &out), 0);
  EXPECT_NE(out.find("or error (per hit, the distance's float error against double"), std::string::npos) << out;
  EXPECT_EQ(run_sdfc("render x.sdf -o x.png --view errors", nullptr, &err), 2);
  EXPECT_NE(err.find(", ray, error; got 'errors'"), std::string::npos) << err;
}

}  // namespace
}  // namespace sdf::test
