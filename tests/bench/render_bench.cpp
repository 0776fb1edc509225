// sdfc_render_bench: the GLSL backend and the headless runtime on every
// example: time from scene text to validated GLSL (lex, parse, check, emit,
// glslang), the shader's size, and render times at 640x360 and 1280x720 with
// the GL context the runtime picks (llvmpipe where there is no GPU). The
// first render of a shader includes the driver's compile; the figure given is
// the median of --runs renders after it (the cold one is given apart).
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
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "compile.h"
#include "gl_context.h"
#include "glsl.h"
#include "glsl_validate.h"
#include "gl_draw.h"
#include "host_uniforms.h"
#include "cpu.h"
#include "detail.h"
#include "knobs.h"
#include "relative.h"
#include "step_bounds.h"
#include "scene_settings.h"
#include "shader.h"

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

// GL against the CPU backend on one example, one table row.
void backends_row(const sdf::gl::Context& ctx, const std::string& name, const std::string& text, int runs, int w, int h) {
  sdf::Compilation c = sdf::compile(name + ".sdf", text);
  if (!c.scene) {
    std::fprintf(stderr, "sdfc_render_bench: %s does not compile\n", name.c_str());
    std::exit(1);
  }
  // As `sdfc render` draws it: about the render's origin, within its reach
  // (render/relative.h).
  sdf::render::RenderSettings world;
  sdf::render::Vec3 o = sdf::render::render_origin(world);
  const sdf::Scene s = sdf::render::drawn_scene(*c.scene, world, {}, 360, o);
  sdf::render::RenderSettings shaded = sdf::render::relative_settings(world, o, s), stats = shaded;
  stats.view = sdf::render::View::Stats;
  auto frame = [&](const sdf::render::RenderSettings& st) {
    sdf::FrameInputs in{.setting = [st](const sdf::UniformDecl& d) { return sdf::render::setting_value(st, d); }};
    for (const sdf::ParamInfo& p : s.params) in.params.push_back(p.value);
    return in;
  };
  auto gl_render = [&](const sdf::render::RenderSettings& st) {
    sdf::GlslShader frag = sdf::emit_fragment(s, sdf::render::march_main(st, s));
    std::vector<sdf::UniformValue> u = sdf::host_uniforms(frag.interface, s, frame(st));
    std::string log;
    auto img = sdf::gl::render(ctx, sdf::emit_vertex(), {frag.source, frag.interface, u}, {.width = w, .height = h}, log);
    if (!img) {
      std::fprintf(stderr, "sdfc_render_bench: %s: %s\n", name.c_str(), log.c_str());
      std::exit(1);
    }
    return *img;
  };
  sdf::render::RenderStats st = sdf::render::stats_of(gl_render(stats).rgba);
  gl_render(shaded);  // the driver's compile
  std::vector<double> gl_ms, cpu_ms;
  sdf::render::CpuCounters counters;
  sdf::FrameInputs in = frame(shaded);
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    gl_render(shaded);
    gl_ms.push_back(ms_since(t0));
    t0 = Clock::now();
    sdf::render::render_cpu(s, shaded, in, {.width = w, .height = h, .counters = &counters});
    cpu_ms.push_back(ms_since(t0));
  }
  double g = median(gl_ms), k = median(cpu_ms), px = double(w) * double(h);
  std::printf("| %s | %.1f | %.1f | %.2f | %.1f | %d | %.1f |\n", name.c_str(), g, k, k / g, double(st.total_steps) / px,
              st.max_steps, double(counters.field_evals) / px);
  std::fflush(stdout);
}

// One row of --table shaders: the render shader's size as the example
// draws it, all terms on, then each off alone, then all off.
void shaders_row(const std::string& name, const std::string& text, int h) {
  sdf::Compilation c = sdf::compile(name + ".sdf", text);
  if (!c.scene) return;
  const sdf::Scene& s = *c.scene;
  sdf::FrameInputs in;
  for (const sdf::ParamInfo& p : s.params) in.params.push_back(p.value);
  sdf::render::RenderSettings base;
  sdf::render::apply_scene_blocks(s, in, base);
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
    sdf::Scene d = sdf::render::detail_scene(s, r, h, in);
    sdf::GlslShader g = sdf::emit_fragment(d, sdf::render::march_main(r, d));
    std::printf(" %zu (%zu) |", g.source.size(), g.line_node.size());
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
    sdf::render::RenderSettings r = sdf::render::knob_settings(s, in, {.quality = q, .sets = {}});
    sdf::Scene d = sdf::render::detail_scene(s, r, h, in);
    sdf::GlslShader g = sdf::emit_fragment(d, sdf::render::march_main(r, d));
    std::printf(" %zu (%zu) |", g.source.size(), g.line_node.size());
  }
  std::printf("\n");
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
  if (table == "backends" || table == "all") {
    std::printf("Backends at %dx%d, default settings:\n\n", bw, bh);
    std::printf("| example | GL ms | CPU ms | CPU / GL | mean steps | max steps | field evals / pixel |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
    for (const std::string& name : names) backends_row(*ctx, name, example_text(dir, name), runs, bw, bh);
    std::printf("\n");
  }
  if (table != "front" && table != "all") return 0;
  std::printf("| example | text -> validated GLSL ms | shader bytes | 640x360 ms (cold) | 640x360 ms | 1280x720 ms |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  std::string vert = sdf::emit_vertex();
  for (const std::string& name : names) {
    std::string text = example_text(dir, name);
    sdf::GlslShader frag;
    std::vector<double> front;
    std::vector<sdf::UniformValue> u;
    const sdf::render::RenderSettings settings;
    for (int r = 0; r < runs; ++r) {
      auto t0 = Clock::now();
      sdf::Compilation c = sdf::compile(name + ".sdf", text);
      if (!c.scene) {
        std::fprintf(stderr, "sdfc_render_bench: %s does not compile\n", name.c_str());
        return 1;
      }
      frag = sdf::emit_fragment(*c.scene, sdf::render::march_main(settings), {.scene_name = name + ".sdf"});
      if (!sdf::validate_glsl(frag.source, sdf::ShaderStage::Fragment).ok) {
        std::fprintf(stderr, "sdfc_render_bench: glslang rejects %s\n", name.c_str());
        return 1;
      }
      front.push_back(ms_since(t0));
      sdf::FrameInputs in{.setting = [&](const sdf::UniformDecl& d) { return sdf::render::setting_value(settings, d); }};
      for (const sdf::ParamInfo& p : c.scene->params) in.params.push_back(p.value);
      u = sdf::host_uniforms(frag.interface, *c.scene, in);
    }
    auto time_render = [&](int w, int h) {
      std::string log;
      auto t0 = Clock::now();
      auto img = sdf::gl::render(*ctx, vert, {frag.source, frag.interface, u}, {.width = w, .height = h, .tile = 256}, log);
      if (!img) {
        std::fprintf(stderr, "sdfc_render_bench: %s: %s\n", name.c_str(), log.c_str());
        std::exit(1);
      }
      return ms_since(t0);
    };
    double cold = time_render(640, 360);
    std::vector<double> small, large;
    for (int r = 0; r < runs; ++r) small.push_back(time_render(640, 360));
    for (int r = 0; r < runs; ++r) large.push_back(time_render(1280, 720));
    std::printf("| %s | %.2f | %zu | %.1f | %.1f | %.1f |\n", name.c_str(), median(front), frag.source.size(), cold, median(small),
                median(large));
    std::fflush(stdout);
  }
  return 0;
}
