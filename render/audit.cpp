#include "audit.h"

#include <algorithm>
#include <cmath>

#include "framing.h"
#include "interp.h"
#include "source.h"
#include "tape.h"

namespace sdf::render {
namespace {

// The i-th point of the Halton sequence in bases 2, 3, 5.
double radical_inverse(size_t i, size_t base) {
  double f = 1, r = 0;
  for (; i > 0; i /= base) {
    f /= static_cast<double>(base);
    r += f * static_cast<double>(i % base);
  }
  return r;
}

}  // namespace

AuditBounds audit_bounds(const Scene& scene, const FrameInputs& frame, double half) {
  AuditBounds b;
  if (half <= 0) {
    Framing f = frame_scene(scene, frame, 1.0);
    if (f.found) {
      double w = 0.25 * std::max({f.hi[0] - f.lo[0], f.hi[1] - f.lo[1], f.hi[2] - f.lo[2]});
      for (size_t i = 0; i < 3; ++i) b.lo[i] = f.lo[i] - w, b.hi[i] = f.hi[i] + w;
      b.framed = true;
      return b;
    }
    half = 4;
  }
  b.lo = {-half, -half, -half};
  b.hi = {half, half, half};
  return b;
}

Audit audit_scene(const Scene& scene, const FrameInputs& frame, size_t samples, double half) {
  Audit a;
  AuditBounds bounds = audit_bounds(scene, frame, half);
  a.lo = bounds.lo;
  a.hi = bounds.hi;
  a.framed = bounds.framed;
  Box box = bounds.box();
  box.with_params(frame.params);
  box.time = Interval::point(frame.time);
  Lipschitz l = lipschitz(scene.ir, box);
  a.derived = l.bound(scene.distance());
  a.cls = l.cls[scene.distance()];
  Tape tape = make_tape(scene.ir, scene.distance());
  Evaluator<double> ev(tape);
  ev.set_time(frame.time);
  for (size_t i = 0; i < frame.params.size(); ++i) ev.set_param(i, frame.params[i]);
  double size = std::max({a.hi[0] - a.lo[0], a.hi[1] - a.lo[1], a.hi[2] - a.lo[2]});
  auto gradient = [&](const Vec3& p, double h) {
    double g2 = 0;
    for (size_t axis = 0; axis < 3; ++axis) {
      Vec3 u = p, v = p;
      u[axis] += h;
      v[axis] -= h;
      double d = (ev.eval_one(u[0], u[1], u[2]) - ev.eval_one(v[0], v[1], v[2])) / (2 * h);
      g2 += d * d;
    }
    return std::sqrt(g2);
  };
  double h = 1e-6 * size;
  for (size_t i = 1; i <= samples; ++i) {
    Vec3 p{};
    const size_t base[3] = {2, 3, 5};
    for (size_t k = 0; k < 3; ++k) p[k] = a.lo[k] + (a.hi[k] - a.lo[k]) * radical_inverse(i, base[k]);
    double coarse = gradient(p, h), fine = gradient(p, h / 4);
    if (!std::isfinite(coarse) || !std::isfinite(fine)) continue;
    if (fine > 2 * coarse + 1e-6) {
      ++a.jumps;
      continue;
    }
    ++a.samples;
    double g = std::min(coarse, fine);
    if (g > a.largest) a.largest = g, a.where = p;
  }
  return a;
}

std::string audit_text(const Audit& a) {
  std::string out = "bounds: " + format_vec(a.lo) + " .. " + format_vec(a.hi) +
                    (a.framed ? " (the scene's finite part, widened by a quarter)\n" : " (a cube about the origin)\n");
  out += "derived bound: L <= " + number_text(a.derived) + " (" + exactness_name(a.cls) + ")\n";
  out += "largest sampled |grad|: " + number_text(a.largest) + " at " + format_vec(a.where) + " (" +
         std::to_string(a.samples) + " samples, central differences in double)\n";
  if (a.derived > 0 && a.derived < INFINITY)
    out += "sampled / derived: " + number_text(std::round(a.largest / a.derived * 1000) / 1000) + "\n";
  if (a.jumps) out += std::to_string(a.jumps) + " samples straddle a jump of the field (no gradient there): skipped\n";
  if (a.exceeded()) out += "the sampled gradient exceeds the derived bound: the bound is wrong there (please report)\n";
  return out;
}

}  // namespace sdf::render
