#include "targets.h"

#include <array>

#include "instancing.h"
#include "scene_settings.h"
#include "shader.h"

namespace sdf::render {

namespace {
constexpr std::array<std::pair<std::string_view, Target>, 5> kTargets = {{
    {"gl330", Target::Gl330},
    {"shadertoy", Target::Shadertoy},
    {"webgl2", Target::Webgl2},
    {"vulkan", Target::Vulkan},
    {"library", Target::Library},
}};

FrameInputs default_frame(const Scene& scene) {
  FrameInputs in;
  for (const ParamInfo& p : scene.params) in.params.push_back(p.value);
  return in;
}
}  // namespace

std::optional<Target> parse_target(std::string_view name) {
  for (const auto& [n, t] : kTargets)
    if (n == name) return t;
  return std::nullopt;
}

const char* target_name(Target t) {
  for (const auto& [n, tt] : kTargets)
    if (tt == t) return n.data();
  return "?";
}

RenderSettings scene_settings(const Scene& scene) {
  RenderSettings settings;
  apply_scene_blocks(scene, default_frame(scene), settings);
  return settings;
}

TargetShader emit_target(const Scene& scene, const RenderSettings& settings, Target target,
                         const TargetOptions& options) {
  (void)target;  // issue 13: only gl330 so far
  // Instanced as a render at the origin would draw it (instancing.h).
  uint32_t budget = instance_list_budget(settings, &scene);
  InstancePlan plan = plan_instancing(scene, {.list_budget = budget});
  TargetShader out;
  out.shader = emit_fragment(scene, march_main(settings, scene),
                             {.scene_name = options.scene_name, .instancing = &plan, .loop_budget = budget});
  out.source = out.shader.source;
  FrameInputs frame = default_frame(scene);
  frame.setting = [&](const UniformDecl& d) { return setting_value(settings, d); };
  out.defaults = host_uniforms(out.shader.interface, scene, frame);
  return out;
}

}  // namespace sdf::render
