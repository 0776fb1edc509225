// `sdfc tradeoff`: speed against accuracy, measured on the user's scene.
//
// Takes a scene and either nothing (the presets draft, default and high) or
// knob sweeps (--knob NAME=V1,V2,...: each value on top of the default
// preset, one sweep per --knob, not their cross product); gives, in a
// folder (-o, default ./tradeoff-SCENE, made when missing), for every config against the
// reference (reference_settings below: the CPU renderer in double, rendered
// and timed once, and once more at each other aa the configs use, since a
// config's error is against the reference at its own aa: compare.h;
// reference_aaN.png), and the reference's convergence (below, on stderr
// and in tradeoff.md): tradeoff.md and tradeoff.csv (the median, minimum
// and maximum wall-clock time of --runs draws, timed round-robin over the
// configs after one warm-up draw each, the metrics of render/compare.h,
// field evaluations per pixel, the two Pareto fronts), each config's PNG
// and its difference image against its reference (diff_NAME.png;
// reference_diff.png: the reference against the stricter one), pareto.png
// (PSNR against time and against evaluations per pixel, each front marked;
// pareto.gp is its gnuplot script, data included) and contact.png (every
// image beside its difference, labelled; contact.gp).
//
// The fronts: one per aa the configs use (each config's error is against
// the reference at its aa, and one front never mixes references). A config
// whose render overshoots (kPixelOvershoot on any pixel) is on no front and
// beats none. On time, a config is on the front only when it is faster than
// every config at least as accurate (a higher PSNR, or an equal one listed
// earlier) by more than the spread: its slowest timed draw is faster than
// their fastest. On evaluations per pixel (deterministic on the CPU) it is
// on the front when it takes fewer than every config at least as accurate.
//
// The warnings sdfc render prints are carried: the step report's lines
// (once per run) and each config's render report warnings, on stderr and in
// tradeoff.md. The plots are drawn by
// gnuplot; without it the tables and images are still written and the
// command fails naming the package (gnuplot-nox). Every config uses the
// camera framed once (framing.h) unless the scene gives one. One progress
// line per config on stderr (in place on a terminal). Every file goes
// through output.h. Apart from the time and Pareto columns, the output is
// the same on every run.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "compare.h"
#include "compile.h"
#include "frame.h"
#include "scene.h"
#include "shader_budget.h"

namespace sdf::gl {
class Context;
}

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

// What stays the same over the draws of one run (tradeoff's configs or the
// sweep's settings): the scene, the size, the frame's inputs, the framing
// (found once, for every draw) and the GL context (null on the CPU, set by
// the caller, which owns it and must keep it beyond every renderer).
struct TradeoffBench {
  const TradeoffArgs& a;
  const Compilation& c;
  std::string name;
  int w = 0, h = 0;
  bool cpu = false;
  FrameInputs in;
  std::optional<render::Framing> framing{};
  const gl::Context* ctx = nullptr;
};

// The bench of a run of `a` on the loaded scene c at w x h: the params and
// time of a, the scene's camera checked and, where it sets none, framed at
// the size's aspect.
TradeoffBench tradeoff_bench(const TradeoffArgs& a, const Compilation& c, int w, int h);

// The median of v (0 when v is empty).
double median(std::vector<double> v);

// printf's format f of one number v, as a string.
std::string fmt(const char* f, double v);

// Field evaluations per pixel of a draw at settings s: on the CPU the
// renderer's count (counted); on GL estimated from the ray readout as the
// shader's loops run them: per sample, the primary steps, and per hit the
// secondary loop's bound (normal taps, AO samples, shadow steps of every
// shadow-casting light: an upper bound, a shadow ray may stop early), times
// the samples per pixel (the first sample's ray stands for the others).
double evals_per_pixel(const render::RayReadout& rays, uint64_t counted, const render::RenderSettings& s,
                       const Scene& scene, bool cpu);

// ---- The ruler: the reference every config is measured against, built
// for it rather than taken from a preset, so that it does not share the
// machinery it measures. The raw field (no per-part step field) stepped by
// one sound global bound: the derived Lipschitz bound of the scene's
// distance over the render's reach (step_bounds.h StepReport::whole), set
// as render.lipschitz, which replaces the derived per-part bounds and a
// scene's own render.lipschitz; plain sphere tracing (the relaxed march at
// relax 1), step scale 1, min_step 0, hit kReferenceHit, kReferenceSteps
// steps times the bound rounded up (at most kMaxReferenceSteps), in double
// on the CPU; the shading knobs as --quality reference sets them (16 AO
// samples, 256 shadow steps, every fbm octave with no level of detail, aa
// 2) and the scene's look knobs kept. Where the derived bound is infinite,
// not a number or above kMaxReferenceBound (a twist, a bend or an fbm over
// a reach of tens of units: 976 on twisted_column.sdf, 5e9 on
// arms_bulge.sdf, infinite on hall.sdf), a march by it would need that many
// times the steps and never converge: the reference then steps by the
// scene's own render.lipschitz where it sets one (a hand-set bound, which
// sdfc audit can check), else by the derived per-part bounds
// (render.lipschitz 0), with the same strict march, and `fallback` says so (tradeoff warns; its convergence line says
// whether the reference can be trusted). Refusing instead would leave a
// third of the examples without a trade to measure.
inline constexpr double kMaxReferenceBound = 64;
inline constexpr double kReferenceHit = 1e-5;
inline constexpr int kReferenceSteps = 4096;
inline constexpr int kMaxReferenceSteps = 32767;  // twice it still fits the stats view's 16-bit step count

struct ReferenceSettings {
  render::RenderSettings settings{};  // world settings, for FrameRequest::settings
  double bound = 1;                    // the global bound stepped by (render.lipschitz); 0: the per-part bounds
  std::string fallback{};              // not empty: no usable global bound, why, and what is stepped by instead
};

// The reference of a render asked as `request` (its size, time, params,
// camera and framing are used; its knobs, aa, view and precision are not).
// Plan the reference with request.settings = settings and
// request.framing as the configs' (tradeoff frames once).
ReferenceSettings reference_settings(const Scene& scene, const render::FrameRequest& request);

// The reference made 2x stricter: half the hit threshold, twice the steps,
// half the step scale. The convergence line compares against it.
render::RenderSettings stricter_reference(const render::RenderSettings& reference);

// The reference is converged when it is at least kConvergedPsnr dB from the
// stricter one and none of its pixels overshoots or runs out of steps.
// tradeoff draws both at one sample per pixel (the strictest per pixel: aa
// averages differences away) and, when the reference is not converged,
// warns loudly, says so above the table and goes on: its errors are then
// a floor, not a measure (a refusal would leave a user with nothing on the
// very scenes that need a look).
inline constexpr double kConvergedPsnr = 50;
struct Convergence {
  render::Metrics m{};  // the reference's rays and image against the stricter one's
  bool converged = false;
  std::string line{};   // "reference: converged: 71.35 dB, SSIM 1.0000 against a 2x stricter one ...; stepped by render.lipschitz = 2.39"
};
Convergence check_convergence(const render::Metrics& reference_against_stricter, double bound);

}  // namespace sdf::driver
