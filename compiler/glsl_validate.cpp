#include "glsl_validate.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>

#include <mutex>

namespace sdf {

GlslCheck validate_glsl(const std::string& source, ShaderStage stage) {
  static std::once_flag init;
  std::call_once(init, [] { glslang::InitializeProcess(); });
  EShLanguage lang = stage == ShaderStage::Vertex ? EShLangVertex : EShLangFragment;
  glslang::TShader shader(lang);
  const char* text = source.c_str();
  shader.setStrings(&text, 1);
  // Plain desktop GLSL, no SPIR-V target (as glslangValidator checks it):
  // the shader is what a GL driver will compile.
  auto messages = static_cast<EShMessages>(EShMsgDefault);
  GlslCheck out;
  out.ok = shader.parse(GetDefaultResources(), 330, false, messages);
  if (out.ok) {
    glslang::TProgram program;
    program.addShader(&shader);
    out.ok = program.link(messages);
    if (!out.ok) out.log = program.getInfoLog();
  } else {
    out.log = shader.getInfoLog();
  }
  return out;
}

}  // namespace sdf
