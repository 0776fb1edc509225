// Shader targets: a scene and its render settings -> the source of one
// target's shader and its interface as data.
//
// gl330 is the render shader sdfc draws (GLSL 3.30 core, march.glsl's main);
// shadertoy, webgl2 and vulkan are the same raymarcher declared each host's
// way; library is map() (and the material roots) with the helpers they use
// and the params, for a host's own main. The scene's camera, march and
// lighting settings are uniforms with the scene's values as defaults, so a
// host can move the camera. (Issue 13: first cut holds gl330 only.)
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "glsl.h"
#include "glsl_validate.h"
#include "host_uniforms.h"
#include "settings.h"

namespace sdf::render {

enum class Target { Gl330, Shadertoy, Webgl2, Vulkan, Library };

// "gl330", "shadertoy", "webgl2", "vulkan", "library"; nullopt for another name.
std::optional<Target> parse_target(std::string_view name);
const char* target_name(Target t);

struct TargetOptions {
  std::string scene_name = "scene";  // for the header comment
};

struct TargetShader {
  std::string source;
  ShaderStage stage = ShaderStage::Fragment;
  GlslShader shader;  // the emitter's output: line table, interface
  // The value of each uniform the host sets at the scene's settings, t = 0
  // and the params' defaults: the defaults a host starts from.
  std::vector<UniformValue> defaults;
};

// The scene's settings at t = 0 with the params' defaults (its blocks over
// the render defaults).
RenderSettings scene_settings(const Scene& scene);

TargetShader emit_target(const Scene& scene, const RenderSettings& settings, Target target,
                         const TargetOptions& options = {});

}  // namespace sdf::render
