// The audit of a scene's step bounds (sdfc audit): the derived Lipschitz
// bound of the distance (compiler/lipschitz.h) against the gradient
// measured by sampling and then hunted by a climb, over the scene's bounds,
// and the scene's own render.lipschitz against what was measured.
//
// The bounds: the finite part the framing search finds (framing.h), widened
// by a quarter of its size on every side, or the cube [-half, half]^3 when
// the caller gives half > 0 or nothing finite is found (half 4 then). The
// samples: a Halton sequence of points in that box (deterministic), at each
// the central-difference gradient of the distance in double, at step h =
// 1e-6 of the box's size and at h / 4; where the estimate grows as the step
// shrinks, the point straddles a jump of the field (floor, sign, a repeated
// shape that leaves its cell), where no gradient exists: counted apart.
//
// The hunt: from the kAuditStarts largest samples (no two within
// kAuditReach of the box's size of each other on every axis, so each climbs
// its own hill), a local search of kAuditRounds rounds, each trying
// kAuditTries points (a Halton sequence in bases 7, 11, 13, so
// deterministic) in a cube about the best point so far, of half-side
// kAuditReach of the box's size at first and halved after every round that
// finds nothing better, clamped to the box. A point scores the difference
// quotient |f(b) - f(a)| / |b - a| of the pair a, b = p -+ h u, u the
// direction of the gradient there, at h and at h / 4 (the smaller; a point
// where it grows fourfold straddles a jump and scores nothing). The best
// pair is a difference quotient the field reaches, so a lower bound of its
// Lipschitz constant over the box: a step bound below it is unsound there,
// whatever the sampling missed. The whole audit costs 12 evaluations per
// sample and at most kAuditStarts * (kAuditRounds * kAuditTries + 1) * 10
// for the hunt (184,960), whatever the scene. The box leaves out the
// scene's infinite parts (a ground plane), which the render sees: --half
// hunts over a cube instead.
//
// A sampled gradient or hunted quotient above the derived bound is a defect
// of the bound (or a field continuous where the IR says it jumps): the audit
// reports where. A scene's render.lipschitz = L steps every ray by d / L
// (divided again by render.step_scale): the audit reports it too low when the
// hunted quotient exceeds L / step_scale.
#pragma once
#include <string>

#include "host_uniforms.h"
#include "lipschitz.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

inline constexpr size_t kAuditSamples = 20000;
inline constexpr size_t kAuditStarts = 64, kAuditRounds = 12, kAuditTries = 24;
inline constexpr double kAuditReach = 0.05;  // the first round's half-side, of the box's size

// |f(b) - f(a)| / |b - a| for two points near each other.
struct Quotient {
  double value = 0;
  Vec3 a{}, b{};
  Vec3 at() const { return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2}; }
  double apart() const;  // |b - a|
};
// "2.13624" (6 significant digits), as the report and E0560 quote values.
std::string measured_text(double v);

struct Audit {
  Vec3 lo{}, hi{};     // the box sampled
  bool framed = false;  // the box came from the framing search
  double derived = 0;   // the distance's bound over the box
  Exactness cls = Exactness::Exact;
  double largest = 0;   // the largest sampled gradient length
  Vec3 where{};         // and where it was found
  size_t samples = 0, jumps = 0;
  Quotient hunted;      // the largest difference quotient the hunt found
  size_t hunt_starts = 0, hunt_evaluations = 0;
  double setting = 0;     // the scene's render.lipschitz (0: not set, the derived bounds per part)
  double step_scale = 1;  // and its render.step_scale
  bool exceeded() const { return above(std::max(largest, hunted.value), derived); }
  // The bound the march steps by with the scene's setting: L / step_scale.
  double setting_bound() const { return setting / step_scale; }
  bool setting_too_low() const { return setting > 0 && above(hunted.value, setting_bound()); }
  static bool above(double measured, double bound) { return measured > bound * (1 + 1e-6) + 1e-6; }
};

// The box an audit samples (above): the coordinates only, and whether it
// came from the framing search.
struct AuditBounds {
  Vec3 lo{}, hi{};
  bool framed = false;
  Box box() const { return {{lo[0], hi[0]}, {lo[1], hi[1]}, {lo[2], hi[2]}}; }
};
AuditBounds audit_bounds(const Scene& scene, const FrameInputs& frame, double half = 0);

Audit audit_scene(const Scene& scene, const FrameInputs& frame, size_t samples = kAuditSamples, double half = 0);

// The report: the box, the derived bound and class, the largest sampled
// gradient and where, the hunted quotient and its pair (their midpoint and
// how far apart), their ratios to the
// derived bound, the jumps, and the scene's render.lipschitz against the
// hunted quotient.
std::string audit_text(const Audit& a);

}  // namespace sdf::render
