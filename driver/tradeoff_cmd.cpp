// The tradeoff command (tradeoff_cmd.h).
#include "tradeoff_cmd.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "commands.h"
#include "compare.h"
#include "framing.h"
#include "png_writer.h"
#include "relative.h"
#include "render_cmd.h"
#include "scene_settings.h"
#include "shader.h"
#include "knobs.h"
#include "step_bounds.h"
#include "tradeoff_sweep.h"

extern char** environ;

namespace sdf::driver {
namespace {

// A preset, or one value of one knob on top of the default preset.
struct Config {
  std::string label{};
  const render::Knob* knob = nullptr;
  double value = 0;
  render::Quality quality = render::Quality::Default;
};

// A knob's value as typed: a number, or on / off for a flag.
double knob_number(const std::string& name, const std::string& text) {
  if (text == "on" || text == "off") return text == "on";
  NumberRead<double> r = read_number<double>(text);
  if (r.fault != NumberFault::None) throw UsageError{"--knob " + name + "=" + text + ": " + number_fault_text<double>(text, r.fault)};
  return r.value;
}

// --knob NAME=V1,V2,...: the knob's configs, each value checked on the
// default settings (set_knob: the name, the range).
std::vector<Config> knob_configs(const std::string& spec) {
  size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw UsageError{"--knob expects NAME=V1,V2,..., as in steps=64,128, got '" + spec + "'"};
  std::string name = spec.substr(0, eq);
  if (name.starts_with("render.")) name = name.substr(7);
  std::vector<Config> out;
  std::set<double> seen;
  for (size_t at = eq + 1; at <= spec.size();) {
    size_t end = std::min(spec.find(',', at), spec.size());
    std::string text = spec.substr(at, end - at), error;
    if (text.empty()) throw UsageError{"--knob " + name + ": an empty value in '" + spec + "'"};
    double v = knob_number(name, text);
    render::RenderSettings s;
    if (!render::set_knob(s, name, v, error)) throw UsageError{"--knob " + name + "=" + text + ": " + error};
    if (!seen.insert(v).second) throw UsageError{"--knob " + name + " lists the value " + text + " twice"};
    out.push_back({.label = name + "=" + text, .knob = render::find_knob(name), .value = v});
    at = end + 1;
  }
  return out;
}

// The presets, or the default preset and every knob's values.
std::vector<Config> plan_configs(const std::vector<std::string>& knobs) {
  using render::Quality;
  std::vector<Config> out;
  if (knobs.empty()) {
    for (Quality q : {Quality::Draft, Quality::Default, Quality::High}) out.push_back({.label = render::quality_name(q), .quality = q});
    return out;
  }
  out.push_back({.label = "default"});
  for (const std::string& k : knobs)
    for (Config& c : knob_configs(k)) out.push_back(std::move(c));
  if (out.size() > kMaxTradeoffConfigs)
    throw UsageError{"tradeoff measures at most " + std::to_string(kMaxTradeoffConfigs) + " configs, the --knob values ask for " +
                     std::to_string(out.size())};
  return out;
}

// A file name for a config's image: the label with anything but
// [A-Za-z0-9._=-] as '_'.
std::string slug(const std::string& label) {
  std::string s = label;
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && !std::strchr("._=-", ch)) ch = '_';
  return s;
}

using Bench = TradeoffBench;

// The preset (or the default with the knob), the scene's blocks in the
// precedence of knobs.h, and the camera framed once (frame.h); its world
// settings checked.
render::FrameRequest request_for(const Bench& b, const Config& c) {
  render::KnobChoice choice{.quality = c.quality, .sets = {}};
  if (c.knob) choice.sets.push_back({c.knob, c.value});
  render::FrameRequest r{.width = b.w, .height = b.h, .time = b.in.time, .params = b.in.params, .knobs = choice,
                         .framing = b.framing};
  std::string bad = render::check_settings(render::framed_settings(*b.c.scene, r, b.framing, b.in));
  if (!bad.empty()) throw UsageError{c.label + ": " + bad};
  return r;
}

// One config measured: its plan and renderer (kept for the timing rounds;
// neither moves once made), its last shaded image, its ray readout, the
// time of each timed draw, the CPU's field evaluations (0 on GL) and the
// warnings sdfc render would print for it.
struct Drawn {
  render::FramePlan plan;
  render::CpuCounters counters;
  std::unique_ptr<render::Renderer> renderer;
  Image shaded;
  render::RayReadout rays;
  std::vector<double> ms;
  uint64_t field_evals = 0;
  std::vector<std::string> steps_said, warnings;
};

// The renderer of a plan: GL after its shader is checked; nullptr after
// the failure is said (rc).
std::unique_ptr<render::Renderer> renderer_for(const Bench& b, const render::FramePlan& plan, bool cpu,
                                               render::CpuCounters& counters, int& rc) {
  render::RendererOptions o{.scene_name = b.name, .shader_budget = b.a.shader_budget, .cancel = &render_cancel(),
                            .say = say_line, .counters = &counters};
  if (cpu) return std::make_unique<render::CpuRenderer>(plan, o);
  auto gl = std::make_unique<render::GlRenderer>(plan, o);
  if (!gl->prepare(plan.first)) return rc = say_failure(b.c, plan, gl->failure()), nullptr;
  gl->attach(*b.ctx);
  return gl;
}

int interrupted(int sig) {
  std::fprintf(stderr, "\nsdfc: interrupted by signal %d: no output written\n", sig);
  return 128 + sig;
}

// One timed draw of the shaded image. rc: kOk, or the status after a
// message (a failed draw, a signal).
int time_draw(const Bench& b, Drawn& d) {
  auto t0 = std::chrono::steady_clock::now();
  std::optional<Image> img = d.renderer->draw(d.plan.first, b.in);
  d.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  if (int sig = cancel_signal()) return interrupted(sig);
  if (!img) return say_failure(b.c, d.plan, d.renderer->failure());
  d.shaded = std::move(*img);
  return kOk;
}

// Plans and draws a config: its stats and ray views, then its shaded image,
// a warm-up draw (GL compiles at its first) or, with timed, the draw timed
// (the reference, drawn once). rc as time_draw's.
int prepare(const Bench& b, const render::FrameRequest& request, bool cpu, bool timed, Drawn& out) {
  out.plan = render::plan_frame(*b.c.scene, request);  // as sdfc render draws it
  const render::RenderSettings& s = out.plan.first;
  int rc = kOk;
  out.renderer = renderer_for(b, out.plan, cpu, out.counters, rc);
  if (!out.renderer) return rc;
  auto stats = out.renderer->draw_view(s, render::View::Stats, b.in);
  auto depth = stats ? out.renderer->draw_view(s, render::View::Ray, b.in) : std::nullopt;
  if (int sig = cancel_signal()) return interrupted(sig);
  if (!depth) return say_failure(b.c, out.plan, out.renderer->failure());
  if (int rc2 = time_draw(b, out)) return rc2;
  if (!timed) out.ms.clear();
  out.rays = render::rays_of_stats(*stats);
  std::vector<render::RayPixel> px = render::rays_of(depth->rgba, depth->width, depth->height, s.march.far);
  for (size_t i = 0; i < px.size() && i < out.rays.t.size(); ++i) out.rays.t[i] = px[i].t;
  out.field_evals = out.counters.field_evals;  // the shaded draw's
  out.steps_said = step_warnings(b.c, out.plan.steps);
  out.warnings = frame_warnings(out.plan, s, *stats, out.shaded, !cpu);
  return kOk;
}

struct Row {
  std::string label, file, diff, backend;
  int runs = 0, aa = 1;
  double ms = 0, ms_min = 0, ms_max = 0;  // median, fastest and slowest timed draw
  render::Metrics m{};
  double evals = 0;
  bool estimated = false, reference = false;
  bool front_time = false, front_evals = false;
};

// ---- Progress and warnings on stderr: one line per config; on a terminal
// what is being drawn is shown in place first.

const char* clear_line() { return escapes_on_stderr() ? "\r\033[K" : ""; }

void progress_start(size_t i, size_t n, const std::string& label) {
  if (escapes_on_stderr()) std::fprintf(stderr, "\rsdfc: [%zu/%zu] %s: drawing...\033[K", i, n, terminal_text(label).c_str());
}

void progress(size_t i, size_t n, const Row& r) {
  std::fprintf(stderr, "%ssdfc: [%zu/%zu] %s: %.2f dB, SSIM %.4f, %.2f%% hit/miss differ, %.2f%% wrong surface%s\n",
               clear_line(), i, n, terminal_text(r.label).c_str(), r.m.psnr, r.m.ssim, 100 * r.m.mismatch,
               100 * r.m.wrong_surface, r.m.overshoot > 0 ? ", overshoots" : "");
}

// The warnings of a config as sdfc render prints them: the step report once
// per run (said holds what was printed), the report's warnings per config;
// kept in `all` for tradeoff.md.
void carry_warnings(const std::string& label, const Drawn& d, std::set<std::string>& said, std::vector<std::string>& all) {
  for (const std::string& line : d.steps_said)
    if (said.insert(line).second) all.push_back(line);
  for (const std::string& w : d.warnings) all.push_back(label + ": " + w);
}

// The fronts (tradeoff_cmd.h): per aa, without the configs that overshoot.
void mark_fronts(std::vector<Row>& rows) {
  auto eligible = [](const Row& r) { return !r.reference && r.m.overshoot == 0; };
  for (size_t i = 0; i < rows.size(); ++i) {
    Row& x = rows[i];
    if (!eligible(x)) continue;
    x.front_time = x.front_evals = true;
    for (size_t j = 0; j < rows.size(); ++j) {
      const Row& y = rows[j];
      bool as_accurate = y.m.psnr > x.m.psnr || (y.m.psnr == x.m.psnr && j < i);
      if (j == i || !eligible(y) || y.aa != x.aa || !as_accurate) continue;
      x.front_time = x.front_time && x.ms_max < y.ms_min;
      x.front_evals = x.front_evals && x.evals < y.evals;
    }
  }
}

// ---- The outputs.

std::string front_cell(const Row& r, bool on) { return r.reference ? "" : r.m.overshoot > 0 ? "overshoots" : on ? "yes" : "no"; }

std::string csv_of(const std::vector<Row>& rows) {
  std::string out =
      "config,backend,runs,aa,time_ms,time_min_ms,time_max_ms,pareto,pareto_evals,psnr_db,ssim,psnr_ref_aa_db,mismatch,"
      "wrong_surface,depth_err_mean,depth_err_max,overshoot,out_of_steps,steps_mean,steps_p99,evals_per_pixel,evals_kind\n";
  for (const Row& r : rows)
    out += csv_field(r.label) + "," + csv_field(r.backend) + "," + std::to_string(r.runs) + "," + std::to_string(r.aa) + "," +
           fmt("%.3f", r.ms) + "," + fmt("%.3f", r.ms_min) + "," + fmt("%.3f", r.ms_max) + "," + front_cell(r, r.front_time) +
           "," + front_cell(r, r.front_evals) + "," + fmt("%.3f", r.m.psnr) + "," + fmt("%.6f", r.m.ssim) + "," +
           fmt("%.3f", r.m.psnr_ref_aa) + "," + fmt("%.6f", r.m.mismatch) + "," + fmt("%.6f", r.m.wrong_surface) + "," +
           fmt("%.6g", r.m.depth_mean) + "," + fmt("%.6g", r.m.depth_max) + "," + fmt("%.6f", r.m.overshoot) + "," +
           fmt("%.6f", r.m.out_of_steps) + "," + fmt("%.2f", r.m.steps_mean) + "," + fmt("%.0f", r.m.steps_p99) + "," +
           fmt("%.1f", r.evals) + "," + (r.estimated ? "estimated" : "counted") + "\n";
  return out;
}

std::string markdown_row(const Row& r) {
  return "| " + markdown_text(r.label) + (r.reference ? " (" + r.backend + ")" : "") + " | " + std::to_string(r.aa) + " | " +
         fmt("%.1f", r.ms) + " | " + fmt("%.1f", r.ms_min) + ".." + fmt("%.1f", r.ms_max) + " | " + fmt("%.2f", r.m.psnr) +
         " | " + fmt("%.4f", r.m.ssim) + " | " + fmt("%.2f", r.m.psnr_ref_aa) + " | " + fmt("%.3f%%", 100 * r.m.mismatch) +
         " | " + fmt("%.3f%%", 100 * r.m.wrong_surface) + " | " + fmt("%.2e", r.m.depth_mean) + " | " +
         fmt("%.2e", r.m.depth_max) + " | " + fmt("%.3f%%", 100 * r.m.overshoot) + " | " + fmt("%.1f", r.m.steps_mean) +
         " | " + fmt("%.0f", r.m.steps_p99) + " | " + fmt("%.1f", r.evals) + (r.estimated ? " (est.)" : "") + " | " +
         front_cell(r, r.front_time) + " | " + front_cell(r, r.front_evals) + " |\n";
}

std::string markdown_of(const Bench& b, const std::vector<Row>& rows, const Convergence& conv,
                        const std::vector<std::string>& warnings) {
  std::string out = "# sdfc tradeoff: " + markdown_text(b.name) + "\n\n";
  out += markdown_code("sdfc tradeoff " + b.a.scene + " --size " + std::to_string(b.w) + "x" + std::to_string(b.h) +
                       " --backend " + (b.cpu ? "cpu" : "gl") + " --runs " + std::to_string(b.a.runs)) +
         ". Errors are against the reference (the CPU renderer in double on the raw field, plain sphere tracing by "
         "the scene's derived global Lipschitz bound, hit 1e-5, drawn once per aa the configs use). Time: the median, "
         "fastest and slowest wall-clock time of " + std::to_string(b.a.runs) +
         " draws, timed round-robin over the configs after a warm-up draw each (image read back included; the "
         "reference's is one draw on the CPU).\n\n";
  out += (conv.converged ? "" : "**") + conv.line + (conv.converged ? "" : "**: its errors are a floor, not a measure") + "\n\n";
  if (!warnings.empty()) {
    out += "Warnings (as sdfc render prints them):\n\n";
    for (const std::string& w : warnings) out += "- " + markdown_text(w) + "\n";
    out += "\n";
  }
  out += "| config | aa | time (ms) | min..max (ms) | PSNR (dB) | SSIM | PSNR vs ref aa (dB) | hit/miss differ | wrong surface | "
         "depth error mean | depth error max | overshoot | steps mean | steps p99 | evals/pixel | front (time) | front (evals) |\n"
         "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|:-:|:-:|\n";
  for (const Row& r : rows) out += markdown_row(r);
  out += "\nPSNR (the error): of the shaded RGB images, peak 255, 99 dB when identical, against the reference drawn at "
         "the config's own aa, so that it measures what the march, normal, AO, shadow and fbm knobs lose at equal "
         "sampling (against another aa the edges' aliasing dominates and hides them). SSIM: the structural similarity "
         "of the luma, 8x8 windows, against the same reference (1 when identical). PSNR vs ref aa: against the "
         "reference at its own aa (2), aliasing included: what aa buys. Hit/miss differ: the share of pixels that "
         "hit where the reference misses or the other way. Wrong surface: the share of pixels both hit whose "
         "|t - t_ref| / t_ref exceeds 5%: the ray stopped on another surface (tunnelled, or short of it). Depth error: "
         "|t - t_ref| / t_ref over the pixels both hit. Overshoot: the share of pixels whose march stepped through the "
         "surface. Steps: primary steps per ray (the first sample's). Evals/pixel: field evaluations per pixel, "
         "counted by the CPU renderer; (est.) on GL: primary steps plus, per hit, the bound of the normal, AO and "
         "shadow loop, times the samples per pixel. Fronts, one per aa (one reference each): on time, no config at "
         "least as accurate is within the spread of its time (its slowest draw is faster than their fastest); on "
         "evals, none at least as accurate takes as few; a config that overshoots is on neither.\n\n"
         "![PSNR against time and evaluations](pareto.png)\n\n![the images and their differences](contact.png)\n";
  return out;
}

// The front of one measure (ms or evals) as gnuplot data: per aa a block of
// points by the measure, blocks apart by a blank line (gnuplot breaks its
// lines there).
std::string front_data(const std::vector<Row>& rows, bool time) {
  std::map<int, std::vector<const Row*>> by_aa;
  for (const Row& r : rows)
    if (time ? r.front_time : r.front_evals) by_aa[r.aa].push_back(&r);
  std::string out;
  for (auto& [aa, on] : by_aa) {
    std::sort(on.begin(), on.end(), [&](const Row* x, const Row* y) { return time ? x->ms < y->ms : x->evals < y->evals; });
    for (const Row* r : on) out += fmt("%.3f", time ? r->ms : r->evals) + " " + fmt("%.3f", r->m.psnr) + "\n";
    out += "\n";
  }
  return out;
}

std::string pareto_script(const Bench& b, const std::vector<Row>& rows) {
  std::string data;
  for (const Row& r : rows) {
    if (r.reference) continue;
    data += gnuplot_datum(r.label + " (aa " + std::to_string(r.aa) + ")" + (r.m.overshoot > 0 ? ", overshoots" : "")) + " " +
            fmt("%.3f", r.ms) + " " + fmt("%.3f", r.ms_min) + " " + fmt("%.3f", r.ms_max) + " " + fmt("%.3f", r.m.psnr) +
            " " + fmt("%.3f", r.evals) + "\n";
  }
  std::string title = b.name + ", " + std::to_string(b.w) + "x" + std::to_string(b.h) + ", " + (b.cpu ? "CPU" : "GL") + " renderer";
  auto plot = [](const char* front, const char* points, const char* x) {
    return std::string("plot ") + front + " using 1:2 with linespoints lw 2 pt 6 ps 2.4 lc rgb '#d62728' title 'Pareto front (per aa)', \\\n" +
           "     $data using " + points + " pt 7 ps 1.4 lc rgb '#1f77b4' title 'configs', \\\n" +
           "     $data using " + x + ":1 with labels offset char 0.8,0.8 left notitle\n";
  };
  return "# sdfc tradeoff: PSNR against frame time and against evaluations per pixel. Redraw with: gnuplot pareto.gp > "
         "pareto.png\nset terminal pngcairo noenhanced size 1500,600 font 'sans,10'\n$data << EOD\n" + data +
         "EOD\n$front << EOD\n" + front_data(rows, true) + "EOD\n$evals << EOD\n" + front_data(rows, false) +
         "EOD\nset multiplot layout 1,2 title " + gnuplot_string(title) +
         "\nset ylabel 'PSNR against the reference at the same aa (dB, higher is closer)'\n"
         "set grid\nset key bottom right\nset offsets graph 0.08, graph 0.2, graph 0.1, graph 0.1\n"
         "set title 'error against time (bars: fastest to slowest draw)'\nset xlabel 'median frame time (ms, wall clock)'\n" +
         plot("$front", "2:5:3:4 with xerrorbars", "2:5") +
         "set title 'error against field evaluations'\nset xlabel 'field evaluations per pixel'\n" + plot("$evals", "6:5 with points", "6:5") +
         "unset multiplot\n";
}

// Tiles of the images' size (at least 240 pixels wide), each image beside
// its difference against its reference, titled with its config, PSNR and
// time: two pairs to a line.
std::string contact_script(const Bench& b, const std::vector<Row>& rows) {
  std::vector<std::pair<std::string, std::string>> tiles;  // file, title
  for (const Row& r : rows) {
    tiles.push_back({r.file, r.label + (r.reference ? " (CPU, double, aa " : " (aa ") + std::to_string(r.aa) + ")" +
                                 "\n" + fmt("%.2f dB, ", r.m.psnr) + fmt("%.1f ms", r.ms)});
    tiles.push_back({r.diff, r.reference ? "against 2x stricter (aa 1), x4" : "difference x4" + fmt(", SSIM %.4f", r.m.ssim)});
  }
  size_t n = tiles.size(), cols = std::min<size_t>(n, 4), lines = (n + cols - 1) / cols;
  int tw = std::max(240, b.w), th = tw * b.h / b.w + 52, W = int(cols) * tw, H = int(lines) * th;
  std::string s = "# sdfc tradeoff: the images and their differences, labelled. Redraw with: gnuplot contact.gp > contact.png\n"
                  "set terminal pngcairo noenhanced size " + std::to_string(W) + "," + std::to_string(H) +
                  " font 'sans,9'\nset multiplot\nunset key\nunset tics\nunset border\nset autoscale fix\n"
                  "set lmargin 0.5\nset rmargin 0.5\nset bmargin 0.2\nset tmargin 3.4\n";
  for (size_t i = 0; i < n; ++i) {
    double x = double(i % cols) / double(cols), y = 1.0 - double(i / cols + 1) / double(lines);
    const std::string& title = tiles[i].second;
    size_t nl = title.find('\n');
    std::string t = nl == std::string::npos ? gnuplot_string(title)
                                            : gnuplot_string(title.substr(0, nl)) + ".\"\\n\"." + gnuplot_string(title.substr(nl + 1));
    s += "set origin " + fmt("%.4f", x) + "," + fmt("%.4f", y) + "\nset size ratio -1 " + fmt("%.4f", 1.0 / double(cols)) +
         "," + fmt("%.4f", 1.0 / double(lines)) + "\nset title " + t + "\nplot " + gnuplot_string(tiles[i].first) +
         " binary filetype=png with rgbimage\n";
  }
  return s + "unset multiplot\n";
}

// Runs `gnuplot SCRIPT` in dir; its standard output (the PNG) in out.
bool run_gnuplot(const std::string& dir, const std::string& script, std::string& out, std::string& why) {
  int fds[2];
  if (::pipe(fds) != 0) return why = std::strerror(errno), false;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addchdir_np(&fa, dir.c_str());
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  std::string prog = "gnuplot";
  char* argv[] = {prog.data(), const_cast<char*>(script.c_str()), nullptr};
  pid_t pid = 0;
  int rc = posix_spawnp(&pid, "gnuplot", &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    why = rc == ENOENT ? "gnuplot is not installed (Debian: apt-get install gnuplot-nox)" : std::strerror(rc);
    return false;
  }
  char buf[65536];
  for (ssize_t k; (k = ::read(fds[0], buf, sizeof buf)) != 0;)
    if (k > 0) out.append(buf, static_cast<size_t>(k));
    else if (errno != EINTR) break;
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !out.empty()) return true;
  why = "gnuplot failed on " + script + " (exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
  return false;
}

bool write_png_file(const std::string& path, const Image& img) {
  auto out = open_or_say(path);
  if (!out) return false;
  std::string why;
  bool ok = render::write_png(img, [&](std::string_view bytes) { return out->write(bytes); }, why) && out->commit();
  if (!ok) std::fprintf(stderr, "sdfc: error: cannot write %s: %s\n", shown(path).c_str(), (why.empty() ? out->why() : why).c_str());
  return ok;
}

// The plots, each script kept beside its PNG. Without gnuplot the scripts
// are kept and the set goes in place without plots (an old run's plots are
// removed, never left beside new tables). False when a file could not be
// written: then nothing goes in place.
bool write_plots(StagedFolder& dir, const Bench& b, const std::vector<Row>& rows, bool& plotted) {
  plotted = false;
  for (auto [name, script] : {std::pair{"pareto", pareto_script(b, rows)}, std::pair{"contact", contact_script(b, rows)}}) {
    std::string gp = std::string(name) + ".gp", png, why;
    if (!write_output(dir.path() + "/" + gp, script)) return false;
    if (!run_gnuplot(dir.path(), gp, png, why)) {
      std::fprintf(stderr, "sdfc: error: cannot draw %s.png: %s; the tables, images and scripts are written\n", name, why.c_str());
      for (const char* old : {"pareto.png", "contact.png"}) dir.remove_on_commit(old);
      return true;
    }
    if (!write_output(dir.path() + "/" + name + ".png", png)) return false;
  }
  return plotted = true;
}

// The output folder (default ./tradeoff-SCENE), its parents made when
// missing; its files are staged beside it and put in place together.
std::unique_ptr<StagedFolder> output_dir(const TradeoffArgs& a) {
  std::string dir = a.out;
  if (dir.empty()) {
    std::string stem = std::filesystem::path(a.scene == "-" ? "stdin" : a.scene).stem().string();
    dir = "tradeoff-" + stem;
  }
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) throw OutputError{shown(dir) + " is not a folder"};
  std::filesystem::path parent = std::filesystem::path(dir).lexically_normal().parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) throw OutputError{"cannot make the folder " + shown(parent.string()) + ": " + ec.message()};
  std::string why;
  auto staged = open_staged_folder(dir, why);
  if (!staged) throw OutputError{"cannot write in " + shown(dir) + ": " + why};
  return staged;
}

// ref: the reference at the config's aa; ref_full: at the reference's own.
Row row_of(const Config& c, const Drawn& d, const Drawn& ref, const Drawn& ref_full, const Bench& b, bool cpu) {
  const render::RenderSettings& s = d.plan.first;
  Row r{.label = c.label, .file = slug(c.label) + ".png", .diff = "diff_" + slug(c.label) + ".png",
        .backend = cpu ? "cpu" : "gl", .aa = s.aa};
  r.m = render::compare(d.shaded, d.rays, ref.shaded, ref.rays, ref_full.shaded);
  r.evals = evals_per_pixel(d.rays, d.field_evals, s, *b.c.scene, cpu);
  r.estimated = !cpu;
  return r;
}

void set_times(Row& r, const Drawn& d) {
  r.runs = int(d.ms.size());
  r.ms = median(d.ms);
  r.ms_min = d.ms.empty() ? 0 : *std::min_element(d.ms.begin(), d.ms.end());
  r.ms_max = d.ms.empty() ? 0 : *std::max_element(d.ms.begin(), d.ms.end());
}

// The request of the reference at aa.
render::FrameRequest at_aa(render::FrameRequest r, const render::RenderSettings& s, int aa) {
  r.settings = s;
  r.settings->aa = aa;
  return r;
}

// Everything drawn on the way, for the outputs.
struct Measured {
  std::map<int, std::unique_ptr<Drawn>> refs;  // the reference at each aa
  std::unique_ptr<Drawn> stricter;            // at aa 1
  std::vector<std::unique_ptr<Drawn>> drawn;  // the configs'
  std::vector<Row> rows;
  Convergence conv;
  std::vector<std::string> warnings;
  std::string fallback;
};

// The reference at its aa, at 1 and at every config's; the stricter one at
// 1; the convergence line. rc as prepare's.
int draw_references(const Bench& b, const render::FrameRequest& base, const ReferenceSettings& ref, const std::set<int>& aas,
                    Measured& out, std::set<std::string>& said) {
  for (int aa : aas) {
    auto d = std::make_unique<Drawn>();
    if (int rc = prepare(b, at_aa(base, ref.settings, aa), true, true, *d)) return rc;
    carry_warnings("reference (aa " + std::to_string(aa) + ")", *d, said, out.warnings);
    out.refs[aa] = std::move(d);
  }
  out.stricter = std::make_unique<Drawn>();
  if (int rc = prepare(b, at_aa(base, stricter_reference(ref.settings), 1), true, true, *out.stricter)) return rc;
  const Drawn &one = *out.refs.at(1), &strict = *out.stricter;
  out.conv = check_convergence(render::compare(one.shaded, one.rays, strict.shaded, strict.rays, strict.shaded), ref.bound);
  std::fprintf(stderr, "%ssdfc: %s%s\n", clear_line(), out.conv.converged ? "" : "warning: ", terminal_text(out.conv.line).c_str());
  return kOk;
}

// Every config prepared, then timed round-robin (--runs rounds), so that
// a slow spell of the machine falls on every config alike.
int draw_configs(const Bench& b, const std::vector<Config>& configs, const std::vector<render::FrameRequest>& requests,
                 Measured& out) {
  for (size_t i = 0; i < configs.size(); ++i) {
    progress_start(i + 1, configs.size(), configs[i].label);
    out.drawn.push_back(std::make_unique<Drawn>());
    if (int rc = prepare(b, requests[i], b.cpu, false, *out.drawn[i])) return rc;
  }
  for (int run = 0; run < b.a.runs; ++run)
    for (size_t i = 0; i < configs.size(); ++i) {
      if (escapes_on_stderr()) std::fprintf(stderr, "\rsdfc: timing: round %d/%d, %s\033[K", run + 1, b.a.runs, terminal_text(configs[i].label).c_str());
      if (int rc = time_draw(b, *out.drawn[i])) return rc;
    }
  return kOk;
}

// The rows: the reference's, then each config's against the reference at
// its aa; the fronts; every warning said.
void make_rows(const Bench& b, const std::vector<Config>& configs, int ref_aa, Measured& out, std::set<std::string>& said) {
  const Drawn& full = *out.refs.at(ref_aa);
  out.rows.push_back(row_of({.label = "reference"}, full, full, full, b, true));
  out.rows[0].reference = true;
  out.rows[0].diff = "reference_diff.png";
  set_times(out.rows[0], full);
  progress(0, configs.size(), out.rows[0]);
  for (size_t i = 0; i < configs.size(); ++i) {
    const Drawn& d = *out.drawn[i];
    out.rows.push_back(row_of(configs[i], d, *out.refs.at(d.plan.first.aa), full, b, b.cpu));
    set_times(out.rows.back(), d);
    progress(i + 1, configs.size(), out.rows.back());
    carry_warnings(configs[i].label, d, said, out.warnings);
  }
  for (const std::string& w : out.warnings) std::fprintf(stderr, "sdfc: warning: %s\n", terminal_text(w).c_str());
  mark_fronts(out.rows);
}

bool write_images(const std::string& dir, const Measured& m, int ref_aa) {
  const Drawn& full = *m.refs.at(ref_aa);
  bool ok = write_png_file(dir + "/" + m.rows[0].file, full.shaded);
  for (const auto& [aa, d] : m.refs)
    if (aa != ref_aa) ok = write_png_file(dir + "/reference_aa" + std::to_string(aa) + ".png", d->shaded) && ok;
  ok = write_png_file(dir + "/" + m.rows[0].diff, render::difference_image(m.refs.at(1)->shaded, m.stricter->shaded)) && ok;
  for (size_t i = 0; i < m.drawn.size(); ++i) {
    const Drawn& d = *m.drawn[i];
    ok = write_png_file(dir + "/" + m.rows[i + 1].file, d.shaded) && ok;
    ok = write_png_file(dir + "/" + m.rows[i + 1].diff, render::difference_image(d.shaded, m.refs.at(d.plan.first.aa)->shaded)) && ok;
  }
  return ok;
}

int measure(const Bench& b, const std::vector<Config>& configs) {
  std::vector<render::FrameRequest> requests;
  for (const Config& c : configs) requests.push_back(request_for(b, c));  // every config checked before any work
  render::FrameRequest base = request_for(b, {.label = "reference"});
  ReferenceSettings ref = reference_settings(*b.c.scene, base);
  if (!ref.fallback.empty()) std::fprintf(stderr, "sdfc: warning: %s\n", ref.fallback.c_str());
  std::set<int> aas{1, ref.settings.aa};
  for (const render::FrameRequest& r : requests) aas.insert(render::framed_settings(*b.c.scene, r, b.framing, b.in).aa);
  std::unique_ptr<StagedFolder> staged = output_dir(b.a);
  const std::string& dir = staged->path();
  Measured m;
  m.fallback = ref.fallback;
  std::set<std::string> said;
  progress_start(0, configs.size(), "reference");
  if (int rc = draw_references(b, base, ref, aas, m, said)) return rc;
  if (int rc = draw_configs(b, configs, requests, m)) return rc;
  make_rows(b, configs, ref.settings.aa, m, said);
  bool ok = write_images(dir, m, ref.settings.aa);
  ok = write_output(dir + "/tradeoff.csv", csv_of(m.rows)) && ok;
  if (!m.fallback.empty()) m.warnings.insert(m.warnings.begin(), m.fallback);
  ok = write_output(dir + "/tradeoff.md", markdown_of(b, m.rows, m.conv, m.warnings)) && ok;
  if (!ok) return kInputError;
  bool plotted = false;
  if (!write_plots(*staged, b, m.rows, plotted)) return kInputError;
  if (int sig = cancel_signal()) return std::fprintf(stderr, "sdfc: interrupted by signal %d: no output written\n", sig), 128 + sig;
  if (!staged->commit()) {
    std::fprintf(stderr, "sdfc: error: cannot put the outputs in place: %s\n", staged->why().c_str());
    return kInputError;
  }
  return plotted ? kOk : kInputError;
}

}  // namespace

ReferenceSettings reference_settings(const Scene& scene, const render::FrameRequest& request) {
  render::FrameRequest r = request;
  r.settings = std::nullopt, r.aa = std::nullopt, r.view = std::nullopt, r.precision = std::nullopt;
  // the derived bounds (lipschitz 0 beats the scene's own) give the bound over the reach
  r.knobs = {.quality = render::Quality::Reference, .sets = {{render::find_knob("lipschitz"), 0.0}}};
  render::FramePlan probe = render::plan_frame(scene, r);
  ReferenceSettings out{.settings = render::requested_settings(scene, probe.request, probe.inputs(r.time))};
  double whole = probe.steps.whole;
  if (!(whole <= kMaxReferenceBound)) {
    out.fallback = "the derived global bound of the distance over the render's reach is " +
                   (std::isnan(whole) ? std::string("not a number") : std::isinf(whole) ? "infinite" : fmt("%.4g", whole)) +
                   " (" + exactness_name(probe.steps.cls) + "; a ruler steps by at most " + fmt("%.0f", kMaxReferenceBound) +
                   "): the reference steps by the scene's own render.lipschitz where it sets one, else by the "
                   "derived per-part bounds (step_bounds.h), the machinery it measures; its convergence line says "
                   "whether it can be trusted";
    r.knobs.sets.clear();
    out.bound = render::requested_settings(scene, r, probe.inputs(r.time)).march.lipschitz;  // 0 when not set
  } else {
    out.bound = std::max(1.0, whole);
  }
  render::March& m = out.settings.march;
  m.lipschitz = out.bound;
  m.relax = 1;
  m.method = render::MarchMethod::Relaxed;
  m.step_scale = 1;
  m.min_step = 0;
  m.hit_eps = kReferenceHit;
  m.max_steps = int(std::min(double(kMaxReferenceSteps), kReferenceSteps * std::ceil(std::max(1.0, out.bound))));
  out.settings.precision = render::Precision::Double;
  return out;
}

render::RenderSettings stricter_reference(const render::RenderSettings& reference) {
  render::RenderSettings s = reference;
  s.march.hit_eps /= 2;
  s.march.max_steps *= 2;
  s.march.step_scale /= 2;
  return s;
}

Convergence check_convergence(const render::Metrics& m, double bound) {
  Convergence c{.m = m, .converged = m.psnr >= kConvergedPsnr && m.overshoot == 0 && m.out_of_steps == 0};
  c.line = std::string("reference: ") + (c.converged ? "converged" : "NOT converged") + fmt(": %.2f dB", m.psnr) +
           fmt(", SSIM %.4f", m.ssim) +
           " against a 2x stricter one (half the hit threshold, twice the steps, half the step scale; one sample per "
           "pixel); its own overshoot " + fmt("%.3f%%", 100 * m.overshoot) +
           fmt(", out of steps %.3f%%", 100 * m.out_of_steps) + fmt(", wrong surface %.3f%%", 100 * m.wrong_surface) +
           fmt(", hit/miss differ %.3f%%", 100 * m.mismatch) + (bound >= 1 ? "; stepped by render.lipschitz = " + fmt("%.4g", bound) : "; stepped by the derived per-part bounds") +
           (c.converged ? "" : " (converged: at least " + fmt("%.0f", kConvergedPsnr) + " dB, no pixel overshooting or out of steps)");
  return c;
}

int cmd_tradeoff(const TradeoffArgs& a) {
  if (sweep_asked(a)) return cmd_tradeoff_sweep(a);
  auto [w, h] = parse_size(a.size);
  if (a.runs < 1 || a.runs > kMaxTradeoffRuns)
    throw UsageError{"--runs must be from 1 to " + std::to_string(kMaxTradeoffRuns) + ", got " + std::to_string(a.runs)};
  if (a.backend != "gl" && a.backend != "cpu") throw UsageError{"--backend must be gl or cpu, got '" + a.backend + "'"};
  check_time(a.time);
  std::vector<Config> configs = plan_configs(a.knobs);
  auto c = load(a.scene);
  if (!c) return kInputError;
  Bench b = tradeoff_bench(a, *c, w, h);
  std::unique_ptr<gl::Context> ctx;
  if (!b.cpu && !(ctx = open_gl(gl::Backend::Auto, false))) return kNoGl;
  b.ctx = ctx.get();
  return measure(b, configs);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double evals_per_pixel(const render::RayReadout& rays, uint64_t counted, const render::RenderSettings& s,
                       const Scene& scene, bool cpu) {
  size_t pixels = rays.steps.size();
  if (pixels == 0) return 0;
  if (cpu) return double(counted) / double(pixels);
  render::LoopBounds lb = render::loop_bounds(s, &scene);
  double sum = 0;
  for (size_t i = 0; i < pixels; ++i) sum += rays.steps[i] + ((rays.cls[i] & render::kPixelHit) ? lb.secondary() : 0);
  return double(s.aa * s.aa) * sum / double(pixels);
}

TradeoffBench tradeoff_bench(const TradeoffArgs& a, const Compilation& c, int w, int h) {
  TradeoffBench b{.a = a, .c = c, .name = base_name(a.scene), .w = w, .h = h, .cpu = a.backend == "cpu",
                  .in = {.time = a.time, .params = param_values(*c.scene, a.sets)}};
  render::RenderSettings base;  // defaults and the scene's blocks: the camera
  render::apply_scene_blocks(*c.scene, b.in, base);
  check_camera(base.camera);
  if (!base.camera_given) b.framing = render::frame_scene(*c.scene, b.in, double(w) / h, base.camera);
  return b;
}

Command add_tradeoff_command(CLI::App& app) {
  auto a = std::make_shared<TradeoffArgs>();
  TradeoffArgs& xa = *a;
  auto* trade = app.add_subcommand("tradeoff", "Measure speed against accuracy: the presets or knob values against the reference");
  trade->add_option("SCENE", xa.scene, "the .sdf file ('-' for standard input)")->required();
  trade->add_option("--knob", xa.knobs, "NAME=V1,V2,...: each value on the default preset instead of the presets (repeatable: one sweep each)");
  trade->add_option("--size", xa.size, "WIDTHxHEIGHT")->capture_default_str();
  trade->add_option("--backend", xa.backend, "gl or cpu: the renderer measured (the reference is always the CPU's, in double)")->capture_default_str();
  trade->add_option("-o,--output", xa.out, "the folder of the outputs (default: ./tradeoff-SCENE)");
  trade->add_option("--runs", xa.runs, "rounds of timed draws, round-robin over the configs after a warm-up draw each; the median and the spread (min..max) are reported")
      ->transform(count_flag())
      ->capture_default_str();
  trade->add_option("--time", xa.time, "the time t")->transform(number_flag())->capture_default_str();
  trade->add_option("--set", xa.sets, "set a param: NAME=VALUE (repeatable)");
  add_shader_budget(trade, xa.shader_budget);
  add_sweep_flags(trade, xa);
  add_import_flag(trade);
  return {trade, [a] { return cmd_tradeoff(*a); }};
}

}  // namespace sdf::driver
