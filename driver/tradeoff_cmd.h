// `sdfc tradeoff`: speed against accuracy, measured on the user's scene.
//
// Takes a scene and either nothing (the presets draft, default and high) or
// knob sweeps (--knob NAME=V1,V2,...: each value on top of the default
// preset, one sweep per --knob, not their cross product); gives, in a
// folder (-o, default ./tradeoff-SCENE, made when missing), for every config against the
// reference (--quality reference: the CPU renderer in double, rendered and
// timed once, and once more at each other aa the configs use, since a
// config's error is against the reference at its own aa: compare.h;
// reference_aaN.png): tradeoff.md and tradeoff.csv (the median wall-clock time of
// --runs draws, the metrics of render/compare.h, field evaluations
// per pixel), each config's PNG, pareto.png (PSNR against time, the Pareto
// front marked; pareto.gp is its gnuplot script, data included) and
// contact.png (every image, labelled; contact.gp). The plots are drawn by
// gnuplot; without it the tables and images are still written and the
// command fails naming the package (gnuplot-nox). Every config uses the
// camera framed once (framing.h) unless the scene gives one. One progress
// line per config on stderr (in place on a terminal). Every file goes
// through output.h. Apart from the time and Pareto columns, the output is
// the same on every run.
#pragma once
#include <string>
#include <vector>

#include "shader_budget.h"

namespace sdf::driver {

// The most configs one run measures (presets or knob values in all).
inline constexpr size_t kMaxTradeoffConfigs = 64;
inline constexpr int kMaxTradeoffRuns = 100;

struct TradeoffArgs {
  std::string scene, out, size = "320x180", backend = "gl";
  std::vector<std::string> knobs, sets;
  int runs = 5;
  double time = 0;
  size_t shader_budget = kHardInlinedLines;
  bool sweep = false;    // --sweep (tradeoff_sweep.h)
  double budget_ms = 0;  // --budget MS; 0: not given
};

int cmd_tradeoff(const TradeoffArgs& args);

}  // namespace sdf::driver
