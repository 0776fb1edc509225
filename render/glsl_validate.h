// GLSL validation with glslang's front end, in process, and SPIR-V
// generation through glslang's library.
//
// Every shader sdfc writes passes through here first; a shader glslang
// rejects is an internal compiler error, never written. A profile says how
// glslang reads the source: desktop GL (the version line decides, 330 when
// there is none), OpenGL ES 3.00 (WebGL2; the source's own #version 300 es),
// or GLSL for Vulkan 1.0 with SPIR-V 1.0 semantics (the rules a Vulkan
// driver applies: every non-opaque uniform in a block, explicit locations).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sdf {

enum class ShaderStage { Vertex, Fragment };

enum class GlslProfile { Gl330, Es300, Vulkan10 };

struct GlslCheck {
  bool ok = false;
  std::string log;  // glslang's info log when !ok
};

GlslCheck validate_glsl(const std::string& source, ShaderStage stage, GlslProfile profile = GlslProfile::Gl330);

// The SPIR-V words of a Vulkan 1.0 shader (GlslProfile::Vulkan10), compiled
// by glslang::GlslangToSpv; nullopt and glslang's log when it does not
// validate.
std::optional<std::vector<uint32_t>> compile_spirv(const std::string& source, ShaderStage stage, std::string& log);

}  // namespace sdf
