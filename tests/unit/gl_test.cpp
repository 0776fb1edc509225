// The GPU side, on whatever GL context can be made (llvmpipe here and in CI):
// the probe shader's distances against the float interpreter on every example
// and every op, and rendered PNGs. Skipped, with a message, only where no GL
// context can be made at all.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <span>

#include "gl_context.h"
#include "gl_util.h"
#include "glsl.h"
#include "png_writer.h"
#include "gl_draw.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {


#define REQUIRE_GL()                                                              \
  if (!context()) GTEST_SKIP() << "no GL context can be made on this machine"



float ulp(float v) {
  v = std::fabs(v);
  return std::nextafter(v, INFINITY) - v;
}

// Random points in the scene's bounds, points pulled onto its surface by a
// few Newton steps on the CPU field, the same a hair either side, and the
// awkward ones: the origin, the axes, far away.
std::vector<float> test_points(const Scene& s, size_t n) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> ev(tape);
  ev.set_params(s.param_defaults());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  std::vector<float> xyz;
  auto push = [&](double x, double y, double z) { xyz.insert(xyz.end(), {float(x), float(y), float(z)}); };
  for (double a : {0.0, 1.0, -1.0, 100.0, -1e4})
    for (int axis = 0; axis < 3; ++axis) push(axis == 0 ? a : 0, axis == 1 ? a : 0, axis == 2 ? a : 0);
  while (xyz.size() / 3 < n) {
    double p[3] = {u(rng), u(rng), u(rng)};
    push(p[0], p[1], p[2]);
    for (int step = 0; step < 4; ++step) {
      double d = ev.eval_one(p[0], p[1], p[2]), g[3], h = 1e-4, gg = 0;
      for (int k = 0; k < 3; ++k) {
        double q[3] = {p[0], p[1], p[2]};
        q[k] += h;
        double up = ev.eval_one(q[0], q[1], q[2]);
        q[k] -= 2 * h;
        g[k] = (up - ev.eval_one(q[0], q[1], q[2])) / (2 * h);
        gg += g[k] * g[k];
      }
      if (!(gg > 1e-12) || !std::isfinite(d)) break;
      for (int k = 0; k < 3; ++k) p[k] -= d * g[k] / gg;
    }
    push(p[0], p[1], p[2]);
    push(p[0] + 1e-3, p[1], p[2]);
    push(p[0], p[1] - 1e-3, p[2]);
  }
  return xyz;
}

struct Agreement {
  double max_abs = 0, max_ulps = 0;
  size_t n = 0, over = 0;
};

// |gpu - cpu| <= max(abs_tol, k ulp(cpu)) point by point.
Agreement agree(const std::vector<float>& gpu, const std::vector<float>& cpu, double abs_tol, double k) {
  Agreement a;
  a.n = cpu.size();
  for (size_t i = 0; i < cpu.size() && i < gpu.size(); ++i) {
    double e = std::fabs(double(gpu[i]) - double(cpu[i]));
    if (std::isnan(gpu[i]) != std::isnan(cpu[i])) e = INFINITY;
    if (std::isnan(gpu[i]) && std::isnan(cpu[i])) e = 0;
    a.max_abs = std::max(a.max_abs, e);
    // ULPs mean little next to a zero: count them where the absolute bound does not already hold
    if (e > abs_tol) a.max_ulps = std::max(a.max_ulps, e / ulp(cpu[i]));
    if (e > std::max(abs_tol, k * ulp(cpu[i]))) ++a.over;
  }
  return a;
}

class GpuExample : public testing::TestWithParam<std::filesystem::path> {};

// Tolerance: + - * are correctly rounded in GLSL and on the CPU alike; the
// rest (sin, cos, exp, atan, pow on llvmpipe: 1 to 347 ULP) enter through
// intermediate values, so the bound is on the result: 4e-6 absolute (a
// hundred-thousandth of the scenes' unit size, far below a raymarcher's hit
// threshold) or 64 ULP of the distance.
TEST_P(GpuExample, ProbeAgreesWithTheInterpreter) {
  REQUIRE_GL();
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  std::vector<float> xyz = test_points(*c.scene, 10000);
  std::vector<float> gpu = gpu_distances(*c.scene, xyz), cpu = cpu_distances(*c.scene, xyz);
  ASSERT_EQ(gpu.size(), cpu.size());
  Agreement a = agree(gpu, cpu, 4e-6, 64);
  std::printf("[ largest GPU-CPU error ] %s: %zu points, %.3g absolute, %.3g ULP, %zu over\n",
              GetParam().filename().c_str(), a.n, a.max_abs, a.max_ulps, a.over);
  EXPECT_EQ(a.over, 0u);
}

TEST_P(GpuExample, RendersANonTrivialImageTheSameTwice) {
  REQUIRE_GL();
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  GlslShader frag = render_shader(*c.scene);
  std::vector<UniformValue> values = default_uniforms(*c.scene, frag);
  std::string log;
  gl::RenderOptions o{.width = 160, .height = 90, .tile = 64};
  auto a = gl::render(*context(), emit_vertex(), {frag.source, frag.interface, values}, o, log);
  auto b = gl::render(*context(), emit_vertex(), {frag.source, frag.interface, values}, o, log);
  ASSERT_TRUE(a && b) << log;
  EXPECT_EQ(a->rgba, b->rgba);
  std::set<uint32_t> colours;
  size_t magenta = 0;
  for (size_t i = 0; i < a->rgba.size(); i += 4) {
    colours.insert(uint32_t(a->rgba[i]) << 16 | uint32_t(a->rgba[i + 1]) << 8 | a->rgba[i + 2]);
    magenta += a->rgba[i] == 255 && a->rgba[i + 1] == 0 && a->rgba[i + 2] == 255;
  }
  EXPECT_GT(colours.size(), 50u);
  EXPECT_EQ(magenta, 0u) << "non-finite pixels";
}

INSTANTIATE_TEST_SUITE_P(Examples, GpuExample, testing::ValuesIn(files_under(source_dir() + "/examples", ".sdf")),
                         [](const auto& p) { return p.param.stem().string(); });

// Every op of the table on the GPU against the float interpreter, on ordinary
// and awkward inputs where GLSL defines the op (NaN and infinities are
// undefined in GLSL, so they are left out; denormals may be flushed).
TEST(GpuOps, EveryOpAgreesWithTheInterpreter) {
  REQUIRE_GL();
  const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, -2.5f, 3.0f, 100.0f, 1e20f, -1e20f, 0.1f, 7.25f, -0.75f, 1e-3f};
  std::vector<float> xyz;
  for (float a : special)
    for (float b : special) xyz.insert(xyz.end(), {a, b, 0.3f});
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-10, 10);
  for (int i = 0; i < 10000; ++i) xyz.insert(xyz.end(), {u(rng), u(rng), u(rng)});
  for (int i = 0; i < kOpCount; ++i) {
    const OpInfo& info = kOpInfo[i];
    if (info.leaf) continue;
    std::string name = info.name;
    Scene s{.ir = Ir{}, .roots = {{.name = "distance"}}, .params = {}, .node_span = {}};
    NodeId x = s.ir.input(Op::X), y = s.ir.input(Op::Y), z = s.ir.input(Op::Z);
    s.roots[0].nodes[0] = s.ir.make(static_cast<Op>(i), x, y, z);
    // keep to each op's GPU domain (ops.def): the CPU pins NaN outside it, GLSL leaves it undefined
    std::vector<float> pts;
    for (size_t k = 0; k < xyz.size(); k += 3)
      if (in_gpu_domain(static_cast<Op>(i), xyz[k], xyz[k + 1], xyz[k + 2]))
        pts.insert(pts.end(), {xyz[k], xyz[k + 1], xyz[k + 2]});
    std::vector<float> gpu = gpu_distances(s, pts), cpu = cpu_distances(s, pts);
    // within the op's GPU tolerance columns: 0 and 0 is the same bits (up to flushed denormals)
    double k = info.gpu_ulps, abs_tol = std::max(info.gpu_abs, 1e-37);
    Agreement a = agree(gpu, cpu, abs_tol, k);
    EXPECT_GT(a.n, 100u) << name << ": its GPU domain left too few points";
    std::printf("[ op %-6s ] %zu points: largest error %.3g absolute, %.3g ULP\n", name.c_str(), a.n, a.max_abs, a.max_ulps);
    EXPECT_EQ(a.over, 0u) << name;
  }
}

// The edges of every op, outside its GPU domain too: zeros of either sign,
// infinities, NaN, tiny and huge operands. GLSL leaves many of these undefined
// (pow(0, y <= 0), atan of a NaN), so ops.def pins each one and the sdf_
// helpers compute the pinned value. The shader and the float interpreter must
// give the same class (NaN, +inf, -inf, finite) everywhere, and where an
// operand is a zero, an infinity or a NaN and both are finite, values within
// the op's tolerance columns. (Large finite operands outside the domain, such
// as sin(1e20), may differ in value: the domain column says so.)
TEST(GpuOps, EdgesAgreeWithTheInterpreter) {
  REQUIRE_GL();
  const float edges[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, -2.5f, 3.0f, 1e-30f, 1e-40f, -1e-40f, 1e20f, -1e20f, 1e30f, -1e30f,
                         INFINITY, -INFINITY, NAN};
  auto special = [](float v) { return v == 0 || !std::isfinite(v) || std::fpclassify(v) == FP_SUBNORMAL; };
  auto kind = [](float v) { return std::isnan(v) ? 0 : v == INFINITY ? 1 : v == -INFINITY ? 2 : 3; };
  for (int i = 0; i < kOpCount; ++i) {
    const OpInfo& info = kOpInfo[i];
    if (info.leaf) continue;
    std::vector<float> xyz;
    for (float a : edges)
      for (float b : info.arity > 1 ? std::span(edges) : std::span(edges, 1))
        for (float c : info.arity > 2 ? std::span(edges) : std::span(edges, 1)) xyz.insert(xyz.end(), {a, b, c});
    Scene s{.ir = Ir{}, .roots = {{.name = "distance"}}, .params = {}, .node_span = {}};
    NodeId x = s.ir.input(Op::X), y = s.ir.input(Op::Y), z = s.ir.input(Op::Z);
    s.roots[0].nodes[0] = s.ir.make(static_cast<Op>(i), x, y, z);
    std::vector<float> gpu = gpu_distances(s, xyz), cpu = cpu_distances(s, xyz);
    ASSERT_EQ(gpu.size(), cpu.size()) << info.name;
    size_t wrong = 0;
    double abs_tol = std::max(info.gpu_abs, 1e-37);
    for (size_t k = 0; k < cpu.size(); ++k) {
      const float* o = &xyz[3 * k];
      bool edge = special(o[0]) || (info.arity > 1 && special(o[1])) || (info.arity > 2 && special(o[2]));
      bool ok = kind(gpu[k]) == kind(cpu[k]);
      if (ok && edge && std::isfinite(cpu[k]))
        ok = std::fabs(double(gpu[k]) - cpu[k]) <= std::max(abs_tol, info.gpu_ulps * ulp(cpu[k]));
      if (!ok && ++wrong <= 6)
        ADD_FAILURE() << info.name << "(" << o[0] << ", " << o[1] << ", " << o[2] << "): shader " << gpu[k]
                      << ", interpreter " << cpu[k];
    }
    EXPECT_EQ(wrong, 0u) << info.name << ": " << wrong << " of " << cpu.size() << " edge inputs disagree";
  }
}

// Each backend that can be made here computes the same distances.
TEST(GpuBackends, EveryAvailableBackendAgreesWithTheInterpreter) {
  REQUIRE_GL();
  Compilation c = compile_ok("scene = smooth_union(box(vec3(0.5)), sphere(0.7), k: 0.2) + 0.05 * noise(3 * p)\n");
  std::vector<float> xyz = test_points(*c.scene, 2000), cpu = cpu_distances(*c.scene, xyz);
  GlslShader frag = probe_shader(*c.scene);
  std::vector<UniformValue> values = default_uniforms(*c.scene, frag);
  int made = 0;
  for (gl::Backend b : {gl::Backend::EglDevice, gl::Backend::EglSurfaceless, gl::Backend::OsMesa}) {
    std::string why, log;
    auto ctx = gl::make_context(b, why);
    if (!ctx) {
      std::printf("[ backend ] %s: not here (%s)\n", gl::backend_name(b), why.c_str());
      continue;
    }
    ++made;
    auto d = gl::probe(*ctx, emit_vertex(), {frag.source, frag.interface, values}, xyz, 1, log);
    ASSERT_TRUE(d) << gl::backend_name(b) << ": " << log;
    Agreement a = agree(*d, cpu, 4e-6, 64);
    std::printf("[ backend ] %s: %s, largest error %.3g\n", gl::backend_name(b), ctx->describe().c_str(), a.max_abs);
    EXPECT_EQ(a.over, 0u) << gl::backend_name(b);
  }
  EXPECT_GE(made, 1);
  ASSERT_TRUE(context()->make_current());  // give the shared context back to the other tests
}

TEST(GpuOutput, PngIsEncodedWholeOrNotAtAll) {
  gl::Image img{4, 3, std::vector<uint8_t>(4 * 3 * 4, 200)};
  std::string bytes, why;
  ASSERT_TRUE(render::write_png(img, [&](std::string_view b) { return bytes.append(b), true; }, why)) << why;
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(bytes.compare(bytes.size() - 8, 4, "IEND"), 0);
  // a sink that refuses stops the encoding, and write_png says so
  size_t calls = 0;
  EXPECT_FALSE(render::write_png(img, [&](std::string_view) { return ++calls, false; }, why));
  EXPECT_EQ(calls, 1u);
}

}  // namespace
}  // namespace sdf::test
