// libsdfc, shader targets: a Scene -> the source of one target's shader, as
// `sdfc glsl --target NAME` writes it, validated by glslang.
//
// gl330 is the render shader sdfc itself draws; shadertoy, webgl2 and vulkan
// are the same raymarcher for those hosts; library is map() and the helpers
// it uses, for a host's own main(). The shader draws what `sdfc render` draws
// at 1280x720 with no flags (its settings, framing, step field and fbm
// detail), t = 0 and the params' defaults; `uniforms` lists the value of each
// uniform a host sets there (camera, march and lighting settings, params).
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sdfc/compile.h"
#include "sdfc/export.h"

namespace sdfc {

enum class Target { Gl330, Shadertoy, Webgl2, Vulkan, Library };

// "gl330", "shadertoy", "webgl2", "vulkan", "library"; nullopt for another name.
SDFC_API std::optional<Target> parse_target(std::string_view name);
SDFC_API const char* target_name(Target target);

struct UniformDefault {
  std::string name = {};  // as declared in the source
  int size = 1;      // components, 1 to 4
  bool integer = false;
  float value[4] = {0, 0, 0, 0};
};

struct Shader {
  std::string error = {};   // empty on success
  std::string source = {};  // the shader's text
  std::string stage = {};   // "fragment" or "vertex"
  std::vector<UniformDefault> uniforms = {};
  bool ok() const { return error.empty(); }
};

// The one error: a shader glslang rejects for its target's profile (an
// internal error of sdfc, with glslang's log).
SDFC_API Shader emit(const Scene& scene, Target target = Target::Gl330);
// By name; an unknown name is an error that lists the known ones.
SDFC_API Shader emit(const Scene& scene, std::string_view target);

}  // namespace sdfc
