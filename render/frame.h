// The frame's plan: a scene and what a caller asks of a render -> what every
// consumer draws. One owner for the sequence, on the model of Fidget's
// ImageRenderConfig::run: the driver's render, trace and tradeoff, the
// library, the viewer, the shader targets, the tests and the benchmarks ask
// plan_frame() and a Renderer (renderer.h), and none writes the steps again.
//
// plan_frame() takes the steps that hold for the whole render, in order:
//  1. the settings: the render defaults, a --quality preset other than
//     reference, the scene's blocks, --quality reference, the knobs
//     (knobs.h), then the request's camera, aa, view and precision; or the
//     request's own settings (tests and benchmarks that set them by hand);
//  2. framing: with no camera given, the camera framed at the request's
//     aspect at the first frame (framing.h), fitted to every frame;
//  3. the render origin, the first frame's eye on a grid (relative.h);
//  4. the drawn scene: fbm octaves for this camera and image height
//     (detail.h), about the origin (relative.h), the step field of its
//     over-estimating parts (step_bounds.h).
// Each frame then has its world settings (settings()), those settings about
// the origin (drawn_settings(): step 5, with the step scale of a
// render.lipschitz override folded in), and frame_shader() gives the shader
// of drawn settings: the loop budget and the instancing plan (shader.h,
// instancing.h) and the march's main with map() emitted (step 6). The
// renderer checks and draws it (renderer.h: the shader budget, glslang, the
// GL program and the host's uniforms, or the CPU renderer).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "framing.h"
#include "glsl.h"
#include "host_uniforms.h"
#include "instancing.h"
#include "knobs.h"
#include "scene.h"
#include "settings.h"
#include "shader.h"
#include "step_bounds.h"

namespace sdf::render {

// The image a render draws: each side at most kMaxImageSide, at most
// kMaxImagePixels in all (the driver's --size and the library's
// RenderOptions are held to them; docs/limits.md's table quotes them).
inline constexpr long kMaxImageSide = 16384;
inline constexpr long kMaxImagePixels = 64l << 20;
// Empty when w x h is a size a render can draw, else why not.
std::string check_image_size(long w, long h);

// The frame at t = 0 with the params' defaults, no settings callback: the
// scene's default frame, in one place.
FrameInputs default_frame(const Scene& scene);

// The scene's settings at its default frame (its blocks over the render
// defaults; no knobs, no framing).
RenderSettings scene_settings(const Scene& scene);

// The camera a caller gives (--eye, --target, --up, --fov): eye or target
// give the camera (no framing); up and fov alone shape the framed camera.
struct CameraChoice {
  std::optional<Vec3> eye = std::nullopt, target = std::nullopt, up = std::nullopt;
  std::optional<double> fov = std::nullopt;
};

// What a caller asks of a render, as data; every field has the default of
// `sdfc render` with no flags.
struct FrameRequest {
  int width = 1280, height = 720;
  // The first frame: its time and the params (empty: their defaults).
  double time = 0;
  // The times of the other frames drawn with the plan (an animation's): the
  // drawn scene holds within render_reach of every frame's camera, not only
  // the first's (the replay about the origin decides mirror planes and
  // unions by that reach, relative.h).
  std::vector<double> later_times = {};
  std::vector<double> params = {};
  KnobChoice knobs = {};
  CameraChoice camera = {};
  std::optional<int> aa = std::nullopt;      // not given: the scene's render { aa }
  std::optional<View> view = std::nullopt;   // not given: shaded
  std::optional<Precision> precision = std::nullopt;  // not given: the knobs' (reference is double)
  // Given: these world settings instead of step 1 (knobs and the choices
  // above are not read); framing still applies when they give no camera.
  std::optional<RenderSettings> settings = std::nullopt;
  // False: no framing, the settings' camera as it is even when nothing
  // gave it (tests and benchmarks that set every setting by hand).
  bool frame_camera = true;
  // The time the camera is framed at (not given: time): an animation's
  // shards frame at its first frame, so each has the same camera.
  std::optional<double> framing_time = std::nullopt;
  // Given: this framing instead of framing again (tradeoff frames once for
  // all its configurations).
  std::optional<Framing> framing = std::nullopt;
  // Given: this origin instead of the first frame's eye on a grid (the
  // library target is drawn about 0, in world coordinates).
  std::optional<Vec3> origin = std::nullopt;
};

struct FramePlan {
  const Scene* world = nullptr;  // the scene as checked; must outlive the plan
  FrameRequest request = {};    // with the params filled
  std::optional<Framing> framing = std::nullopt;  // when the camera was framed
  RenderSettings first = {};     // the first frame's world settings
  Vec3 origin{};
  double reach = 0;              // how far from the origin any frame evaluates (render_reach)
  Scene drawn;                   // about the origin, its distance the step field
  StepReport steps = {};         // how the drawn scene's parts are stepped

  // The inputs of the frame at this time (the request's params).
  FrameInputs inputs(double time) const;
  // The world settings of a frame: step 1 at its inputs (the scene's blocks
  // may read t and the params), the framed camera fitted.
  RenderSettings settings(const FrameInputs& in) const;
  // World settings about the origin, as the shader and the CPU renderer
  // take them (relative.h relative_settings).
  RenderSettings drawn_settings(const RenderSettings& world) const;
};

// Step 1 alone at these inputs, without framing: what the driver checks the
// camera of (driver::check_camera) before it plans.
RenderSettings requested_settings(const Scene& scene, const FrameRequest& request, const FrameInputs& in);

// A frame's world settings: requested_settings() with the framed camera
// fitted (FramePlan::settings; tradeoff checks each configuration's so
// before any work).
RenderSettings framed_settings(const Scene& scene, const FrameRequest& request, const std::optional<Framing>& framing,
                               const FrameInputs& in);

// Steps 1-4. The camera is not checked here: the caller checks the camera
// of requested_settings() first where a flag can be wrong.
FramePlan plan_frame(const Scene& scene, const FrameRequest& request = {});

// The instancing of the drawn scene's large unions (instancing.h): none for
// a stepped scene, whose map_march() writes every member (the instanced
// loop is map()'s, which the march then does not call).
InstancePlan drawn_instancing(const Scene& drawn, const InstanceOptions& options);

// The shader of a frame: the march's main for these drawn settings, map()
// emitted with the large unions instanced within its loop budget.
struct FrameShader {
  ShaderMain main = {};
  uint32_t loop_budget = 0;
  GlslShader frag = {};
  // What makes two frames' programs the same: the main's text and defines.
  std::string key = {};
};
// The key alone (the renderer's program cache looks it up before emitting).
std::string shader_key(const ShaderMain& main);
// plan, when given, is the instancing of the drawn scene for this loop
// budget (instance_list_budget of the settings); else it is made here.
FrameShader frame_shader(const FramePlan& plan, const RenderSettings& drawn, const std::string& scene_name,
                         const InstancePlan* plan_for_budget = nullptr);

}  // namespace sdf::render
