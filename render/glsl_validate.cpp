#include "glsl_validate.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <memory>
#include <mutex>

namespace sdf {
namespace {

EShMessages messages_of(GlslProfile profile) {
  // Desktop and ES: plain GLSL, no SPIR-V target (as glslangValidator checks
  // it without -V): the shader is what a GL or WebGL driver will compile.
  if (profile != GlslProfile::Vulkan10) return EShMsgDefault;
  return static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
}

// The shader parsed and linked into program, or the log of the failure.
GlslCheck parse_and_link(glslang::TShader& shader, glslang::TProgram& program, const std::string& source,
                         ShaderStage stage, GlslProfile profile) {
  static std::once_flag init;
  std::call_once(init, [] { glslang::InitializeProcess(); });
  EShLanguage lang = stage == ShaderStage::Vertex ? EShLangVertex : EShLangFragment;
  const char* text = source.c_str();
  shader.setStrings(&text, 1);
  int version = 330;
  if (profile == GlslProfile::Vulkan10) {
    shader.setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
    shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_0);
    shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_0);
    version = 450;
  }
  if (profile == GlslProfile::Es300) version = 300;
  EShMessages messages = messages_of(profile);
  GlslCheck out;
  out.ok = shader.parse(GetDefaultResources(), version, false, messages);
  if (!out.ok) {
    out.log = shader.getInfoLog();
    return out;
  }
  program.addShader(&shader);
  out.ok = program.link(messages);
  if (!out.ok) out.log = program.getInfoLog();
  return out;
}

EShLanguage language(ShaderStage stage) { return stage == ShaderStage::Vertex ? EShLangVertex : EShLangFragment; }

}  // namespace

GlslCheck validate_glsl(const std::string& source, ShaderStage stage, GlslProfile profile) {
  glslang::TShader shader(language(stage));
  glslang::TProgram program;
  return parse_and_link(shader, program, source, stage, profile);
}

std::optional<std::vector<uint32_t>> compile_spirv(const std::string& source, ShaderStage stage, std::string& log) {
  glslang::TShader shader(language(stage));
  glslang::TProgram program;
  GlslCheck check = parse_and_link(shader, program, source, stage, GlslProfile::Vulkan10);
  if (!check.ok) {
    log = check.log;
    return std::nullopt;
  }
  std::vector<uint32_t> words;
  spv::SpvBuildLogger logger;
  glslang::SpvOptions options;
  options.validate = false;  // spirv-val in the tests; glslang's own needs SPIRV-Tools linked
  glslang::GlslangToSpv(*program.getIntermediate(language(stage)), words, &logger, &options);
  log = logger.getAllMessages();
  if (words.empty()) return std::nullopt;
  return words;
}

}  // namespace sdf
