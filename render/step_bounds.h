// Step bounds for a render: a scene (relative to the render's origin) and
// its settings -> the same scene with a second field beside its distance,
// the step the march advances by, so the march never steps past a surface
// of a field that over-estimates (a twist, a bend, an fbm displacement),
// while the hit test, the normal, AO, the penumbra, the materials and every
// other reader read the distance itself (roots[0], unchanged).
//
// How: the derived bound of every node over the render's reach (a cube of
// half-size `reach` about the origin). Where the distance's bound is at
// most 1, the scene is unchanged and the march steps by the distance.
// Otherwise each over-estimating part below the distance's min/max/neg
// spine (lipschitz.h over_parts) is bounded on its own: its surface is
// located by the framing search (framing.h: the interpreter sampled on an
// octree, sampling rather than intervals, because intervals lose the
// correlation of a rotated point's coordinates and cannot shrink a twist's
// box) on the part with its own offsets taken out (the least constant it
// adds to each coordinate), so the box found moves with the scene and does
// not depend on where the scene or the render origin is; that box is widened by 4% of its size (the search's cells are about
// 3%) plus two margins (2% of its size each), and the part's bound is
// derived again over the widened box, where it is much smaller than over
// the reach (a twist's bound grows with the distance from its axis). The
// step takes the part divided by that bound inside the box (or the larger
// of that and its shell's bound, lipschitz.h shell_of: a shape displaced by
// a bounded term steps as the shape away from it), and the distance to the
// box (plus a margin) outside it. A part whose surface the search does not
// find as finite (a twisted plane), or whose value outside its box is not
// positive, is divided by its bound over the whole reach instead. However
// large a finite bound, the part is stepped by it (slow, never wrong); only
// a part with no finite bound is left as it is, and the report says so.
// The scene then has the root kMarchRoot, a vec2 of the distance and the
// step (march.glsl's map_march(), cpu.cpp's march tape).
// settings.march.lipschitz >= 1 overrides all of it (relative_settings folds
// it into the step scale).
#pragma once
#include <string>
#include <vector>

#include "host_uniforms.h"
#include "lipschitz.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

inline constexpr size_t kMaxBoundedParts = 32;  // parts bounded on their own; the rest share the reach's bound
// The root of a stepped scene that the march reads: vec2(distance, step).
inline constexpr const char* kMarchRoot = "march";

struct StepPart {
  Span span;            // the part's expression in the scene
  double bound = 1;     // over its box (guarded) or over the reach
  bool guarded = false;  // bounded in its box, the distance to the box outside
  bool unbounded = false;  // no finite bound: left as it is
  Vec3 lo{}, hi{};       // its box, when guarded
  bool shell = false;    // stepped by its shell's bound away from it (lipschitz.h shell_of)
  double core_bound = 1;  // the shell's core's bound
  int grid = 0;           // local bounds over grid^3 cells of its box (0: none)
  double cell_lo = 0, cell_hi = 0;  // the least and largest of them
};

struct StepReport {
  double whole = 1;  // the distance's bound over the reach
  Exactness cls = Exactness::Exact;
  bool overridden = false;  // render.lipschitz was given
  std::vector<StepPart> parts;
};

Scene bounded_scene(const Scene& relative, const RenderSettings& settings, const FrameInputs& frame, double reach,
                    StepReport* report = nullptr);

// The scene as the renderer draws it, one definition for render, trace,
// tradeoff, the targets, the tests and the benchmarks: its fbm octaves capped
// and faded for this camera and image height (detail.h), then about
// `origin` (relative.h) for points within `reach` of it (every frame's
// render_reach: the replay decides mirror planes and unions by it), then
// with the step beside its distance (above).
Scene drawn_scene(const Scene& world, const RenderSettings& settings, const FrameInputs& frame, int height,
                  const Vec3& origin, double reach, StepReport* report = nullptr);

// The drawn scene's root kMarchRoot, nullptr when it steps by its distance.
const Root* march_root(const Scene& drawn);

// "the distance is a lower bound of the distance (L <= 1): plain steps", or
// one line per part, naming its span "at bytes B..E" (the driver's
// located() spells it FILE:LINE:COL 'text', as for trace). The parts of one
// expression (a repeat's neighbour copies, a mirror's sides) are one line,
// "(N copies)": the largest of their bounds, the box around their boxes.
std::vector<std::string> step_report_lines(const StepReport& report);

// When the march ran out of steps on more than 10% of the pixels and parts
// are stepped by a bound above 1: one warning that names each such part
// once (as step_report_lines does) and its bound, the steps it costs; else none.
std::vector<std::string> out_of_steps_lines(const StepReport& report, const RenderStats& stats);

}  // namespace sdf::render
