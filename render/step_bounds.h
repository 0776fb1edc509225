// Step bounds for a render: a scene (relative to the render's origin) and
// its settings -> the same scene whose distance root is the step field of
// compiler/lipschitz.h, so the march never steps past a surface of a field
// that over-estimates (a twist, a bend, an fbm displacement).
//
// How: the derived bound of every node over the render's reach (a cube of
// half-size `reach` about the origin). Where the distance's bound is at
// most 1, the scene is unchanged. Otherwise each over-estimating part below
// the distance's min/max/neg spine (lipschitz.h over_parts) is bounded on
// its own: its surface is located by the framing search (framing.h: the
// interpreter sampled on an octree, sampling rather than intervals, because
// intervals lose the correlation of a rotated point's coordinates and
// cannot shrink a twist's box), that box is widened by 4% of its size
// (the search's cells are about 3%) plus two margins (2% of its size each), and the part's bound is derived
// again over the widened box, where it is much smaller than over the reach
// (a twist's bound grows with the distance from its axis). The step field
// takes the part divided by that bound inside the box, and the distance to
// the box (plus a margin) outside it. A part whose surface the search does
// not find as finite (a twisted plane), or whose value outside its box is
// not positive, is divided by its bound over the whole reach instead; a part
// whose bound is infinite or above kMaxStepBound is left as it is, and the
// report says so. A part divided by L meets the hit test at up to L times
// the threshold from its surface.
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
// A part whose bound exceeds this is left as it is: divided by more, its
// field would pass the hit test (d < eps) at L times eps from its surface
// and spend L times the steps; the report says to measure it (sdfc audit)
// and set render.lipschitz.
inline constexpr double kMaxStepBound = 16;

struct StepPart {
  Span span;            // the part's expression in the scene
  double bound = 1;     // over its box (guarded) or over the reach
  bool guarded = false;  // bounded in its box, the distance to the box outside
  bool unbounded = false;  // no usable bound (infinite or above kMaxStepBound): left as it is
  Vec3 lo{}, hi{};       // its box, when guarded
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
// tradeoff, the tests and the benchmarks: its fbm octaves capped and faded
// for this camera and image height (detail.h), then about `origin`
// (relative.h, within render_reach of the settings), then its distance
// replaced by the step field (above). With keep_distance the distance
// itself is carried through as the last root (the library target's map()
// beside its step field).
Scene drawn_scene(const Scene& world, const RenderSettings& settings, const FrameInputs& frame, int height,
                  const Vec3& origin, StepReport* report = nullptr, bool keep_distance = false);

// "the distance is a lower bound of the distance (L <= 1): plain steps", or
// one line per part, naming its span "at bytes B..E" (the driver's
// located() spells it FILE:LINE:COL 'text', as for trace).
std::vector<std::string> step_report_lines(const StepReport& report);

}  // namespace sdf::render
