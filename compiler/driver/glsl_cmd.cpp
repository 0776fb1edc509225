// sdfc glsl: the source of a shader target (runtime/render/targets.h),
// validated by glslang, to a file or standard output.
#include <string>

#include "commands.h"
#include "driver.h"
#include "shader_budget.h"
#include "targets.h"

namespace sdf::driver {
namespace {

struct GlslArgs {
  std::string scene, out;
  bool vertex = false;
  size_t budget = kHardInlinedLines;
};

int cmd_glsl(const GlslArgs& a) {
  if (a.scene.empty() && !a.vertex) throw UsageError{"glsl needs a SCENE (or --vertex)"};
  refuse_input_as_output(a.scene, a.out);
  std::string text;
  ShaderStage stage = a.vertex ? ShaderStage::Vertex : ShaderStage::Fragment;
  if (a.vertex) {
    text = emit_vertex();
  } else {
    auto c = load(a.scene);
    if (!c) return kInputError;
    // The render shader at the scene's settings at t = 0 with the params' defaults.
    const Scene& s = *c->scene;
    render::TargetShader t = render::emit_target(s, render::scene_settings(s), render::Target::Gl330,
                                                 {.scene_name = base_name(a.scene)});
    within_budget(s, t.shader, a.budget, false);
    text = std::move(t.source);
  }
  if (!validated(text, stage)) return kInternal;
  return write_output(a.out, text) ? kOk : kInputError;
}

}  // namespace

Command add_glsl_command(CLI::App& app) {
  auto a = std::make_shared<GlslArgs>();
  auto* glsl = app.add_subcommand("glsl", "Write the scene's GLSL fragment shader (validated by glslang)");
  glsl->add_option("SCENE", a->scene, "the .sdf file ('-' for standard input)");
  glsl->add_option("-o,--output", a->out, "the output file (default: standard output)");
  glsl->add_flag("--vertex", a->vertex, "write the fullscreen-triangle vertex shader instead");
  glsl->add_option("--shader-budget", a->budget, "warn when map() has more lines than render and probe allow (their --shader-budget)")
      ->capture_default_str();
  add_import_flag(glsl);
  return {glsl, [a] { return cmd_glsl(*a); }};
}

}  // namespace sdf::driver
