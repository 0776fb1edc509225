// Fuzz target: the whole compile to validated GLSL. Any scene that checks
// cleanly must give shaders (render, probe, probe with gradient) that glslang
// accepts: a rejected shader is an internal compiler error, and aborts.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "compile.h"
#include "glsl.h"
#include "glsl_validate.h"
#include "gl_draw.h"
#include "shader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  sdf::Compilation c = sdf::compile("fuzz.sdf", text);
  if (!c.scene) return 0;
  for (const sdf::ShaderMain& main : {sdf::render::march_main({}), sdf::gl::probe_main(false), sdf::gl::probe_main(true)}) {
    sdf::GlslShader s = sdf::emit_fragment(*c.scene, main);
    sdf::GlslCheck check = sdf::validate_glsl(s.source, sdf::ShaderStage::Fragment);
    if (!check.ok) {
      std::fprintf(stderr, "glslang rejected the shader of:\n%s\n--- log:\n%s\n--- shader:\n%s\n", text.c_str(),
                   check.log.c_str(), s.source.c_str());
      std::abort();
    }
  }
  return 0;
}
