#include "frame.h"

#include <algorithm>

#include "relative.h"
#include "scene_settings.h"

namespace sdf::render {

std::string check_image_size(long w, long h) {
  if (w >= 1 && h >= 1 && w <= kMaxImageSide && h <= kMaxImageSide && w * h <= kMaxImagePixels) return {};
  return "each side from 1 to " + std::to_string(kMaxImageSide) + ", at most " + std::to_string(kMaxImagePixels >> 20) +
         " Mpixels in all";
}

FrameInputs default_frame(const Scene& scene) {
  return {.params = scene.param_defaults()};
}

RenderSettings scene_settings(const Scene& scene) {
  RenderSettings settings;
  apply_scene_blocks(scene, default_frame(scene), settings);
  return settings;
}

RenderSettings requested_settings(const Scene& scene, const FrameRequest& r, const FrameInputs& in) {
  if (r.settings) return *r.settings;
  RenderSettings s = knob_settings(scene, in, r.knobs);
  const CameraChoice& c = r.camera;
  if (c.eye) s.camera.eye = *c.eye;
  if (c.target) s.camera.target = *c.target;
  if (c.up) s.camera.up = *c.up;
  if (c.fov) s.camera.fov = *c.fov;
  if (c.eye || c.target) s.camera_given = true;
  if (r.aa) s.aa = *r.aa;
  s.view = r.view.value_or(View::Shaded);
  if (r.precision) s.precision = *r.precision;
  return s;
}

FrameInputs FramePlan::inputs(double time) const { return {.time = time, .params = request.params}; }

RenderSettings framed_settings(const Scene& scene, const FrameRequest& request, const std::optional<Framing>& framing,
                               const FrameInputs& in) {
  RenderSettings s = requested_settings(scene, request, in);
  if (!s.camera_given && framing) fit_settings(*framing, s);
  return s;
}

RenderSettings FramePlan::settings(const FrameInputs& in) const { return framed_settings(*world, request, framing, in); }

RenderSettings FramePlan::drawn_settings(const RenderSettings& w) const { return relative_settings(w, origin, drawn); }

FramePlan plan_frame(const Scene& scene, const FrameRequest& request) {
  FramePlan p;
  p.world = &scene;
  p.request = request;
  if (p.request.params.empty()) p.request.params = scene.param_defaults();
  FrameInputs first = p.inputs(request.time), framed = p.inputs(request.framing_time.value_or(request.time));
  RenderSettings s = requested_settings(scene, p.request, framed);
  if (!s.camera_given && request.frame_camera)
    p.framing = request.framing ? *request.framing
                                : frame_scene(scene, framed, static_cast<double>(request.width) / request.height, s.camera);
  p.first = p.settings(first);
  // Camera-relative evaluation, always: the shader works near 0 however far
  // the camera is (near the origin the origin is 0: the plain scene).
  p.origin = request.origin ? *request.origin : render_origin(p.first);
  p.reach = render_reach(p.first, p.origin);
  for (double t : request.later_times) p.reach = std::max(p.reach, render_reach(p.settings(p.inputs(t)), p.origin));
  p.drawn = drawn_scene(scene, p.first, first, request.height, p.origin, p.reach, &p.steps);
  return p;
}

std::string shader_key(const ShaderMain& main) {
  std::string key(main.text);
  for (const std::string& d : main.defines) key += "\n#define " + d;
  return key;
}

InstancePlan drawn_instancing(const Scene& drawn, const InstanceOptions& options) {
  if (march_root(drawn)) return {};
  return plan_instancing(drawn, options);
}

FrameShader frame_shader(const FramePlan& plan, const RenderSettings& drawn, const std::string& scene_name,
                         const InstancePlan* instancing) {
  FrameShader f{.main = march_main(drawn, plan.drawn), .loop_budget = instance_list_budget(drawn, &plan.drawn)};
  f.key = shader_key(f.main);
  std::optional<InstancePlan> own;
  if (!instancing) instancing = &own.emplace(drawn_instancing(plan.drawn, {.list_budget = f.loop_budget}));
  f.frag = emit_fragment(plan.drawn, f.main, {.scene_name = scene_name, .instancing = instancing, .loop_budget = f.loop_budget});
  return f;
}

}  // namespace sdf::render
