// Helpers of the renderer's tests (render_cpu_test.cpp,
// render_lighting_test.cpp, far_origin_test.cpp): a scene rendered by the
// shader on GL and by the CPU renderer under the same settings, as the
// driver draws it (camera-relative), and image comparisons.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "cpu.h"
#include "frame.h"
#include "renderer.h"
#include "gl_context.h"
#include "gl_draw.h"
#include "detail.h"
#include "relative.h"
#include "shader.h"
#include "step_bounds.h"
#include "test_util.h"

namespace sdf::test {

inline gl::Context* render_context() {
  static std::string why;
  static std::unique_ptr<gl::Context> ctx = gl::make_context(gl::Backend::Auto, why);
  if (ctx) ctx->make_current();  // other test files make contexts of their own
  return ctx.get();
}

#define REQUIRE_RENDER_GL() \
  if (!render_context()) GTEST_SKIP() << "no GL context can be made on this machine"

// The probe shader's distances at the points (x, y, z triples) at time t,
// the scene's params at their defaults.
inline std::vector<float> gpu_probe(const Scene& s, const std::vector<float>& xyz, double time = 0) {
  std::string log;
  GlslShader frag = probe_shader(s);
  std::vector<UniformValue> values = default_uniforms(s, frag, time);
  auto d = gl::probe(*render_context(), emit_vertex(), {frag.source, frag.interface, values}, xyz, 1, log);
  EXPECT_TRUE(d) << log;
  return d ? *d : std::vector<float>();
}

inline FrameInputs frame_of(const Scene& s, const render::RenderSettings& settings, double time = 0) {
  FrameInputs in{.time = time};
  in.params = s.param_defaults();
  in.setting = [settings](const UniformDecl& d) { return render::setting_value(settings, d); };
  return in;
}

// A scene as the driver renders it: its plan (frame.h) at these world
// settings as given (no framing), camera-relative about the eye; fbm's
// octaves as a render at this height draws them (detail.h), one sample of a
// 64-row image when height is not given.
inline render::FramePlan plan_of(const Scene& world, const render::RenderSettings& settings, int width, int height,
                                 double time = 0) {
  return render::plan_frame(world, {.width = width, .height = height > 0 ? height : 64, .time = time,
                                    .settings = settings, .frame_camera = false});
}

// The scene and settings the renderer draws; plain, when relative is
// false, for the tests that show why camera-relative evaluation matters.
struct Drawn {
  Scene scene;
  render::RenderSettings settings;
};
inline Drawn as_drawn(const Scene& world, const render::RenderSettings& settings, bool relative, int height = 0) {
  if (!relative) return {world, settings};
  render::FramePlan plan = plan_of(world, settings, 64, height);
  return {plan.drawn, plan.drawn_settings(plan.first)};
}

// instanced false: the scene's large unions as straight-line code, the
// field the CPU renderer marches (it does not instance), for the tests that
// compare the two implementations of the march on one field; `sdfc render`
// instances them on GL.
// A render shader of scene s drawn at t = 0 with these settings, outside
// the Renderer: for the tests that draw what render never draws.
inline Image draw_shader(const Scene& s, const GlslShader& frag, const render::RenderSettings& settings, int w, int h) {
  std::vector<UniformValue> values = host_uniforms(frag.interface, s, frame_of(s, settings));
  std::string log;
  auto img = gl::render(*render_context(), emit_vertex(), {frag.source, frag.interface, values}, {.width = w, .height = h}, log);
  EXPECT_TRUE(img) << log;
  return img ? *img : Image{};
}

// One frame of a plan, drawn by GL (gpu) or the CPU renderer at these world
// settings and inputs: for the tests that draw frames other than the
// plan's first (an animation's later ones, another time).
inline Image draw_frame(const render::FramePlan& plan, const render::RenderSettings& world, const FrameInputs& in, bool gpu) {
  std::optional<Image> img;
  if (gpu) {
    render::GlRenderer r(plan, {.shader_budget = 0});
    r.attach(*render_context());
    img = r.draw(world, in);
    EXPECT_TRUE(img) << r.failure().message;
  } else {
    img = render::CpuRenderer(plan, {}).draw(world, in);
    EXPECT_TRUE(img);
  }
  return img ? *img : Image{};
}

inline Image gpu_image(const Scene& world, const render::RenderSettings& world_settings, int w, int h,
                       bool relative = true, bool instanced = true) {
  if (!relative) return draw_shader(world, emit_fragment(world, render::march_main(world_settings, world)), world_settings, w, h);
  render::FramePlan plan = plan_of(world, world_settings, w, h);
  if (!instanced) {
    render::RenderSettings drawn = plan.drawn_settings(plan.first);
    InstancePlan none;
    return draw_shader(plan.drawn, render::frame_shader(plan, drawn, "scene", &none).frag, drawn, w, h);
  }
  render::GlRenderer r(plan, {.shader_budget = 0});
  r.attach(*render_context());
  auto img = r.draw(plan.first, plan.inputs(0));
  EXPECT_TRUE(img) << r.failure().message;
  return img ? *img : Image{};
}

inline Image cpu_image(const Scene& world, const render::RenderSettings& world_settings, int w, int h,
                       render::CpuCounters* counters = nullptr, bool relative = true) {
  if (!relative) {
    auto img = render::render_cpu(world, world_settings, frame_of(world, world_settings),
                                  {.width = w, .height = h, .counters = counters});
    EXPECT_TRUE(img);
    return img ? *img : Image{};
  }
  render::FramePlan plan = plan_of(world, world_settings, w, h);
  render::CpuRenderer r(plan, {.counters = counters});
  auto img = r.draw(plan.first, plan.inputs(0));
  EXPECT_TRUE(img);
  return img ? *img : Image{};
}

// The share of pixels whose colour differs by more than 8/255 in a channel
// (1 when a has none): what the far-from-origin tests hold to 0.1%.
inline double differing(const Image& a, const Image& b) {
  size_t n = a.rgba.size() / 4, diff = 0;
  for (size_t i = 0; i < n && i * 4 + 3 < b.rgba.size(); ++i) {
    bool d = false;
    for (size_t c = 0; c < 3; ++c) d |= std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c])) > 8;
    diff += d;
  }
  return n ? double(diff) / double(n) : 1.0;
}

// PSNR over the RGB of the pixels where mask is true (all when empty); 99 dB
// when they are identical.
inline double psnr(const Image& a, const Image& b, const std::vector<bool>& mask = {}) {
  double se = 0;
  size_t n = 0;
  for (size_t i = 0; i + 3 < a.rgba.size() && i + 3 < b.rgba.size(); i += 4) {
    if (!mask.empty() && !mask[i / 4]) continue;
    for (size_t c = 0; c < 3; ++c) {
      double d = double(a.rgba[i + c]) - double(b.rgba[i + c]);
      se += d * d;
    }
    n += 3;
  }
  if (n == 0 || se == 0) return 99.0;
  return 10.0 * std::log10(255.0 * 255.0 / (se / double(n)));
}

struct Comparison {
  double mask_agree = 0;  // share of pixels whose hit bit agrees
  double psnr = 0;        // of the shaded images, on the pixels both hit
};

// gs, cs: stats views; gi, ci: the shaded images.
inline Comparison compare(const Image& gs, const Image& cs, const Image& gi, const Image& ci) {
  size_t n = gs.rgba.size() / 4, agree = 0;
  std::vector<bool> both(n, false);
  for (size_t i = 0; i < n && i * 4 < cs.rgba.size(); ++i) {
    bool g = gs.rgba[i * 4 + 2] & render::kPixelHit, c = cs.rgba[i * 4 + 2] & render::kPixelHit;
    agree += g == c;
    both[i] = g && c;
  }
  return {.mask_agree = n ? double(agree) / double(n) : 0, .psnr = psnr(gi, ci, both)};
}

}  // namespace sdf::test
