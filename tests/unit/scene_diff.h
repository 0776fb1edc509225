// The checks of the generated-scene differential, shared by the unit test
// (scene_differential_test.cpp) and the fuzz target
// (tests/fuzz/fuzz_scene_differential.cpp): one scene's float and double
// interpreter, its probe shader and its CPU and GL renders compared. Each
// returns "" when they agree, else what disagrees, where. No gtest: the fuzz
// target links only the libraries.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "cpu.h"
#include "error_bound.h"
#include "frame.h"
#include "gl_draw.h"
#include "glsl.h"
#include "host_uniforms.h"
#include "renderer.h"
#include "scene_settings.h"
#include "shader.h"
#include "tape.h"

namespace sdf::test {

using Points3 = std::vector<std::array<double, 3>>;

// The origin, the axes, zeros of either sign, tiny and awkward points (where
// p.x = 0 takes pow(p.x, -1) and atan(p.y, p.x) to their edges), then
// random ones from a fixed seed.
inline Points3 differential_points() {
  Points3 pts = {{0, 0, 0},  {-0.0, 0, 0}, {1, 0, 0},     {0, 1, 0},     {0, 0, 1},
                 {-1, 0, 0}, {0, -1, 0},   {0, -0.0, -2}, {1e-30, 0, 0}, {0.5, -2.5, 3},
                 {2, 2, 2},  {0, 0.5, 0}};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  while (pts.size() < 32) pts.push_back({u(rng), u(rng), u(rng)});
  return pts;
}

// NaN, +inf, -inf or a finite number.
inline int value_class(double v) { return std::isnan(v) ? 0 : v == INFINITY ? 1 : v == -INFINITY ? 2 : 3; }

// The params at their defaults, t = 0, settings for the rest.
inline FrameInputs differential_frame(const Scene& s, const render::RenderSettings& settings) {
  FrameInputs in{.time = 0};
  in.params = s.param_defaults();
  in.setting = [settings](const UniformDecl& d) { return render::setting_value(settings, d); };
  return in;
}

// The float interpreter within the error bound (error_bound.h) of the double
// one wherever double is a number, and where that bound is finite the two
// agree on NaN-ness.
inline std::string interpreter_disagreement(const Scene& s, const Points3& pts) {
  std::string why = check_float_bound(s, pts).violation;
  if (!why.empty()) return why;
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  std::vector<double> params = s.param_defaults();
  ef.set_params(params);
  ed.set_params(params);
  for (auto [x, y, z] : pts) {
    float f = ef.eval_one(float(x), float(y), float(z));
    double d = ed.eval_one(x, y, z);
    if (std::isfinite(float_error_bound(s.ir, s.distance(), params, x, y, z, 0).error) && std::isnan(f) != std::isnan(d)) {
      char line[160];
      std::snprintf(line, sizeof line, "at (%g, %g, %g): float %.9g, double %.17g", x, y, z, double(f), d);
      return line;
    }
  }
  return "";
}

// The probe shader against the float interpreter at each point: the same
// class (NaN, +inf, -inf, finite), and finite values within the tolerance
// the table allows. Each GPU op is within gpu_ulps (at most 512, atan2) of
// float's own rounding, so (1 + 512) times the float error bound bounds the
// shader's distance from the double value, and that plus the float bound its
// distance from the float interpreter; 4e-6 absolute or 64 ULP of the result
// is the examples' floor (gl_test.cpp).
inline std::string probe_disagreement(const gl::Context& ctx, const Scene& s, const Points3& pts) {
  std::vector<float> xyz;
  for (auto [x, y, z] : pts) xyz.insert(xyz.end(), {float(x), float(y), float(z)});
  GlslShader frag = emit_fragment(s, gl::probe_main(false));
  std::vector<UniformValue> values = host_uniforms(frag.interface, s, differential_frame(s, {}));
  std::string log;
  auto gpu = gl::probe(ctx, emit_vertex(), {frag.source, frag.interface, values}, xyz, 1, log);
  if (!gpu || gpu->size() != pts.size()) return "the probe gave no distances: " + log;
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ef(tape);
  std::vector<double> params = s.param_defaults();
  ef.set_params(params);
  for (size_t i = 0; i < pts.size(); ++i) {
    auto [x, y, z] = pts[i];
    float cpu = ef.eval_one(float(x), float(y), float(z)), g = (*gpu)[i];
    float ulp = std::nextafter(std::fabs(cpu), INFINITY) - std::fabs(cpu);
    double bound = float_error_bound(s.ir, s.distance(), params, x, y, z, 0).error;
    double tol = std::max({4e-6, 64.0 * ulp, (1.0 + 512.0 + 1.0) * bound});
    if (value_class(g) == value_class(cpu) && (value_class(cpu) != 3 || std::fabs(double(g) - cpu) <= tol)) continue;
    char line[200];
    std::snprintf(line, sizeof line, "at (%g, %g, %g): shader %.9g, float interpreter %.9g (tolerance %.3g)", x, y, z,
                  double(g), double(cpu), tol);
    return line;
  }
  return "";
}

// The CPU renderer against the shader on a small image of the stats view,
// each as `sdfc render` draws it (the scene's own blocks, the default
// camera): the same number of
// non-finite pixels (a NaN field is an error at its pixel on both), and,
// with masks, the hit masks on all but 1% of the pixels (a ray grazing a
// surface may step across it on one side only). Masks may differ more where
// the field leaves an op's GPU domain along the rays (a rotation by
// pow(length(p), p.z) reaches sin of 1e7 near a 1e20 box: 46 of 960 pixels,
// the fuzz target's first finding), so the fuzz target checks the
// non-finite pixels alone.
inline std::string render_disagreement(const gl::Context& ctx, const Scene& s, bool masks = true, int w = 40,
                                       int h = 24) {
  render::RenderSettings settings = render::scene_settings(s);
  settings.view = render::View::Stats;
  // As `sdfc render` draws it (frame.h), the default camera not framed.
  render::FramePlan plan = render::plan_frame(s, {.width = w, .height = h, .settings = settings, .frame_camera = false});
  render::GlRenderer gl(plan, {.shader_budget = 0});
  gl.attach(ctx);
  auto gpu = gl.draw(plan.first, plan.inputs(0));
  auto cpu = render::CpuRenderer(plan).draw(plan.first, plan.inputs(0));
  if (!gpu || !cpu || gpu->rgba.size() != cpu->rgba.size()) return "no image: " + gl.failure().message;
  render::RenderStats g = render::stats_of(gpu->rgba), c = render::stats_of(cpu->rgba);
  if (g.non_finite != c.non_finite)
    return "non-finite pixels: shader " + std::to_string(g.non_finite) + ", CPU " + std::to_string(c.non_finite);
  size_t differ = 0, n = gpu->rgba.size() / 4;
  for (size_t i = 0; i < n; ++i)
    differ += ((gpu->rgba[4 * i + 2] ^ cpu->rgba[4 * i + 2]) & render::kPixelHit) != 0;
  if (masks && differ * 100 > n) return "hit masks differ on " + std::to_string(differ) + " of " + std::to_string(n) + " pixels";
  return "";
}

}  // namespace sdf::test
