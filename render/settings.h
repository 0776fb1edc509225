// Render settings: everything the renderer decides that the scene does not.
//
// This folder is the renderer: render policy (camera, lights, materials'
// defaults, sky, fog, the march and its budgets, the lighting terms, the
// views, the colour of an error) lives here and nowhere else. One documented
// algorithm (march.glsl's header comment) is implemented twice: as GLSL
// (shader.cpp gives it to the emitter as a ShaderMain; the GL runtime draws
// it) and on the CPU over the interpreter (cpu.h). The compiler gives the
// scene's functions; the GL runtime (runtime/gl_draw.h) only dispatches draws.
//
// The defaults here are the documented defaults of docs/rendering.md. A scene's
// blocks (camera, light, background, render) override them per frame
// (scene_settings.h), and the command line overrides the scene.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sdf::render {

using Vec3 = std::array<double, 3>;

// The colour of a pixel whose ray met a NaN distance, or whose colour is not
// finite (sdfc's NaN rule, docs/internals.md): magenta, so it cannot pass for sky.
inline constexpr std::array<uint8_t, 3> kNanColor = {255, 0, 255};

struct Camera {
  Vec3 eye = {3.0, 2.2, 4.0};
  Vec3 target = {0.0, 0.0, 0.0};
  Vec3 up = {0.0, 1.0, 0.0};
  double fov = 58.10920819815429;  // vertical field of view, degrees: a focal length of 1.8
};

// A directional light shines from `direction`, a point light from
// `position`; a sky light is a hemisphere around `direction`
// (clamp(0.5 + 0.5 n.L, 0, 1), times the AO, no shadow, no specular): the
// default fill.
struct Light {
  enum class Kind : uint8_t { Directional, Point, Sky } kind = Kind::Directional;
  Vec3 direction = {0.6, 0.8, 0.4};  // towards the light (directional, sky)
  Vec3 position = {0.0, 5.0, 0.0};   // point lights
  Vec3 color = {1.0, 0.95, 0.85};
  double intensity = 1.0;
  double softness = 8.0;  // iq's penumbra factor k: larger is harder
  bool shadows = true;
};

// The material of every shape the scene does not paint.
struct Material {
  Vec3 color = {0.85, 0.75, 0.60};
  double specular = 0.25;
  double roughness = 0.5;
};

struct Background {
  Vec3 sky = {0.35, 0.50, 0.80};      // straight up
  Vec3 horizon = {0.80, 0.87, 1.0};   // towards the horizon and below
  Vec3 fog_color = {0.80, 0.87, 1.0};
  // fog = 1 - exp(-density * t^2). Unless set (by the scene's background
  // block), the density is this one at the default far distance and goes as
  // 1 / far^2 (RenderSettings::fog), so the fog reaches the same share of
  // the way to far in a scene of any size.
  double fog_density = 0.002;
  bool fog_density_set = false;
  // A hit fades into the sky over this last fraction of far (smoothstep), so
  // a surface cut off by far shows no edge. 0: no fade.
  double sky_fade = 0.2;
};

// How the primary ray steps (march.glsl's step 2). Both take plain sphere
// tracing steps at relax 1.
enum class MarchMethod : uint8_t {
  Relaxed,      // Keinert et al. 2014: every step relax * d, plain after a step that fails
  Accelerated,  // Balint and Valasek 2018: the step from the planar extrapolation of the last two distances
};

struct March {
  int max_steps = 192;    // compile-time loop bound
  double far = 40.0;      // ray length at which a ray is sky
  double hit_eps = 4e-4;  // hit when d < hit_eps * max(t, hit_floor)
  double hit_floor = 0.1;
  double min_step = 0.0;  // smallest step taken
  double relax = 1.9;     // the relaxation (1: plain sphere tracing; MarchMethod says how steps use it)
  MarchMethod method = MarchMethod::Accelerated;  // at relax 1.9: 0.59-0.92x plain's steps at equal error (steps_bench)
  double step_scale = 1.0;  // every step is d * step_scale (a step factor below 1 is safer, above 1 faster)
  // The field's Lipschitz bound: 0 (the default) uses the bounds the
  // compiler derives per part (compiler/lipschitz.h), so only the parts that
  // over-estimate are stepped more carefully; L >= 1 overrides them with one
  // global bound (every step d / L).
  double lipschitz = 0.0;
};

// Level of detail of the fbm displacement (compiler: the fbm built-in).
struct Detail {
  int max_octaves = 16;  // no fbm sums more octaves than this
  bool lod = true;       // fade octaves finer than a sample's footprint where they are evaluated (detail.h)
};

// The CPU renderer's arithmetic: float, the shader's (the default), or
// double, the ground truth of --quality reference and sdfc tradeoff. The
// GL renderer always draws in float.
enum class Precision : uint8_t { Float, Double };

struct Lighting {
  bool ao = true;
  int ao_samples = 5;     // the seed's 5 samples along the normal
  double ao_delta = 0.1;  // sample i at i * ao_delta, weight 1 / 2^i
  double ao_strength = 3.0;  // ao = clamp(1 - ao_strength * occlusion, 0, 1)
  bool shadows = true;
  int shadow_steps = 32;  // compile-time loop bound per light
  double shadow_start = 0.02;    // the shadow ray starts this far from the hit
  double shadow_min_step = 0.02;  // each shadow step is clamp(d, min, max)
  double shadow_max_step = 0.5;
  double shadow_softness = 0;  // > 0: every light's penumbra factor k, overriding the lights' own
  bool specular = true;
  bool fog = true;
  bool bump = true;        // materials' bump amplitude (0 leaves the normal alone)
  int normal_taps = 6;     // 6: central differences; 4: the tetrahedron
  double normal_eps = 5e-4;  // scaled by max(t, 1), never under 4 ulps of the hit's largest coordinate
  double gamma = 2.2;
};

// What a render draws per pixel: one row of views.def each.
enum class View : uint8_t {
#define VIEW(e, ...) e,
#include "views.def"
#undef VIEW
};

// A view's row of views.def (the columns are explained there).
struct ViewInfo {
  View view;
  const char* name;
  const char* define;
  bool viewer;
  bool readout;
  bool surface;
  const char* description;
};

// Every view, in the View enum's order: kViews[i].view is View(i).
inline constexpr ViewInfo kViews[] = {
#define VIEW(e, ...) ViewInfo{.view = View::e, __VA_ARGS__},
#include "views.def"
#undef VIEW
};

const ViewInfo& view_info(View v);
const char* view_name(View v);  // "shaded", ...
// The view named `name` (a row's name, exactly); false for another name.
bool parse_view(const std::string& name, View& out);
// Every view's name in the table's order, joined by ", " ("shaded, steps, ...").
std::string view_names();

// The renderer uses the first kMaxLights lights.
inline constexpr size_t kMaxLights = 8;

// The lights used when the scene gives none: a warm key light casting soft
// shadows and a blue sky fill, in the seed's style.
std::vector<Light> default_lights();

struct RenderSettings {
  Camera camera;
  bool camera_given = false;  // by the scene or the command line; else frame automatically
  std::vector<Light> lights;  // empty: the default key light and sky fill
  Material material;
  Background background;
  March march;
  Lighting lighting;
  Detail detail;
  Precision precision = Precision::Float;
  int aa = 1;  // aa x aa samples per pixel
  View view = View::Shaded;
  // The largest coordinate offset the scene still adds to the point before
  // reading it (relative.h, world_scale): where a field reads p + 4e7 in
  // float, the normal's epsilon must exceed that position's ULP.
  double world_scale = 0;
  // lights, or the default ones when there are none, each with
  // lighting.shadow_softness as its softness when that is above 0.
  std::vector<Light> effective_lights() const;
  // The fog density the renderers use: background.fog_density as set, else
  // scaled to the far distance (fog_density * (March{}.far / far)^2).
  double fog() const;
};

// The first setting out of its range, as "aa must be from 1 to 8, got 0"
// (named as in settings.h), or "" when every setting is usable. Both
// backends clamp what they cannot draw (aa and max_steps to at least 1,
// normal_taps to 4 or 6) rather than fail, so a caller that skips this
// check gets a picture, not a crash.
std::string check_settings(const RenderSettings& settings);

// The stats view encodes, per pixel, the primary ray of the pixel's first
// sample: R and G the step count (low byte, high byte), B the class bits
// below, A 255. Both backends write it; the render report reads it.
enum PixelClass : uint8_t {
  kPixelHit = 1,
  kPixelOutOfSteps = 2,  // the step budget ran out before a hit or the far plane
  kPixelOvershoot = 4,   // some step landed inside the surface beyond the threshold
  kPixelNonFinite = 8,   // a NaN or infinite distance, or a colour that is not finite
  kPixelInside = 16,     // the ray started inside a solid (d < 0 at the eye)
};

struct RenderStats {
  size_t pixels = 0, hit = 0, out_of_steps = 0, overshoot = 0, non_finite = 0, inside = 0;
  uint64_t total_steps = 0;
  int max_steps = 0;
};
// The stats of a stats-view image (RGBA8, any row order).
RenderStats stats_of(const std::vector<uint8_t>& rgba);

// The ray view encodes, per pixel, the primary ray of the pixel's first
// sample, for measuring depth against a reference: R, G, B the 24-bit
// fixed-point q = floor(clamp(t / far, 0, 1) * 2^24), at most 2^24 - 1,
// high byte first; A its class bits above. Both backends write it (no
// shading, one sample per pixel); the CPU renderer can also give the
// unrounded t (CpuOptions::rays). A miss's t is that of its last step,
// clamped to far.
inline constexpr uint32_t kRayUnit = 1u << 24;
struct RayPixel {
  double t = 0;     // along the ray from the eye, in world units
  uint8_t cls = 0;  // PixelClass bits
};
// The rays of a ray-view image of w x h pixels (RGBA8, any row order, pixel
// i of the result from pixel i of the image): t = q / 2^24 * far, within
// far / 2^24 below the t the renderer had. Empty when rgba does not hold w x
// h pixels.
std::vector<RayPixel> rays_of(const std::vector<uint8_t>& rgba, int w, int h, double far);

}  // namespace sdf::render
