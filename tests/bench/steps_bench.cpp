// sdfc_steps_bench: what the derived step bounds, over-relaxation and the
// accelerated march buy, in primary steps per ray at equal error, on the
// examples.
//
// Takes the examples (or those named), each drawn as `sdfc render` draws it
// (render/frame.h plan_frame: the drawn scene, step_bounds.h) by
// the CPU renderer at --size (default 320x180, one sample per pixel, so the
// figures are deterministic), and the reference of `sdfc tradeoff`
// (--quality reference: double, 4096 steps, hit 1e-5) drawn once, also at
// one sample per pixel. Gives two Markdown tables:
//   (a) derived local bounds (render.lipschitz = 0, also on the examples
//       whose block sets it) against one global bound L (render.lipschitz
//       = L: every step d / L), on the examples whose field over-estimates
//       (some part's derived bound > 1): the smallest L of a fixed grid
//       at equal error to the derived render, both renders' mean primary
//       steps per ray and their ratio;
//   (b) the relaxed march (render.march = 0, Keinert et al.'s
//       over-relaxation) and the accelerated one (render.march = 1, Balint
//       and Valasek's step from the last two distances), each at relax =
//       1.2 .. 2, against plain sphere tracing (relax 1) on every example,
//       each drawn with its own settings: for each method, of the relax
//       values at equal error to the plain render, the one with the fewest
//       steps, and the ratio; then the default march (settings.h) as the
//       example draws it, and whether it is at equal error.
// Equal error (kTolMismatch, kTolPsnr), against the
// reference: the candidate's share of pixels whose hit/miss differs is at
// most the baseline's plus 0.1% of the pixels, it has no larger share of
// overshooting pixels, and in (b) its PSNR is at most 0.5 dB below the
// baseline's ((a) leaves the PSNR out: see equal_error). The output's header
// says so.
//
// With no example named, the outside scenes (kOutside: twist4, a bent
// twist, an fbm rock, polar copies, moved profiles) are measured after them.
//
//   build/tests/sdfc_steps_bench [--size WxH] [--verbose] [--march-only] [EXAMPLE...]
// (--march-only: table (b) alone).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "compare.h"
#include "compile.h"
#include "cpu.h"
#include "frame.h"

namespace {

using namespace sdf;
using render::Metrics;
using render::RenderSettings;

constexpr double kTolMismatch = 0.001;   // share of the pixels
constexpr double kTolPsnr = 0.5;         // dB
constexpr double kGlobalGrid[] = {1, 1.1, 1.25, 1.5, 1.75, 2, 2.5, 3, 4, 5, 6, 8, 10, 12, 16};
constexpr double kRelaxGrid[] = {1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0};

// One render: the shaded image, the rays (exact t, class bits), the mean
// primary steps per ray (one sample per pixel) and the step report.
struct Shot {
  Image shaded;
  render::RayReadout rays;
  double steps = 0;
  render::StepReport report;
  Metrics m{};
};

// As `sdfc render` draws it (render/frame.h), at one sample per pixel. The
// CPU renderer's draw is called below the Renderer for the rays it reads
// out (RendererOptions has no readout).
Shot draw(const Scene& world, RenderSettings st, int w, int h) {
  st.aa = 1;
  st.view = render::View::Shaded;
  render::FramePlan plan = render::plan_frame(world, {.width = w, .height = h, .settings = st, .frame_camera = false});
  Shot out;
  out.report = plan.steps;
  render::CpuCounters counters;
  std::vector<render::RayPixel> px;
  auto img = render::render_cpu(plan.drawn, plan.drawn_settings(plan.first), plan.inputs(0),
                                {.width = w, .height = h, .counters = &counters, .rays = &px});
  out.shaded = std::move(*img);  // nullopt only when cancelled: there is no cancel here
  out.rays = {.width = w, .height = h, .cls = {}, .steps = std::vector<uint32_t>(px.size(), 0), .t = {}};
  for (const render::RayPixel& p : px) out.rays.cls.push_back(p.cls), out.rays.t.push_back(p.t);
  out.steps = double(counters.primary_steps) / double(w * h);
  return out;
}

// (a) compares the geometry only (with_psnr false): the AO and the soft
// shadows read the field's value, and the derived render's field (the part
// divided by its bound) is not the global render's, so their shading differs
// even where every ray ends at the same point.
bool equal_error(const Metrics& cand, const Metrics& base, bool with_psnr) {
  return cand.mismatch <= base.mismatch + kTolMismatch && cand.overshoot <= base.overshoot &&
         (!with_psnr || cand.psnr >= base.psnr - kTolPsnr);
}

// What stays the same over one example's renders.
struct Example {
  std::string name;
  Compilation c;
  RenderSettings base{};  // defaults, the scene's blocks, the camera framed
  Shot ref{};
  int w = 0, h = 0;
};

bool g_verbose = false;  // --verbose: every candidate's figures on stderr

Shot measured(const Example& e, const RenderSettings& st) {
  Shot s = draw(*e.c.scene, st, e.w, e.h);
  s.m = render::compare(s.shaded, s.rays, e.ref.shaded, e.ref.rays, e.ref.shaded);  // both at aa 1
  if (g_verbose)
    std::fprintf(stderr, "  %s lipschitz %g march %d relax %g: steps %.2f overshoot %.3f%% differ %.3f%% psnr %.2f depth %.2g\n",
                 e.name.c_str(), st.march.lipschitz, static_cast<int>(st.march.method), st.march.relax, s.steps, 100 * s.m.overshoot, 100 * s.m.mismatch,
                 s.m.psnr, s.m.depth_mean);
  return s;
}

// The example's settings as `sdfc tradeoff` makes them (the default
// preset, or the reference), the camera framed once as the driver does.
RenderSettings settings_of(const Scene& s, const render::FramePlan& framed, bool reference) {
  render::FrameRequest r = framed.request;
  if (reference) r.knobs.quality = render::Quality::Reference;
  return render::framed_settings(s, r, framed.framing, framed.inputs(0));
}

// Scenes that are not examples, measured beside them: the strong twist of
// tests/unit/step_bounds_test.cpp, a small over-estimating part in a larger
// scene (where one global bound pays for the part everywhere), and one of
// each class an outside check tried: a bend of a twist, an fbm rock, polar
// copies and moved profiles.
struct Outside {
  const char* name;
  const char* text;
};
constexpr Outside kOutside[] = {
    {"twist4",
     "camera { eye = vec3(2.2, 0.8, 3.0); target = vec3(0, 0, 0); fov = 50 }\n"
     "scene = union(twist(box(vec3(0.3, 1.4, 0.3)), 4), plane(vec3(0, 1, 0), 1.5))\n"},
    {"bent_twist",
     "camera { eye = vec3(2.6, 1.0, 3.2); target = vec3(0, 0, 0); fov = 50 }\n"
     "scene = union(bend(twist(box(vec3(1.6, 0.2, 0.2)), 2), 0.4), plane(vec3(0, 1, 0), 1.2))\n"},
    {"fbm_rock",
     "camera { eye = vec3(2.4, 1.2, 3.0); target = vec3(0, 0, 0); fov = 50 }\n"
     "scene = union(sphere(1) + 0.15 * fbm(3 * p, octaves: 5), plane(vec3(0, 1, 0), 1.1))\n"},
    {"polar",
     "camera { eye = vec3(2.0, 1.6, 2.6); target = vec3(0, 0, 0); fov = 50 }\n"
     "scene = union(polar(translate(box(vec3(0.15, 0.5, 0.1)), vec3(1, 0, 0)), 8), plane(vec3(0, 1, 0), 0.5))\n"},
    {"profiles",
     "camera { eye = vec3(2.4, 1.4, 3.0); target = vec3(0, 0, 0); fov = 50 }\n"
     "scene = union(revolve(translate(circle(0.25), vec3(0, 0.5, 0)), 1), "
     "translate(extrude(translate(circle(0.2), vec3(0.5, 0, 0)), 0.3), vec3(0, 0, 1.5)), plane(vec3(0, 1, 0), 0.8))\n"},
};

std::optional<Example> load(const std::string& name, const std::string& text, int w, int h) {
  Example e{.name = name, .c = compile(name + ".sdf", text), .base = {}, .ref = {}, .w = w, .h = h};
  if (!e.c.scene) return std::nullopt;
  const Scene& s = *e.c.scene;
  render::FramePlan framed = render::plan_frame(s, {.width = w, .height = h});
  e.base = settings_of(s, framed, false);
  e.ref = draw(s, settings_of(s, framed, true), w, h);
  return e;
}

// The example's text, or an outside scene's (kOutside).
std::string source_of(const std::filesystem::path& dir, const std::string& name) {
  for (const Outside& o : kOutside)
    if (name == o.name) return o.text;
  std::ifstream f(dir / (name + ".sdf"));
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string pct(double share) { return fmt("%.2f%%", 100 * share); }

// "976 / 1.19 (1 part, 1 left as it is)": the distance's derived bound over
// the reach, the largest bound a part is stepped by, and what bounded_scene
// did with the over-estimating parts.
std::string bound_text(const render::StepReport& r) {
  size_t left = 0;
  double used = 0;
  for (const render::StepPart& p : r.parts) {
    left += p.unbounded;
    if (!p.unbounded) used = std::max(used, p.bound);
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g / ", r.whole);
  std::string out = buf + (used > 0 ? fmt("%.3g", used) : std::string("-")) + " (" + std::to_string(r.parts.size()) +
                    (r.parts.size() == 1 ? " part" : " parts");
  if (left) out += ", " + std::to_string(left) + " left as " + (left == 1 ? "it is" : "they are");
  if (left == r.parts.size()) out += ": plain steps";
  return out + ")";
}

// steps | overshoot | hit/miss differ | [depth error |] PSNR
std::string metrics_text(const Shot& s, bool depth) {
  char buf[160], d[32] = "";
  if (depth) std::snprintf(d, sizeof d, "%.2g | ", s.m.depth_mean);
  std::snprintf(buf, sizeof buf, "%.1f | %s | %s | %s%.1f", s.steps, pct(s.m.overshoot).c_str(), pct(s.m.mismatch).c_str(),
                d, s.m.psnr);
  return buf;
}

// (a): one row; false (and no row) when the field does not over-estimate.
bool global_row(const Example& e) {
  RenderSettings st = e.base;
  st.march.relax = 1;  // plain steps: (a) is about the bounds alone
  st.march.method = render::MarchMethod::Relaxed;
  double scene_l = st.march.lipschitz;
  st.march.lipschitz = 0;
  Shot derived = measured(e, st);
  if (derived.report.parts.empty()) return false;
  std::optional<Shot> found;
  double l = 0;
  for (double g : kGlobalGrid) {
    st.march.lipschitz = g;
    Shot s = measured(e, st);
    if (equal_error(s.m, derived.m, false)) {
      found = std::move(s), l = g;
      break;
    }
  }
  char scene[32] = "-";
  if (scene_l >= 1) std::snprintf(scene, sizeof scene, "%g", scene_l);
  std::printf("| %s | %s | %s | %s | ", e.name.c_str(), bound_text(derived.report).c_str(), scene,
              metrics_text(derived, true).c_str());
  if (found)
    std::printf("%g | %s | %.2f |\n", l, metrics_text(*found, true).c_str(), found->steps / derived.steps);
  else
    std::printf("none up to %g | - | - | - | - | - | - |\n", kGlobalGrid[std::size(kGlobalGrid) - 1]);
  std::fflush(stdout);
  return true;
}

// After (a): what the examples' own render.lipschitz gives, one line each.
std::string scene_l_note(const Example& e) {
  if (!(e.base.march.lipschitz >= 1)) return "";
  Shot s = measured(e, e.base);
  return "- " + e.name + ", its own render.lipschitz = " + fmt("%g", e.base.march.lipschitz) + ": steps " +
         fmt("%.1f", s.steps) + ", overshoot " + pct(s.m.overshoot) + ", hit/miss differ " + pct(s.m.mismatch) +
         ", depth error " + fmt("%.2g", s.m.depth_mean) + ".\n";
}

// Of relax in kRelaxGrid under method, the one with the fewest steps at
// equal error to plain; nullopt when none is.
struct Best {
  double relax = 1;
  Shot shot;
};
std::optional<Best> best_of(const Example& e, render::MarchMethod method, const Shot& plain) {
  RenderSettings st = e.base;
  st.march.method = method;
  std::optional<Best> best;
  for (double x : kRelaxGrid) {
    st.march.relax = x;
    Shot s = measured(e, st);
    if (equal_error(s.m, plain.m, true) && (!best || s.steps < best->shot.steps)) best = Best{x, std::move(s)};
  }
  return best;
}

// (b): one row per example, its own settings: plain, then each method at
// its best relax.
void relax_row(const Example& e) {
  RenderSettings st = e.base;
  st.march.relax = 1;
  st.march.method = render::MarchMethod::Relaxed;
  Shot plain = measured(e, st);
  std::printf("| %s | %s |", e.name.c_str(), metrics_text(plain, false).c_str());
  for (render::MarchMethod method : {render::MarchMethod::Relaxed, render::MarchMethod::Accelerated}) {
    std::optional<Best> b = best_of(e, method, plain);
    if (b)
      std::printf(" %g | %s | %.2f |", b->relax, metrics_text(b->shot, false).c_str(), b->shot.steps / plain.steps);
    else
      std::printf(" none | - | - | - | - | - |");
  }
  RenderSettings d = e.base;  // the default march (settings.h) under the example's own blocks
  Shot s = measured(e, d);
  std::printf(" %.1f | %.2f | %s |\n", s.steps, s.steps / plain.steps, equal_error(s.m, plain.m, true) ? "yes" : "no");
  std::fflush(stdout);
}

void print_header(int argc, char** argv, int w, int h) {
  std::string cmd = "build/tests/sdfc_steps_bench";
  for (int i = 1; i < argc; ++i) cmd += std::string(" ") + argv[i];
  std::printf("`%s` (CPU renderer, %dx%d, one sample per pixel, %u threads; deterministic).\n\n", cmd.c_str(), w, h,
              std::thread::hardware_concurrency());
  std::printf("Errors are against the reference of `sdfc tradeoff` (`--quality reference`: double, 4096 steps, hit 1e-5, "
              "relax 1; drawn here at one sample per pixel). Steps: mean primary steps per ray. Depth error: mean "
              "|t - t_ref| / t_ref over the pixels both hit. **Equal error**: a candidate matches a baseline when its "
              "share of pixels whose hit/miss differs from the reference is at most the baseline's plus %.1f%% of the "
              "pixels, its share of overshooting pixels is no larger than the baseline's, and, in (b) only, its "
              "PSNR is at most %.1f dB below the baseline's. (a) leaves the PSNR out: AO and soft shadows read the "
              "field's value, and the derived render's field (each over-estimating part divided by its own bound) is "
              "not the global render's, so their shading differs where every ray ends at the same point.\n\n",
              100 * kTolMismatch, kTolPsnr);
}

}  // namespace

int main(int argc, char** argv) {
  int w = 320, h = 180;
  bool march_only = false;  // --march-only: table (b) alone
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--verbose") g_verbose = true;
    else if (a == "--march-only") march_only = true;
    else if (a == "--size" && i + 1 < argc && std::sscanf(argv[i + 1], "%dx%d", &w, &h) == 2 && w > 0 && h > 0) ++i;
    else names.push_back(a);
  }
  namespace fs = std::filesystem;
  fs::path dir = fs::path(SDFC_SOURCE_DIR) / "examples";
  bool named = !names.empty();
  if (!named)
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".sdf") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  if (!named)
    for (const Outside& o : kOutside) names.push_back(o.name);
  std::vector<Example> examples;
  auto t0 = std::chrono::steady_clock::now();
  for (const std::string& n : names) {
    std::fprintf(stderr, "sdfc_steps_bench: %s: reference...\n", n.c_str());
    std::optional<Example> e = load(n, source_of(dir, n), w, h);
    if (!e) {
      std::fprintf(stderr, "sdfc_steps_bench: %s does not compile\n", n.c_str());
      return 1;
    }
    examples.push_back(std::move(*e));
  }
  print_header(argc, argv, w, h);
  if (!march_only) {
    std::printf("(a) Derived local bounds (render.lipschitz = 0) against one global bound L (render.lipschitz = L, every "
                "step d / L): the smallest L of {");
    for (double g : kGlobalGrid) std::printf("%s%g", g == kGlobalGrid[0] ? "" : ", ", g);
    std::printf("} at equal error to the derived render, on the examples whose field over-estimates (some part's "
                "derived bound > 1; the others are left out). 'derived bound': the distance's bound over the render's "
                "reach / the largest bound a part is stepped by (however large; only a part with no finite bound is left "
                "as it is). The global L is the smallest at equal error on these pixels, not a bound known to be sound "
                "(sdfc audit may hunt a larger difference quotient). 'scene L': the example's own render.lipschitz, "
                "turned off in this column's render.\n\n");
    std::printf("| example | derived bound: reach / stepped by | scene L | derived steps | overshoot | hit/miss differ "
                "| depth error | PSNR | global L | steps | overshoot | hit/miss differ | depth error | PSNR | global / "
                "derived steps |\n");
    std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    std::string exact;
    for (const Example& e : examples) {
      std::fprintf(stderr, "sdfc_steps_bench: %s: global bounds...\n", e.name.c_str());
      if (!global_row(e)) exact += (exact.empty() ? "" : ", ") + e.name;
    }
    std::printf("\nLeft out of (a), their derived bound is at most 1 (a lower bound of the distance: plain steps): %s.\n\n",
                exact.empty() ? "none" : exact.c_str());
    std::string notes;
    for (const Example& e : examples) notes += scene_l_note(e);
    if (!notes.empty()) std::printf("The examples that set render.lipschitz, drawn as they are:\n\n%s", notes.c_str());
  }
  std::printf("\n(b) Relaxed (render.march = 0, Keinert et al.) and accelerated (render.march = 1, Balint and "
              "Valasek) marches against plain sphere tracing (relax 1), each example with its own settings: for each "
              "method, of relax in {1.2, 1.3, ..., 2}, the one with the fewest steps at equal error to plain; then the "
              "default march (settings.h: accelerated, relax 1.9) as the example draws it, and whether it is at equal "
              "error.\n\n");
  std::printf("| example | plain steps | overshoot | hit/miss differ | PSNR | relaxed: relax | steps | overshoot | "
              "hit/miss differ | PSNR | relaxed / plain | accelerated: relax | steps | overshoot | hit/miss differ | "
              "PSNR | accelerated / plain | default: steps | default / plain | default at equal error |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Example& e : examples) {
    std::fprintf(stderr, "sdfc_steps_bench: %s: over-relaxation...\n", e.name.c_str());
    relax_row(e);
  }
  std::fprintf(stderr, "sdfc_steps_bench: %.1f s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}
