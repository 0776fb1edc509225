// sdfc_loop_bench: where a loop should stay a loop in the shader (issue 12).
// For loops of n trips, emits the render shader twice, unrolled (the loop
// budget 0: glsl.h GlslOptions::loop_budget) and rolled (compiler/reroll.h,
// budget unlimited, every match rolled whatever its size), and gives the GLSL lines, the inlined lines of map()
// (shader_budget.h) and llvmpipe's cold compile with Mesa's shader cache
// disabled (MESA_SHADER_CACHE_DISABLE=true, set here): compile + link and a
// 16x16 render (which compiles again and JITs at the first draw), in CPU
// seconds of the whole process. Two loops:
//   - sum: metaballs, -log(sum(for i in 0..n { exp(-4 * |p - c_i|) })) / 4,
//     three per-trip constants, about 14 lines a trip;
//   - state: a loop carrying four scalars (x, y, z and a done flag) built as
//     an IR by hand (the shape the iterate construct records: state
//     flattened to scalars, state' = state + (new - state)(1 - done)),
//     about 22 lines a trip.
// It also prints the render's own loop budget at the default settings
// (render/shader.h instance_list_budget): the trips a rolled loop may have
// in a render before llvmpipe's 65,535-iteration limit would cut it.
//
// The draw column is the CPU seconds of a 160x160 render less the 16x16
// one's (both compile cold): what the loop costs per pixel, roughly (noisy
// where it is small beside the compile).
//
//   build/tests/sdfc_loop_bench [--family sum|state] [--sizes N,N,...]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "compile.h"
#include "gl_context.h"
#include "gl_draw.h"
#include "glsl.h"
#include "host_uniforms.h"
#include "shader.h"
#include "shader_budget.h"

namespace {

double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

sdf::Scene sum_scene(int n) {
  std::string text = "scene = -log(sum(for i in 0.." + std::to_string(n) +
                     " { exp(-4 * length(p - vec3(sin(i * 1.3) * 2, cos(i * 0.7) * 2, sin(i * 0.37) * 2))) })) / 4\n";
  sdf::Compilation c = sdf::compile("sum.sdf", text);
  if (!c.scene) {
    std::fprintf(stderr, "sdfc_loop_bench: the sum scene of %d trips does not compile\n", n);
    std::exit(1);
  }
  return *c.scene;
}

// The state loop of the header, n trips, as a compacted scene.
sdf::Scene state_scene(int n) {
  using sdf::Op;
  sdf::Ir ir;
  sdf::NodeId px = ir.input(Op::X), py = ir.input(Op::Y), pz = ir.input(Op::Z);
  std::vector<sdf::NodeId> st{px, py, pz, ir.constant(0)};
  sdf::Ir::LoopMark mark{{st}};
  auto mul = [&](sdf::NodeId a, sdf::NodeId b) { return ir.make(Op::Mul, a, b); };
  auto add = [&](sdf::NodeId a, sdf::NodeId b) { return ir.make(Op::Add, a, b); };
  auto sub = [&](sdf::NodeId a, sdf::NodeId b) { return ir.make(Op::Sub, a, b); };
  for (int k = 0; k < n; ++k) {
    sdf::NodeId c = ir.constant(0.9 + 0.1 * std::sin(k)), x = st[0], y = st[1], z = st[2];
    sdf::NodeId r2 = add(add(mul(x, x), mul(y, y)), mul(z, z));
    sdf::NodeId done = ir.make(Op::Max, st[3], ir.make(Op::Step, ir.constant(4), r2));
    sdf::NodeId keep = sub(ir.constant(1), done);
    sdf::NodeId nx = add(mul(mul(x, y), c), px), ny = add(ir.make(Op::Sin, sub(y, z)), py);
    sdf::NodeId nz = add(mul(ir.make(Op::Abs, z), ir.constant(0.5)), mul(pz, c));
    auto blend = [&](sdf::NodeId old, sdf::NodeId now) { return add(old, mul(sub(now, old), keep)); };
    st = {blend(x, nx), blend(y, ny), blend(z, nz), done};
    mark.boundary.push_back(st);
  }
  ir.mark_loop(mark);
  std::vector<sdf::NodeId> roots{sub(ir.make(Op::Sqrt, add(add(mul(st[0], st[0]), mul(st[1], st[1])), mul(st[2], st[2]))),
                                     ir.constant(1))};
  sdf::Scene s{.ir = ir.compact(roots), .roots = {sdf::Root{.name = "distance", .nodes = {roots[0], 0, 0}}}, .params = {},
               .node_span = {}};
  s.node_span.assign(s.ir.size(), sdf::Span{0, 0});
  return s;
}

struct Measured {
  sdf::ShaderSize size;
  uint64_t rolled = 0;
  double link = 0, render = 0, draw = 0;
};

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

Measured measure(const sdf::gl::Context& ctx, const sdf::Scene& scene, uint64_t budget) {
  const sdf::render::RenderSettings settings;
  sdf::GlslShader frag = sdf::emit_fragment(scene, sdf::render::march_main(settings), {.loop_budget = budget, .roll_min_lines = 0});
  std::string vert = sdf::emit_vertex(), log;
  sdf::FrameInputs in{.setting = [&](const sdf::UniformDecl& d) { return sdf::render::setting_value(settings, d); }};
  std::vector<sdf::UniformValue> values = sdf::host_uniforms(frag.interface, scene, in);
  Measured m{.size = sdf::measure_shader(scene, frag), .rolled = frag.rolled_iterations};
  double t0 = cpu_s();
  bool linked = compile_and_link(ctx.api(), vert, frag.source);
  double t1 = cpu_s();
  bool drawn = sdf::gl::render(ctx, vert, {frag.source, frag.interface, values}, {.width = 16, .height = 16, .tile = 256}, log)
                   .has_value();
  double t2 = cpu_s();
  drawn = drawn && sdf::gl::render(ctx, vert, {frag.source, frag.interface, values}, {.width = 160, .height = 160, .tile = 256}, log)
                       .has_value();
  m.link = t1 - t0, m.render = t2 - t1, m.draw = std::max(0.0, cpu_s() - t2 - m.render);
  if (!linked || !drawn) {
    std::fprintf(stderr, "sdfc_loop_bench: the driver rejected a shader: %s\n", log.c_str());
    std::exit(1);
  }
  return m;
}

std::vector<int> parse_sizes(const std::string& s) {
  std::vector<int> v;
  for (size_t at = 0; at < s.size();) {
    size_t comma = s.find(',', at);
    if (comma == std::string::npos) comma = s.size();
    v.push_back(std::max(2, std::atoi(s.substr(at, comma - at).c_str())));
    at = comma + 1;
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> families = {"sum", "state"};
  std::vector<int> sizes = {4, 8, 16, 32, 64, 256, 1024};
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--family" && i + 1 < argc) families = {argv[++i]};
    else if (a == "--sizes" && i + 1 < argc) sizes = parse_sizes(argv[++i]);
    else {
      std::fprintf(stderr, "usage: sdfc_loop_bench [--family sum|state] [--sizes N,N,...]\n");
      return 2;
    }
  }
  setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  std::string why;
  auto ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (!ctx) {
    std::fprintf(stderr, "sdfc_loop_bench: no GL context: %s\n", why.c_str());
    return 3;
  }
  const sdf::render::RenderSettings defaults;
  std::printf("sdfc_loop_bench: %s; MESA_SHADER_CACHE_DISABLE=true; render at 16x16; the render's loop budget at the default "
              "settings: %u iterations per map() call\n\n",
              ctx->describe().c_str(), sdf::render::instance_list_budget(defaults));
  std::printf("| loop | trips | unrolled: lines | inlined | compile+link s | render s | draw s | rolled: lines | inlined | "
              "compile+link s | render s | draw s | render ratio |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& fam : families)
    for (int n : sizes) {
      sdf::Scene s = fam == "sum" ? sum_scene(n) : state_scene(n);
      Measured u = measure(*ctx, s, 0), r = measure(*ctx, s, UINT64_MAX);
      std::printf("| %s | %d | %zu | %zu | %.2f | %.2f | %.2f | %zu | %zu | %.2f | %.2f | %.2f | %.2f%s |\n", fam.c_str(), n,
                  u.size.lines, u.size.inlined_lines, u.link, u.render, u.draw, r.size.lines, r.size.inlined_lines, r.link,
                  r.render, r.draw, r.render / u.render, r.rolled ? "" : " (not rolled)");
      std::fflush(stdout);
    }
  return 0;
}
