// sdfc tradeoff: the metrics of render/compare.h on synthetic images,
// and the command end to end (its Gpu tests render with GL).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "compare.h"
#include "test_util.h"
#include "tradeoff_cmd.h"

namespace sdf::render {
namespace {

Image flat(int w, int h, uint8_t v) { return Image{w, h, std::vector<uint8_t>(size_t(w * h) * 4, v)}; }

RayReadout rays(size_t n, uint8_t cls, uint32_t steps, double t) {
  return RayReadout{.width = int(n), .height = 1, .cls = std::vector<uint8_t>(n, cls),
                    .steps = std::vector<uint32_t>(n, steps), .t = std::vector<double>(n, t)};
}

TEST(TradeoffMetrics, IdenticalIsTheCapAndNoError) {
  Image a = flat(8, 4, 120);
  RayReadout r = rays(32, kPixelHit, 10, 3.0);
  Metrics m = compare(a, r, a, r, a);
  EXPECT_EQ(m.psnr, kPsnrIdentical);
  EXPECT_EQ(m.mismatch, 0);
  EXPECT_EQ(m.depth_mean, 0);
  EXPECT_EQ(m.depth_max, 0);
  EXPECT_EQ(m.both_hit, 32u);
  EXPECT_EQ(m.steps_mean, 10);
}

TEST(TradeoffMetrics, PsnrFollowsTheMeanSquaredErrorOverRgbOnly) {
  Image a = flat(10, 10, 100), b = a;
  b.rgba[0] = 110;  // one channel of one pixel, off by 10
  b.rgba[3] = 0;    // alpha is not compared
  double mse = 100.0 / 300.0;
  EXPECT_NEAR(psnr(a, b), 10 * std::log10(255.0 * 255.0 / mse), 1e-9);
  // Tiny differences never pass the cap.
  Image big = flat(300, 300, 100), one = big;
  one.rgba[0] = 101;
  EXPECT_EQ(psnr(big, one), kPsnrIdentical);
  EXPECT_LT(psnr(a, flat(10, 10, 0)), psnr(a, b));
}

TEST(TradeoffMetrics, MismatchDepthAndOvershoot) {
  Image img = flat(4, 1, 0);
  RayReadout ref = rays(4, kPixelHit, 5, 2.0);
  RayReadout got = ref;
  got.cls[3] = 0;                           // a miss where the reference hits
  got.t = {2.2, 2.0, 1.9, 50.0};            // the miss's t is not read
  got.cls[1] = kPixelHit | kPixelOvershoot;
  Metrics m = compare(img, got, img, ref, img);
  EXPECT_DOUBLE_EQ(m.mismatch, 0.25);
  EXPECT_DOUBLE_EQ(m.overshoot, 0.25);
  EXPECT_EQ(m.both_hit, 3u);
  EXPECT_NEAR(m.depth_max, 0.1, 1e-12);
  EXPECT_NEAR(m.depth_mean, (0.1 + 0 + 0.05) / 3, 1e-12);
}

TEST(TradeoffMetrics, NoPixelBothHitGivesZeroDepthError) {
  Image img = flat(3, 1, 0);
  Metrics m = compare(img, rays(3, 0, 1, 0), img, rays(3, kPixelHit, 1, 1), img);
  EXPECT_EQ(m.both_hit, 0u);
  EXPECT_EQ(m.depth_mean, 0);
  EXPECT_EQ(m.mismatch, 1.0);
}

// The error is against the reference at the config's aa; the other
// reference gives psnr_ref_aa, and the ray metrics are the same either way.
TEST(TradeoffMetrics, TheErrorIsAgainstTheSameAaReference) {
  Image shot = flat(10, 10, 100), same_aa = shot, other_aa = flat(10, 10, 90);
  same_aa.rgba[0] = 110;
  RayReadout r = rays(100, kPixelHit, 4, 2.0);
  Metrics m = compare(shot, r, same_aa, r, other_aa);
  EXPECT_DOUBLE_EQ(m.psnr, psnr(shot, same_aa));
  EXPECT_DOUBLE_EQ(m.psnr_ref_aa, psnr(shot, other_aa));
  EXPECT_GT(m.psnr, m.psnr_ref_aa);
  EXPECT_EQ(m.mismatch, 0);
}

TEST(TradeoffMetrics, StepsMeanAndNearestRankPercentile) {
  RayReadout r = rays(100, kPixelHit, 0, 1);
  for (uint32_t i = 0; i < 100; ++i) r.steps[i] = 100 - i;  // 1..100, in no order
  Image img = flat(100, 1, 0);
  Metrics m = compare(img, r, img, r, img);
  EXPECT_DOUBLE_EQ(m.steps_mean, 50.5);
  EXPECT_EQ(m.steps_p99, 99);
  EXPECT_EQ(percentile({}, 0.99), 0);
  EXPECT_EQ(percentile({7}, 0.99), 7);
  EXPECT_EQ(percentile({1, 2}, 0.5), 1);
}

// A ray that stops on another surface: both hit, |dt| / t above
// kWrongSurfaceDepth; a hit within it is the same surface.
TEST(TradeoffMetrics, WrongSurfaceAndOutOfSteps) {
  Image img = flat(5, 1, 0);
  RayReadout ref = rays(5, kPixelHit, 5, 2.0), got = ref;
  got.t = {2.0, 2.0 * (1 + kWrongSurfaceDepth / 2), 2.0 * (1 + 5 * kWrongSurfaceDepth), 2.0 * (1 - 3 * kWrongSurfaceDepth), 9};
  got.cls[4] = kPixelOutOfSteps;  // a miss: neither wrong nor compared
  Metrics m = compare(img, got, img, ref, img);
  EXPECT_DOUBLE_EQ(m.wrong_surface, 2.0 / 5);
  EXPECT_DOUBLE_EQ(m.out_of_steps, 1.0 / 5);
  EXPECT_DOUBLE_EQ(m.mismatch, 1.0 / 5);
  EXPECT_EQ(compare(img, ref, img, ref, img).wrong_surface, 0);
}

constexpr double kC1 = (0.01 * 255) * (0.01 * 255), kC2 = (0.03 * 255) * (0.03 * 255);

// SSIM by hand: flat windows compare by their means alone (no variance);
// a checkerboard against flat grey loses the structure term.
TEST(TradeoffMetrics, SsimOfFlatAndCheckeredWindows) {
  EXPECT_DOUBLE_EQ(ssim(flat(8, 8, 120), flat(8, 8, 120)), 1.0);
  EXPECT_NEAR(ssim(flat(8, 8, 120), flat(8, 8, 130)), (2.0 * 120 * 130 + kC1) / (120.0 * 120 + 130.0 * 130 + kC1), 1e-9);
  Image checker = flat(8, 8, 0);
  for (size_t i = 0; i < 64; ++i)
    if ((i % 8 + i / 8) % 2) std::fill_n(&checker.rgba[i * 4], 3, uint8_t{255});
  double m = 127.5, v = 127.5 * 127.5;
  EXPECT_NEAR(ssim(checker, flat(8, 8, 128)), (2 * m * 128 + kC1) / (m * m + 128.0 * 128 + kC1) * kC2 / (v + kC2), 1e-9);
}

// Windows every 4 pixels: on 16 x 8 they start at x = 0, 4 and 8; the right
// half off by 10 gives one identical window, one flat pair and one half.
TEST(TradeoffMetrics, SsimIsTheMeanOverHalfOverlappingWindows) {
  Image a = flat(16, 8, 120), b = a;
  for (size_t y = 0; y < 8; ++y)
    for (size_t x = 8; x < 16; ++x) std::fill_n(&b.rgba[(y * 16 + x) * 4], 3, uint8_t{130});
  double flat_pair = (2.0 * 120 * 130 + kC1) / (120.0 * 120 + 130.0 * 130 + kC1);
  double half = (2.0 * 120 * 125 + kC1) / (120.0 * 120 + 125.0 * 125 + kC1) * kC2 / (25 + kC2);
  EXPECT_NEAR(ssim(a, b), (1 + half + flat_pair) / 3, 1e-9);
  EXPECT_NEAR(compare(a, rays(128, 0, 1, 0), b, rays(128, 0, 1, 0), b).ssim, ssim(a, b), 1e-12);
}

TEST(TradeoffMetrics, DifferenceImageIsFourTimesTheLargestChannel) {
  Image a = flat(3, 1, 100), b = a;
  b.rgba[1] = 110;                    // pixel 0: G off by 10
  b.rgba[4] = 0, b.rgba[6] = 90;      // pixel 1: R off by 100, B by 10
  b.rgba[11] = 0;                     // pixel 2: alpha only
  Image d = difference_image(a, b);
  ASSERT_EQ(d.rgba.size(), 12u);
  EXPECT_EQ((std::vector<uint8_t>(d.rgba.begin(), d.rgba.end())),
            (std::vector<uint8_t>{40, 40, 40, 255, 255, 255, 255, 255, 0, 0, 0, 255}));
}

TEST(TradeoffMetrics, StatsViewDecodes) {
  Image s = flat(2, 1, 0);
  s.rgba = {44, 1, kPixelHit | kPixelOvershoot, 255, 3, 0, kPixelOutOfSteps, 255};
  RayReadout r = rays_of_stats(s);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[0], 300u);
  EXPECT_EQ(r.cls[0], kPixelHit | kPixelOvershoot);
  EXPECT_EQ(r.steps[1], 3u);
  EXPECT_EQ(r.cls[1], kPixelOutOfSteps);
  EXPECT_EQ(r.width, 2);
}

}  // namespace
}  // namespace sdf::render

// ---- The command, end to end.

namespace sdf::test {
namespace {

namespace fs = std::filesystem;

std::string example(const std::string& name) { return source_dir() + "/examples/" + name; }

// A small scene, quick to compile: a sphere on a floor.
std::string small_scene() {
  static fs::path p = [] {
    fs::path f = fs::temp_directory_path() / ("sdfc_tradeoff_" + std::to_string(::getpid()) + "_ball.sdf");
    write_file(f, "scene = union(sphere(0.5), plane(vec3(0, 1, 0), 0.5))\n");
    return f;
  }();
  return p.string();
}

// A fresh folder per test.
fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("sdfc_tradeoff_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    rows.emplace_back();
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) rows.back().push_back(cell);
  }
  return rows;
}

// The CSV without the columns that depend on the time (time_ms, its
// spread, pareto: the front on time).
std::string without_times(const std::string& csv) {
  auto rows = csv_rows(csv);
  std::string out;
  for (auto& r : rows) {
    EXPECT_EQ(r.size(), rows[0].size());
    for (size_t i = 0; i < r.size(); ++i)
      if (!rows[0][i].starts_with("time_") && rows[0][i] != "pareto") out += r[i] + ",";
    out += "\n";
  }
  return out;
}

size_t column(const std::vector<std::string>& header, const std::string& name) {
  return size_t(std::find(header.begin(), header.end(), name) - header.begin());
}

TEST(TradeoffGpu, PresetsOnGlWriteEveryOutput) {
  fs::path dir = fresh_dir("gl");
  std::string err;
  ASSERT_EQ(run_sdfc("tradeoff " + small_scene() + " --size 32x18 --runs 1 -o " + dir.string(), nullptr, &err), 0) << err;
  for (const char* f : {"tradeoff.md", "tradeoff.csv", "pareto.gp", "pareto.png", "contact.gp", "contact.png",
                        "reference.png", "draft.png", "default.png", "high.png"})
    EXPECT_GT(fs::file_size(dir / f), 0u) << f;
  EXPECT_NE(err.find("[3/3] high"), std::string::npos) << err;  // progress, one line per config
  auto rows = csv_rows(read_file(dir / "tradeoff.csv"));
  ASSERT_EQ(rows.size(), 5u);
  size_t psnr = column(rows[0], "psnr_db"), kind = column(rows[0], "evals_kind");
  EXPECT_EQ(rows[1][0], "reference");
  EXPECT_EQ(rows[1][kind], "counted");  // the reference is the CPU's
  EXPECT_EQ(std::stod(rows[1][psnr]), render::kPsnrIdentical);
  for (size_t i = 2; i < rows.size(); ++i) {
    EXPECT_LT(std::stod(rows[i][psnr]), render::kPsnrIdentical) << rows[i][0];
    EXPECT_EQ(rows[i][kind], "estimated") << rows[i][0];
  }
  EXPECT_NE(read_file(dir / "tradeoff.csv").find(",yes,"), std::string::npos);  // the fastest is on the front
  fs::remove_all(dir);
}

// The same run twice: the same table apart from the time and Pareto
// columns (the CPU backend, so that the test stays short; GL's llvmpipe is
// bit-identical run to run, NOTES.md).
TEST(TradeoffGpu, TheErrorsAreTheSameTwice) {
  std::string csv[2], png[2];
  for (int run = 0; run < 2; ++run) {
    fs::path dir = fresh_dir("twice" + std::to_string(run));
    std::string err;
    ASSERT_EQ(run_sdfc("tradeoff " + example("columns.sdf") + " --size 64x36 --runs 1 --backend cpu -o " + dir.string(),
                       nullptr, &err),
              0)
        << err;
    csv[run] = read_file(dir / "tradeoff.csv");
    for (const char* f : {"reference.png", "draft.png", "default.png", "high.png"}) png[run] += read_file(dir / f);
    fs::remove_all(dir);
  }
  EXPECT_EQ(without_times(csv[0]), without_times(csv[1]));
  EXPECT_TRUE(png[0] == png[1]) << "the images differ between two runs";
  auto rows = csv_rows(csv[0]);
  ASSERT_EQ(rows.size(), 5u);
  size_t psnr = column(rows[0], "psnr_db");
  for (size_t i = 2; i < rows.size(); ++i) EXPECT_LT(std::stod(rows[i][psnr]), render::kPsnrIdentical) << rows[i][0];
}

TEST(TradeoffGpu, OneSweepPerKnobOnTheDefaultPresetCountedOnTheCpu) {
  fs::path dir = fresh_dir("sweep");
  std::string err;
  ASSERT_EQ(run_sdfc("tradeoff " + example("columns.sdf") +
                         " --size 48x27 --runs 1 --backend cpu --knob steps=16,64 --knob render.ao_samples=1,3 -o " + dir.string(),
                     nullptr, &err),
            0)
      << err;
  auto rows = csv_rows(read_file(dir / "tradeoff.csv"));
  ASSERT_EQ(rows.size(), 7u);  // header, reference, default, two values of each knob
  std::vector<std::string> labels;
  for (size_t i = 1; i < rows.size(); ++i) labels.push_back(rows[i][0]);
  EXPECT_EQ(labels, (std::vector<std::string>{"reference", "default", "steps=16", "steps=64", "ao_samples=1", "ao_samples=3"}));
  size_t kind = column(rows[0], "evals_kind"), steps = column(rows[0], "steps_p99");
  for (size_t i = 1; i < rows.size(); ++i) EXPECT_EQ(rows[i][kind], "counted");
  EXPECT_LE(std::stod(rows[3][steps]), 16);  // steps=16 caps the march
  EXPECT_TRUE(fs::exists(dir / "steps=16.png"));
  fs::remove_all(dir);
}

TEST(TradeoffGpu, WithoutGnuplotTheTablesAreWrittenAndTheErrorNamesThePackage) {
  fs::path dir = fresh_dir("nognuplot");
  std::string err;
  EXPECT_EQ(run_sdfc("tradeoff " + example("columns.sdf") + " --size 32x18 --runs 1 --backend cpu -o " + dir.string(),
                     nullptr, &err, "PATH=/nonexistent"),
            1);
  EXPECT_NE(err.find("gnuplot-nox"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir / "tradeoff.csv"));
  EXPECT_TRUE(fs::exists(dir / "tradeoff.md"));
  EXPECT_FALSE(fs::exists(dir / "pareto.png"));
  fs::remove_all(dir);
}

// A run's files appear together: a run stopped while gnuplot draws (a
// stand-in gnuplot that sends SIGINT to sdfc) leaves the old run's set as it
// was and no staged folder; a finished run replaces the set, keeping files
// of the user's; without gnuplot the old plots go with the old tables.
TEST(TradeoffGpu, AnInterruptedRunLeavesTheOldSetWhole) {
  fs::path dir = fresh_dir("whole"), bin = fresh_dir("whole_bin");
  std::string args = "tradeoff " + example("columns.sdf") + " --size 16x9 --runs 1 --backend cpu -o " + dir.string(), err;
  ASSERT_EQ(run_sdfc(args, nullptr, &err), 0) << err;
  std::string csv = read_file(dir / "tradeoff.csv"), plot = read_file(dir / "pareto.png");
  write_file(dir / "notes.txt", "mine");
  fs::create_directories(bin);
  write_file(bin / "gnuplot", "#!/bin/sh\nkill -INT $PPID\nsleep 5\nexit 1\n");
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  EXPECT_EQ(run_sdfc(args + " --knob steps=16,32", nullptr, &err, "PATH=" + bin.string() + ":/usr/bin:/bin"), 130) << err;
  EXPECT_EQ(read_file(dir / "tradeoff.csv"), csv) << "the old table was replaced by an interrupted run";
  EXPECT_EQ(read_file(dir / "pareto.png"), plot);
  EXPECT_FALSE(fs::exists(dir / "steps=16.png"));
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("." + dir.filename().string() + ".sdfc-"), std::string::npos) << e.path();
  EXPECT_EQ(run_sdfc(args + " --knob steps=16,32", nullptr, &err, "PATH=/nonexistent"), 1) << err;
  EXPECT_TRUE(fs::exists(dir / "steps=16.png"));
  EXPECT_NE(read_file(dir / "tradeoff.csv"), csv);
  EXPECT_FALSE(fs::exists(dir / "pareto.png")) << "an old plot beside new tables";
  EXPECT_TRUE(fs::exists(dir / "pareto.gp"));
  EXPECT_EQ(read_file(dir / "notes.txt"), "mine");
  fs::remove_all(dir);
  fs::remove_all(bin);
}

// ---- The ruler: the reference's convergence, the wrong-surface column and
// the fronts without an overshooting config (the CPU backend, small images).

std::string scene_file(const std::string& name, const std::string& text) {
  fs::path f = fs::temp_directory_path() / ("sdfc_tradeoff_" + std::to_string(::getpid()) + "_" + name + ".sdf");
  write_file(f, text);
  return f.string();
}

TEST(TradeoffRuler, TheReferencesConvergenceIsPrintedAndWritten) {
  fs::path dir = fresh_dir("converged");
  std::string err;
  ASSERT_EQ(run_sdfc("tradeoff " + small_scene() + " --size 48x27 --runs 2 --backend cpu -o " + dir.string(), nullptr, &err), 0)
      << err;
  EXPECT_NE(err.find("sdfc: reference: converged: "), std::string::npos) << err;
  EXPECT_NE(err.find("stepped by render.lipschitz = 1"), std::string::npos) << err;  // a sphere and a plane: exact
  EXPECT_NE(read_file(dir / "tradeoff.md").find("reference: converged: "), std::string::npos);
  for (const char* f : {"reference_diff.png", "diff_draft.png", "diff_default.png", "diff_high.png"})
    EXPECT_GT(fs::file_size(dir / f), 0u) << f;
  EXPECT_NE(read_file(dir / "contact.gp").find("'diff_high.png'"), std::string::npos);
  auto rows = csv_rows(read_file(dir / "tradeoff.csv"));
  size_t lo = column(rows[0], "time_min_ms"), mid = column(rows[0], "time_ms"), hi = column(rows[0], "time_max_ms");
  ASSERT_LT(std::max({lo, mid, hi}), rows[0].size());
  for (size_t i = 2; i < rows.size(); ++i) {
    EXPECT_LE(std::stod(rows[i][lo]), std::stod(rows[i][mid])) << rows[i][0];
    EXPECT_LE(std::stod(rows[i][mid]), std::stod(rows[i][hi])) << rows[i][0];
  }
  fs::remove_all(dir);
}

// A thin plate whose field over-estimates by 3, in front of a wall. Stepped
// as if it were exact (lipschitz=1) most rays that meet the plate tunnel to
// the wall: hit/miss agrees everywhere and no step is marked as an
// overshoot, so only the wrong-surface column sees it. Stepped by its bound
// (lipschitz=3) none does. step_scale=2 overshoots and is on no front.
TEST(TradeoffRuler, TheWrongSurfaceColumnSeesTunnellingAndAnOverstepperIsOnNoFront) {
  std::string scene = scene_file("thin", "camera { eye = vec3(0.3, 0.4, 4); target = vec3(0, 0, 0) }\n"
                                         "scene = union(3 * box(vec3(0.8, 0.8, 0.01)), plane(vec3(0, 0, 1), 1))\n");
  fs::path dir = fresh_dir("tunnel");
  std::string err;
  ASSERT_EQ(run_sdfc("tradeoff " + scene + " --size 48x27 --runs 1 --backend cpu --knob lipschitz=1,3 --knob step_scale=2 -o " +
                         dir.string(),
                     nullptr, &err),
            0)
      << err;
  EXPECT_NE(err.find("stepped by render.lipschitz = 3"), std::string::npos) << err;
  auto rows = csv_rows(read_file(dir / "tradeoff.csv"));
  ASSERT_EQ(rows.size(), 6u);  // header, reference, default, lipschitz=1, lipschitz=3, step_scale=2
  size_t wrong = column(rows[0], "wrong_surface"), mismatch = column(rows[0], "mismatch"), over = column(rows[0], "overshoot");
  size_t front = column(rows[0], "pareto"), evals = column(rows[0], "pareto_evals");
  const auto &tunnels = rows[3], &sound = rows[4], &overstep = rows[5];
  ASSERT_EQ(tunnels[0], "lipschitz=1");
  EXPECT_GT(std::stod(tunnels[wrong]), 0.02);
  EXPECT_EQ(std::stod(tunnels[mismatch]), 0);
  EXPECT_EQ(std::stod(tunnels[over]), 0);
  EXPECT_EQ(std::stod(sound[wrong]), 0);
  ASSERT_EQ(overstep[0], "step_scale=2");
  EXPECT_GT(std::stod(overstep[over]), 0);
  EXPECT_EQ(overstep[front], "overshoots");
  EXPECT_EQ(overstep[evals], "overshoots");
  for (size_t i = 2; i < 5; ++i) EXPECT_NE(rows[i][front], "overshoots") << rows[i][0];
  fs::remove_all(dir);
  fs::remove(scene);
}

// No usable global bound (a division by a range through 0): the reference
// steps by the per-part bounds, and says so loudly, with its convergence.
TEST(TradeoffRuler, AFieldWithoutAFiniteBoundFallsBackAndSaysSo) {
  std::string scene = scene_file("unbounded", "scene = sphere(0.5) / (0.5 + sin(p.x))\n");
  fs::path dir = fresh_dir("unbounded");
  std::string err;
  EXPECT_EQ(run_sdfc("tradeoff " + scene + " --size 16x9 --runs 1 --backend cpu -o " + dir.string(), nullptr, &err), 0) << err;
  EXPECT_NE(err.find("warning: the derived global bound of the distance over the render's reach is infinite"), std::string::npos)
      << err;
  EXPECT_NE(err.find("stepped by the derived per-part bounds"), std::string::npos) << err;
  EXPECT_NE(read_file(dir / "tradeoff.md").find("is infinite"), std::string::npos);
  fs::remove_all(dir);
  fs::remove(scene);
}

TEST(TradeoffGpu, ConfigLimitJustUnder) {
  fs::path dir = fresh_dir("limit");
  std::string values;
  for (size_t i = 1; i < driver::kMaxTradeoffConfigs; ++i) values += (i > 1 ? "," : "") + std::to_string(i);
  std::string err;
  EXPECT_EQ(run_sdfc("tradeoff " + small_scene() + " --size 4x2 --runs 1 --backend cpu --knob steps=" + values +
                         " -o " + dir.string(),
                     nullptr, &err),
            0)
      << err;
  EXPECT_EQ(csv_rows(read_file(dir / "tradeoff.csv")).size(), driver::kMaxTradeoffConfigs + 2);
  fs::remove_all(dir);
}

// ---- The presets are ordered on every example: the error (PSNR against
// the reference at the config's aa, compare.h) rises from reference to high
// to default to draft, and the cost falls. The cost asserted is the CPU's
// counted field evaluations per pixel (deterministic); the median wall
// times (noisy on a shared machine) are printed beside it as information.

std::vector<std::string> every_example() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(source_dir() + "/examples"))
    if (e.path().extension() == ".sdf") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

class PresetOrder : public ::testing::TestWithParam<std::string> {};

TEST_P(PresetOrder, ErrorFallsAndCostRisesFromDraftToReference) {
  fs::path dir = fresh_dir("order_" + GetParam());
  std::string err;
  ASSERT_EQ(run_sdfc("tradeoff " + example(GetParam() + ".sdf") + " --size 96x54 --runs 3 --backend cpu -o " + dir.string(),
                     nullptr, &err),
            0)
      << err;
  auto rows = csv_rows(read_file(dir / "tradeoff.csv"));
  fs::remove_all(dir);
  ASSERT_EQ(rows.size(), 5u);
  size_t psnr = column(rows[0], "psnr_db"), evals = column(rows[0], "evals_per_pixel"), ms = column(rows[0], "time_ms");
  ASSERT_LT(std::max({psnr, evals, ms}), rows[0].size());
  // From the most accurate to the least: reference, high, default, draft.
  const char* order[] = {"reference", "high", "default", "draft"};
  const size_t at[] = {1, 4, 3, 2};  // their rows: reference first, then draft, default, high
  std::printf("%s:\n  %-10s %10s %14s %10s\n", GetParam().c_str(), "preset", "PSNR (dB)", "evals/pixel", "ms");
  for (size_t i = 0; i < 4; ++i) {
    const auto& r = rows[at[i]];
    ASSERT_EQ(r[0], order[i]);
    std::printf("  %-10s %10s %14s %10s\n", r[0].c_str(), r[psnr].c_str(), r[evals].c_str(), r[ms].c_str());
  }
  // Two presets are compared against one reference: their own aa's when they
  // share it, else the reference's own aa (psnr_ref_aa_db).
  size_t aa = column(rows[0], "aa"), psnr_ref = column(rows[0], "psnr_ref_aa_db");
  ASSERT_LT(std::max(aa, psnr_ref), rows[0].size());
  for (size_t i = 0; i + 1 < 4; ++i) {
    const auto &better = rows[at[i]], &worse = rows[at[i + 1]];
    size_t by = better[aa] == worse[aa] ? psnr : psnr_ref;
    EXPECT_GT(std::stod(better[by]), std::stod(worse[by])) << better[0] << " against " << worse[0];
    EXPECT_GT(std::stod(better[evals]), std::stod(worse[evals])) << better[0] << " against " << worse[0];
  }
}

INSTANTIATE_TEST_SUITE_P(EveryExample, PresetOrder, ::testing::ValuesIn(every_example()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

struct BadArgs {
  std::string args, message;
};

TEST(Tradeoff, BadArgumentsAreUsageErrorsBeforeAnyWork) {
  std::string over;
  for (size_t i = 1; i <= driver::kMaxTradeoffConfigs; ++i) over += (i > 1 ? "," : "") + std::to_string(i);
  const BadArgs cases[] = {
      {"--knob steps", "expects NAME=V1,V2"},
      {"--knob =1", "expects NAME=V1,V2"},
      {"--knob steps=", "expects NAME=V1,V2"},
      {"--knob steps=8,,16", "an empty value"},
      {"--knob steps=8,8", "twice"},
      {"--knob no_such_knob=1", "no_such_knob"},
      {"--knob steps=" + over, "at most 64 configs"},
      {"--runs 0", "--runs must be from 1 to 100"},
      {"--runs 101", "--runs must be from 1 to 100"},
      {"--backend osmesa", "--backend must be gl or cpu"},
      {"--size 0x10", "--size"},
  };
  fs::path dir = fresh_dir("bad");
  for (const BadArgs& c : cases) {
    std::string err;
    EXPECT_EQ(run_sdfc("tradeoff " + example("columns.sdf") + " " + c.args + " -o " + dir.string(), nullptr, &err), 2) << c.args;
    EXPECT_NE(err.find(c.message), std::string::npos) << c.args << ": " << err;
    EXPECT_FALSE(fs::exists(dir)) << c.args;  // nothing made
  }
}

TEST(Tradeoff, AnOutputThatIsNotAFolderIsRefused) {
  fs::path file = fresh_dir("notafolder");
  write_file(file, "keep");
  std::string err;
  EXPECT_EQ(run_sdfc("tradeoff " + example("columns.sdf") + " --backend cpu -o " + file.string(), nullptr, &err), 1);
  EXPECT_NE(err.find("is not a folder"), std::string::npos) << err;
  EXPECT_EQ(read_file(file), "keep");
  fs::remove(file);
}

}  // namespace
}  // namespace sdf::test
