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

// What stays the same over the configs.
struct Bench {
  const TradeoffArgs& a;
  const Compilation& c;
  std::string name;
  int w = 0, h = 0;
  bool cpu = false;
  FrameInputs in;
  std::optional<render::Framing> framing{};  // framed once for every config
  const gl::Context* ctx = nullptr;
};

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

// One config drawn: its last shaded image, its ray readout, the time of
// each timed draw, and the CPU's field evaluations (0 on GL).
struct Drawn {
  Image shaded;
  render::RayReadout rays;
  std::vector<double> ms;
  uint64_t field_evals = 0;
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

// rc: kOk, or the status after a message (a failed shader, a signal).
int draw_config(const Bench& b, const render::FrameRequest& request, bool cpu, int runs, Drawn& out) {
  render::FramePlan plan = render::plan_frame(*b.c.scene, request);  // as sdfc render draws it
  const render::RenderSettings& s = plan.first;
  render::CpuCounters counters;
  int rc = kOk;
  std::unique_ptr<render::Renderer> d = renderer_for(b, plan, cpu, counters, rc);
  if (!d) return rc;
  auto stats = d->draw_view(s, render::View::Stats, b.in);
  auto depth = stats ? d->draw_view(s, render::View::Ray, b.in) : std::nullopt;
  std::optional<Image> img = depth && !cpu ? d->draw(s, b.in) : depth;  // GL: the first draw compiles
  for (int i = 0; i < runs && img; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    img = d->draw(s, b.in);
    out.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  if (int sig = cancel_signal()) {
    std::fprintf(stderr, "\nsdfc: interrupted by signal %d: no output written\n", sig);
    return 128 + sig;
  }
  if (!img) return say_failure(b.c, plan, d->failure());
  out.shaded = std::move(*img);
  out.rays = render::rays_of_stats(*stats);
  std::vector<render::RayPixel> px = render::rays_of(depth->rgba, depth->width, depth->height, s.march.far);
  for (size_t i = 0; i < px.size() && i < out.rays.t.size(); ++i) out.rays.t[i] = px[i].t;
  out.field_evals = counters.field_evals;
  return kOk;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::string label, file, backend;
  int runs = 0, aa = 1;
  double ms = 0;
  render::Metrics m{};
  double evals = 0;
  bool estimated = false, pareto = false, reference = false;
};

// Field evaluations per pixel: counted on the CPU; on GL estimated from the
// stats readout as the shader's loops run them: per sample, the primary
// steps, and per hit the secondary loop's bound (normal taps, AO samples,
// shadow steps of every shadow-casting light: an upper bound, a shadow ray
// may stop early), times the samples per pixel (the first sample's ray
// stands for the others).
double evals_per_pixel(const Drawn& d, const render::RenderSettings& s, const Scene& scene, bool cpu) {
  size_t pixels = d.rays.steps.size();
  if (pixels == 0) return 0;
  if (cpu) return double(d.field_evals) / double(pixels);
  render::LoopBounds lb = render::loop_bounds(s, &scene);
  double sum = 0;
  for (size_t i = 0; i < pixels; ++i) sum += d.rays.steps[i] + ((d.rays.cls[i] & render::kPixelHit) ? lb.secondary() : 0);
  return double(s.aa * s.aa) * sum / double(pixels);
}

// ---- Progress on stderr: one line per config; on a terminal the config
// being drawn is shown in place first.

void progress_start(size_t i, size_t n, const std::string& label) {
  if (isatty(2)) std::fprintf(stderr, "\rsdfc: [%zu/%zu] %s: drawing...\033[K", i, n, terminal_text(label).c_str());
}

void progress(size_t i, size_t n, const Row& r) {
  std::fprintf(stderr, "%ssdfc: [%zu/%zu] %s: %.1f ms, %.2f dB, %.2f%% hit/miss differ\n", isatty(2) ? "\r\033[K" : "", i,
               n, terminal_text(r.label).c_str(), r.ms, r.m.psnr, 100 * r.m.mismatch);
}

// The Pareto front: the configs no faster config matches in PSNR (the
// error: against the reference at the config's aa).
void mark_pareto(std::vector<Row>& rows) {
  std::vector<Row*> by_time;
  for (Row& r : rows)
    if (!r.reference) by_time.push_back(&r);
  std::stable_sort(by_time.begin(), by_time.end(), [](const Row* a, const Row* b) { return a->ms < b->ms; });
  double best = -1;
  for (Row* r : by_time)
    if (r->m.psnr > best) best = r->m.psnr, r->pareto = true;
}

// ---- The outputs.

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string csv_of(const std::vector<Row>& rows) {
  std::string out =
      "config,backend,runs,aa,time_ms,pareto,psnr_db,psnr_ref_aa_db,mismatch,depth_err_mean,depth_err_max,overshoot,"
      "steps_mean,steps_p99,evals_per_pixel,evals_kind\n";
  for (const Row& r : rows)
    out += csv_field(r.label) + "," + csv_field(r.backend) + "," + std::to_string(r.runs) + "," + std::to_string(r.aa) + "," + fmt("%.3f", r.ms) +
           "," + (r.reference ? "" : r.pareto ? "yes" : "no") + "," + fmt("%.3f", r.m.psnr) + "," +
           fmt("%.3f", r.m.psnr_ref_aa) + "," + fmt("%.6f", r.m.mismatch) + "," + fmt("%.6g", r.m.depth_mean) + "," +
           fmt("%.6g", r.m.depth_max) + "," + fmt("%.6f", r.m.overshoot) + "," + fmt("%.2f", r.m.steps_mean) + "," +
           fmt("%.0f", r.m.steps_p99) + "," + fmt("%.1f", r.evals) + "," + (r.estimated ? "estimated" : "counted") + "\n";
  return out;
}

std::string markdown_of(const Bench& b, const std::vector<Row>& rows) {
  std::string out = "# sdfc tradeoff: " + markdown_text(b.name) + "\n\n";
  out += markdown_code("sdfc tradeoff " + b.a.scene + " --size " + std::to_string(b.w) + "x" + std::to_string(b.h) +
                       " --backend " + (b.cpu ? "cpu" : "gl") + " --runs " + std::to_string(b.a.runs)) +
         ". Errors are against the reference " +
         "(`--quality reference`: the CPU renderer in double, drawn once per aa the configs use). Time: the median " +
         "wall-clock time of " + std::to_string(b.a.runs) +
         " draws (image read back included; the reference's is one draw on the CPU).\n\n";
  out += "| config | aa | time (ms) | PSNR (dB) | PSNR vs ref aa (dB) | hit/miss differ | depth error mean | depth error max | "
         "overshoot | steps mean | steps p99 | evals/pixel | Pareto |\n|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|:-:|\n";
  for (const Row& r : rows)
    out += "| " + markdown_text(r.label) + (r.reference ? " (" + r.backend + ")" : "") + " | " + std::to_string(r.aa) + " | " +
           fmt("%.1f", r.ms) + " | " + fmt("%.2f", r.m.psnr) + " | " + fmt("%.2f", r.m.psnr_ref_aa) + " | " +
           fmt("%.3f%%", 100 * r.m.mismatch) + " | " + fmt("%.2e", r.m.depth_mean) + " | " + fmt("%.2e", r.m.depth_max) +
           " | " + fmt("%.3f%%", 100 * r.m.overshoot) + " | " + fmt("%.1f", r.m.steps_mean) + " | " +
           fmt("%.0f", r.m.steps_p99) + " | " + fmt("%.1f", r.evals) + (r.estimated ? " (est.)" : "") + " | " +
           (r.reference ? "" : r.pareto ? "yes" : "") + " |\n";
  out += "\nPSNR (the error): of the shaded RGB images, peak 255, 99 dB when identical, against the reference drawn at "
         "the config's own aa, so that it measures what the march, normal, AO, shadow and fbm knobs lose at equal "
         "sampling (against another aa the edges' aliasing dominates and hides them). PSNR vs ref aa: against the "
         "reference at its own aa (2), aliasing included: what aa buys. Hit/miss differ: the share of pixels that "
         "hit where the reference misses or the other way. Depth error: |t - t_ref| / t_ref over the pixels both hit. "
         "Overshoot: the share of pixels whose march stepped through the surface. Steps: primary steps per ray (the "
         "first sample's). Evals/pixel: field evaluations per pixel, counted by the CPU renderer; (est.) on GL: primary "
         "steps plus, per hit, the bound of the normal, AO and shadow loop, times the samples per pixel. Pareto: no "
         "faster config has a higher PSNR.\n\n![PSNR against time](pareto.png)\n\n![the images](contact.png)\n";
  return out;
}

std::string pareto_script(const Bench& b, const std::vector<Row>& rows) {
  std::string data, front;
  std::vector<const Row*> on;
  for (const Row& r : rows) {
    if (r.reference) continue;
    data += gnuplot_datum(r.label + " (aa " + std::to_string(r.aa) + ")") + " " + fmt("%.3f", r.ms) + " " + fmt("%.3f", r.m.psnr) + "\n";
    if (r.pareto) on.push_back(&r);
  }
  std::sort(on.begin(), on.end(), [](const Row* x, const Row* y) { return x->ms < y->ms; });
  for (const Row* r : on) front += fmt("%.3f", r->ms) + " " + fmt("%.3f", r->m.psnr) + "\n";
  return "# sdfc tradeoff: PSNR against frame time. Redraw with: gnuplot pareto.gp > pareto.png\n"
         "set terminal pngcairo noenhanced size 900,600 font 'sans,10'\n$data << EOD\n" + data + "EOD\n$front << EOD\n" + front +
         "EOD\nset title " + gnuplot_string(b.name + ", " + std::to_string(b.w) + "x" + std::to_string(b.h) + ", " +
                                    (b.cpu ? "CPU" : "GL") + " renderer: error against time") +
         "\nset xlabel 'median frame time (ms, wall clock)'\nset ylabel 'PSNR against the reference at the same aa (dB, higher is closer)'\n"
         "set grid\nset key bottom right\nset offsets graph 0.08, graph 0.2, graph 0.1, graph 0.1\n"
         "plot $front using 1:2 with lines lw 2 lc rgb '#d62728' title 'Pareto front', \\\n"
         "     $data using 2:3 with points pt 7 ps 1.4 lc rgb '#1f77b4' title 'configs', \\\n"
         "     $data using 2:3:1 with labels offset char 0.8,0.8 left notitle\n";
}

// Tiles of the images' size (at least 240 pixels wide), each titled with
// its config, PSNR and time: four to a line.
std::string contact_script(const Bench& b, const std::vector<Row>& rows) {
  size_t n = rows.size(), cols = std::min<size_t>(n, 4), lines = (n + cols - 1) / cols;
  int tw = std::max(240, b.w), th = tw * b.h / b.w + 52, W = int(cols) * tw, H = int(lines) * th;
  std::string s = "# sdfc tradeoff: the images, labelled. Redraw with: gnuplot contact.gp > contact.png\n"
                  "set terminal pngcairo noenhanced size " + std::to_string(W) + "," + std::to_string(H) +
                  " font 'sans,9'\nset multiplot\nunset key\nunset tics\nunset border\nset autoscale fix\n"
                  "set lmargin 0.5\nset rmargin 0.5\nset bmargin 0.2\nset tmargin 3.4\n";
  for (size_t i = 0; i < n; ++i) {
    const Row& r = rows[i];
    double x = double(i % cols) / double(cols), y = 1.0 - double(i / cols + 1) / double(lines);
    s += "set origin " + fmt("%.4f", x) + "," + fmt("%.4f", y) + "\nset size ratio -1 " + fmt("%.4f", 1.0 / double(cols)) +
         "," + fmt("%.4f", 1.0 / double(lines)) + "\nset title " + gnuplot_string(r.label + (r.reference ? " (CPU, double, aa " : " (aa ") + std::to_string(r.aa) + ")") +
         ".\"\\n\"." + gnuplot_string(fmt("%.2f dB, ", r.m.psnr) + fmt("%.1f ms", r.ms)) + "\nplot " + gnuplot_string(r.file) +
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
Row row_of(const Config& c, const Drawn& d, const Drawn& ref, const Drawn& ref_full, const render::RenderSettings& s,
           const Bench& b, bool cpu) {
  Row r{.label = c.label, .file = slug(c.label) + ".png", .backend = cpu ? "cpu" : "gl", .runs = int(d.ms.size()),
        .aa = s.aa, .ms = median(d.ms)};
  r.m = render::compare(d.shaded, d.rays, ref.shaded, ref.rays, ref_full.shaded);
  r.evals = evals_per_pixel(d, s, *b.c.scene, cpu);
  r.estimated = !cpu;
  return r;
}

int measure(const Bench& b, const std::vector<Config>& configs) {
  Config ref_config{.label = "reference", .quality = render::Quality::Reference};
  render::FrameRequest ref_request = request_for(b, ref_config);
  std::vector<render::FrameRequest> requests;
  for (const Config& c : configs) requests.push_back(request_for(b, c));  // every config checked before any work
  auto settings_of = [&](const render::FrameRequest& r) { return render::framed_settings(*b.c.scene, r, b.framing, b.in); };
  render::RenderSettings ref_settings = settings_of(ref_request);
  std::vector<render::RenderSettings> settings;
  for (const render::FrameRequest& r : requests) settings.push_back(settings_of(r));
  std::unique_ptr<StagedFolder> staged = output_dir(b.a);
  const std::string& dir = staged->path();
  Drawn ref;
  progress_start(0, configs.size(), ref_config.label);
  if (int rc = draw_config(b, ref_request, true, 1, ref)) return rc;
  std::map<int, Drawn> refs;
  for (const render::RenderSettings& s : settings) {
    if (s.aa == ref_settings.aa || refs.count(s.aa)) continue;
    render::FrameRequest r = ref_request;
    r.aa = s.aa;
    if (int rc = draw_config(b, r, true, 1, refs[s.aa])) return rc;
  }
  auto ref_at = [&](int aa) -> const Drawn& { return aa == ref_settings.aa ? ref : refs.at(aa); };
  std::vector<Row> rows{row_of(ref_config, ref, ref, ref, ref_settings, b, true)};
  rows[0].reference = true;
  progress(0, configs.size(), rows[0]);
  std::vector<Drawn> drawn(configs.size());
  for (size_t i = 0; i < configs.size(); ++i) {
    progress_start(i + 1, configs.size(), configs[i].label);
    if (int rc = draw_config(b, requests[i], b.cpu, b.a.runs, drawn[i])) return rc;
    rows.push_back(row_of(configs[i], drawn[i], ref_at(settings[i].aa), ref, settings[i], b, b.cpu));
    progress(i + 1, configs.size(), rows.back());
  }
  mark_pareto(rows);
  bool ok = write_png_file(dir + "/" + rows[0].file, ref.shaded);
  for (const auto& [aa, d] : refs) ok = write_png_file(dir + "/reference_aa" + std::to_string(aa) + ".png", d.shaded) && ok;
  for (size_t i = 0; i < configs.size(); ++i) ok = write_png_file(dir + "/" + rows[i + 1].file, drawn[i].shaded) && ok;
  ok = write_output(dir + "/tradeoff.csv", csv_of(rows)) && ok;
  ok = write_output(dir + "/tradeoff.md", markdown_of(b, rows)) && ok;
  if (!ok) return kInputError;
  bool plotted = false;
  if (!write_plots(*staged, b, rows, plotted)) return kInputError;
  if (int sig = cancel_signal()) return std::fprintf(stderr, "sdfc: interrupted by signal %d: no output written\n", sig), 128 + sig;
  if (!staged->commit()) {
    std::fprintf(stderr, "sdfc: error: cannot put the outputs in place: %s\n", staged->why().c_str());
    return kInputError;
  }
  return plotted ? kOk : kInputError;
}

}  // namespace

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
  Bench b{.a = a, .c = *c, .name = base_name(a.scene), .w = w, .h = h, .cpu = a.backend == "cpu",
          .in = {.time = a.time, .params = param_values(*c->scene, a.sets)}};
  render::RenderSettings base;  // defaults and the scene's blocks: the camera
  render::apply_scene_blocks(*c->scene, b.in, base);
  check_camera(base.camera);
  if (!base.camera_given) b.framing = render::frame_scene(*c->scene, b.in, double(w) / h, base.camera);
  std::unique_ptr<gl::Context> ctx;
  if (!b.cpu && !(ctx = open_gl(gl::Backend::Auto, false))) return kNoGl;
  b.ctx = ctx.get();
  return measure(b, configs);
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
  trade->add_option("--runs", xa.runs, "draws timed per config; the median is reported")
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
