// sdfc_compile_bench: how llvmpipe's cold shader compile grows with the
// emitted shader. Generates scenes of growing size in three shapes (a union
// of n distinct spheres, a chain of n smooth unions of boxes, a max of n
// fbm calls), emits the render shader as `sdfc render` does (render/frame.h
// plan_frame, frame_shader), and times, with Mesa's on-disk shader cache
// disabled (MESA_SHADER_CACHE_DISABLE=true, set here before the GL context
// is made):
//   - glCompileShader + glLinkProgram alone (the GLSL front end and NIR);
//   - a fresh GL renderer's draw of a 16x16 image (render/renderer.h), which
//     compiles and links again and then draws: llvmpipe JITs the fragment
//     shader with LLVM at the first draw.
// Times are CPU seconds of the whole process (CLOCK_PROCESS_CPUTIME_ID), so
// other load on the machine changes them little, with the calling thread's
// share (CLOCK_THREAD_CPUTIME_ID: llvmpipe compiles on the thread that
// draws) and wall seconds beside them. Then fits log(time) against
// log(measure) for each measure of the shader (IR nodes, lines of map(),
// lines, bytes) and says which predicts the render's time best: the figures
// behind compiler/shader_budget.h.
//
//   build/tests/sdfc_compile_bench [--large] [--family spheres|smooth|fbm] [--sizes N,N,...]
//
// --large adds the sizes that take minutes (1000 spheres, 30 fbm calls: a minute or two each).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "compile.h"
#include "frame.h"
#include "gl_context.h"
#include "glsl.h"
#include "renderer.h"
#include "shader_budget.h"

namespace {

double clock_s(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct Times {
  double cpu = 0, thread = 0, wall = 0;
};

// Times f() in process CPU, thread CPU and wall seconds.
template <class F>
Times timed(F&& f) {
  double c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID), t0 = clock_s(CLOCK_THREAD_CPUTIME_ID), w0 = clock_s(CLOCK_MONOTONIC);
  f();
  return {clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0, clock_s(CLOCK_THREAD_CPUTIME_ID) - t0, clock_s(CLOCK_MONOTONIC) - w0};
}

// The scene of one family at size n: n distinct parts, placed apart.
std::string scene_text(const std::string& family, int n) {
  std::string N = std::to_string(n);
  std::string place = "vec3(sin(i * 1.3) * 2, cos(i * 0.7) * 2, sin(i * 0.37) * 2)";
  if (family == "spheres") return "scene = union(for i in 0.." + N + " { translate(sphere(0.05 + 0.0001 * i), " + place + ") })\n";
  if (family == "smooth")
    return "scene = smooth_union(for i in 0.." + N + " { translate(box(vec3(0.1 + 0.0001 * i)), " + place + ") }, k: 0.1)\n";
  return "scene = sphere(1) + 0.1 * max(for i in 0.." + N +
         " { fbm(p * (1 + 0.01 * i) + vec3(i * 0.37, i * 0.11, i * 0.23), 4) })\n";
}

struct Row {
  std::string family;
  int n = 0;
  sdf::ShaderSize size;
  Times link, render;
};

// Compiles and links the pair with the context's entry points, then deletes
// the program; false (with the log) when the driver rejects it.
bool compile_and_link(const sdf::gl::Api& gl, const std::string& vert, const std::string& frag) {
  GLuint prog = gl.CreateProgram();
  for (auto [stage, text] : {std::pair{GL_VERTEX_SHADER, &vert}, std::pair{GL_FRAGMENT_SHADER, &frag}}) {
    GLuint s = gl.CreateShader(stage);
    const char* src = text->c_str();
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    gl.AttachShader(prog, s);
    gl.DeleteShader(s);
  }
  gl.LinkProgram(prog);
  GLint ok = 0;
  gl.GetProgramiv(prog, GL_LINK_STATUS, &ok);
  gl.DeleteProgram(prog);
  return ok != 0;
}

Row measure(const sdf::gl::Context& ctx, const std::string& family, int n) {
  sdf::Compilation c = sdf::compile(family + ".sdf", scene_text(family, n));
  if (!c.scene) {
    std::fprintf(stderr, "sdfc_compile_bench: the %s scene of size %d does not compile\n", family.c_str(), n);
    std::exit(1);
  }
  // The shader of `sdfc render` at its default size (fbm's octaves for its
  // 720 rows) and default settings, no framing (render/frame.h); drawn over
  // 16x16, so that the draw costs little beside llvmpipe's JIT.
  const sdf::render::FramePlan plan =
      sdf::render::plan_frame(*c.scene, {.settings = sdf::render::RenderSettings{}, .frame_camera = false});
  sdf::render::FramePlan small = plan;
  small.request.width = small.request.height = 16;
  sdf::GlslShader frag = sdf::render::frame_shader(plan, plan.drawn_settings(plan.first), family).frag;
  std::string vert = sdf::emit_vertex();
  Row r{family, n, sdf::measure_shader(plan.drawn, frag), {}, {}};
  bool linked = false, drawn = false;
  r.link = timed([&] { linked = compile_and_link(ctx.api(), vert, frag.source); });
  // A fresh renderer: it compiles and links again, then draws (the shader
  // is emitted and checked by glslang before the clock).
  sdf::render::GlRenderer gl(small, {.scene_name = family, .shader_budget = 0});
  gl.attach(ctx);
  bool prepared = gl.prepare(small.first);
  r.render = timed([&] { drawn = prepared && gl.draw(small.first, small.inputs(0)).has_value(); });
  std::string log = gl.failure().message;
  if (!linked || !drawn) {
    std::fprintf(stderr, "sdfc_compile_bench: the driver rejected the %s shader of size %d: %s\n", family.c_str(), n,
                 log.c_str());
    std::exit(1);
  }
  return r;
}

// Least squares of log(y) on log(x): slope, intercept and the RMS residual
// (as a factor: 1.1 means typically 10% off).
struct Fit {
  double slope = 0, intercept = 0, rms_factor = 1;
  double at(double x) const { return std::exp(intercept) * std::pow(x, slope); }
};

Fit fit_loglog(const std::vector<double>& x, const std::vector<double>& y) {
  double n = static_cast<double>(x.size()), sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  Fit f;
  f.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  f.intercept = (sy - f.slope * sx) / n;
  double ss = 0;
  for (size_t i = 0; i < x.size(); ++i) ss += std::pow(std::log(y[i]) - std::log(f.at(x[i])), 2);
  f.rms_factor = std::exp(std::sqrt(ss / n));
  return f;
}

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> v;
  for (size_t at = 0; at < s.size();) {
    size_t comma = s.find(',', at);
    if (comma == std::string::npos) comma = s.size();
    v.push_back(std::max(1, std::atoi(s.substr(at, comma - at).c_str())));
    at = comma + 1;
  }
  return v;
}

// The sizes of each family: the default run stays under about three minutes
// of CPU on llvmpipe (2 cores).
std::vector<int> default_sizes(const std::string& family, bool large) {
  if (family == "spheres") return large ? std::vector<int>{10, 30, 100, 200, 300, 500, 1000}
                                        : std::vector<int>{10, 30, 100, 200, 300};
  if (family == "smooth") return large ? std::vector<int>{10, 30, 100, 200, 300} : std::vector<int>{10, 30, 100, 200};
  return large ? std::vector<int>{1, 2, 4, 8, 16, 30} : std::vector<int>{1, 2, 4, 8};
}

void print_fits(const std::vector<Row>& rows) {
  std::printf("\nFit of the render's process CPU seconds, t = C * measure^k, over the rows that took >= 0.5 s:\n\n");
  std::printf("| measure | k (all) | C (all) | typical error (all) | k spheres | k smooth | k fbm |\n|---|---:|---:|---:|---:|---:|---:|\n");
  using Get = double (*)(const Row&);
  std::pair<const char*, Get> measures[] = {
      {"IR nodes", [](const Row& r) { return double(r.size.nodes); }},
      {"lines of map()", [](const Row& r) { return double(r.size.map_lines); }},
      {"shader lines", [](const Row& r) { return double(r.size.lines); }},
      {"shader bytes", [](const Row& r) { return double(r.size.bytes); }},
      {"inlined lines", [](const Row& r) { return double(r.size.inlined_lines); }},
  };
  for (auto [name, get] : measures) {
    std::vector<double> x, y;
    std::string per_family;
    for (const char* fam : {"spheres", "smooth", "fbm"}) {
      std::vector<double> fx, fy;
      for (const Row& r : rows)
        if (r.render.cpu >= 0.5 && r.family == fam) fx.push_back(get(r)), fy.push_back(r.render.cpu);
      x.insert(x.end(), fx.begin(), fx.end());
      y.insert(y.end(), fy.begin(), fy.end());
      char buf[32];
      std::snprintf(buf, sizeof buf, fx.size() >= 2 ? " %.2f |" : " - |", fx.size() >= 2 ? fit_loglog(fx, fy).slope : 0.0);
      per_family += buf;
    }
    if (x.size() < 2) continue;
    Fit f = fit_loglog(x, y);
    std::printf("| %s | %.2f | %.3g | %.0f%% |%s\n", name, f.slope, std::exp(f.intercept), 100 * (f.rms_factor - 1),
                per_family.c_str());
  }
}

// The curve of compiler/shader_budget.h refitted to these rows: the
// exponent fixed, the coefficient by least squares in log space, and the
// sizes at which it passes 2 s and 60 s.
void print_budget_fit(const std::vector<Row>& rows) {
  double sum = 0, sum2 = 0, n = 0;
  for (const Row& r : rows) {
    if (r.render.cpu < 0.5) continue;
    double lc = std::log((r.render.cpu - sdf::kBaseSeconds) / double(r.size.map_calls)) -
                sdf::kExponent * std::log(double(r.size.inlined_lines));
    sum += lc, sum2 += lc * lc, n += 1;
  }
  if (n < 1) return;
  double c = std::exp(sum / n), err = std::exp(std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n))));
  auto lines_at = [&](double s) { return std::pow((s - sdf::kBaseSeconds) / (c * sdf::kRenderMapCalls), 1 / sdf::kExponent); };
  std::printf("\nAt the budget's exponent %.2f: t = %.2f + %.3g * map_calls * inlined_lines^%.2f (typically within a factor of %.2f); "
              "2 s at %.0f lines, 60 s at %.0f lines. compiler/shader_budget.h has C = %.3g, soft %zu, hard %zu.\n",
              sdf::kExponent, sdf::kBaseSeconds, c, sdf::kExponent, err, lines_at(2), lines_at(60), sdf::kCoefficient,
              sdf::kSoftInlinedLines, sdf::kHardInlinedLines);
}

}  // namespace

int main(int argc, char** argv) {
  bool large = false;
  std::vector<std::string> families = {"spheres", "smooth", "fbm"};
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--large") large = true;
    else if (a == "--family" && i + 1 < argc) families = {argv[++i]};
    else if (a == "--sizes" && i + 1 < argc) sizes = parse_sizes(argv[++i]);
    else {
      std::fprintf(stderr, "usage: sdfc_compile_bench [--large] [--family spheres|smooth|fbm] [--sizes N,N,...]\n");
      return 2;
    }
  }
  // Cold compiles only: Mesa would otherwise answer a repeated shader from
  // ~/.cache/mesa_shader_cache about 50x faster.
  setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  std::string why;
  auto ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (!ctx) {
    std::fprintf(stderr, "sdfc_compile_bench: no GL context: %s\n", why.c_str());
    return 3;
  }
  std::printf("sdfc_compile_bench: %s; MESA_SHADER_CACHE_DISABLE=true; render at 16x16\n\n", ctx->describe().c_str());
  std::printf("| scene | n | IR nodes | map() lines | inlined lines | shader lines | bytes | compile+link CPU s | render CPU s | of it on the calling thread | render wall s | budget estimate s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<Row> rows;
  for (const std::string& fam : families)
    for (int n : sizes.empty() ? default_sizes(fam, large) : sizes) {
      Row r = measure(*ctx, fam, n);
      rows.push_back(r);
      std::printf("| %s | %d | %zu | %zu | %zu | %zu | %zu | %.2f | %.2f | %.0f%% | %.2f | %.2f |\n", fam.c_str(), n, r.size.nodes,
                  r.size.map_lines, r.size.inlined_lines, r.size.lines, r.size.bytes, r.link.cpu, r.render.cpu,
                  100 * r.render.thread / r.render.cpu, r.render.wall, sdf::estimated_compile_seconds(r.size));
      std::fflush(stdout);
    }
  print_fits(rows);
  print_budget_fit(rows);
  return 0;
}
