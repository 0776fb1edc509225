// The sweep and the budget of sdfc tradeoff (tradeoff_sweep.h).
#include "tradeoff_sweep.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "commands.h"
#include "compare.h"
#include "framing.h"
#include "knobs.h"
#include "render_cmd.h"
#include "scene_settings.h"
#include "shader.h"

namespace sdf::driver {
namespace {

using render::Knob;
using KnobSets = std::vector<std::pair<const Knob*, double>>;

using Bench = TradeoffBench;

// One setting (knob values on the default preset and the scene's blocks),
// drawn and measured.
struct Trial {
  std::string label;
  KnobSets sets;
  std::unique_ptr<render::FramePlan> plan{};
  std::unique_ptr<render::Renderer> renderer{};
  render::CpuCounters counters{};
  render::RenderSettings knobs{};  // before framing scales hit and normal_eps (frame.h step 1)
  Image shaded{};
  render::RayReadout rays{};
  std::vector<double> cpu_ms{}, wall_ms{};
  double db = 0, evals = 0, overshoot = 0;

  double cpu() const { return median(cpu_ms); }
  double wall() const { return median(wall_ms); }
  const render::RenderSettings& settings() const { return plan->first; }
};

// "default", or "hit=1e-05, steps=384" in the knob table's order.
std::string label_of(const KnobSets& sets) {
  std::string out;
  for (auto [k, v] : sets) out += (out.empty() ? "" : ", ") + std::string(k->name) + "=" + render::format_knob_value(*k, v);
  return out.empty() ? "default" : out;
}

// sets with knob k at v (replaced when sets hold k), in the knob table's
// order (the table is one vector, so its addresses are its order).
KnobSets with_knob(KnobSets sets, const Knob* k, double v) {
  std::erase_if(sets, [&](const auto& kv) { return kv.first == k; });
  sets.push_back({k, v});
  std::sort(sets.begin(), sets.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  return sets;
}

// The trial's plan as `sdfc render` makes it, its world settings checked.
Trial plan_trial(const Bench& b, KnobSets sets, render::Quality q = render::Quality::Default) {
  Trial t{.label = label_of(sets), .sets = sets};
  render::FrameRequest r{.width = b.w, .height = b.h, .time = b.in.time, .params = b.in.params,
                         .knobs = {.quality = q, .sets = std::move(sets)}, .framing = b.framing};
  t.knobs = render::requested_settings(*b.c.scene, r, b.in);
  t.plan = std::make_unique<render::FramePlan>(render::plan_frame(*b.c.scene, r));
  std::string bad = render::check_settings(t.settings());
  if (!bad.empty()) throw UsageError{t.label + ": " + bad};
  return t;
}

// The status after a signal stopped a draw, or kOk.
int interrupted() {
  int sig = cancel_signal();
  if (sig) std::fprintf(stderr, "\nsdfc: interrupted by signal %d\n", sig);
  return sig ? 128 + sig : kOk;
}

// The trial's renderer, its stats and ray views, and one warm-up image (on
// GL the first draw compiles): rc kOk, or the status after the failure is
// said. The renderer holds the address of t's counters: t stays in place
// from here on.
int open_trial(const Bench& b, Trial& t, bool cpu) {
  render::RendererOptions o{.scene_name = b.name, .shader_budget = b.a.shader_budget, .cancel = &render_cancel(),
                            .say = say_line, .counters = &t.counters};
  if (cpu) {
    t.renderer = std::make_unique<render::CpuRenderer>(*t.plan, o);
  } else {
    auto gl = std::make_unique<render::GlRenderer>(*t.plan, o);
    if (!gl->prepare(t.settings())) return say_failure(b.c, *t.plan, gl->failure());
    gl->attach(*b.ctx);
    t.renderer = std::move(gl);
  }
  const render::RenderSettings& s = t.settings();
  auto stats = t.renderer->draw_view(s, render::View::Stats, b.in);
  auto ray = stats ? t.renderer->draw_view(s, render::View::Ray, b.in) : std::nullopt;
  auto img = ray ? t.renderer->draw(s, b.in) : std::nullopt;
  if (int rc = interrupted()) return rc;
  if (!img) return say_failure(b.c, *t.plan, t.renderer->failure());
  t.shaded = std::move(*img);
  t.rays = render::rays_of_stats(*stats);
  std::vector<render::RayPixel> px = render::rays_of(ray->rgba, ray->width, ray->height, s.march.far);
  for (size_t i = 0; i < px.size() && i < t.rays.t.size(); ++i) t.rays.t[i] = px[i].t;
  t.evals = evals_per_pixel(t.rays, t.counters.field_evals, t.settings(), *b.c.scene, cpu);
  return kOk;
}

double cpu_clock_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// One timed draw: the process's CPU time and the wall-clock time.
int timed_draw(const Bench& b, Trial& t) {
  double c0 = cpu_clock_ms();
  auto w0 = std::chrono::steady_clock::now();
  bool ok = t.renderer->draw(t.settings(), b.in).has_value();
  t.wall_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count());
  t.cpu_ms.push_back(cpu_clock_ms() - c0);
  if (int rc = interrupted()) return rc;
  return ok ? kOk : say_failure(b.c, *t.plan, t.renderer->failure());
}

// ---- The reference and the trials measured against it.

// The reference at each aa: tradeoff's (tradeoff_cmd.h reference_settings:
// the raw field stepped by a sound global bound, small steps, in double)
// with aa set, so the sweep is measured with the ruler tradeoff uses.
struct References {
  std::map<int, Trial> at;
  const Trial& of(int aa) const { return at.at(aa); }
};

Trial reference_trial(const Bench& b, int aa) {
  render::FrameRequest r{.width = b.w, .height = b.h, .time = b.in.time, .params = b.in.params, .framing = b.framing};
  ReferenceSettings ref = reference_settings(*b.c.scene, r);
  if (!ref.fallback.empty()) std::fprintf(stderr, "sdfc: warning: %s\n", terminal_text(ref.fallback).c_str());
  ref.settings.aa = aa;
  r.settings = ref.settings;
  Trial t{.label = "reference", .knobs = ref.settings};
  t.plan = std::make_unique<render::FramePlan>(render::plan_frame(*b.c.scene, r));
  return t;
}

int draw_reference(const Bench& b, References& refs, int aa) {
  if (refs.at.count(aa)) return kOk;
  std::fprintf(stderr, "sdfc: the reference at aa %d...\n", aa);
  auto it = refs.at.emplace(aa, reference_trial(b, aa)).first;
  return open_trial(b, it->second, true);
}

// The trial's errors against the reference at its aa (the reference's own
// aa for the image is not reported here: tradeoff's table has it).
void score(Trial& t, const References& refs) {
  const Trial& ref = refs.of(t.settings().aa);
  render::Metrics m = render::compare(t.shaded, t.rays, ref.shaded, ref.rays, ref.shaded);
  t.db = m.psnr;
  t.overshoot = m.overshoot;
}

// Opens every trial and its reference, then times them interleaved: draw r
// of every trial before draw r + 1 of any.
int measure(const Bench& b, std::vector<Trial>& trials, References& refs) {
  for (size_t i = 0; i < trials.size(); ++i) {
    Trial& t = trials[i];
    if (int rc = draw_reference(b, refs, t.settings().aa)) return rc;
    if (int rc = open_trial(b, t, b.cpu)) return rc;
    score(t, refs);
    std::fprintf(stderr, "sdfc: [%zu/%zu] %s: %.2f dB, %.1f evals/pixel\n", i + 1, trials.size(),
                 terminal_text(t.label).c_str(), t.db, t.evals);
  }
  std::fprintf(stderr, "sdfc: timing %zu settings, %d draws each, interleaved...\n", trials.size(), b.a.runs);
  for (int r = 0; r < b.a.runs; ++r)
    for (Trial& t : trials)
      if (int rc = timed_draw(b, t)) return rc;
  return kOk;
}

// ---- The sweep.

// The values the sweep moves a preset knob to: each preset's, and half the
// smallest and twice the largest where the range holds them (not for a flag
// or a choice, nor aa: its reference would need 16 samples a pixel).
std::vector<double> sweep_values(const Knob& k) {
  std::set<double> v(k.quality.begin(), k.quality.end());
  bool open = k.kind() != render::KnobKind::Flag && k.range().n_choices == 0 && std::string_view(k.name) != "aa";
  if (open) {
    double lo = *v.begin() / 2, hi = *v.rbegin() * 2;
    if (k.kind() == render::KnobKind::Integer) lo = std::floor(lo);
    for (double x : {lo, hi})
      if (x != 0 && render::check_knob(k, x).empty()) v.insert(x);
  }
  return {v.begin(), v.end()};
}

// The default first, then every preset knob at every sweep value but the
// one the default holds.
std::vector<Trial> sweep_trials(const Bench& b) {
  std::vector<Trial> out;
  out.push_back(plan_trial(b, {}));
  for (const Knob& k : render::knobs()) {
    if (!k.preset) continue;
    double held = render::knob_value(out[0].knobs, k);
    for (double v : sweep_values(k))
      if (v != held) out.push_back(plan_trial(b, {{&k, v}}));
  }
  return out;
}

// What a value does against the default, in the table's rank order. A
// difference in dB below kSameDb, or in CPU time within the larger of the
// two settings' spread (slowest minus fastest draw), counts as none.
enum class Gain { Free, Buys, Saves, Same, Loses };
constexpr const char* kGainNames[] = {"free", "buys", "saves", "same", "loses"};
constexpr double kSameDb = 0.05;

struct Ranked {
  const Trial* t;
  Gain gain;
  double key;  // larger first within a gain
};

double spread(const std::vector<double>& v) {
  auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return v.empty() ? 0 : *hi - *lo;
}

Ranked rank_of(const Trial& t, const Trial& base) {
  double db = t.db - base.db, ms = t.cpu() - base.cpu();
  int up = db >= kSameDb ? 1 : db <= -kSameDb ? -1 : 0;
  int dearer = std::abs(ms) <= std::max(spread(t.cpu_ms), spread(base.cpu_ms)) ? 0 : ms > 0 ? 1 : -1;
  if (up > 0 && dearer <= 0) return {&t, Gain::Free, db};
  if (up > 0) return {&t, Gain::Buys, db / ms};
  if (dearer < 0) return {&t, Gain::Saves, up == 0 ? HUGE_VAL : ms / db};  // ms saved per dB lost
  if (up == 0 && dearer == 0) return {&t, Gain::Same, -ms};
  return {&t, Gain::Loses, db - ms};
}

// The knob values (trials[1...]) in rank order against trials[0].
std::vector<Ranked> ranking(const std::vector<Trial>& trials) {
  std::vector<Ranked> out;
  for (size_t i = 1; i < trials.size(); ++i) out.push_back(rank_of(trials[i], trials[0]));
  std::stable_sort(out.begin(), out.end(),
                   [](const Ranked& x, const Ranked& y) { return x.gain != y.gain ? x.gain < y.gain : x.key > y.key; });
  return out;
}

std::string signed_fmt(const char* f, double v) { return (v >= 0 ? "+" : "") + fmt(f, v); }

std::string table_row(const std::string& rank, const Trial& t, const Trial& base, const char* gain, bool est) {
  double db = t.db - base.db, ms = t.cpu() - base.cpu();
  bool is_base = &t == &base;
  auto [lo, hi] = std::minmax_element(t.wall_ms.begin(), t.wall_ms.end());
  return "| " + rank + " | " + markdown_text(t.label) + " | " + gain + " | " + fmt("%.2f", t.db) + " | " +
         (is_base ? "" : signed_fmt("%.2f", db)) + " | " + fmt("%.2f", t.cpu()) + " | " + (is_base ? "" : signed_fmt("%.2f", ms)) +
         " | " + (is_base || ms == 0 ? "" : fmt("%.1f", db / ms)) + " | " + fmt("%.2f", t.wall()) + " (" + fmt("%.2f", *lo) +
         "-" + fmt("%.2f", *hi) + ") | " + fmt("%.1f", t.evals) + (est ? " (est.)" : "") + " | " +
         (is_base ? "" : signed_fmt("%.1f%%", 100 * (t.evals / base.evals - 1))) + " | " + fmt("%.3f%%", 100 * t.overshoot) + " |\n";
}

std::string sweep_table(const Bench& b, const std::vector<Trial>& trials) {
  std::string out = "# sdfc tradeoff --sweep: " + markdown_text(b.name) + "\n\n";
  out += markdown_code("sdfc tradeoff " + b.a.scene + " --sweep --size " + std::to_string(b.w) + "x" + std::to_string(b.h) +
                       " --backend " + (b.cpu ? "cpu" : "gl") + " --runs " + std::to_string(b.a.runs)) +
         ": every preset knob moved alone from the default. PSNR against tradeoff's reference (a sound global bound, "
         "small steps, double) at the row's aa; CPU ms: "
         "the median of " + std::to_string(b.a.runs) + " interleaved draws' process CPU time (every thread), wall ms its "
         "wall-clock median (fastest-slowest); dB per ms: dB gained per CPU ms spent. Ranked against the default: free "
         "(dB gained, no time spent), buys (most dB per ms first), saves (time saved, fewest dB lost per ms first), same "
         "(neither), loses; a change under 0.05 dB, or in CPU time within the two settings' spread of draws, counts as "
         "none.\n\n";
  out += "| rank | setting | gain | PSNR (dB) | Δ dB | CPU ms | Δ ms | dB per ms | wall ms | evals/pixel | Δ evals | overshoot |\n"
         "|--:|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  out += table_row("", trials[0], trials[0], "", !b.cpu);
  size_t n = 0;
  for (const Ranked& r : ranking(trials))
    out += table_row(std::to_string(++n), *r.t, trials[0], kGainNames[static_cast<int>(r.gain)], !b.cpu);
  return out;
}

// ---- The budget.

bool fits(const Trial& t, double budget) { return t.cpu() <= budget && t.wall() <= budget; }

// The render block of the trial's setting: each knob the scene's own
// render block sets or the trial chose, at its value in this frame (as the
// block gives it: before framing scales it).
std::string render_block(const Bench& b, const Trial& t) {
  std::string out;
  for (const Knob& k : render::knobs()) {
    bool chosen = std::any_of(t.sets.begin(), t.sets.end(), [&](const auto& kv) { return kv.first == &k; });
    bool scene = std::any_of(b.c.scene->roots.begin(), b.c.scene->roots.end(),
                             [&](const Root& r) { return r.name == "render." + std::string(k.name); });
    if (chosen || scene) out += (out.empty() ? " " : "; ") + std::string(k.name) + " = " + number_text(render::knob_value(t.knobs, k));
  }
  return "render {" + out + (out.empty() ? "}" : " }") + "\n";
}

// A new trial of these sets, measured on its own (--runs draws).
int measure_one(const Bench& b, KnobSets sets, References& refs, std::vector<std::unique_ptr<Trial>>& tried) {
  tried.push_back(std::make_unique<Trial>(plan_trial(b, std::move(sets))));
  Trial& t = *tried.back();
  if (int rc = draw_reference(b, refs, t.settings().aa)) return rc;
  if (int rc = open_trial(b, t, b.cpu)) return rc;
  score(t, refs);
  for (int r = 0; r < b.a.runs; ++r)
    if (int rc = timed_draw(b, t)) return rc;
  std::fprintf(stderr, "sdfc: budget: %s: %.2f dB, %.2f ms CPU, %.2f ms wall\n", terminal_text(t.label).c_str(), t.db,
               t.cpu(), t.wall());
  return kOk;
}

// The fastest setting measured, for the error when none fits.
const Trial& fastest(const std::vector<Trial>& sweep, const std::vector<std::unique_ptr<Trial>>& tried) {
  const Trial* best = &sweep[0];
  for (const Trial& t : sweep) best = std::max(t.cpu(), t.wall()) < std::max(best->cpu(), best->wall()) ? &t : best;
  for (const auto& t : tried) best = std::max(t->cpu(), t->wall()) < std::max(best->cpu(), best->wall()) ? t.get() : best;
  return *best;
}

bool has_render_block(const Bench& b) {
  return std::any_of(b.c.scene->roots.begin(), b.c.scene->roots.end(), [](const Root& r) { return r.name.starts_with("render."); });
}

// The greedy climb of tradeoff_sweep.h from the default, then the chosen
// setting's figures and block on stdout; or the error when none fits.
int climb(const Bench& b, const std::vector<Trial>& sweep, References& refs) {
  double budget = b.a.budget_ms;
  std::vector<std::unique_ptr<Trial>> tried;
  std::vector<Ranked> ranked = ranking(sweep);
  const Trial* at = &sweep[0];
  for (const Ranked& r : ranked) {
    if (fits(*at, budget)) break;
    if (r.gain != Gain::Saves && r.gain != Gain::Free) continue;
    if (int rc = measure_one(b, with_knob(at->sets, r.t->sets[0].first, r.t->sets[0].second), refs, tried)) return rc;
    at = tried.back().get();
  }
  if (!fits(*at, budget)) {
    const Trial& f = fastest(sweep, tried);
    std::fprintf(stderr, "sdfc: error: no setting fits a frame budget of %s ms at %dx%d on %s: the fastest measured, %s, takes %.2f ms CPU and %.2f ms wall\n",
                 number_text(budget).c_str(), b.w, b.h, b.cpu ? "the cpu backend" : "gl", terminal_text(f.label).c_str(), f.cpu(), f.wall());
    return kInputError;
  }
  for (const Ranked& r : ranked) {
    if (r.gain != Gain::Buys && r.gain != Gain::Free) continue;
    if (int rc = measure_one(b, with_knob(at->sets, r.t->sets[0].first, r.t->sets[0].second), refs, tried)) return rc;
    const Trial& next = *tried.back();
    if (fits(next, budget) && next.db > at->db) at = &next;
  }
  std::printf("// sdfc tradeoff --budget %s at %dx%d on %s: %s, %.2f dB against the reference, %.2f ms CPU, %.2f ms wall, "
              "%.1f evals/pixel%s\n%s",
              number_text(budget).c_str(), b.w, b.h, b.cpu ? "cpu" : "gl", at->label.c_str(), at->db, at->cpu(), at->wall(),
              at->evals, has_render_block(b) ? " (in place of the scene's own render block)" : "", render_block(b, *at).c_str());
  return kOk;
}

}  // namespace

void add_sweep_flags(CLI::App* tradeoff, TradeoffArgs& a) {
  tradeoff->add_flag("--sweep", a.sweep,
                     "move every preset knob alone from the default to each preset's value and a step beyond; print one "
                     "table ranked by dB gained per ms");
  tradeoff->add_option("--budget", a.budget_ms,
                       "MS: after the sweep, the best setting whose frame takes at most MS ms (CPU and wall clock) here; "
                       "prints its render { } block")
      ->transform(number_flag(true));
}

bool sweep_asked(const TradeoffArgs& a) { return a.sweep || a.budget_ms > 0; }

int cmd_tradeoff_sweep(const TradeoffArgs& a) {
  auto [w, h] = parse_size(a.size);
  if (!a.knobs.empty()) throw UsageError{"--sweep and --budget choose the knob values themselves; --knob is for the table of tradeoff without them"};
  if (!a.out.empty()) throw UsageError{"--sweep and --budget print on standard output; -o is for the table of tradeoff without them"};
  if (a.runs < 1 || a.runs > kMaxTradeoffRuns)
    throw UsageError{"--runs must be from 1 to " + std::to_string(kMaxTradeoffRuns) + ", got " + std::to_string(a.runs)};
  if (a.backend != "gl" && a.backend != "cpu") throw UsageError{"--backend must be gl or cpu, got '" + a.backend + "'"};
  check_time(a.time);
  auto c = load(a.scene);
  if (!c) return kInputError;
  Bench b = tradeoff_bench(a, *c, w, h);
  std::unique_ptr<gl::Context> ctx;  // before the trials, so that their GL renderers go first
  std::vector<Trial> trials = sweep_trials(b);  // every setting checked before any work
  if (!b.cpu && !(ctx = open_gl(gl::Backend::Auto, false))) return kNoGl;
  b.ctx = ctx.get();
  References refs;
  if (int rc = measure(b, trials, refs)) return rc;
  std::string table = sweep_table(b, trials);
  if (a.budget_ms <= 0) return std::fputs(table.c_str(), stdout), kOk;
  std::fputs(("\n" + table + "\n").c_str(), stderr);
  return climb(b, trials, refs);
}

}  // namespace sdf::driver
