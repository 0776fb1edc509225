// sdfc_render_bench: the GLSL backend and the headless runtime on every
// example: time from scene text to validated GLSL (lex, parse, check, emit,
// glslang), the shader's size, and render times at 640x360 and 1280x720 with
// the GL context the runtime picks (llvmpipe where there is no GPU). The
// first render of a shader includes the driver's compile; the figure given is
// the median of --runs renders after it (the cold one is given apart).
//
//   build/tests/sdfc_render_bench [--runs R] [EXAMPLE...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "compile.h"
#include "gl_context.h"
#include "glsl.h"
#include "glsl_validate.h"
#include "gl_draw.h"
#include "host_uniforms.h"
#include "shader.h"

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::vector<std::string> names;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else names.push_back(a);
  }
  namespace fs = std::filesystem;
  fs::path dir = fs::path(SDFC_SOURCE_DIR) / "examples";
  if (names.empty())
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".sdf") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());

  std::string why;
  auto ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (!ctx) {
    std::fprintf(stderr, "sdfc_render_bench: no GL context: %s\n", why.c_str());
    return 3;
  }
  std::printf("sdfc_render_bench: %s; medians of %d runs\n\n", ctx->describe().c_str(), runs);
  std::printf("| example | text -> validated GLSL ms | shader bytes | 640x360 ms (cold) | 640x360 ms | 1280x720 ms |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  std::string vert = sdf::emit_vertex();
  for (const std::string& name : names) {
    std::ifstream f(dir / (name + ".sdf"));
    std::stringstream ss;
    ss << f.rdbuf();
    std::string text = ss.str();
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
