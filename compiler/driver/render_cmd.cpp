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
#include <set>
#include <unordered_map>

#include "gl_context.h"
#include "gl_draw.h"
#include "host_uniforms.h"
#include "png_writer.h"
#include "shader.h"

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

gl::Backend parse_backend(const std::string& name) {
  if (name == "auto") return gl::Backend::Auto;
  if (name == "egl-device") return gl::Backend::EglDevice;
  if (name == "egl-surfaceless") return gl::Backend::EglSurfaceless;
  if (name == "osmesa") return gl::Backend::OsMesa;
  throw UsageError{"--backend must be auto, egl-device, egl-surfaceless or osmesa, got '" + name + "'"};
}

// A shader the driver rejects, in the scene's terms where the line table can
// tell: "0:LINE(COL): ..." names a line of map(), whose IR node has a span.
void report_driver_log(const Compilation& c, const GlslShader& shader, const std::string& log) {
  std::fprintf(stderr, "sdfc: internal compiler error: the GL driver rejected the generated shader:\n%s\n", log.c_str());
  std::optional<Span> span = span_of_driver_log(*c.scene, shader, log);
  if (!span) return;
  LineCol lc = c.source->line_col(span->begin);
  std::string where = c.source->name() + ":" + std::to_string(lc.line) + ":" + std::to_string(lc.col);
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

constexpr int kMaxFrames = 100000;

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

// --size WxH; each side 1..16384 and at most 64 Mpixels, checked before any
// allocation.
std::pair<int, int> parse_size(const std::string& s) {
  unsigned long w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(s.c_str(), "%lu%c%lu%c", &w, &x, &h, &rest) != 3 || x != 'x')
    throw UsageError{"--size expects WIDTHxHEIGHT, as in 1280x720, got '" + s + "'"};
  if (w < 1 || h < 1 || w > 16384 || h > 16384 || w * h > (64ul << 20))
    throw UsageError{"--size " + s + " is out of range: each side from 1 to 16384, at most 64 Mpixels in all"};
  return {static_cast<int>(w), static_cast<int>(h)};
}

// Every frame's path, checked before any work: none is the input, no two
// name the same file (-o 'd%04d/../x.png'), and each frame's folder exists
// and is writable (access() also says EROFS to root).
std::vector<std::string> output_paths(const RenderArgs& a) {
  std::vector<std::string> paths;
  std::unordered_map<std::string, int> seen;
  std::set<std::string> dirs;
  for (int frame = 0; frame < a.frames; ++frame) {
    paths.push_back(a.frames > 1 ? frame_path(a.out, frame) : a.out);
    refuse_input_as_output(a.scene, paths.back());
    if (a.frames == 1 || paths.back() == "-") continue;
    std::filesystem::path p = std::filesystem::absolute(paths.back()).lexically_normal();
    auto [it, fresh] = seen.emplace(p.string(), frame);
    if (!fresh)
      throw UsageError{"frames " + std::to_string(it->second) + " and " + std::to_string(frame) + " would both write '" +
                       p.string() + "'"};
    dirs.insert(p.parent_path().string());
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

struct Frame {
  const Compilation& c;
  const GlslShader& frag;
  const std::string& vert;
  const std::vector<double>& values;
  const render::RenderSettings& settings;
  int w, h;
};

int render_frame(const gl::Context& ctx, const Frame& f, const RenderArgs& a, int frame, const std::string& path,
                 Output& out) {
  std::string log;
  double time = a.time + frame / a.fps;
  auto t0 = std::chrono::steady_clock::now();
  gl::RenderOptions o{.width = f.w, .height = f.h, .tile = 256, .cancel = &g_cancel};
  std::vector<UniformValue> values = uniforms(*f.c.scene, f.frag, f.values, time, &f.settings);
  auto img = gl::render(ctx, f.vert, {f.frag.source, f.frag.interface, values}, o, log);
  if (int sig = g_cancel.requested.load()) return interrupted(sig, static_cast<size_t>(frame), static_cast<size_t>(a.frames), path);
  if (!img) {
    report_driver_log(f.c, f.frag, log);
    return kInternal;
  }
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (a.verbose) {
    size_t magenta = 0;  // the shader's mark for a NaN or an infinity
    const auto& nan = render::kNanColor;
    for (size_t i = 0; i < img->rgba.size(); i += 4)
      magenta += img->rgba[i] == nan[0] && img->rgba[i + 1] == nan[1] && img->rgba[i + 2] == nan[2];
    std::fprintf(stderr, "sdfc: %s: %dx%d at t = %g in %.1f ms, %zu non-finite (magenta) pixels\n", path.c_str(), f.w,
                 f.h, time, ms, magenta);
  }
  return write_png_to(out, path, *img) ? kOk : kInputError;
}

}  // namespace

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

int cmd_render(const RenderArgs& a) {
  auto [w, h] = parse_size(a.size);
  if (a.frames < 1 || a.frames > kMaxFrames)
    throw UsageError{"--frames must be from 1 to " + std::to_string(kMaxFrames) + ", got " + std::to_string(a.frames)};
  if (a.frames > 1 && !valid_frame_pattern(a.out))
    throw UsageError{"an animation's -o needs one %d (or %04d) for the frame number, as in frame_%04d.png"};
  if (!(a.fps > 0) || !std::isfinite(a.fps)) throw UsageError{"--fps must be a positive number"};
  check_time(a.time);
  check_time(a.time + (a.frames - 1) / a.fps, "the last frame's time");
  std::vector<std::string> paths = output_paths(a);
  gl::Backend backend = parse_backend(a.backend);
  auto c = load(a.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  std::vector<double> values = param_values(s, a.sets);
  render::RenderSettings settings;
  GlslShader frag = emit_fragment(s, render::march_main(settings), {.scene_name = base_name(a.scene)});
  if (!within_budget(s, frag, a.shader_budget, true)) return kInputError;
  std::string vert = emit_vertex();
  if (!validated(frag.source, ShaderStage::Fragment) || !validated(vert, ShaderStage::Vertex)) return kInternal;
  auto first = open_or_say(paths[0]);  // an unwritable output is found before any GL work
  if (!first) return kInputError;
  auto ctx = open_gl(backend, a.verbose);
  if (!ctx) return kNoGl;
  for (size_t frame = 0; frame < paths.size(); ++frame) {
    auto out = frame == 0 ? std::move(first) : open_or_say(paths[frame]);
    if (!out) return kInputError;
    if (int rc = render_frame(*ctx, {*c, frag, vert, values, settings, w, h}, a, static_cast<int>(frame), paths[frame], *out)) return rc;
  }
  return kOk;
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
  if (!within_budget(s, frag, a.shader_budget, true)) return kInputError;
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
    report_driver_log(*c, frag, log);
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
