// sdfc_render_bench: the GLSL backend and the headless runtime on every
// example, each drawn as `sdfc render` draws it (render/frame.h plan_frame,
// render/renderer.h) at the default settings, no framing: time from scene
// text to validated GLSL (lex, parse, check, plan the frame, emit, glslang),
// the shader's size, and render times at 640x360 and 1280x720 with the GL
// context the runtime picks (llvmpipe where there is no GPU). Each render is
// a fresh renderer's draw: the driver's compile and link, then the draw. The
// first render of a shader includes the driver's cold compile; the figure
// given is the median of --runs renders after it (the cold one is given
// apart).
// The second table sets the two backends of the renderer side by side at
// --size (default 640x360), default settings: GL ms per frame, the CPU
// backend's (render_cpu, every core) and their ratio, measured in the same
// run, mean and maximum steps per primary ray (the stats view) and field
// evaluations per pixel (the CPU backend's count: primary steps, normal
// taps, AO samples, shadow steps).
// --table presets (no GL needed, not part of all): each example's render
// shader per GL preset (draft, default, high).
// --table shaders (no GL needed, not part of all): each example's render
// shader (the scene's settings, fbm's level of detail at --size) in bytes
// and lines with every term on and with each switched off alone.
//
//   build/tests/sdfc_render_bench [--runs R] [--table front|backends|shaders|all] [--size WxH] [EXAMPLE...]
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

#include "compile.h"
#include "frame.h"
#include "gl_context.h"
#include "glsl_validate.h"
#include "knobs.h"
#include "renderer.h"

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

// As `sdfc render` draws the scene (render/frame.h) at these world settings
// as they are (no framing), at w x h.
sdf::render::FramePlan plan_of(const sdf::Scene& world, const sdf::render::RenderSettings& settings, int w, int h) {
  return sdf::render::plan_frame(world, {.width = w, .height = h, .settings = settings, .frame_camera = false});
}

// One GL draw of the plan's frame at these settings by a fresh renderer, so
// the driver's compile and link are in every figure as in the first; the
// shader is emitted and checked by glslang before the clock starts. The
// milliseconds, and the image in *img when given; exits when it fails.
double timed_gl(const sdf::gl::Context& ctx, const sdf::render::FramePlan& plan, const sdf::render::RenderSettings& st,
                const std::string& name, sdf::Image* img = nullptr) {
  sdf::render::GlRenderer r(plan, {.shader_budget = 0});
  r.attach(ctx);
  std::optional<sdf::Image> out;
  Clock::time_point t0{};
  if (r.prepare(st)) {
    t0 = Clock::now();
    out = r.draw(st, plan.inputs(0));
  }
  double ms = ms_since(t0);
  if (!out) {
    std::fprintf(stderr, "sdfc_render_bench: %s: %s\n", name.c_str(), r.failure().message.c_str());
    std::exit(1);
  }
  if (img) *img = std::move(*out);
  return ms;
}

// GL against the CPU backend on one example, one table row.
void backends_row(const sdf::gl::Context& ctx, const std::string& name, const std::string& text, int runs, int w, int h) {
  sdf::Compilation c = sdf::compile(name + ".sdf", text);
  if (!c.scene) {
    std::fprintf(stderr, "sdfc_render_bench: %s does not compile\n", name.c_str());
    std::exit(1);
  }
  const sdf::render::FramePlan plan = plan_of(*c.scene, sdf::render::RenderSettings{}, w, h);
  sdf::render::RenderSettings stats = plan.first;
  stats.view = sdf::render::View::Stats;
  sdf::Image stats_img;
  timed_gl(ctx, plan, stats, name, &stats_img);
  sdf::render::RenderStats st = sdf::render::stats_of(stats_img.rgba);
  timed_gl(ctx, plan, plan.first, name);  // the driver's compile
  std::vector<double> gl_ms, cpu_ms;
  sdf::render::CpuCounters counters;
  sdf::render::CpuRenderer cpu(plan, {.counters = &counters});
  for (int r = 0; r < runs; ++r) {
    gl_ms.push_back(timed_gl(ctx, plan, plan.first, name));
    auto t0 = Clock::now();
    cpu.draw(plan.first, plan.inputs(0));
    cpu_ms.push_back(ms_since(t0));
  }
  double g = median(gl_ms), k = median(cpu_ms), px = double(w) * double(h);
  std::printf("| %s | %.1f | %.1f | %.2f | %.1f | %d | %.1f |\n", name.c_str(), g, k, k / g, double(st.total_steps) / px,
              st.max_steps, double(counters.field_evals) / px);
  std::fflush(stdout);
}

// The size of the render shader of the scene at these world settings, as
// the example draws it at h rows (the width does not change the shader):
// " bytes (lines) |".
void print_shader_size(const sdf::Scene& s, const sdf::render::RenderSettings& r, int h) {
  sdf::render::FramePlan plan = plan_of(s, r, h, h);
  sdf::GlslShader g = sdf::render::frame_shader(plan, plan.drawn_settings(plan.first), "scene").frag;
  std::printf(" %zu (%zu) |", g.source.size(), g.line_node.size());
}

// One row of --table shaders: the render shader's size as the example
// draws it, all terms on, then each off alone, then all off.
void shaders_row(const std::string& name, const std::string& text, int h) {
  sdf::Compilation c = sdf::compile(name + ".sdf", text);
  if (!c.scene) return;
  const sdf::Scene& s = *c.scene;
  const sdf::render::RenderSettings base = sdf::render::scene_settings(s);
  using Off = void (*)(sdf::render::RenderSettings&);
  const Off offs[] = {
      [](sdf::render::RenderSettings&) {},
      [](sdf::render::RenderSettings& r) { r.lighting.ao = false; },
      [](sdf::render::RenderSettings& r) { r.lighting.shadows = false; },
      [](sdf::render::RenderSettings& r) { r.lighting.bump = false; },
      [](sdf::render::RenderSettings& r) { r.lighting.fog = false; },
      [](sdf::render::RenderSettings& r) { r.lighting.specular = false; },
      [](sdf::render::RenderSettings& r) { r.detail.max_octaves = 0; },
      [](sdf::render::RenderSettings& r) {
        r.lighting.ao = r.lighting.shadows = r.lighting.bump = r.lighting.fog = r.lighting.specular = false;
        r.detail.max_octaves = 0;
      }};
  std::printf("| %s |", name.c_str());
  for (Off off : offs) {
    sdf::render::RenderSettings r = base;
    off(r);
    print_shader_size(s, r, h);
  }
  std::printf("\n");
}

std::string example_text(const std::filesystem::path& dir, const std::string& name) {
  std::ifstream f(dir / (name + ".sdf"));
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// One row of --table presets: the render shader's size under each preset
// that draws on GL (knobs.h), the scene's own render block kept.
void presets_row(const std::string& name, const std::string& text, int h) {
  sdf::Compilation c = sdf::compile(name + ".sdf", text);
  if (!c.scene) return;
  const sdf::Scene& s = *c.scene;
  sdf::FrameInputs in;
  for (const sdf::ParamInfo& p : s.params) in.params.push_back(p.value);
  std::printf("| %s |", name.c_str());
  for (auto q : {sdf::render::Quality::Draft, sdf::render::Quality::Default, sdf::render::Quality::High}) {
    print_shader_size(s, sdf::render::knob_settings(s, in, {.quality = q, .sets = {}}), h);
  }
  std::printf("\n");
}

// One row of the front table: scene text to validated GLSL, then the GL
// renders at 640x360 (the first one cold) and 1280x720.
void front_row(const sdf::gl::Context& ctx, const std::string& name, const std::string& text, int runs) {
  std::optional<sdf::Compilation> c;
  std::optional<sdf::render::FramePlan> small;
  size_t bytes = 0;
  std::vector<double> front;
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    c = sdf::compile(name + ".sdf", text);
    if (!c->scene) {
      std::fprintf(stderr, "sdfc_render_bench: %s does not compile\n", name.c_str());
      std::exit(1);
    }
    small = plan_of(*c->scene, {}, 640, 360);
    sdf::GlslShader frag = sdf::render::frame_shader(*small, small->drawn_settings(small->first), name + ".sdf").frag;
    if (!sdf::validate_glsl(frag.source, sdf::ShaderStage::Fragment).ok) {
      std::fprintf(stderr, "sdfc_render_bench: glslang rejects %s\n", name.c_str());
      std::exit(1);
    }
    front.push_back(ms_since(t0));
    bytes = frag.source.size();
  }
  const sdf::render::FramePlan large = plan_of(*c->scene, {}, 1280, 720);
  double cold = timed_gl(ctx, *small, small->first, name);
  std::vector<double> small_ms, large_ms;
  for (int r = 0; r < runs; ++r) small_ms.push_back(timed_gl(ctx, *small, small->first, name));
  for (int r = 0; r < runs; ++r) large_ms.push_back(timed_gl(ctx, large, large.first, name));
  std::printf("| %s | %.2f | %zu | %.1f | %.1f | %.1f |\n", name.c_str(), median(front), bytes, cold, median(small_ms),
              median(large_ms));
  std::fflush(stdout);
}

int main(int argc, char** argv) {
  int runs = 5, bw = 640, bh = 360;
  std::string table = "all";
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--table" && i + 1 < argc) table = argv[++i];
    else if (a == "--size" && i + 1 < argc && std::sscanf(argv[i + 1], "%dx%d", &bw, &bh) == 2) ++i;
    else names.push_back(a);
  }
  namespace fs = std::filesystem;
  fs::path dir = fs::path(SDFC_SOURCE_DIR) / "examples";
  if (names.empty())
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".sdf") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());

  if (table == "presets") {
    std::printf("Render shader bytes (lines) per example and preset, fbm LOD at %d rows:\n\n", bh);
    std::printf("| example | draft | default | high |\n|---|---:|---:|---:|\n");
    for (const std::string& name : names) presets_row(name, example_text(dir, name), bh);
    return 0;
  }
  if (table == "shaders") {
    std::printf("Render shader bytes (lines) per example, scene settings, fbm LOD at %d rows:\n\n", bh);
    std::printf("| example | all on | AO off | shadows off | bump off | fog off | specular off | octaves 0 | all off |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const std::string& name : names) shaders_row(name, example_text(dir, name), bh);
    return 0;
  }
  std::string why;
  auto ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (!ctx) {
    std::fprintf(stderr, "sdfc_render_bench: no GL context: %s\n", why.c_str());
    return 3;
  }
  std::printf("sdfc_render_bench: %s; %u hardware threads; medians of %d runs\n\n", ctx->describe().c_str(),
              std::thread::hardware_concurrency(), runs);
  // The front table first: its cold render compiles the shader that the
  // backends table draws too (Mesa's shader cache would have it after).
  if (table == "front" || table == "all") {
    std::printf("| example | text -> validated GLSL ms | shader bytes | 640x360 ms (cold) | 640x360 ms | 1280x720 ms |\n");
    std::printf("|---|---:|---:|---:|---:|---:|\n");
    for (const std::string& name : names) front_row(*ctx, name, example_text(dir, name), runs);
    std::printf("\n");
  }
  if (table == "backends" || table == "all") {
    std::printf("Backends at %dx%d, default settings:\n\n", bw, bh);
    std::printf("| example | GL ms | CPU ms | CPU / GL | mean steps | max steps | field evals / pixel |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
    for (const std::string& name : names) backends_row(*ctx, name, example_text(dir, name), runs, bw, bh);
  }
  return 0;
}
