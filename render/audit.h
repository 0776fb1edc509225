// The audit of a scene's step bounds (sdfc audit): the derived Lipschitz
// bound of the distance (compiler/lipschitz.h) against the gradient
// measured by sampling, over the scene's bounds.
//
// The bounds: the finite part the framing search finds (framing.h), widened
// by a quarter of its size on every side, or the cube [-half, half]^3 when
// the caller gives half > 0 or nothing finite is found (half 4 then). The
// samples: a Halton sequence of points in that box (deterministic), at each
// the central-difference gradient of the distance in double, at step h =
// 1e-6 of the box's size and at h / 4; where the estimate grows as the step
// shrinks, the point straddles a jump of the field (floor, sign, a repeated
// shape that leaves its cell), where no gradient exists: counted apart.
// A sampled gradient above the derived bound is a defect of the bound (or a
// field continuous where the IR says it jumps): the audit reports where.
#pragma once
#include <string>

#include "host_uniforms.h"
#include "lipschitz.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

inline constexpr size_t kAuditSamples = 20000;

struct Audit {
  Vec3 lo{}, hi{};     // the box sampled
  bool framed = false;  // the box came from the framing search
  double derived = 0;   // the distance's bound over the box
  Exactness cls = Exactness::Exact;
  double largest = 0;   // the largest sampled gradient length
  Vec3 where{};         // and where it was found
  size_t samples = 0, jumps = 0;
  bool exceeded() const { return largest > derived * (1 + 1e-6) + 1e-6; }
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
// gradient and where, their ratio, the jumps.
std::string audit_text(const Audit& a);

}  // namespace sdf::render
