// Shader targets: a scene and its render settings -> the source of one
// target's shader and its interface as data.
//
// gl330 is the render shader sdfc draws (GLSL 3.30 core, march.glsl's main),
// the one target that reads host-computed uniforms (hoisted nodes, per-frame
// roots, tables: host_uniforms.h). Every other target is self-contained
// (GlslOptions::self_contained): its only inputs are resolution, time, the
// params and the render settings (camera, march, lighting), so a host with
// no sdfc interpreter can draw it. Those with a march (shadertoy, webgl2,
// vulkan) draw the large unions instanced as gl330 does (instancing.h: the
// same groups, grids and lists), each group's table written in the source
// as arrays (glsl.h GlslOptions::self_contained) instead of a
// texture; a group whose table is over kMaxEmbeddedTexels stays
// straight-line code there.
//
// - shadertoy: paste-ready. No #version, no uniform (iResolution and iTime
//   are Shadertoy's own), `void mainImage(out vec4 fragColor, in vec2
//   fragCoord)`, the params and the settings as consts with the scene's
//   values (a param's range in its comment).
// - webgl2: `#version 300 es`, precision highp float and int, `out vec4
//   fragColor`, the uniforms named as gl330 names them.
// - vulkan: `#version 450`, every uniform a member of one std140 block at
//   set 0, binding 0, `layout(location = 0) out vec4 fragColor`, y flipped
//   (Vulkan counts rows from the top) so the image is upright.
// - library: `float map(vec3 p)` and a function per material root of the
//   scene (`vec3 map_material_color(vec3 p)`, ...) with the helpers they use,
//   the params as uniforms and iTime where the scene reads t: no version
//   line, no main, no march, for #include in a host's GLSL 3.30 shader.
//
// The settings are uniforms (consts for Shadertoy) with the scene's values as
// defaults: TargetShader::defaults has the value of every uniform the
// source declares but iResolution, and webgl2, vulkan and library list
// them in a comment block at the top of the source. The view is chosen at
// compile time (SDF_VIEW): TargetOptions::view, one shader per view.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frame.h"
#include "glsl.h"
#include "glsl_validate.h"
#include "host_uniforms.h"
#include "settings.h"

namespace sdf::render {

// A shader target: one row of targets.def each.
enum class Target {
#define TARGET(e, ...) e,
#include "targets.def"
#undef TARGET
};

// The most texels of a group's table a self-contained target embeds (16
// bytes each: 1 MB of the 16 MB of private data WebGL accepts in
// all, about 2.4 MB of source).
inline constexpr size_t kMaxEmbeddedTexels = 1 << 16;

// A target's row of targets.def (the columns are explained there).
struct TargetInfo {
  Target target;
  const char* name;
  const char* description;
  GlslProfile profile;
  bool vertex;
};

// Every target, in the Target enum's order: kTargets[i].target is Target(i).
inline constexpr TargetInfo kTargets[] = {
#define TARGET(e, ...) TargetInfo{.target = Target::e, __VA_ARGS__},
#include "targets.def"
#undef TARGET
};

const TargetInfo& target_info(Target t);
// A row's name ("gl330", "shadertoy", ...), exactly; nullopt for another name.
std::optional<Target> parse_target(std::string_view name);
const char* target_name(Target t);
// Every target's name in the table's order, joined by '|' ("gl330|shadertoy|...").
std::string target_names();

struct TargetOptions {
  std::string scene_name = "scene";  // for the header comment
  // The view the shader draws (shaded, steps, normals...): the settings'
  // own when unset.
  std::optional<View> view = std::nullopt;
};

struct TargetShader {
  Target target = Target::Gl330;
  std::string source;
  ShaderStage stage = ShaderStage::Fragment;
  GlslProfile profile = GlslProfile::Gl330;  // how glslang checks it (validation_source)
  GlslShader shader;  // the emitter's output: line table, interface
  // The value of each uniform the host sets at the scene's settings, t = 0
  // and the params' defaults: the defaults a host starts from. Covers every
  // declared uniform but iResolution (and, for gl330, the tables).
  std::vector<UniformValue> defaults;
  // The fullscreen-triangle vertex shader in this target's GLSL (the
  // targets whose row has vertex: gl330, webgl2); "" for the others.
  std::string vertex;
  // vulkan: each member of the uniform block at its std140 byte offset, in
  // the block's order, and the block's size (the bytes a host's buffer must
  // hold, as glslang's reflection gives it); empty else.
  struct BlockMember {
    std::string name, type;
    uint32_t offset = 0;
  };
  std::vector<BlockMember> block;
  uint32_t block_size = 0;
  // emit_render_target: the render's origin, which the shader's positions,
  // camera and lights are relative to (0 for library), and the camera in
  // world coordinates; 0 and the settings' camera for emit_target.
  Vec3 origin{};
  Camera world_camera{};
};

TargetShader emit_target(const Scene& scene, const RenderSettings& settings, Target target,
                         const TargetOptions& options = {});

// The frame a target is planned for, as sdfc render's first frame: its size
// gives the automatic framing's aspect and the fbm detail's image height.
struct TargetFrame {
  int width = 1280, height = 720;
  std::optional<View> view = std::nullopt;  // the settings' own when unset
  std::string scene_name = "scene";
};

// A target that draws what `sdfc render --size WxH` draws with no flags at
// t = 0 and the params' defaults: the knobs' settings (knob_settings), the
// camera framed at the frame's aspect when the scene gives none
// (framing.h), the scene as drawn (step_bounds.h drawn_scene: fbm detail for
// the frame's height, about the render's origin, the step field) with the
// relative settings (relative.h: the step scale of render.lipschitz, the
// camera and lights about the origin). Every setting the render reads is in
// the target: sdfc glsl, sdfc html and the tests call this.
//
// The library target is the scene about origin 0, so map() takes world
// coordinates; what a host must add to draw render's image is exported
// beside it: `const float SDF_STEP_SCALE` (every march step is
// d * SDF_STEP_SCALE) always, and, when the scene is stepped by bounds,
// `float map_step(vec3 p)`, the step field to march by in place of map()
// (map() stays the distance, for normals and shading).
TargetShader emit_render_target(const Scene& world, Target target, const TargetFrame& frame = {});
// The same in two steps, for a caller that emits several targets of one
// frame (the viewer's views) or needs the drawn scene (the shader budget):
// the plan of render's first frame for this target (the library's about 0,
// keeping the plain distance), and the target emitted from it.
FramePlan target_plan(const Scene& world, Target target, const TargetFrame& frame = {});
TargetShader emit_planned_target(const FramePlan& plan, Target target, const TargetOptions& options = {});

// The fullscreen-triangle vertex shader of a target (TargetShader::vertex);
// "" for a target whose row has no vertex.
std::string target_vertex(Target target);

// What glslang checks for a target, in its profile: the source itself;
// shadertoy's within shadertoy_harness (as ES 3.00); library's after a
// #version 330 core line and before a stub main that calls map().
std::string validation_source(const TargetShader& t);
GlslCheck validate_target(const TargetShader& t);

// A Shadertoy shader made a whole fragment shader as Shadertoy makes it:
// the version line ("#version 300 es" with precision lines, or a desktop
// one), the uniforms iResolution, iTime and iMouse, the source, and a main
// that calls mainImage with gl_FragCoord.xy into `out vec4 sdf_fragColor`.
std::string shadertoy_harness(const std::string& source, const std::string& version = "#version 300 es");

// A uniform's value as a GLSL expression of its type ("1.5", "vec3(0.0, 1.0, 5.0)").
std::string glsl_value(const UniformValue& v);

}  // namespace sdf::render
