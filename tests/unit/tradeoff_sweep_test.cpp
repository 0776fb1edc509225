// sdfc tradeoff --sweep and --budget (driver/tradeoff_sweep.h), end to end
// on tiny images: the sweep's rows against the knob table, the budget's
// block compiled back, its errors. TradeoffSweepGpu draws with GL.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "knobs.h"
#include "test_util.h"

namespace sdf::test {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("sdfc_sweep_" + std::to_string(::getpid()) + "_" + name);
}

// A sphere on a floor, with the render block given (or none).
std::string scene_file(const std::string& name, const std::string& render_block = "") {
  fs::path f = temp_file(name + ".sdf");
  write_file(f, "scene = union(sphere(0.5), plane(vec3(0, 1, 0), 0.5))\n" + render_block);
  return f.string();
}

// The setting column and the rest of each row of the sweep's table, the
// Markdown's backslash escapes removed.
std::vector<std::vector<std::string>> table_rows(const std::string& md) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(md);
  for (std::string line; std::getline(in, line);) {
    if (!line.starts_with("| ") || line.starts_with("| rank")) continue;
    std::vector<std::string> cells;
    std::istringstream cs(line.substr(1));
    for (std::string cell; std::getline(cs, cell, '|');) {
      std::erase(cell, '\\');
      size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    rows.push_back(cells);
  }
  return rows;
}

// The labels the header promises: every preset knob at each preset's value
// and at half the smallest and twice the largest where its range holds them
// (no step beyond for a flag, a choice or aa), the default's value left out.
std::multiset<std::string> expected_labels() {
  std::multiset<std::string> out;
  for (const render::Knob& k : render::knobs()) {
    if (!k.preset) continue;
    std::set<double> v(k.quality.begin(), k.quality.end());
    if (k.kind() != render::KnobKind::Flag && k.range().n_choices == 0 && std::string(k.name) != "aa") {
      double lo = *v.begin() / 2, hi = *v.rbegin() * 2;
      if (k.kind() == render::KnobKind::Integer) lo = std::floor(lo);
      for (double x : {lo, hi})
        if (x != 0 && render::check_knob(k, x).empty()) v.insert(x);
    }
    for (double x : v)
      if (x != k.default_value()) out.insert(std::string(k.name) + "=" + render::format_knob_value(k, x));
  }
  return out;
}

// Columns: rank, setting, gain, PSNR, dB, CPU ms, ms, dB per ms, wall ms,
// evals/pixel, evals, overshoot.
void expect_sweep_table(const std::string& md, bool estimated) {
  auto rows = table_rows(md);
  ASSERT_FALSE(rows.empty()) << md;
  EXPECT_EQ(rows[0][1], "default");
  std::multiset<std::string> labels;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 12u) << md;
    labels.insert(rows[i][1]);
    EXPECT_EQ(rows[i][0], std::to_string(i)) << "ranks count up";
    EXPECT_NE(std::string("free buys saves same loses").find(rows[i][2]), std::string::npos) << rows[i][2];
  }
  EXPECT_EQ(labels, expected_labels()) << md;
  for (const auto& r : rows) {
    double db = std::stod(r[3]), evals = std::stod(r[9]), cpu = std::stod(r[5]);
    EXPECT_TRUE(std::isfinite(db) && db > 0 && db <= 99) << r[1] << ": " << r[3];
    EXPECT_TRUE(std::isfinite(evals) && evals > 0) << r[1] << ": " << r[9];
    EXPECT_TRUE(std::isfinite(cpu) && cpu >= 0) << r[1];
    EXPECT_EQ(r[9].find("(est.)") != std::string::npos, estimated) << r[9];
  }
}

TEST(TradeoffSweep, OneRowPerKnobValueWithFiniteFigures) {
  std::string out, err;
  ASSERT_EQ(run_sdfc("tradeoff " + scene_file("ball") + " --sweep --size 24x16 --backend cpu --runs 1", &out, &err), 0) << err;
  expect_sweep_table(out, false);
  // A tighter hit threshold brings the default closer to the reference: the
  // row's dB is above the default's (the finding, in small; at 12x8
  // the framed ball's few edge pixels no longer show it: +0.00 dB, +1.30 at
  // 24x16).
  auto rows = table_rows(out);
  auto row = std::find_if(rows.begin(), rows.end(), [](const auto& r) { return r[1] == "hit=1e-05"; });
  ASSERT_NE(row, rows.end());
  EXPECT_GT(std::stod((*row)[3]), std::stod(rows[0][3]));
}

// The stdout of --budget: the comment's figures and the block.
struct Pick {
  double db = 0, cpu = 0, wall = 0;
  std::string comment, block;
};
Pick pick_of(const std::string& out) {
  Pick p;
  std::istringstream in(out);
  std::getline(in, p.comment);
  std::getline(in, p.block);
  auto number_before = [&](const std::string& unit) {
    size_t at = p.comment.find(unit);
    if (at == std::string::npos || at < 2) return std::nan("");
    size_t from = p.comment.rfind(' ', at - 1) + 1;
    return std::stod(p.comment.substr(from, at - from));
  };
  p.db = number_before(" dB against");
  p.cpu = number_before(" ms CPU");
  p.wall = number_before(" ms wall");
  return p;
}

TEST(TradeoffSweep, BudgetPrintsABlockThatCompilesAndFits) {
  std::string scene = scene_file("budget", "render { ao_samples = 4 }\n"), out, err;
  ASSERT_EQ(run_sdfc("tradeoff " + scene + " --budget 100000 --size 12x8 --backend cpu --runs 1", &out, &err), 0) << err;
  Pick p = pick_of(out);
  ASSERT_TRUE(p.comment.starts_with("// sdfc tradeoff --budget 100000 at 12x8 on cpu: ")) << out;
  EXPECT_NE(p.comment.find("in place of the scene's own render block"), std::string::npos) << p.comment;
  ASSERT_TRUE(p.block.starts_with("render {")) << out;
  EXPECT_NE(p.block.find("ao_samples = "), std::string::npos) << "the scene's own entry is kept: " << p.block;
  EXPECT_LE(p.cpu, 100000);
  EXPECT_LE(p.wall, 100000);
  // Closer to the reference than the default it climbed from (the sweep's
  // table is on stderr).
  auto rows = table_rows(err);
  ASSERT_FALSE(rows.empty()) << err;
  EXPECT_GE(p.db, std::stod(rows[0][3]));
  // The whole output, pasted in place of the scene's block, compiles and
  // renders.
  fs::path pasted = temp_file("pasted.sdf");
  write_file(pasted, "scene = union(sphere(0.5), plane(vec3(0, 1, 0), 0.5))\n" + out);
  std::string check_err;
  EXPECT_EQ(run_sdfc("check " + pasted.string(), nullptr, &check_err), 0) << check_err << out;
  fs::path png = temp_file("pasted.png");
  EXPECT_EQ(run_sdfc("render " + pasted.string() + " --backend cpu --size 12x8 -o " + png.string(), nullptr, &check_err), 0)
      << check_err;
}

TEST(TradeoffSweep, NoSettingFitsATinyBudget) {
  std::string out, err;
  EXPECT_EQ(run_sdfc("tradeoff " + scene_file("tiny") + " --budget 1e-9 --size 12x8 --backend cpu --runs 1", &out, &err), 1);
  EXPECT_EQ(out, "");
  EXPECT_NE(err.find("sdfc: error: no setting fits a frame budget of 1e-09 ms at 12x8 on the cpu backend: the fastest "
                     "measured, "),
            std::string::npos)
      << err;
}

TEST(TradeoffSweep, FlagsThatDoNotGoTogetherAreUsageErrors) {
  std::string scene = scene_file("usage");
  struct Case {
    std::string args, says;
  } cases[] = {
      {"--sweep --knob steps=64", "--knob is for"},
      {"--sweep -o somewhere", "-o is for"},
      {"--budget 0", "--budget"},
      {"--budget -5", "--budget"},
      {"--budget ten", "--budget"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(run_sdfc("tradeoff " + scene + " " + c.args + " --backend cpu --size 12x8", nullptr, &err), 2) << c.args;
    EXPECT_NE(err.find(c.says), std::string::npos) << c.args << ": " << err;
  }
}

TEST(TradeoffSweepGpu, SweepOnGlHasEveryRow) {
  std::string out, err;
  ASSERT_EQ(run_sdfc("tradeoff " + scene_file("gl") + " --sweep --size 12x8 --runs 1", &out, &err), 0) << err;
  expect_sweep_table(out, true);
}

}  // namespace
}  // namespace sdf::test
