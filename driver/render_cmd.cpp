// The render and probe commands (render_cmd.h).
#include "render_cmd.h"

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <charconv>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

#include "commands.h"
#include "crosscheck.h"
#include "error_view.h"
#include "cpu.h"
#include "frame.h"
#include "renderer.h"
#include "framing.h"
#include "gl_context.h"
#include "gl_draw.h"
#include "host_uniforms.h"
#include "instancing.h"
#include "interp.h"
#include "png_writer.h"
#include "detail.h"
#include "relative.h"
#include "step_bounds.h"
#include "scene_settings.h"
#include "shader.h"
#include "tape.h"

namespace sdf::driver {

gl::Backend parse_backend(const std::string& name) {
  if (name == "auto") return gl::Backend::Auto;
  if (name == "egl-device") return gl::Backend::EglDevice;
  if (name == "egl-surfaceless") return gl::Backend::EglSurfaceless;
  if (name == "osmesa") return gl::Backend::OsMesa;
  if (name == "cpu") throw UsageError{"--backend cpu is for render; probe computes with the GPU shader (sdfc eval is the CPU's)"};
  throw UsageError{"--backend must be auto, egl-device, egl-surfaceless or osmesa, got '" + name + "'"};
}

namespace {

struct BackendChoice {
  bool cpu = false;
  gl::Backend gl = gl::Backend::Auto;
};

BackendChoice parse_render_backend(const std::string& name) {
  if (name == "cpu") return {.cpu = true};
  if (name == "auto" || name == "egl-device" || name == "egl-surfaceless" || name == "osmesa") return {.gl = parse_backend(name)};
  throw UsageError{"--backend must be auto, egl-device, egl-surfaceless, osmesa or cpu, got '" + name + "'"};
}

}  // namespace

void report_driver_log(const Compilation& c, const Scene& scene, const GlslShader& shader, const std::string& log) {
  std::fprintf(stderr, "sdfc: internal compiler error: the GL driver rejected the generated shader:\n%s\n", log.c_str());
  std::optional<Span> span = span_of_driver_log(scene, shader, log);
  if (!span) return;
  std::string where = c.source->location(span->begin);
  std::fprintf(stderr, "%s: note: the failing GLSL line comes from this expression\n", where.c_str());
}

std::unique_ptr<gl::Context> open_gl(gl::Backend backend, bool verbose) {
  std::string why;
  auto ctx = gl::make_context(backend, why);
  if (!ctx) {
    std::fprintf(stderr, "sdfc: error: no GL context could be made (%s)\n", why.c_str());
    return nullptr;
  }
  if (verbose) std::fprintf(stderr, "sdfc: %s\n", ctx->describe().c_str());
  return ctx;
}

namespace {

// SIGINT, SIGTERM and SIGHUP. While a render draws its tiles, the first one
// asks it to stop after the tile (cmd_render then removes its temporary file
// and returns 128 + N); at any other time, or at a second signal, the handler
// removes the temporary files and exits 128 + N at once.
gl::Cancel g_cancel;

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP"; }

void say_async(const char* text) {
  ssize_t n = ::write(2, text, std::strlen(text));
  (void)n;
}

extern "C" void on_signal(int sig) {
  int none = 0;
  if (g_cancel.armed.load() && g_cancel.requested.compare_exchange_strong(none, sig)) return;
  remove_temp_files_now();
  say_async("sdfc: interrupted by ");
  say_async(signal_name(sig));
  say_async("\n");
  ::_exit(128 + sig);
}

// The file name of frame i: OUT with its one %d (as in %04d) filled in.
std::string frame_path(const std::string& pattern, int frame) {
  int n = std::snprintf(nullptr, 0, pattern.c_str(), frame);
  std::string out(static_cast<size_t>(n) + 1, '\0');
  std::snprintf(out.data(), out.size(), pattern.c_str(), frame);
  out.pop_back();
  return out;
}

// An animation's -o must hold exactly one integer conversion, %d or %0Nd,
// and no other '%' (so snprintf reads nothing else).
bool valid_frame_pattern(const std::string& p) {
  size_t at = p.find('%');
  if (at == std::string::npos) return false;
  size_t i = at + 1;
  while (i < p.size() && std::isdigit(static_cast<unsigned char>(p[i]))) ++i;
  return i < p.size() && p[i] == 'd' && i - at <= 4 && p.find('%', i) == std::string::npos;
}

}  // namespace

// --size WxH: two plain decimal numbers (plain_count), each side 1..16384
// and at most 64 Mpixels, checked before any allocation.
std::pair<int, int> parse_size(const std::string& s) {
  size_t x = s.find('x');
  std::optional<long> w = plain_count<long>(std::string_view(s).substr(0, x));
  std::optional<long> h = x == std::string::npos ? std::nullopt : plain_count<long>(std::string_view(s).substr(x + 1));
  if (!w || !h)
    throw UsageError{"--size expects WIDTHxHEIGHT, two whole numbers in plain decimal digits, as in 1280x720, got '" + s + "'"};
  if (std::string why = render::check_image_size(*w, *h); !why.empty())
    throw UsageError{"--size " + s + " is out of range: " + why};
  return {static_cast<int>(*w), static_cast<int>(*h)};
}

namespace {

// ---- The command line's render settings.

std::string vec_usage(const char* flag, const std::string& text, const std::string& why) {
  return std::string(flag) + " expects X,Y,Z: three finite numbers with one comma between them, got '" + text + "'" +
         (why.empty() ? "" : " (" + why + ")");
}

// One finite number, the whole of text, read by read_number (source.h) as a
// double: the camera is placed on the host in double. What is wrong, in
// *why when given.
bool parse_number(std::string_view text, double& v, std::string* why = nullptr) {
  NumberRead<double> r = read_number<double>(text);
  if (why) *why = number_fault_text<double>(text, r.fault);
  v = r.value;
  return r.fault == NumberFault::None;
}

// Strictly X,Y,Z: no spaces, no fourth number, no empty field.
render::Vec3 parse_vec3(const char* flag, const std::string& text) {
  render::Vec3 v{};
  size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    size_t end = i < 2 ? text.find(',', pos) : text.size();
    if (end == std::string::npos) throw UsageError{vec_usage(flag, text, "only " + std::to_string(i + 1) + " of three numbers")};
    std::string_view part(text.data() + pos, end - pos);
    if (i == 2 && part.find(',') != std::string_view::npos) throw UsageError{vec_usage(flag, text, "more than three numbers")};
    std::string why;
    if (!parse_number(part, v[static_cast<size_t>(i)], &why)) throw UsageError{vec_usage(flag, text, why)};
    pos = end + 1;
  }
  return v;
}

}  // namespace

render::CameraChoice parse_camera_flags(const CameraArgs& a) {
  render::CameraChoice f;
  if (!a.eye.empty()) f.eye = parse_vec3("--eye", a.eye);
  if (!a.target.empty()) f.target = parse_vec3("--target", a.target);
  if (!a.up.empty()) f.up = parse_vec3("--up", a.up);
  if (!a.fov.empty()) {
    double v = 0;
    if (!parse_number(a.fov, v) || !(v > 0 && v < 180))
      throw UsageError{"--fov expects the vertical field of view in degrees, a number between 0 and 180 (exclusive), got '" +
                       a.fov + "'"};
    f.fov = v;
  }
  return f;
}

namespace {

render::Vec3 minus(const render::Vec3& a, const render::Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double length(const render::Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

}  // namespace

// A camera the march can use: eye and target apart, up neither zero nor
// along the view direction.
void check_camera(const render::Camera& c) {
  using render::format_vec;
  render::Vec3 d = minus(c.target, c.eye);
  if (!(length(d) > 0)) throw UsageError{"the camera's eye and target are the same point " + format_vec(c.eye)};
  if (!(length(c.up) > 0)) throw UsageError{"the camera's up vector is zero"};
  render::Vec3 x = {d[1] * c.up[2] - d[2] * c.up[1], d[2] * c.up[0] - d[0] * c.up[2], d[0] * c.up[1] - d[1] * c.up[0]};
  if (length(x) <= 1e-9 * length(d) * length(c.up))
    throw UsageError{"the camera's up " + format_vec(c.up) + " is parallel to its view direction from " + format_vec(c.eye) +
                     " to " + format_vec(c.target) + ": give another --up"};
}

std::string view_help() {
  std::string help;
  for (const render::ViewInfo& v : render::kViews) help += std::string(help.empty() ? "" : ", ") + v.name + " (" + v.description + ")";
  return help + " or " + kErrorView + " (" + kErrorViewHelp + ")";
}

namespace {

// Not given: 0, the scene's render { aa } (else 1).
int parse_aa(std::optional<int> given) {
  if (!given) return 0;
  int aa = *given;
  if (aa < 1 || aa > 8) throw UsageError{"--aa must be from 1 to 8 (N x N samples per pixel), got " + std::to_string(aa)};
  return aa;
}

render::View parse_view_flag(const std::string& name) {
  render::View v;
  if (render::parse_view(name, v)) return v;
  throw UsageError{"--view must be one of " + render::view_names() + ", " + kErrorView + "; got '" + name + "'"};
}

struct Shard {
  int index = 0, count = 1;
};

// --shard I/N: two plain decimal numbers (plain_count), 0 <= I < N <= kMaxFrames.
Shard parse_shard(const std::string& text) {
  if (text.empty()) return {};
  std::string usage = "--shard expects I/N, this machine's index from 0 and the number of machines, as in 0/4; got '" + text + "'";
  size_t slash = text.find('/');
  if (slash == std::string::npos) throw UsageError{usage};
  auto number = [&](std::string_view part) {
    std::string why;
    std::optional<int> v = plain_count<int>(part, &why);
    if (!v) throw UsageError{usage + ": " + why};
    return *v;
  };
  Shard s{number(std::string_view(text).substr(0, slash)), number(std::string_view(text).substr(slash + 1))};
  if (s.count < 1 || s.count > kMaxFrames)
    throw UsageError{"--shard " + text + ": the number of machines N must be from 1 to " + std::to_string(kMaxFrames)};
  if (s.index >= s.count)
    throw UsageError{"--shard " + text + ": the index I must be from 0 to N - 1 = " + std::to_string(s.count - 1)};
  return s;
}

// The frames this run renders: f = I, I + N, ... below frames.
std::vector<int> shard_frames(int frames, Shard s) {
  std::vector<int> out;
  for (int f = s.index; f < frames; f += s.count) out.push_back(f);
  return out;
}

// ---- Outputs.

// The paths of the frames this run renders, checked before any work: none is
// the input, no two frames of the whole animation name the same file
// (-o 'd%04d/../x.png'), and each folder this run writes exists and is
// writable (access() also says EROFS to root).
std::vector<std::string> output_paths(const RenderArgs& a, const std::vector<int>& mine) {
  std::unordered_map<std::string, int> seen;
  for (int frame = 0; frame < a.frames && a.frames > 1; ++frame) {
    std::string path = frame_path(a.out, frame);
    if (path == "-") continue;
    std::filesystem::path p = std::filesystem::absolute(path).lexically_normal();
    auto [it, fresh] = seen.emplace(p.string(), frame);
    if (!fresh)
      throw UsageError{"frames " + std::to_string(it->second) + " and " + std::to_string(frame) + " would both write '" +
                       p.string() + "'"};
  }
  std::vector<std::string> paths;
  std::set<std::string> dirs;
  for (int frame : mine) {
    paths.push_back(a.frames > 1 ? frame_path(a.out, frame) : a.out);
    refuse_input_as_output(a.scene, paths.back());
    if (a.frames > 1 && paths.back() != "-")
      dirs.insert(std::filesystem::absolute(paths.back()).lexically_normal().parent_path().string());
  }
  for (const std::string& d : dirs)
    if (::access(d.c_str(), W_OK | X_OK) != 0)
      throw OutputError{"cannot write the frames in '" + d + "': " + std::strerror(errno)};
  return paths;
}

int interrupted(int sig, size_t frame, size_t frames, const std::string& path) {
  std::fprintf(stderr, "sdfc: interrupted by %s: stopped after %zu of %zu frames, before writing %s\n",
               signal_name(sig), frame, frames, shown(path).c_str());
  return 128 + sig;
}

bool write_png_to(Output& out, const std::string& path, const Image& img) {
  std::string why;
  bool ok = render::write_png(img, [&](std::string_view bytes) { return out.write(bytes); }, why) && out.commit();
  if (!ok) std::fprintf(stderr, "sdfc: error: cannot write %s: %s\n", shown(path).c_str(), (why.empty() ? out.why() : why).c_str());
  return ok;
}

size_t magenta_pixels(const Image& img) {
  size_t n = 0;  // the shader's mark for a NaN or an infinity
  const auto& nan = render::kNanColor;
  for (size_t i = 0; i + 3 < img.rgba.size(); i += 4)
    n += img.rgba[i] == nan[0] && img.rgba[i + 1] == nan[1] && img.rgba[i + 2] == nan[2];
  return n;
}

// ---- Progress of an animation on stderr.

class Progress {
 public:
  Progress(size_t total, bool enabled) : total_(total), enabled_(enabled && total > 1), tty_(escapes_on_stderr()) {}
  // Before any other line on stderr: a terminal's progress line is cleared.
  void interrupt() {
    if (shown_) std::fputs("\r\033[K", stderr);
    shown_ = false;
  }
  void frame_done(const std::string& path) {
    if (!enabled_) return;
    ++done_;
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double rate = s > 0 ? static_cast<double>(done_) / s : 0;
    double left = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0;
    char buf[256];
    if (tty_) {
      std::snprintf(buf, sizeof buf, "\rsdfc: %zu/%zu frames (%.0f%%), %.2f frames/s, about %.0f s left\033[K", done_, total_,
                    100.0 * static_cast<double>(done_) / static_cast<double>(total_), rate, left);
      shown_ = true;
    } else {
      std::snprintf(buf, sizeof buf, "sdfc: frame %zu of %zu written (%s), %.2f frames/s, about %.0f s left\n", done_, total_,
                    terminal_text(path).c_str(), rate, left);
    }
    std::fputs(buf, stderr);
    if (tty_ && done_ == total_) std::fputs("\n", stderr), shown_ = false;
  }

 private:
  size_t total_, done_ = 0;
  bool enabled_, tty_, shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// ---- The frame loop.

// What stays the same over the frames of one render: its plan (frame.h).
struct Job {
  const RenderArgs& a;
  const Compilation& c;
  render::FramePlan plan;
  Evaluator<double>* eye_field;  // the distance, for the camera-inside test
};

int failed(const Job& job, const render::FrameFailure& f) { return say_failure(job.c, job.plan, f); }

render::RendererOptions renderer_options(const Job& job) {
  return {.scene_name = base_name(job.a.scene), .shader_budget = job.a.shader_budget, .cancel = &g_cancel,
          .verbose = job.a.verbose, .say = say_line};
}

// The step bounds in the report: every part with --verbose, a part left
// without a bound always (it may overshoot).
void report_steps(const Job& job, const render::StepReport& steps) {
  bool unbounded = false;
  for (const render::StepPart& p : steps.parts) unbounded |= p.unbounded;
  if (!job.a.verbose && !unbounded) return;
  for (const std::string& line : render::step_report_lines(steps))
    std::fprintf(stderr, "sdfc: %s%s\n", job.a.verbose ? "" : "warning: ", located(job.c, line).c_str());
}

// What the report says after a frame; warnings without --verbose only on the
// first frame (and the first frame with non-finite pixels).
struct Said {
  bool first = true, non_finite = false;
};

void report_frame(const Job& job, render::Renderer& renderer, const render::RenderSettings& s, const FrameInputs& in,
                  const Image& img, Said& said, Progress& progress) {
  bool full = job.a.verbose || said.first;
  std::optional<render::RenderStats> stats;
  if (full) stats = s.view == render::View::Stats ? render::stats_of(img.rgba) : renderer.stats(s, in);
  job.eye_field->set_time(in.time);
  double at_eye = job.eye_field->eval_one(s.camera.eye[0], s.camera.eye[1], s.camera.eye[2]);
  size_t magenta = s.view == render::View::Shaded ? magenta_pixels(img) : 0;
  render::Report r = render::render_report({.camera = s.camera,
                                            .camera_given = s.camera_given,
                                            .framing = job.plan.framing ? &*job.plan.framing : nullptr,
                                            .field_at_eye = at_eye,
                                            .stats = stats ? &*stats : nullptr,
                                            .magenta = magenta,
                                            .pixels = img.rgba.size() / 4,
                                            .far = s.march.far});
  progress.interrupt();
  if (job.a.verbose)
    for (size_t i = said.first ? 0 : 1; i < r.info.size(); ++i) std::fprintf(stderr, "sdfc: %s\n", r.info[i].c_str());
  if (said.first) report_steps(job, job.plan.steps);
  if (stats)
    for (const std::string& w : render::out_of_steps_lines(job.plan.steps, *stats)) r.warnings.push_back(located(job.c, w));
  for (const std::string& w : r.warnings) {
    bool about_nan = w.find("non-finite") != std::string::npos;
    if (job.a.verbose || said.first || (about_nan && !said.non_finite)) std::fprintf(stderr, "sdfc: warning: %s\n", w.c_str());
    said.non_finite |= about_nan;
  }
  said.first = false;
}

int render_frame(const Job& job, render::Renderer& r, int frame, size_t nth, size_t count, const std::string& path,
                 Output& out, Said& said, Progress& progress) {
  double time = job.a.time + frame / job.a.fps;
  FrameInputs in = job.plan.inputs(time);
  render::RenderSettings s = job.plan.settings(in);
  auto t0 = std::chrono::steady_clock::now();
  auto img = r.draw(s, in);
  if (int sig = g_cancel.requested.load()) return interrupted(sig, nth, count, path);
  if (!img) return failed(job, r.failure());
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (job.a.verbose) {
    progress.interrupt();
    std::fprintf(stderr, "sdfc: %s: %dx%d at t = %g in %.1f ms, %zu non-finite (magenta) pixels\n", terminal_text(path).c_str(),
                 job.plan.request.width, job.plan.request.height, time, ms, magenta_pixels(*img));
  }
  report_frame(job, r, s, in, *img, said, progress);
  if (!write_png_to(out, path, *img)) return kInputError;
  progress.frame_done(path);
  return kOk;
}

// first is the first frame's output, opened before any GL work.
int run_frames(const Job& job, render::Renderer& r, const std::vector<int>& frames, const std::vector<std::string>& paths,
               std::unique_ptr<Output> first) {
  Said said;
  Progress progress(frames.size(), true);
  for (size_t i = 0; i < frames.size(); ++i) {
    auto out = i == 0 ? std::move(first) : open_or_say(paths[i]);
    if (!out) return kInputError;
    if (int rc = render_frame(job, r, frames[i], i, frames.size(), paths[i], *out, said, progress)) return rc;
  }
  return kOk;
}

}  // namespace

namespace {

// --set render.NAME=TEXT, TEXT read by read_number (source.h).
std::pair<const render::Knob*, double> parse_knob_set(const std::string& set, size_t eq) {
  std::string name = set.substr(7, eq - 7), text = set.substr(eq + 1);
  NumberRead<double> r = read_number<double>(text);
  const render::Knob* k = render::find_knob(name);
  render::RenderSettings scratch;
  std::string why;
  if (k && r.fault != NumberFault::None) why = number_fault_text<double>(text, r.fault);
  if (!why.empty() || !render::set_knob(scratch, name, r.value, why)) throw UsageError{"--set " + set + ": " + why};
  return {k, r.value};
}

}  // namespace

render::KnobChoice parse_knob_args(const std::string& quality, const std::vector<std::string>& sets,
                         std::vector<std::string>& param_sets) {
  refuse_repeated_sets(sets);
  render::KnobChoice out;
  if (!quality.empty()) {
    render::Quality q;
    if (!render::parse_quality(quality, q))
      throw UsageError{"--quality must be draft, default, high or reference, got '" + quality + "'"};
    out.quality = q;
  }
  for (const std::string& set : sets) {
    size_t eq = set.find('=');
    if (set.rfind("render.", 0) == 0 && eq != std::string::npos) out.sets.push_back(parse_knob_set(set, eq));
    else param_sets.push_back(set);
  }
  return out;
}

// An ignored SIGHUP (nohup) stays ignored. SIGINT is caught even where a
// shell started sdfc in the background with it ignored: `kill -INT` from a
// script or a CI runner must still stop the render cleanly.
void catch_signals() {
  struct sigaction sa{}, old{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int sig : {SIGINT, SIGTERM, SIGHUP})
    if (sig != SIGHUP || (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler != SIG_IGN)) ::sigaction(sig, &sa, nullptr);
}

int cancel_signal() { return g_cancel.requested.load(); }

int say_failure(const Compilation& c, const render::FramePlan& plan, const render::FrameFailure& f) {
  if (!f.driver_log.empty() && f.shader) {
    report_driver_log(c, plan.drawn, *f.shader, f.driver_log);
    return kInternal;
  }
  std::fprintf(stderr, "sdfc: %s%s", f.message.c_str(), !f.message.empty() && f.message.back() == '\n' ? "" : "\n");
  return f.kind == render::FrameFailure::Kind::OverBudget ? kInputError : kInternal;
}

void say_line(const std::string& line) { std::fprintf(stderr, "sdfc: %s\n", line.c_str()); }

Cancel& render_cancel() { return g_cancel; }

namespace {

// Everything render's flags say, checked before any file is read.
struct RenderPlan {
  int w = 0, h = 0;
  render::CameraChoice camera;
  int aa = 1;
  render::View view = render::View::Shaded;
  Shard shard;
  BackendChoice backend;
  render::Precision precision = render::Precision::Float;
  std::vector<int> frames;  // this shard's
  render::KnobChoice knobs;
  std::vector<std::string> param_sets;  // --set NAME=V of params
  bool error_view = false;  // --view error (error_view.h): view is then the ray view its hits come from
};

// --quality reference is the CPU renderer in double.
BackendChoice backend_for(const std::string& backend, const render::KnobChoice& knobs) {
  if (knobs.quality != render::Quality::Reference) return parse_render_backend(backend);
  if (backend == "auto" || backend == "cpu") return {.cpu = true};
  parse_render_backend(backend);  // a name that is no backend at all says so first
  throw UsageError{"--quality reference renders with the CPU renderer in double precision: use --backend cpu (or leave "
                   "--backend out), not --backend " + backend};
}

// --precision: float, or double with the CPU backend (the GL renderer
// draws in float).
render::Precision parse_precision(const std::string& name, const BackendChoice& backend) {
  if (name == "float") return render::Precision::Float;
  if (name != "double") throw UsageError{"--precision must be float or double, got '" + name + "'"};
  if (!backend.cpu) throw UsageError{"--precision double needs --backend cpu: the GL renderer draws in float"};
  return render::Precision::Double;
}

RenderPlan plan_render(const RenderArgs& a) {
  RenderPlan p;
  std::tie(p.w, p.h) = parse_size(a.size);
  if (a.frames < 1 || a.frames > kMaxFrames)
    throw UsageError{"--frames must be from 1 to " + std::to_string(kMaxFrames) + ", got " + std::to_string(a.frames)};
  if (a.frames > 1 && !valid_frame_pattern(a.out))
    throw UsageError{"an animation's -o needs one %d (or %04d) for the frame number, as in frame_%04d.png"};
  if (!(a.fps > 0) || !std::isfinite(a.fps)) throw UsageError{"--fps must be a positive number"};
  check_time(a.time);
  check_time(a.time + (a.frames - 1) / a.fps, "the last frame's time");
  p.camera = parse_camera_flags(a.camera);
  p.aa = parse_aa(a.aa);
  p.error_view = a.view == kErrorView;
  p.view = p.error_view ? render::View::Ray : parse_view_flag(a.view);
  p.shard = parse_shard(a.shard);
  p.knobs = parse_knob_args(a.quality, a.sets, p.param_sets);
  p.backend = backend_for(a.backend, p.knobs);
  p.precision = parse_precision(a.precision, p.backend);
  p.frames = shard_frames(a.frames, p.shard);
  if (p.error_view && a.frames > 1) throw UsageError{"--view error draws one image: leave --frames out"};
  if (p.error_view && p.precision == render::Precision::Double)
    throw UsageError{"--view error compares float with double itself: leave --precision out"};
  return p;
}

// The GL backend's part: the shader checked, the first output opened, then
// the context.
int render_with_gl(const Job& job, gl::Backend backend, const std::vector<int>& frames, const std::vector<std::string>& paths) {
  std::unique_ptr<gl::Context> ctx;  // declared first: it must outlive the renderer's programs
  render::GlRenderer r(job.plan, renderer_options(job));
  if (!r.prepare(job.plan.first)) return failed(job, r.failure());
  auto first = open_or_say(paths[0]);  // an unwritable output is found before any GL work
  if (!first) return kInputError;
  ctx = open_gl(backend, job.a.verbose);
  if (!ctx) return kNoGl;
  r.attach(*ctx);
  return run_frames(job, r, frames, paths, std::move(first));
}

// The CPU backend's part: no GL at all.
int render_with_cpu(const Job& job, const std::vector<int>& frames, const std::vector<std::string>& paths) {
  auto first = open_or_say(paths[0]);
  if (!first) return kInputError;
  render::CpuRenderer r(job.plan, renderer_options(job));
  return run_frames(job, r, frames, paths, std::move(first));
}

// --view error (error_view.h): the output opened first, then the hit
// points, the GPU's distances there on GL, crosscheck's comparison, the
// summary on stderr and the heat map.
int render_error_view(const Job& job, const BackendChoice& backend, const std::string& path) {
  auto out = open_or_say(path);
  if (!out) return kInputError;
  const render::FramePlan& plan = job.plan;
  FrameInputs in = plan.inputs(plan.request.time);
  std::optional<HitPoints> hits = hit_points(plan, in, &g_cancel);
  if (!hits) return interrupted(cancel_signal(), 0, 1, path);
  if (hits->points.empty()) {
    std::fprintf(stderr, "sdfc: error: --view error: no pixel's ray meets the surface within the far distance %g, so "
                 "there is no hit point to compare the field at (render -v says where the camera is and why)\n",
                 plan.first.march.far);
    return kInputError;
  }
  std::optional<std::vector<float>> gpu;
  if (!backend.cpu) {
    int rc = kOk;
    GpuProbeOptions probe{.backend = backend.gl, .verbose = job.a.verbose, .shader_budget = job.a.shader_budget,
                          .scene_name = base_name(job.a.scene)};
    if (!(gpu = gpu_distances(job.c, plan.drawn, probe, in, hits->points, rc))) return rc;
  }
  CrossReport r = crosscheck(plan.drawn, in, hits->points, gpu ? &*gpu : nullptr);
  int w = plan.request.width, h = plan.request.height;
  std::fprintf(stderr, "sdfc: %s\n", error_summary(r, *hits, w, h, plan.origin).c_str());
  if (r.amplifier && !r.passed()) note_amplifier(job.c, plan.drawn, r);
  return write_png_to(*out, path, error_image(r, *hits, w, h)) ? kOk : kInputError;
}

// Everything a render's flags ask of its frames (frame.h); the camera the
// flags and the scene give checked at the animation's first frame.
render::FrameRequest frame_request(const RenderArgs& a, const RenderPlan& p, const Scene& s) {
  render::FrameRequest r{.width = p.w, .height = p.h, .time = a.time + p.frames[0] / a.fps,
                         .params = param_values(s, p.param_sets), .knobs = p.knobs, .camera = p.camera,
                         .aa = p.aa ? std::optional<int>(p.aa) : std::nullopt, .view = p.view,
                         .precision = p.precision == render::Precision::Double ? std::optional(p.precision) : std::nullopt,
                         .framing_time = a.time};
  for (size_t i = 1; i < p.frames.size(); ++i) r.later_times.push_back(a.time + p.frames[i] / a.fps);
  check_camera(render::requested_settings(s, r, {.time = a.time, .params = r.params}).camera);  // framing keeps its direction and up
  return r;
}

}  // namespace

// llvmpipe silently stops an invocation after 65,535 loop iterations in all.
std::string loop_budget_warning(const render::RenderSettings& settings, const Scene& scene) {
  uint64_t loops = render::loop_iterations(settings, &scene);
  if (loops <= render::kLlvmpipeLoopLimit) return "";
  return "a pixel may take " + std::to_string(loops) +
         " loop iterations (aa^2 x (steps + normal taps + AO samples + lights x shadow steps ...)); llvmpipe silently "
         "stops a shader after " + std::to_string(render::kLlvmpipeLoopLimit) +
         ", so some pixels may be cut short: lower render { steps, aa, shadow_steps } or the lights";
}

void warn_loop_budget(const render::RenderSettings& settings, const Scene& scene) {
  std::string w = loop_budget_warning(settings, scene);
  if (!w.empty()) std::fprintf(stderr, "sdfc: warning: %s\n", w.c_str());
}

// Per-point reads of t that float cannot hold at the first or the last
// frame's time (host_uniforms.h): one warning per expression, three at most.
void warn_coarse_time(const Compilation& c, const Scene& s, const std::vector<double>& params, double first, double last) {
  std::vector<NodeId> results;
  for (const Root& r : s.roots)
    for (int k = 0; k < r.size(); ++k) results.push_back(r.nodes[static_cast<size_t>(k)]);
  std::set<std::pair<uint32_t, uint32_t>> said;
  for (double t : {first, last})
    for (const CoarseTimeRead& r : coarse_time_reads(s, results, {.time = t, .params = params})) {
      Span at = r.node < s.node_span.size() ? s.node_span[r.node] : Span{};
      if (said.size() == 3 || !said.insert({at.begin, at.end}).second) continue;
      char line[256];
      std::snprintf(line, sizeof line,
                    "at t = %g, the expression at bytes %u..%u reads %g in float, whose spacing there is %g: it moves in "
                    "steps of that size, not smoothly (periodic functions of t, as in sin(p.x + t), keep their digits)",
                    t, at.begin, at.end, r.value, std::nextafter(static_cast<float>(std::fabs(r.value)), INFINITY) - static_cast<float>(std::fabs(r.value)));
      std::fprintf(stderr, "sdfc: warning: %s\n", located(c, line).c_str());
    }
}

std::vector<std::string> step_warnings(const Compilation& c, const render::StepReport& steps) {
  std::vector<std::string> out;
  bool unbounded = false;
  for (const render::StepPart& p : steps.parts) unbounded |= p.unbounded;
  if (unbounded)
    for (const std::string& line : render::step_report_lines(steps)) out.push_back(located(c, line));
  return out;
}

std::vector<std::string> frame_warnings(const render::FramePlan& plan, const render::RenderSettings& s,
                                        const Image& stats, const Image& shaded, bool gl) {
  std::vector<std::string> out;
  if (std::string w = gl ? loop_budget_warning(s, *plan.world) : ""; !w.empty()) out.push_back(w);
  Tape tape = make_tape(plan.world->ir, plan.world->distance());
  Evaluator<double> eye(tape);
  for (size_t i = 0; i < plan.request.params.size(); ++i) eye.set_param(i, plan.request.params[i]);
  eye.set_time(plan.request.time);
  render::RenderStats st = render::stats_of(stats.rgba);
  render::Report r = render::render_report({.camera = s.camera, .camera_given = s.camera_given,
                                            .framing = plan.framing ? &*plan.framing : nullptr,
                                            .field_at_eye = eye.eval_one(s.camera.eye[0], s.camera.eye[1], s.camera.eye[2]),
                                            .stats = &st, .magenta = magenta_pixels(shaded),
                                            .pixels = shaded.rgba.size() / 4, .far = s.march.far});
  out.insert(out.end(), r.warnings.begin(), r.warnings.end());
  return out;
}

int cmd_render(const RenderArgs& a) {
  RenderPlan p = plan_render(a);
  if (p.frames.empty()) {
    std::fprintf(stderr, "sdfc: shard %d/%d of %d frame%s has no frame to render\n", p.shard.index, p.shard.count, a.frames,
                 a.frames == 1 ? "" : "s");
    return kOk;
  }
  std::vector<std::string> paths = output_paths(a, p.frames);
  auto c = load(a.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> eye_field(tape);
  render::FrameRequest request = frame_request(a, p, s);
  for (size_t i = 0; i < request.params.size(); ++i) eye_field.set_param(i, request.params[i]);
  // The plan: the camera framed at the animation's first frame (the same on
  // every shard), the origin and the drawn scene at this shard's first
  // frame: what both backends draw.
  Job job{.a = a, .c = *c, .plan = render::plan_frame(s, request), .eye_field = &eye_field};
  if (!p.error_view) warn_loop_budget(job.plan.first, s);
  warn_coarse_time(*c, s, request.params, a.time, a.time + (a.frames - 1) / a.fps);
  if (p.error_view) return render_error_view(job, p.backend, paths[0]);
  if (p.backend.cpu) return render_with_cpu(job, p.frames, paths);
  return render_with_gl(job, p.backend.gl, p.frames, paths);
}

// ---- Registration of render (commands.h)

// --set and --quality of render and trace (render/knobs.h).
const char* const kSetHelp = "set a param: NAME=VALUE, or a render knob: render.NAME=VALUE (sdfc knobs lists them; repeatable)";
const char* const kQualityHelp =
    "a preset of the render knobs: draft, default, high or reference (the CPU renderer in double; the scene's render "
    "block beats every preset but reference, --set render.NAME beats all)";

void add_camera_flags(CLI::App* cmd, CameraArgs& c) {
  cmd->add_option("--eye", c.eye, "X,Y,Z: the camera's position (overrides the scene's camera; no automatic framing)");
  cmd->add_option("--target", c.target, "X,Y,Z: the point the camera looks at (no automatic framing)");
  cmd->add_option("--up", c.up, "X,Y,Z: the camera's up direction (default 0,1,0)");
  cmd->add_option("--fov", c.fov, "the vertical field of view in degrees (default 58.1: a focal length of 1.8)");
}

Command add_render_command(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  RenderArgs& ra = *a;
  auto* rend = app.add_subcommand("render", "Render the scene to a PNG with the headless GL runtime");
  rend->add_option("SCENE", ra.scene, "the .sdf file ('-' for standard input)")->required();
  rend->add_option("-o,--output", ra.out, "the PNG to write ('-' for standard output)")->required();
  rend->add_option("--size", ra.size, "WIDTHxHEIGHT")->capture_default_str();
  rend->add_option("--time", ra.time, "the time t (of the first frame)")->transform(number_flag())->capture_default_str();
  rend->add_option("--frames", ra.frames, "render an animation of this many frames (-o holds a %04d)")
      ->transform(count_flag())
      ->capture_default_str();
  rend->add_option("--fps", ra.fps, "frames per second of the animation: frame i is at t = time + i / fps")
      ->transform(number_flag())
      ->capture_default_str();
  rend->add_option("--set", ra.sets, kSetHelp);
  rend->add_option("--quality", ra.quality, kQualityHelp);
  rend->add_option("--backend", ra.backend, "auto, egl-device, egl-surfaceless, osmesa or cpu")->capture_default_str();
  rend->add_option("--precision", ra.precision, "float, or double (the CPU renderer's reference arithmetic; --backend cpu)")
      ->capture_default_str();
  rend->add_flag("-v,--verbose", ra.verbose,
                 "the render report: GL backend, where the camera is and why, the share of pixels that hit, ran out of "
                 "steps, overshot or are not finite, and the time");
  add_shader_budget(rend, ra.shader_budget);
  add_camera_flags(rend, ra.camera);
  rend->add_option("--aa", ra.aa, "anti-aliasing: N x N samples per pixel, 1 to 8 (default: the scene's render { aa }, else 1)")
      ->transform(count_flag());
  rend->add_option("--view", ra.view, view_help())->capture_default_str();
  rend->add_option("--shard", ra.shard, "I/N: render only the frames f with f % N == I (0 <= I < N), names unchanged");
  add_import_flag(rend);
  return {rend, [a] { return cmd_render(*a); }};
}

}  // namespace sdf::driver
