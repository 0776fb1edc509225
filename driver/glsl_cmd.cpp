// sdfc glsl: the source of a shader target (render/targets.h),
// validated by glslang for its profile, to a file or standard output; with
// --spirv, the vulkan target compiled to SPIR-V in process, to a file.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "commands.h"
#include "driver.h"
#include "render_cmd.h"
#include "shader_budget.h"
#include "targets.h"

namespace sdf::driver {
namespace {

struct GlslArgs {
  std::string scene, out, target = "gl330", view, size = "1280x720";
  bool vertex = false, spirv = false;
  size_t budget = kHardInlinedLines;
};

render::Target target_flag(const std::string& name) {
  if (auto t = render::parse_target(name)) return *t;
  throw UsageError{"--target must be one of " + render::target_names() + "; got '" + name + "'"};
}

std::optional<render::View> view_flag(const std::string& name) {
  if (name.empty()) return std::nullopt;
  render::View v{};
  if (render::parse_view(name, v)) return v;
  throw UsageError{"--view must be one of sdfc render's views, " + render::view_names() + "; got '" + name + "'"};
}

// --target's help, from the targets' table: "gl330 (sdfc's own render shader), ...".
std::string target_help() {
  std::string help;
  for (const render::TargetInfo& t : render::kTargets)
    help += (help.empty() ? "" : ", ") + std::string(t.name) + " (" + t.description + ")";
  return help;
}

// The targets with a vertex shader of sdfc's, for --vertex's help: "gl330, webgl2".
std::string vertex_targets() {
  std::string names;
  for (const render::TargetInfo& t : render::kTargets)
    if (t.vertex) names += (names.empty() ? "" : ", ") + std::string(t.name);
  return names;
}

// Whether path names a terminal (binary output must never go to one).
bool is_terminal(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  int fd = open(path.c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  bool tty = isatty(fd) != 0;
  close(fd);
  return tty;
}

// --spirv's rules, before any input is read.
void check_spirv(const GlslArgs& a, render::Target target) {
  if (!a.spirv) return;
  if (target != render::Target::Vulkan)
    throw UsageError{"--spirv compiles the vulkan target only: add --target vulkan (got --target " + a.target + ")"};
  if (a.vertex) throw UsageError{"--spirv writes the fragment shader only: drop --vertex"};
  if (a.out.empty() || a.out == "-" || is_terminal(a.out))
    throw UsageError{"--spirv writes binary SPIR-V: give a file with -o OUT.spv (never a terminal or standard output)"};
}

int write_spirv(const render::TargetShader& t, const std::string& out) {
  std::string log;
  auto words = compile_spirv(t.source, t.stage, log);
  if (!words) {
    std::fprintf(stderr, "sdfc: internal compiler error: glslang could not compile the vulkan shader to SPIR-V:\n%s",
                 log.c_str());
    return kInternal;
  }
  std::string_view bytes(reinterpret_cast<const char*>(words->data()), words->size() * sizeof(uint32_t));
  return write_output(out, bytes) ? kOk : kInputError;
}

int cmd_glsl(const GlslArgs& a) {
  render::Target target = target_flag(a.target);
  std::optional<render::View> view = view_flag(a.view);
  check_spirv(a, target);
  auto [w, h] = parse_size(a.size);
  if (a.scene.empty() && !a.vertex) throw UsageError{"glsl needs a SCENE (or --vertex)"};
  if (a.vertex && target != render::Target::Gl330 && target != render::Target::Webgl2)
    throw UsageError{"--vertex is for --target gl330 and webgl2 (" + a.target + " has no vertex shader of sdfc's)"};
  refuse_input_as_output(a.scene, a.out);
  if (a.vertex) {
    std::string text = render::target_vertex(target);
    if (!validated(text, ShaderStage::Vertex)) return kInternal;
    return write_output(a.out, text) ? kOk : kInputError;
  }
  auto c = load(a.scene);
  if (!c) return kInputError;
  // What sdfc render --size WxH draws at t = 0 with the params' defaults.
  render::FramePlan plan = render::target_plan(*c->scene, target, {.width = w, .height = h, .view = view});
  render::TargetShader t = render::emit_planned_target(plan, target, {.scene_name = base_name(a.scene), .view = view});
  within_budget(plan.drawn, t.shader, a.budget, ShaderUse::Written);
  GlslCheck check = render::validate_target(t);
  if (!check.ok) {
    std::fprintf(stderr, "sdfc: internal compiler error: glslang rejected the generated %s shader:\n%s",
                 render::target_name(target), check.log.c_str());
    return kInternal;
  }
  if (a.spirv) return write_spirv(t, a.out);
  return write_output(a.out, t.source) ? kOk : kInputError;
}

}  // namespace

Command add_glsl_command(CLI::App& app) {
  auto a = std::make_shared<GlslArgs>();
  auto* glsl = app.add_subcommand("glsl", "Write the scene's GLSL fragment shader for a target (validated by glslang)");
  glsl->add_option("SCENE", a->scene, "the .sdf file ('-' for standard input)");
  glsl->add_option("-o,--output", a->out, "the output file (default: standard output)");
  glsl->add_option("--target", a->target, target_help())->capture_default_str();
  glsl->add_option("--view", a->view, "the view the shader draws, as sdfc render's --view (default: the scene's)");
  glsl->add_option("--size", a->size,
                   "WIDTHxHEIGHT of the image the shader is planned for, as sdfc render's --size: the automatic "
                   "framing's aspect and the fbm detail's height (the host may draw any size)")
      ->capture_default_str();
  glsl->add_flag("--spirv", a->spirv, "with --target vulkan: write SPIR-V compiled by glslang (needs -o OUT.spv)");
  glsl->add_flag("--vertex", a->vertex, "write the fullscreen-triangle vertex shader instead (" + vertex_targets() + ")");
  glsl->add_option("--shader-budget", a->budget, "warn when map() has more lines than render and probe allow (their --shader-budget)")
      ->transform(count_flag())
      ->capture_default_str();
  add_import_flag(glsl);
  return {glsl, [a] { return cmd_glsl(*a); }};
}

}  // namespace sdf::driver
