// GLSL validation with glslang's front end, in process.
//
// Every shader sdfc writes passes through here first; a shader glslang
// rejects is an internal compiler error, never written.
#pragma once
#include <string>

namespace sdf {

enum class ShaderStage { Vertex, Fragment };

struct GlslCheck {
  bool ok = false;
  std::string log;  // glslang's info log when !ok
};

GlslCheck validate_glsl(const std::string& source, ShaderStage stage);

}  // namespace sdf
