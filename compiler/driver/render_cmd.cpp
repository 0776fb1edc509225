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

#include "cpu.h"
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
namespace {

// The host's uniform values for one frame (host_uniforms.h); settings are
// the renderer's.
std::vector<UniformValue> uniforms(const Scene& scene, const GlslShader& frag, const std::vector<double>& values,
                                   double time, const render::RenderSettings* settings = nullptr) {
  FrameInputs in{.time = time, .params = values};
  if (settings) in.setting = [settings](const UniformDecl& d) { return render::setting_value(*settings, d); };
  return host_uniforms(frag.interface, scene, in);
}

// The GL backends; render also takes "cpu" (parse_render_backend).
gl::Backend parse_backend(const std::string& name) {
  if (name == "auto") return gl::Backend::Auto;
  if (name == "egl-device") return gl::Backend::EglDevice;
  if (name == "egl-surfaceless") return gl::Backend::EglSurfaceless;
  if (name == "osmesa") return gl::Backend::OsMesa;
  if (name == "cpu") throw UsageError{"--backend cpu is for render; probe computes with the GPU shader (sdfc eval is the CPU's)"};
  throw UsageError{"--backend must be auto, egl-device, egl-surfaceless or osmesa, got '" + name + "'"};
}

struct BackendChoice {
  bool cpu = false;
  gl::Backend gl = gl::Backend::Auto;
};

BackendChoice parse_render_backend(const std::string& name) {
  if (name == "cpu") return {.cpu = true};
  if (name == "auto" || name == "egl-device" || name == "egl-surfaceless" || name == "osmesa") return {.gl = parse_backend(name)};
  throw UsageError{"--backend must be auto, egl-device, egl-surfaceless, osmesa or cpu, got '" + name + "'"};
}

// A shader the driver rejects, in the scene's terms where the line table can
// tell: "0:LINE(COL): ..." names a line of map(), whose IR node has a span.
// scene is the one the shader was emitted from (a render's is camera-relative).
void report_driver_log(const Compilation& c, const Scene& scene, const GlslShader& shader, const std::string& log) {
  std::fprintf(stderr, "sdfc: internal compiler error: the GL driver rejected the generated shader:\n%s\n", log.c_str());
  std::optional<Span> span = span_of_driver_log(scene, shader, log);
  if (!span) return;
  std::string where = c.source->location(span->begin);
  std::fprintf(stderr, "%s: note: the failing GLSL line comes from this expression\n", where.c_str());
}

}  // namespace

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
  if (*w < 1 || *h < 1 || *w > kMaxImageSide || *h > kMaxImageSide || *w * *h > kMaxImagePixels)
    throw UsageError{"--size " + s + " is out of range: each side from 1 to " + std::to_string(kMaxImageSide) +
                     ", at most " + std::to_string(kMaxImagePixels >> 20) + " Mpixels in all"};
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

struct CameraFlags {
  std::optional<render::Vec3> eye, target, up;
  std::optional<double> fov;
};

CameraFlags parse_camera_flags(const CameraArgs& a) {
  CameraFlags f;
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

// --eye or --target give the camera (no automatic framing); --up and --fov
// alone shape the framed camera.
void apply_camera(const CameraFlags& f, render::RenderSettings& s) {
  if (f.eye) s.camera.eye = *f.eye;
  if (f.target) s.camera.target = *f.target;
  if (f.up) s.camera.up = *f.up;
  if (f.fov) s.camera.fov = *f.fov;
  if (f.eye || f.target) s.camera_given = true;
}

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
  size_t n = std::size(render::kViews);
  for (size_t i = 0; i < n; ++i) {
    const render::ViewInfo& v = render::kViews[i];
    help += std::string(i == 0 ? "" : i + 1 == n ? " or " : ", ") + v.name + " (" + v.description + ")";
  }
  return help;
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
  throw UsageError{"--view must be one of " + render::view_names() + "; got '" + name + "'"};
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

// The settings of one frame: the knobs' (knob_settings), then the camera
// flags, --aa and --view.
render::RenderSettings frame_settings(const Scene& scene, const FrameInputs& in, const render::KnobChoice& knobs,
                                      const CameraFlags& camera, int aa, render::View view) {
  render::RenderSettings s = render::knob_settings(scene, in, knobs);
  apply_camera(camera, s);
  if (aa) s.aa = aa;
  s.view = view;
  return s;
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

bool write_png_to(Output& out, const std::string& path, const gl::Image& img) {
  std::string why;
  bool ok = gl::write_png(img, [&](std::string_view bytes) { return out.write(bytes); }, why) && out.commit();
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
  Progress(size_t total, bool enabled) : total_(total), enabled_(enabled && total > 1), tty_(isatty(2) != 0) {}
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

// ---- The backends that draw a frame.

// The GL backend: one program per kind of draw (the image's, and the stats
// view's when the report needs it), compiled once and drawn for every frame.
// It draws the camera-relative scene (relative.h) about one origin for every
// frame; draw() takes the settings in world coordinates.
class GlDrawer : public FrameDrawer {
 public:
  GlDrawer(const Compilation& c, const Scene& relative, const render::Vec3& origin, const std::string& name, int w, int h)
      : c_(c), scene_(relative), origin_(origin), name_(name), w_(w), h_(h), vert_(emit_vertex()) {}

  // Emits and checks (shader budget, glslang) the shader of these settings,
  // before any GL work; the exit status, after a message when not kOk.
  int check(const render::RenderSettings& world, size_t budget) {
    return program(render::relative_settings(world, origin_, scene_), budget).rc;
  }
  // The context every later draw uses; it must outlive this drawer.
  void attach(const gl::Context& ctx) { ctx_ = &ctx; }
  // With --verbose: per instanced group what it became (instancing.h) when a
  // shader is made, and a line for each program compiled and linked (so a
  // test can count them: one per kind of draw for the whole render).
  void set_verbose(bool verbose) { verbose_ = verbose; }

  std::optional<Image> draw(const render::RenderSettings& world, const FrameInputs& in, int& rc) override {
    render::RenderSettings s = render::relative_settings(world, origin_, scene_);
    Program& p = program(s, 0);
    if (p.rc == kOk && !p.drawer) link(p);
    if ((rc = p.rc) != kOk) return std::nullopt;
    FrameInputs f = in;
    f.setting = [&s](const UniformDecl& d) { return render::setting_value(s, d); };
    std::vector<UniformValue> values = host_uniforms(p.frag.interface, scene_, f);
    std::string log;
    auto img = p.drawer->render(p.frag.interface, values, {.width = w_, .height = h_, .tile = 256, .cancel = &g_cancel}, log);
    if (!img && !g_cancel.requested.load()) {
      report_driver_log(c_, scene_, p.frag, log);
      rc = kInternal;
    }
    return img;
  }
  bool has_stats_view(const render::RenderSettings&) const override { return true; }

 private:
  struct Program {
    std::string view;  // the view it draws, for the verbose line
    GlslShader frag;
    std::unique_ptr<gl::Drawer> drawer;  // linked at the first draw
    int rc = kOk;
  };
  // Programs by their compile-time settings: the main's text and defines.
  Program& program(const render::RenderSettings& s, size_t budget) {
    ShaderMain main = render::march_main(s, scene_);
    std::string key = std::string(main.text);
    for (const std::string& d : main.defines) key += "\n#define " + d;
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second;
    Program& p = programs_[key];
    p.view = render::view_name(s.view);
    p.frag = emit_fragment(scene_, main,
                           {.scene_name = name_, .instancing = &plan(s), .loop_budget = render::instance_list_budget(s, &scene_)});
    if (budget && !within_budget(scene_, p.frag, budget, ShaderUse::Compiled)) p.rc = kInputError;
    else if (!validated(p.frag.source, ShaderStage::Fragment) || !validated(vert_, ShaderStage::Vertex)) p.rc = kInternal;
    return p;
  }
  // The instancing of the scene's large unions within this shader's loop
  // budget (render/shader.h), made once per budget.
  const InstancePlan& plan(const render::RenderSettings& s) {
    uint32_t budget = render::instance_list_budget(s, &scene_);
    auto it = plans_.find(budget);
    if (it != plans_.end()) return it->second;
    InstancePlan& p = plans_[budget] = plan_instancing(scene_, {.list_budget = budget});
    if (verbose_)
      for (const std::string& n : p.notes) std::fprintf(stderr, "sdfc: %s\n", n.c_str());
    return p;
  }
  void link(Program& p) {
    std::string log;
    auto t0 = std::chrono::steady_clock::now();
    p.drawer = std::make_unique<gl::Drawer>(*ctx_, vert_, p.frag.source, log);
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (verbose_ && p.drawer->ok())
      std::fprintf(stderr, "sdfc: GL program %zu compiled and linked (%s view, %zu bytes) in %.1f ms\n", ++linked_,
                   p.view.c_str(), p.frag.source.size(), ms);
    if (p.drawer->ok()) return;
    report_driver_log(c_, scene_, p.frag, log);
    p.rc = kInternal;
  }
  const gl::Context* ctx_ = nullptr;
  const Compilation& c_;
  const Scene& scene_;
  render::Vec3 origin_;
  std::string name_;
  int w_, h_;
  std::string vert_;
  std::unordered_map<std::string, Program> programs_;
  size_t linked_ = 0;
  std::map<uint32_t, InstancePlan> plans_;
  bool verbose_ = false;
};

// The CPU backend (runtime/render/cpu.h), every view included; camera-relative
// as GlDrawer is.
class CpuDrawer : public FrameDrawer {
 public:
  CpuDrawer(const Scene& relative, const render::Vec3& origin, int w, int h, render::CpuCounters* counters = nullptr,
            bool verbose = false)
      : scene_(relative), origin_(origin), w_(w), h_(h), counters_(counters), verbose_(verbose) {}
  std::optional<Image> draw(const render::RenderSettings& world, const FrameInputs& in, int& rc) override {
    render::CpuCounters mine;
    render::CpuOptions o{.width = w_, .height = h_, .cancel = &g_cancel, .counters = counters_ ? counters_ : &mine};
    auto img = render::render_cpu(scene_, render::relative_settings(world, origin_, scene_), in, o);
    if (img && verbose_) say_pruning(*o.counters);
    rc = kOk;  // nullopt only when cancelled
    return img;
  }
  // "pruning skipped 97.1% of the distance's instructions (412 cells, tapes
  // of 9-1,800 of 60,001 instructions)", or why it did not prune.
  static void say_pruning(const render::CpuCounters& k) {
    auto n = [](uint64_t v) {
      std::string s = std::to_string(v);
      for (size_t i = s.size(); i > 3; i -= 3) s.insert(i - 3, ",");
      return s;
    };
    if (k.cells == 0) {
      std::fprintf(stderr, "sdfc: cpu: no pruning: the distance's %s instructions run at every point\n",
                   n(k.full_tape).c_str());
      return;
    }
    double skipped = k.full_instructions ? 100.0 * (1.0 - double(k.instructions) / double(k.full_instructions)) : 0;
    std::fprintf(stderr, "sdfc: cpu: pruning skipped %.1f%% of the distance's instructions (%s cells, tapes of %s-%s of %s instructions)\n",
                 skipped, n(k.cells).c_str(), n(k.shortest_tape).c_str(), n(k.longest_tape).c_str(), n(k.full_tape).c_str());
  }
  bool has_stats_view(const render::RenderSettings&) const override { return true; }

 private:
  const Scene& scene_;
  render::Vec3 origin_;
  int w_, h_;
  render::CpuCounters* counters_;
  bool verbose_;
};

// ---- The frame loop.

// What stays the same over the frames of one render.
struct Job {
  const RenderArgs& a;
  const Compilation& c;
  std::vector<double> params;
  CameraFlags camera;
  int aa;
  render::View view;
  render::Precision precision;
  int w, h;
  std::optional<render::Framing> framing;  // when no camera was given
  Evaluator<double>* eye_field;            // the distance, for the camera-inside test
  render::KnobChoice knobs;
  // The render's origin (its first frame's eye) and the scene about it
  // (relative.h): what both backends draw.
  render::Vec3 origin{};
  std::optional<Scene> relative{};
  render::StepReport steps{};  // how the relative scene's parts are stepped (step_bounds.h)
};

render::RenderSettings settings_of(const Job& job, const FrameInputs& in) {
  render::RenderSettings s = frame_settings(*job.c.scene, in, job.knobs, job.camera, job.aa, job.view);
  if (!s.camera_given && job.framing) render::fit_settings(*job.framing, s);
  if (job.precision == render::Precision::Double) s.precision = job.precision;  // --quality reference is double already
  return s;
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

void report_frame(const Job& job, FrameDrawer& drawer, const render::RenderSettings& s, const FrameInputs& in,
                  const Image& img, Said& said, Progress& progress) {
  bool full = job.a.verbose || said.first;
  std::optional<render::RenderStats> stats;
  if (full && s.view != render::View::Stats && drawer.has_stats_view(s)) {
    render::RenderSettings st = s;
    st.view = render::View::Stats;
    st.aa = 1;
    int rc = kOk;
    if (auto simg = drawer.draw(st, in, rc)) stats = render::stats_of(simg->rgba);
  } else if (full && s.view == render::View::Stats && drawer.has_stats_view(s)) {
    stats = render::stats_of(img.rgba);
  }
  job.eye_field->set_time(in.time);
  double at_eye = job.eye_field->eval_one(s.camera.eye[0], s.camera.eye[1], s.camera.eye[2]);
  size_t magenta = s.view == render::View::Shaded ? magenta_pixels(img) : 0;
  render::Report r = render::render_report({.camera = s.camera,
                                            .camera_given = s.camera_given,
                                            .framing = job.framing ? &*job.framing : nullptr,
                                            .field_at_eye = at_eye,
                                            .stats = stats ? &*stats : nullptr,
                                            .magenta = magenta,
                                            .pixels = img.rgba.size() / 4,
                                            .far = s.march.far});
  progress.interrupt();
  if (job.a.verbose)
    for (size_t i = said.first ? 0 : 1; i < r.info.size(); ++i) std::fprintf(stderr, "sdfc: %s\n", r.info[i].c_str());
  if (said.first) report_steps(job, job.steps);
  for (const std::string& w : r.warnings) {
    bool about_nan = w.find("non-finite") != std::string::npos;
    if (job.a.verbose || said.first || (about_nan && !said.non_finite)) std::fprintf(stderr, "sdfc: warning: %s\n", w.c_str());
    said.non_finite |= about_nan;
  }
  said.first = false;
}

int render_frame(const Job& job, FrameDrawer& drawer, int frame, size_t nth, size_t count, const std::string& path,
                 Output& out, Said& said, Progress& progress) {
  double time = job.a.time + frame / job.a.fps;
  FrameInputs in{.time = time, .params = job.params};
  render::RenderSettings s = settings_of(job, in);
  auto t0 = std::chrono::steady_clock::now();
  int rc = kOk;
  auto img = drawer.draw(s, in, rc);
  if (int sig = g_cancel.requested.load()) return interrupted(sig, nth, count, path);
  if (!img) return rc == kOk ? kInternal : rc;
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (job.a.verbose) {
    progress.interrupt();
    std::fprintf(stderr, "sdfc: %s: %dx%d at t = %g in %.1f ms, %zu non-finite (magenta) pixels\n", terminal_text(path).c_str(), job.w,
                 job.h, time, ms, magenta_pixels(*img));
  }
  report_frame(job, drawer, s, in, *img, said, progress);
  if (!write_png_to(out, path, *img)) return kInputError;
  progress.frame_done(path);
  return kOk;
}

// Framing at the animation's first frame, so every shard has the same camera.
std::optional<render::Framing> frame_if_needed(const Job& job) {
  FrameInputs first{.time = job.a.time, .params = job.params};
  render::RenderSettings s = frame_settings(*job.c.scene, first, job.knobs, job.camera, job.aa, job.view);
  check_camera(s.camera);  // framing keeps its direction and up
  if (s.camera_given) return std::nullopt;
  return render::frame_scene(*job.c.scene, first, static_cast<double>(job.w) / job.h, s.camera);
}

// first is the first frame's output, opened before any GL work.
int run_frames(const Job& job, FrameDrawer& drawer, const std::vector<int>& frames, const std::vector<std::string>& paths,
               std::unique_ptr<Output> first) {
  Said said;
  Progress progress(frames.size(), true);
  for (size_t i = 0; i < frames.size(); ++i) {
    auto out = i == 0 ? std::move(first) : open_or_say(paths[i]);
    if (!out) return kInputError;
    if (int rc = render_frame(job, drawer, frames[i], i, frames.size(), paths[i], *out, said, progress)) return rc;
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

std::unique_ptr<FrameDrawer> gl_drawer(const Compilation& c, const Scene& relative, const render::Vec3& origin,
                                       const std::string& name, int w, int h, const render::RenderSettings& first,
                                       size_t budget, const gl::Context& ctx, int& rc) {
  auto d = std::make_unique<GlDrawer>(c, relative, origin, name, w, h);
  if ((rc = d->check(first, budget)) != kOk) return nullptr;
  d->attach(ctx);
  return d;
}

std::unique_ptr<FrameDrawer> cpu_drawer(const Scene& relative, const render::Vec3& origin, int w, int h,
                                        render::CpuCounters* counters) {
  return std::make_unique<CpuDrawer>(relative, origin, w, h, counters);
}

int cancel_signal() { return g_cancel.requested.load(); }

namespace {

// Everything render's flags say, checked before any file is read.
struct RenderPlan {
  int w = 0, h = 0;
  CameraFlags camera;
  int aa = 1;
  render::View view = render::View::Shaded;
  Shard shard;
  BackendChoice backend;
  render::Precision precision = render::Precision::Float;
  std::vector<int> frames;  // this shard's
  render::KnobChoice knobs;
  std::vector<std::string> param_sets;  // --set NAME=V of params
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
  p.view = parse_view_flag(a.view);
  p.shard = parse_shard(a.shard);
  p.knobs = parse_knob_args(a.quality, a.sets, p.param_sets);
  p.backend = backend_for(a.backend, p.knobs);
  p.precision = parse_precision(a.precision, p.backend);
  p.frames = shard_frames(a.frames, p.shard);
  return p;
}

// The GL backend's part: the shader checked, the first output opened, then
// the context.
int render_with_gl(const Job& job, gl::Backend backend, const render::RenderSettings& first_settings,
                   const std::vector<int>& frames, const std::vector<std::string>& paths) {
  std::unique_ptr<gl::Context> ctx;  // declared first: it must outlive the drawer's programs
  GlDrawer drawer(job.c, *job.relative, job.origin, base_name(job.a.scene), job.w, job.h);
  drawer.set_verbose(job.a.verbose);
  if (int rc = drawer.check(first_settings, job.a.shader_budget)) return rc;
  auto first = open_or_say(paths[0]);  // an unwritable output is found before any GL work
  if (!first) return kInputError;
  ctx = open_gl(backend, job.a.verbose);
  if (!ctx) return kNoGl;
  drawer.attach(*ctx);
  return run_frames(job, drawer, frames, paths, std::move(first));
}

// The CPU backend's part: no GL at all.
int render_with_cpu(const Job& job, const std::vector<int>& frames, const std::vector<std::string>& paths) {
  auto first = open_or_say(paths[0]);
  if (!first) return kInputError;
  CpuDrawer drawer(*job.relative, job.origin, job.w, job.h, nullptr, job.a.verbose);
  return run_frames(job, drawer, frames, paths, std::move(first));
}

}  // namespace

// llvmpipe silently stops an invocation after 65,535 loop iterations in all.
void warn_loop_budget(const render::RenderSettings& settings, const Scene& scene) {
  uint64_t loops = render::loop_iterations(settings, &scene);
  if (loops > render::kLlvmpipeLoopLimit)
    std::fprintf(stderr,
                 "sdfc: warning: a pixel may take %llu loop iterations (aa^2 x (steps + normal taps + AO samples + "
                 "lights x shadow steps ...)); llvmpipe silently stops a shader after %llu, so some pixels may be cut "
                 "short: lower render { steps, aa, shadow_steps } or the lights\n",
                 static_cast<unsigned long long>(loops), static_cast<unsigned long long>(render::kLlvmpipeLoopLimit));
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
  Job job{.a = a, .c = *c, .params = param_values(s, p.param_sets), .camera = p.camera, .aa = p.aa, .view = p.view,
          .precision = p.precision, .w = p.w, .h = p.h, .framing = std::nullopt, .eye_field = &eye_field,
          .knobs = p.knobs};
  for (size_t i = 0; i < job.params.size(); ++i) eye_field.set_param(i, job.params[i]);
  job.framing = frame_if_needed(job);
  FrameInputs first_frame{.time = a.time + p.frames[0] / a.fps, .params = job.params};
  render::RenderSettings first_settings = settings_of(job, first_frame);
  warn_loop_budget(first_settings, s);
  // Camera-relative evaluation, always: the shader works near 0 however far
  // the camera is, and a repeat's offset is reduced on the host, in double
  // (near the origin the origin is 0: the plain scene).
  job.origin = render::render_origin(first_settings);
  // fbm octaves capped and faded by the first frame's camera, about the
  // origin, parts that over-estimate the distance stepped by their derived
  // bound (step_bounds.h): what both backends draw.
  job.relative = render::drawn_scene(s, first_settings, first_frame, job.h, job.origin, &job.steps);
  if (p.backend.cpu) return render_with_cpu(job, p.frames, paths);
  return render_with_gl(job, p.backend.gl, first_settings, p.frames, paths);
}

// --pixel X,Y: two plain decimal numbers (plain_count), inside the image.
std::pair<int, int> parse_pixel(const std::string& text, int w, int h) {
  std::string usage = "--pixel expects X,Y, two whole numbers (x from the left, y from the top, from 0), got '" + text + "'";
  size_t comma = text.find(',');
  if (comma == std::string::npos) throw UsageError{usage};
  auto number = [&](std::string_view part) {
    std::string why;
    std::optional<long> v = plain_count<long>(part, &why);
    if (!v) throw UsageError{usage + ": " + why};
    return *v;
  };
  long x = number(std::string_view(text).substr(0, comma)), y = number(std::string_view(text).substr(comma + 1));
  if (x >= w || y >= h)
    throw UsageError{"--pixel " + text + " is outside the " + std::to_string(w) + "x" + std::to_string(h) +
                     " image: x from 0 to " + std::to_string(w - 1) + ", y from 0 to " + std::to_string(h - 1)};
  return {static_cast<int>(x), static_cast<int>(y)};
}

// trace_pixel names scene spans as "at bytes A..B"; the user reads them as
// FILE:LINE:COL and the expression's text.
std::string located(const Compilation& c, const std::string& trace) {
  std::string out;
  const std::string key = "at bytes ";
  size_t at = 0;
  for (size_t k; (k = trace.find(key, at)) != std::string::npos;) {
    out.append(trace, at, k - at);
    size_t a = k + key.size();
    char* end = nullptr;
    unsigned long begin = std::strtoul(trace.c_str() + a, &end, 10);
    unsigned long stop = (end[0] == '.' && end[1] == '.') ? std::strtoul(end + 2, &end, 10) : begin;
    // the span may lie in an imported file: its text, from its base
    size_t file = begin <= UINT32_MAX ? c.source->file_index(static_cast<uint32_t>(begin)) : 0;
    std::string_view text = c.source->file(file).text();
    size_t base = c.source->base(file);
    if (begin > stop || stop - base > text.size()) {
      out += key;
      at = a;
      continue;
    }
    std::string_view expr = text.substr(begin - base, std::min<size_t>(stop - begin, 40));
    out += "at " + terminal_text(c.source->location(static_cast<uint32_t>(begin))) + " '" +
           terminal_text(expr.substr(0, expr.find('\n'))) + "'";
    at = static_cast<size_t>(end - trace.c_str());
  }
  return out + trace.substr(at);
}

int cmd_trace(const TraceArgs& a) {
  auto [w, h] = parse_size(a.size);
  auto [x, y] = parse_pixel(a.pixel, w, h);
  check_time(a.time);
  CameraFlags camera = parse_camera_flags(a.camera);
  std::vector<std::string> param_sets;
  render::KnobChoice knobs = parse_knob_args(a.quality, a.sets, param_sets);
  auto c = load(a.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  FrameInputs in{.time = a.time, .params = param_values(s, param_sets)};
  render::RenderSettings settings = frame_settings(s, in, knobs, camera, 1, render::View::Shaded);
  check_camera(settings.camera);
  if (!settings.camera_given) {
    render::Framing f = render::frame_scene(s, in, static_cast<double>(w) / h, settings.camera);
    render::fit_settings(f, settings);
    std::fprintf(stderr, "sdfc: %s\n", f.how.c_str());
  }
  // As render draws it: about the render's origin (relative.h), so
  // positions print relative to it.
  render::Vec3 origin = render::render_origin(settings);
  Scene relative = render::drawn_scene(s, settings, in, h, origin);
  std::string trace = render::trace_pixel(relative, render::relative_settings(settings, origin, relative), in, w, h, x, y);
  if (origin != render::Vec3{0, 0, 0}) trace = "positions relative to the render's origin " + render::format_vec(origin) + " (near the eye)\n" + trace;
  return write_output("-", located(*c, trace)) ? kOk : kInputError;
}

int cmd_probe(const ProbeArgs& a) {
  check_point_source(a.points);
  check_time(a.points.time);
  gl::Backend backend = parse_backend(a.backend);
  auto c = load(a.points.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  std::vector<double> values = param_values(s, a.points.sets);
  auto pts = gather_points<float>(a.points);
  if (!pts) return kInputError;
  GlslShader frag = emit_fragment(s, gl::probe_main(a.gradient), {.scene_name = base_name(a.points.scene)});
  if (!within_budget(s, frag, a.shader_budget, ShaderUse::Compiled)) return kInputError;
  std::string vert = emit_vertex();
  if (!validated(frag.source, ShaderStage::Fragment) || !validated(vert, ShaderStage::Vertex)) return kInternal;
  auto ctx = open_gl(backend, a.verbose);
  if (!ctx) return kNoGl;
  std::vector<float> xyz;
  xyz.reserve(pts->size() * 3);
  for (size_t i = 0; i < pts->size(); ++i) xyz.insert(xyz.end(), {pts->x[i], pts->y[i], pts->z[i]});
  std::string log;
  int channels = a.gradient ? 4 : 1;
  std::vector<UniformValue> host = uniforms(s, frag, values, a.points.time);
  auto d = gl::probe(*ctx, vert, {frag.source, frag.interface, host}, xyz, channels, log);
  if (!d) {
    report_driver_log(*c, s, frag, log);
    return kInternal;
  }
  std::string out;
  out.reserve(d->size() * 16);
  for (size_t i = 0; i < d->size(); i += static_cast<size_t>(channels)) {
    for (int k = 0; k < channels; ++k) {
      format_distance((*d)[i + static_cast<size_t>(k)], out);
      if (k + 1 < channels) out.back() = ' ';
    }
  }
  return write_output("-", out) ? kOk : kInputError;
}

}  // namespace sdf::driver
