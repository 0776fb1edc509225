// libsdfc: render (include/sdfc/render.h), one frame as `sdfc render` draws
// it: the render layer's plan (render/frame.h: the scene's settings with the
// knobs at their defaults, framing without a camera block, the drawn scene)
// and its renderer (render/renderer.h: the GL runtime or the CPU).
#include "sdfc/render.h"

#include "api_internal.h"
#include "frame.h"
#include "gl_context.h"
#include "renderer.h"

namespace sdfc {
namespace {

namespace r = sdf::render;

Image image_of(sdf::Image img, std::string backend) {
  return {.error = {}, .width = img.width, .height = img.height, .rgba = std::move(img.rgba), .backend = std::move(backend)};
}

// The renderer's message without the driver's "error: " prefix, and an
// internal error called so.
std::string error_of(const r::FrameFailure& f) {
  if (f.kind == r::FrameFailure::Kind::Cancelled) return "the render was cancelled";
  std::string m = f.message;
  if (m.rfind("error: ", 0) == 0) return m.substr(7);
  if (m.rfind("internal compiler error: ", 0) == 0) return "internal error: " + m.substr(25);
  return m;
}

Image draw(r::Renderer& renderer, const r::FramePlan& plan, std::string backend) {
  std::optional<sdf::Image> img = renderer.draw(plan.first, plan.inputs(plan.request.time));
  if (!img) return {.error = error_of(renderer.failure())};
  return image_of(std::move(*img), std::move(backend));
}

// The shader checked before any GL work: within the hard shader budget (a
// larger map() would take minutes to compile on llvmpipe) and by glslang.
Image render_on_gl(const r::FramePlan& plan, const sdf::gl::Context& ctx) {
  r::GlRenderer renderer(plan);
  if (!renderer.prepare(plan.first)) return {.error = error_of(renderer.failure())};
  renderer.attach(ctx);
  return draw(renderer, plan, ctx.describe());
}

}  // namespace

Image render(const Scene& scene, const RenderOptions& options) {
  std::vector<double> params;
  std::string why = r::check_image_size(options.width, options.height);
  if (!why.empty())
    return {.error = "the image size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                     " is out of range: " + why};
  why = frame_values(scene, options.frame, params);
  if (!why.empty()) return {.error = why};
  r::FramePlan plan = r::plan_frame(*scene.impl().c.scene, {.width = options.width, .height = options.height,
                                                            .time = options.frame.time, .params = params});
  if (!r::check_settings(plan.first).empty()) return {.error = "the scene's render settings: " + r::check_settings(plan.first)};
  if (options.backend == Backend::Cpu) {
    r::CpuRenderer cpu(plan);
    return draw(cpu, plan, "cpu");
  }
  std::unique_ptr<sdf::gl::Context> ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (ctx) return render_on_gl(plan, *ctx);
  if (options.backend == Backend::Auto) {
    r::CpuRenderer cpu(plan);
    return draw(cpu, plan, "cpu");
  }
  return {.error = "no GL context could be made (" + why + ")"};
}

}  // namespace sdfc
