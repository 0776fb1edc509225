#include "targets.h"

#include <algorithm>

#include "instancing.h"
#include "relative.h"
#include "scene_settings.h"
#include "shader.h"

namespace sdf::render {

namespace {
// The library's root of the step field (map_step), when the scene is
// stepped by bounds.
constexpr const char* kStepRoot = "step";

constexpr const char* kVulkanBlock = "layout(std140, set = 0, binding = 0) uniform SdfUniforms";

// The render's instancing of a scene for these settings, as emit_gl330 and
// frame_shader plan it (instancing.h).
InstancePlan render_instancing(const Scene& scene, const RenderSettings& settings) {
  return drawn_instancing(scene, {.list_budget = instance_list_budget(settings, &scene)});
}

// The render's instancing for a self-contained target, whose source embeds
// each group's table: a group whose table is over kMaxEmbeddedTexels stays
// straight-line code there (its members join the plan's rest).
InstancePlan embedded_instancing(const Scene& scene, const RenderSettings& settings) {
  InstancePlan plan = render_instancing(scene, settings);
  InstancePlan out{.rest = plan.rest, .notes = plan.notes};
  for (PlannedGroup& g : plan.groups) {
    if (table_layout(g).texels <= kMaxEmbeddedTexels) out.groups.push_back(std::move(g));
    else out.rest.insert(out.rest.end(), g.group.members.begin(), g.group.members.end());
  }
  return out;
}

// The value of a uniform of a self-contained shader at t = 0, the params'
// defaults and these settings (Resolution: none, the host's).
std::optional<UniformValue> default_value(const Scene& scene, const RenderSettings& settings, const UniformDecl& d) {
  switch (d.source) {
    case UniformSource::Time: return UniformValue{.name = d.name, .v = {0.0f}};
    case UniformSource::Param:
      return UniformValue{.name = d.name, .v = {static_cast<float>(scene.params[d.index].value)}};
    case UniformSource::Setting: return setting_value(settings, d);
    case UniformSource::Resolution: case UniformSource::Root: case UniformSource::Hoisted:
    case UniformSource::Points: case UniformSource::Table: break;
  }
  return std::nullopt;
}

// Shadertoy: its own inputs predeclared, everything else a const.
GlslOptions::SpellUniform shadertoy_spelling(const Scene& scene, const RenderSettings& settings) {
  return [&scene, &settings](const UniformDecl& d) -> UniformSpelling {
    if (d.source == UniformSource::Resolution || d.source == UniformSource::Time) return {.form = UniformForm::Omitted};
    std::optional<UniformValue> v = default_value(scene, settings, d);
    return {.form = UniformForm::Const, .value = v ? glsl_value(*v) : d.type + "(0.0)"};
  };
}

GlslOptions target_glsl(Target target, const Scene& scene, const RenderSettings& settings, const TargetOptions& o) {
  GlslOptions g{.scene_name = o.scene_name, .self_contained = true};
  switch (target) {
    case Target::Gl330: break;
    case Target::Shadertoy:
      g.version = "";
      g.precise = false;
      g.output = "";
      g.spell_uniform = shadertoy_spelling(scene, settings);
      break;
    case Target::Webgl2:
      g.version = "#version 300 es";
      g.precise = false;
      g.preamble = {"precision highp float;", "precision highp int;"};
      break;
    case Target::Vulkan:
      g.version = "#version 450";
      g.block = kVulkanBlock;
      g.output = "layout(location = 0) out vec4 fragColor;";
      g.spell_uniform = [](const UniformDecl&) { return UniformSpelling{.form = UniformForm::Block}; };
      break;
    case Target::Library:
      g.version = "";
      g.precise = false;  // the host's version is not known
      g.output = "";
      g.main_part = false;
      g.declare_unused_inputs = false;
      break;
  }
  return g;
}

// The main of a self-contained target; library's names the material roots
// only (their functions, no text).
ShaderMain target_main(Target target, const Scene& scene, const RenderSettings& settings) {
  if (target == Target::Library) {
    ShaderMain m{.name = "library"};
    for (size_t i = 1; i < scene.roots.size(); ++i)
      if (scene.roots[i].name.rfind("material.", 0) == 0 || scene.roots[i].name == kStepRoot)
        m.roots.push_back(scene.roots[i].name);
    return m;
  }
  MarchEntry entry = target == Target::Shadertoy ? MarchEntry::MainImage
                     : target == Target::Vulkan  ? MarchEntry::MainImageFlipped
                                                 : MarchEntry::Main;
  return march_main(settings, scene, {.self_contained = true, .entry = entry});
}

// std140: a scalar is 4 bytes at 4, a vec2 8 at 8, a vec3 12 at 16, a vec4
// 16 at 16; the block's size is where its last member ends.
void lay_out_block(TargetShader& t) {
  uint32_t at = 0;
  for (const UniformDecl& u : t.shader.interface.uniforms) {
    char n = u.type.back();
    uint32_t size = n == '2' ? 8 : n == '3' ? 12 : n == '4' ? 16 : 4, align = size == 12 ? 16 : size;
    at = (at + align - 1) / align * align;
    t.block.push_back({.name = u.name, .type = u.type, .offset = at});
    at += size;
  }
  t.block_size = at;
}

// Lines after the "Generated by" line, the line table kept in step.
void insert_lines(TargetShader& t, const std::vector<std::string>& lines) {
  GlslShader& sh = t.shader;
  size_t at = sh.source.find("// Generated by sdfc");
  at = sh.source.find('\n', at) + 1;
  size_t line = static_cast<size_t>(std::count(sh.source.begin(), sh.source.begin() + static_cast<long>(at), '\n'));
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  sh.source.insert(at, text);
  sh.line_node.insert(sh.line_node.begin() + static_cast<long>(line), lines.size(), -1);
}

// The defaults as a comment block after the "Generated by" line, for a
// host that sets the uniforms itself (three.js, Vulkan, an engine); with
// the block's byte offsets for Vulkan.
void insert_defaults_comment(TargetShader& t) {
  if (t.defaults.empty()) return;
  std::vector<std::string> lines = {t.target == Target::Library
                                        ? "// Uniform defaults (the scene's values at t = 0):"
                                        : "// Uniform defaults (the scene's values at t = 0; iResolution is the host's):"};
  for (const UniformValue& v : t.defaults) lines.push_back("//   " + v.name + " = " + glsl_value(v));
  if (!t.block.empty()) {
    lines.push_back("// SdfUniforms (std140, " + std::to_string(t.block_size) + " bytes), byte offsets:");
    for (const TargetShader::BlockMember& m : t.block) lines.push_back("//   " + std::to_string(m.offset) + " " + m.type + " " + m.name);
  }
  insert_lines(t, lines);
}

TargetShader emit_gl330(const Scene& scene, const RenderSettings& settings, const TargetOptions& options) {
  // Instanced as a render at the origin would draw it (instancing.h).
  InstancePlan plan = render_instancing(scene, settings);
  TargetShader out;
  out.shader = emit_fragment(scene, march_main(settings, scene),
                             {.scene_name = options.scene_name, .instancing = &plan,
                              .loop_budget = instance_list_budget(settings, &scene), .version = kGlslVersion,
                              .precise = false});
  FrameInputs frame = default_frame(scene);
  frame.setting = [&](const UniformDecl& d) { return setting_value(settings, d); };
  out.defaults = host_uniforms(out.shader.interface, scene, frame);
  return out;
}

TargetShader emit_self_contained(const Scene& scene, const RenderSettings& settings, Target target,
                                 const TargetOptions& options) {
  TargetShader out;
  out.target = target;
  ShaderMain main = target_main(target, scene, settings);
  GlslOptions glsl = target_glsl(target, scene, settings, options);
  // instanced as the render draws it; the library's map() is the plain distance
  std::optional<InstancePlan> plan;
  if (target != Target::Library) glsl.instancing = &plan.emplace(embedded_instancing(scene, settings));
  out.shader = emit_fragment(scene, main, glsl);
  for (const UniformDecl& d : out.shader.interface.uniforms)
    if (auto v = default_value(scene, settings, d)) out.defaults.push_back(*v);
  if (target == Target::Vulkan) lay_out_block(out);
  if (target != Target::Shadertoy) insert_defaults_comment(out);
  return out;
}

// The library's scene: the plan's, drawn about origin 0 (world
// coordinates), with its distance as map() and, when the scene is stepped
// by bounds, the step as the root kStepRoot (map_step).
Scene library_scene(const FramePlan& plan) {
  Scene out = plan.drawn;
  for (Root& r : out.roots)
    if (r.name == kMarchRoot) r = Root{.name = kStepRoot, .type = Type::Float, .nodes = {r.nodes[1], 0, 0}, .span = r.span};
  return out;
}

// The library's step scale, as a const after the "Generated by" line, and
// a note when the render instances unions (`instanced` groups) that map()
// writes plainly.
void insert_step_scale(TargetShader& t, const RenderSettings& settings, bool stepped, size_t instanced) {
  std::vector<std::string> lines = {
      std::string("// To draw what sdfc render draws, step by ") + (stepped ? "map_step(p)" : "map(p)") +
          " * SDF_STEP_SCALE; test hits and shade with map(p):",
      "const float SDF_STEP_SCALE = " + glsl_float(static_cast<float>(settings.march.step_scale)) + ";"};
  if (instanced)
    lines.insert(lines.end(), {"// sdfc render draws " + std::to_string(instanced) + " large union" + (instanced > 1 ? "s" : "") +
                                   " of this map() instanced, through a grid: equal to map() near",
                               "// the members, a lower bound of it farther out, where its AO and soft shadows read it,",
                               "// so the shading differs a little."});
  insert_lines(t, lines);
  t.source = t.shader.source;
}

}  // namespace

FramePlan target_plan(const Scene& world, Target target, const TargetFrame& frame) {
  bool library = target == Target::Library;
  return plan_frame(world, {.width = frame.width, .height = frame.height, .view = frame.view,
                            .origin = library ? std::optional<Vec3>(Vec3{0, 0, 0}) : std::nullopt});
}

TargetShader emit_planned_target(const FramePlan& plan, Target target, const TargetOptions& options) {
  if (target == Target::Library) {
    Scene lib = library_scene(plan);
    RenderSettings settings = relative_settings(plan.first, plan.origin, lib);
    TargetShader t = emit_target(lib, settings, target, options);
    size_t instanced = render_instancing(plan.drawn, plan.drawn_settings(plan.first)).groups.size();
    insert_step_scale(t, settings, lib.find_root(kStepRoot) != nullptr, instanced);
    t.world_camera = plan.first.camera;
    return t;
  }
  TargetShader t = emit_target(plan.drawn, plan.drawn_settings(plan.first), target, options);
  t.origin = plan.origin;
  t.world_camera = plan.first.camera;
  return t;
}

TargetShader emit_render_target(const Scene& world, Target target, const TargetFrame& frame) {
  return emit_planned_target(target_plan(world, target, frame), target, {.scene_name = frame.scene_name, .view = frame.view});
}

// kTargets and the enum are expanded from the same rows, so row i is Target(i).
const TargetInfo& target_info(Target t) { return kTargets[static_cast<size_t>(t)]; }

std::optional<Target> parse_target(std::string_view name) {
  for (const TargetInfo& row : kTargets)
    if (name == row.name) return row.target;
  return std::nullopt;
}

const char* target_name(Target t) { return target_info(t).name; }

std::string target_names() {
  std::string s;
  for (const TargetInfo& row : kTargets) s += (s.empty() ? "" : "|") + std::string(row.name);
  return s;
}

TargetShader emit_target(const Scene& scene, const RenderSettings& settings, Target target,
                         const TargetOptions& options) {
  RenderSettings s = settings;
  if (options.view) s.view = *options.view;
  TargetShader out = target == Target::Gl330 ? emit_gl330(scene, s, options) : emit_self_contained(scene, s, target, options);
  out.target = target;
  out.profile = target_info(target).profile;
  out.source = out.shader.source;
  out.vertex = target_vertex(target);
  out.world_camera = s.camera;
  return out;
}

std::string target_vertex(Target target) {
  if (!target_info(target).vertex) return "";
  std::string v = emit_vertex();
  if (target_info(target).profile == GlslProfile::Es300) return "#version 300 es\n" + v.substr(v.find('\n') + 1);
  return v;
}

std::string shadertoy_harness(const std::string& source, const std::string& version) {
  std::string h = version + "\n";
  if (version.find(" es") != std::string::npos) h += "precision highp float;\nprecision highp int;\n";
  h += "uniform vec3 iResolution;\nuniform float iTime;\nuniform vec4 iMouse;\nout vec4 sdf_fragColor;\n";
  return h + source + "\nvoid main() { mainImage(sdf_fragColor, gl_FragCoord.xy); }\n";
}

std::string validation_source(const TargetShader& t) {
  switch (t.target) {
    case Target::Gl330: case Target::Webgl2: case Target::Vulkan: return t.source;
    case Target::Shadertoy: return shadertoy_harness(t.source);
    case Target::Library:
      return std::string(kGlslVersion) + "\n" + t.source +
             "\nout vec4 sdf_fragColor;\nvoid main() { sdf_fragColor = vec4(map(vec3(0.0))); }\n";
  }
  return t.source;
}

GlslCheck validate_target(const TargetShader& t) { return validate_glsl(validation_source(t), t.stage, t.profile); }

std::string glsl_value(const UniformValue& v) {
  auto one = [&](float x) { return v.integer ? std::to_string(static_cast<int>(x)) : glsl_float(x); };
  if (v.size == 1) return one(v.v[0]);
  std::string s = std::string(v.integer ? "ivec" : "vec") + std::to_string(v.size) + "(";
  for (int i = 0; i < v.size; ++i) s += (i ? ", " : "") + one(v.v[static_cast<size_t>(i)]);
  return s + ")";
}

}  // namespace sdf::render
