// libsdfc: render (include/sdfc/render.h), the steps of `sdfc render` for one
// frame: the scene's settings (knobs at their defaults, the scene's blocks),
// automatic framing without a camera block, the camera-relative drawn scene
// (relative.h, step_bounds.h), then the GL runtime or the CPU renderer.
#include "sdfc/render.h"

#include "api_internal.h"
#include "cpu.h"
#include "framing.h"
#include "gl_context.h"
#include "gl_draw.h"
#include "glsl_validate.h"
#include "instancing.h"
#include "knobs.h"
#include "relative.h"
#include "shader.h"
#include "shader_budget.h"
#include "step_bounds.h"

namespace sdfc {
namespace {

namespace r = sdf::render;

// What both backends draw: the scene about the render's origin, and the
// world settings of this frame.
struct Drawn {
  r::RenderSettings world;
  r::Vec3 origin{};
  sdf::Scene relative;
  sdf::FrameInputs in;
};

Drawn drawn(const sdf::Scene& s, const std::vector<double>& params, const RenderOptions& o) {
  sdf::FrameInputs in{.time = o.frame.time, .params = params};
  r::RenderSettings world = r::knob_settings(s, in, {});
  if (!world.camera_given) r::fit_settings(r::frame_scene(s, in, static_cast<double>(o.width) / o.height, world.camera), world);
  r::Vec3 origin = r::render_origin(world);
  return {.world = world, .origin = origin, .relative = r::drawn_scene(s, world, in, o.height, origin), .in = in};
}

Image image_of(sdf::Image img, std::string backend) {
  return {.error = {}, .width = img.width, .height = img.height, .rgba = std::move(img.rgba), .backend = std::move(backend)};
}

Image render_on_cpu(const Drawn& d, const RenderOptions& o) {
  r::CpuOptions co{.width = o.width, .height = o.height};
  std::optional<sdf::Image> img = r::render_cpu(d.relative, r::relative_settings(d.world, d.origin, d.relative), d.in, co);
  if (!img) return {.error = "the CPU render was cancelled"};
  return image_of(std::move(*img), "cpu");
}

// The shader checked before any GL work: within the hard shader budget (a
// larger map() would take minutes to compile on llvmpipe) and by glslang.
Image render_on_gl(const Drawn& d, const RenderOptions& o, const sdf::gl::Context& ctx) {
  r::RenderSettings s = r::relative_settings(d.world, d.origin, d.relative);
  uint32_t budget = r::instance_list_budget(s, &d.relative);
  sdf::InstancePlan plan = sdf::plan_instancing(d.relative, {.list_budget = budget});
  sdf::GlslShader frag = sdf::emit_fragment(d.relative, r::march_main(s, d.relative),
                                            {.scene_name = "scene", .instancing = &plan, .loop_budget = budget});
  sdf::BudgetCheck b = sdf::check_shader_budget(sdf::measure_shader(d.relative, frag));
  if (b.verdict == sdf::BudgetVerdict::OverHard) return {.error = sdf::budget_error(b)};
  if (sdf::GlslCheck c = sdf::validate_glsl(frag.source, sdf::ShaderStage::Fragment); !c.ok)
    return {.error = "internal error: glslang rejected the generated shader:\n" + c.log};
  std::string log;
  sdf::gl::Drawer drawer(ctx, sdf::emit_vertex(), frag.source, log);
  if (!drawer.ok()) return {.error = "internal error: the GL driver rejected the generated shader:\n" + log};
  sdf::FrameInputs f = d.in;
  f.setting = [&s](const sdf::UniformDecl& u) { return r::setting_value(s, u); };
  std::vector<sdf::UniformValue> values = sdf::host_uniforms(frag.interface, d.relative, f);
  auto img = drawer.render(frag.interface, values, {.width = o.width, .height = o.height, .tile = 256}, log);
  if (!img) return {.error = "internal error: the GL draw failed: " + log};
  return image_of(std::move(*img), ctx.describe());
}

std::string check_size(const RenderOptions& o) {
  long w = o.width, h = o.height;
  if (w < 1 || h < 1 || w > 16384 || h > 16384 || w * h > (64l << 20))
    return "the image size " + std::to_string(w) + "x" + std::to_string(h) +
           " is out of range: each side from 1 to 16384, at most 64 Mpixels in all";
  return {};
}

}  // namespace

Image render(const Scene& scene, const RenderOptions& options) {
  std::vector<double> params;
  std::string why = check_size(options);
  if (why.empty()) why = frame_values(scene, options.frame, params);
  if (!why.empty()) return {.error = why};
  Drawn d = drawn(*scene.impl().c.scene, params, options);
  if (!r::check_settings(d.world).empty()) return {.error = "the scene's render settings: " + r::check_settings(d.world)};
  if (options.backend == Backend::Cpu) return render_on_cpu(d, options);
  std::unique_ptr<sdf::gl::Context> ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (ctx) return render_on_gl(d, options, *ctx);
  if (options.backend == Backend::Auto) return render_on_cpu(d, options);
  return {.error = "no GL context could be made (" + why + ")"};
}

}  // namespace sdfc
