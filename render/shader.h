// The GLSL renderer: render settings and a scene -> the main of a render shader.
//
// Gives the raymarcher of march.glsl as a ShaderMain for the emitter: its
// compile-time settings as defines (loop bounds, the view, the lighting terms
// switched on, which material roots the scene has), its run-time settings as
// uniforms, and the values of those uniforms for a frame. The emitter writes
// the scene's functions before it; the GL runtime draws it. march_values()
// is the one place settings become the floats the shader sees: the CPU
// renderer (cpu.h) reads the same values.
#pragma once
#include <array>
#include <cstdint>
#include <optional>

#include "glsl.h"
#include "host_uniforms.h"
#include "settings.h"

namespace sdf::render {

// Call sites of map() in march.glsl: the primary march and the one loop of
// the normal's taps, the AO samples and the shadow marches (a loop the
// driver cannot unroll). Whatever the settings; a test checks them.
inline constexpr size_t kMarchMapCalls = 2;

// llvmpipe stops a shader invocation after this many loop iterations in
// total, silently (NOTES.md).
inline constexpr uint64_t kLlvmpipeLoopLimit = 65535;

template <class T>
using Vec3Of = std::array<T, 3>;
using Vec3f = Vec3Of<float>;

template <class T>
struct LightValues {
  Vec3Of<T> v{};      // the direction towards it (directional, sky, normalised) or its position
  Vec3Of<T> color{};  // colour times intensity
  Vec3Of<T> info{};   // kind (0 directional, 1 point, 2 sky), softness, casts shadows (0 or 1)
};
using ShaderLight = LightValues<float>;

// The settings as the shader's uniforms hold them (T = float), or unrounded
// for the CPU renderer in double (T = double).
template <class T>
struct MarchValuesOf {
  Vec3Of<T> eye{}, right{}, up{}, forward{};  // forward is scaled by the focal length
  T far = 0, hit_eps = 0, hit_floor = 0, min_step = 0, relax = 1, step_scale = 1;
  int method = 0;  // settings.march.method (MarchMethod)
  T normal_eps = 0, ao_delta = 0, ao_strength = 0;
  T origin_scale = 0;  // settings.world_scale
  T shadow_start = 0, shadow_min_step = 0, shadow_max_step = 0;
  Vec3Of<T> sky{}, horizon{}, fog_color{};
  T fog_density = 0;
  T fade_start = 0, fade_scale = 0;  // the sky fade: smoothstep of (t - fade_start) * fade_scale
  T inv_gamma = 1;
  Vec3Of<T> mat_color{};
  T mat_specular = 0, mat_roughness = 0;
  std::vector<LightValues<T>> lights;
};
using MarchValues = MarchValuesOf<float>;
MarchValues march_values(const RenderSettings& settings);
// The same values computed in double and not rounded to float.
MarchValuesOf<double> march_values_double(const RenderSettings& settings);

// The scene's material roots (roots[index]), -1 where it has none.
struct MaterialRoots {
  int color = -1, specular = -1, roughness = -1, bump = -1;
};
MaterialRoots material_roots(const Scene& scene);

// The shader's loop bounds, as march.glsl's defines give them.
struct LoopBounds {
  int samples = 1;           // per pixel: aa^2, 1 in a readout view (views.def: stats, ray)
  int normal_taps = 6, ao_samples = 0, shadow_steps = 0;  // 0: off
  int lights = 0, shadow_lights = 0;
  bool surface = true;       // the view shades hits (normals, AO, shadows): its views.def row's surface
  bool bump = false;
  int secondary() const { return normal_taps + ao_samples + shadow_lights * shadow_steps; }
};
LoopBounds loop_bounds(const RenderSettings& settings, const Scene* scene = nullptr);

// The worst-case loop iterations of one invocation (one pixel) under these
// settings, summed over every loop of march.glsl: samples * (max_steps +
// normal taps + AO samples + shadow lights * shadow_steps + bump taps + the
// light loops). Above kLlvmpipeLoopLimit llvmpipe would cut pixels short.
uint64_t loop_iterations(const RenderSettings& settings, const Scene* scene = nullptr);
// The worst-case map() evaluations of one invocation: samples * (max_steps
// + the loops of the surface terms that call map(): normal taps, AO samples,
// shadow steps, bump taps). Each runs the instanced groups' list loops
// (instancing.h) once more.
uint64_t map_evaluations(const RenderSettings& settings, const Scene* scene = nullptr);
// The iterations the instanced groups' list loops may take per map()
// evaluation, all groups together, for the shader to stay within
// kLlvmpipeLoopLimit: (limit - loop_iterations) / map_evaluations.
uint32_t instance_list_budget(const RenderSettings& settings, const Scene* scene = nullptr);

// How the render main is entered. Main: GL's main() over gl_FragCoord
// (gl330, webgl2). MainImage: Shadertoy's `void mainImage(out vec4
// fragColor, in vec2 fragCoord)` over fragCoord, no main(). MainImageFlipped:
// the same and a main() that calls it with y flipped (Vulkan's gl_FragCoord
// counts rows from the top; the image stays upright).
enum class MarchEntry : uint8_t { Main, MainImage, MainImageFlipped };

struct MarchOptions {
  // For a self-contained shader (GlslOptions::self_contained): a material
  // root computed once per frame is called as its function, not read from
  // its uniform.
  bool self_contained = false;
  MarchEntry entry = MarchEntry::Main;
};

// The render main for this scene: only the material roots it has are called.
ShaderMain march_main(const RenderSettings& settings, const Scene& scene, const MarchOptions& options = {});
// The same for a scene with no material roots.
ShaderMain march_main(const RenderSettings& settings);
// text with its conditional blocks resolved where the defines ("NAME
// VALUE", as ShaderMain::defines) decide them: #ifdef NAME, #ifndef NAME,
// and #if / #elif over comparisons (== != < > <= >=) of integers and
// defined names joined by ||. The directives and the inactive lines go, so
// a term switched off leaves no text behind; a condition of any other form
// is kept verbatim with its whole block, for the driver to decide.
std::string resolve_conditionals(const std::string& text, const std::vector<std::string>& defines);

// The value of one of march_main's uniforms under these settings.
std::optional<UniformValue> setting_value(const RenderSettings& settings, const UniformDecl& decl);

}  // namespace sdf::render
