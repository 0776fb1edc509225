#include "audit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "framing.h"
#include "interp.h"
#include "scene_settings.h"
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

double length(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// The distance in double at the frame's time and params, counting its
// evaluations.
class Field {
 public:
  Field(const Scene& scene, const FrameInputs& frame) : tape_(make_tape(scene.ir, scene.distance())), ev_(tape_) {
    ev_.set_time(frame.time);
    ev_.set_params(frame.params);
  }
  Field(const Field&) = delete;
  Field& operator=(const Field&) = delete;

  double at(const Vec3& p) {
    ++evaluations;
    return ev_.eval_one(p[0], p[1], p[2]);
  }
  Vec3 gradient(const Vec3& p, double h) {
    Vec3 g{};
    for (size_t axis = 0; axis < 3; ++axis) {
      Vec3 u = p, v = p;
      u[axis] += h;
      v[axis] -= h;
      g[axis] = (at(u) - at(v)) / (2 * h);
    }
    return g;
  }
  // The pair p -+ h u and its difference quotient.
  Quotient quotient(const Vec3& p, const Vec3& u, double h) {
    Quotient q;
    for (size_t k = 0; k < 3; ++k) q.a[k] = p[k] - h * u[k], q.b[k] = p[k] + h * u[k];
    q.value = std::fabs(at(q.b) - at(q.a)) / (2 * h);
    return q;
  }

  size_t evaluations = 0;

 private:
  Tape tape_;
  Evaluator<double> ev_;
};

struct Sample {
  double gradient = 0;
  Vec3 at{};
};

// A point's score in the hunt (audit.h): the quotient along its gradient at
// h and h / 4, the smaller; nothing where there is no gradient or it
// straddles a jump.
Quotient score(Field& f, const Vec3& p, double h) {
  Vec3 g = f.gradient(p, h);
  double n = length(g);
  if (!std::isfinite(n) || n == 0) return {};
  Vec3 u = {g[0] / n, g[1] / n, g[2] / n};
  Quotient coarse = f.quotient(p, u, h), fine = f.quotient(p, u, h / 4);
  if (!std::isfinite(coarse.value) || !std::isfinite(fine.value) || fine.value > 2 * coarse.value + 1e-6) return {};
  return fine.value < coarse.value ? fine : coarse;
}

// The climb from one start: tries about the best point so far in a cube
// that halves after every round that finds nothing better; `seed` picks
// this climb's stretch of the sequence, so no two climbs try the same
// offsets.
Quotient climb(Field& f, const Audit& a, Vec3 best_at, double size, double h, size_t seed) {
  Quotient best = score(f, best_at, h);
  double r = kAuditReach * size;
  size_t i = 1 + seed * kAuditRounds * kAuditTries;
  for (size_t round = 0; round < kAuditRounds; ++round) {
    Vec3 centre = best_at;
    for (size_t t = 0; t < kAuditTries; ++t, ++i) {
      Vec3 p{};
      const size_t base[3] = {7, 11, 13};
      for (size_t k = 0; k < 3; ++k)
        p[k] = std::clamp(centre[k] + r * (2 * radical_inverse(i, base[k]) - 1), a.lo[k], a.hi[k]);
      Quotient q = score(f, p, h);
      if (q.value > best.value) best = q, best_at = p;
    }
    if (best_at == centre) r /= 2;
  }
  return best;
}

// The largest samples, the largest first, at most kAuditStarts of them, no
// two within `apart` of each other on every axis (of two such, the larger
// stays): each start climbs its own hill.
void keep_largest(std::vector<Sample>& top, const Sample& s, double apart) {
  auto near = [&](const Sample& t) {
    return std::fabs(t.at[0] - s.at[0]) < apart && std::fabs(t.at[1] - s.at[1]) < apart && std::fabs(t.at[2] - s.at[2]) < apart;
  };
  auto close = std::find_if(top.begin(), top.end(), near);
  if (close != top.end()) {
    if (close->gradient >= s.gradient) return;
    top.erase(close);
  } else if (top.size() == kAuditStarts && s.gradient <= top.back().gradient) {
    return;
  }
  auto at = std::upper_bound(top.begin(), top.end(), s, [](const Sample& x, const Sample& y) { return x.gradient > y.gradient; });
  top.insert(at, s);
  if (top.size() > kAuditStarts) top.pop_back();
}

}  // namespace

double Quotient::apart() const { return length({b[0] - a[0], b[1] - a[1], b[2] - a[2]}); }

std::string measured_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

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
  RenderSettings settings;
  apply_scene_blocks(scene, frame, settings);
  a.setting = settings.march.lipschitz;
  a.step_scale = settings.march.step_scale;
  Field f(scene, frame);
  double size = std::max({a.hi[0] - a.lo[0], a.hi[1] - a.lo[1], a.hi[2] - a.lo[2]});
  double h = 1e-6 * size;
  std::vector<Sample> top;
  for (size_t i = 1; i <= samples; ++i) {
    Vec3 p{};
    const size_t base[3] = {2, 3, 5};
    for (size_t k = 0; k < 3; ++k) p[k] = a.lo[k] + (a.hi[k] - a.lo[k]) * radical_inverse(i, base[k]);
    double coarse = length(f.gradient(p, h)), fine = length(f.gradient(p, h / 4));
    if (!std::isfinite(coarse) || !std::isfinite(fine)) continue;
    if (fine > 2 * coarse + 1e-6) {
      ++a.jumps;
      continue;
    }
    ++a.samples;
    double g = std::min(coarse, fine);
    if (g > a.largest) a.largest = g, a.where = p;
    keep_largest(top, {g, p}, kAuditReach * size);
  }
  size_t before = f.evaluations;
  for (size_t s = 0; s < top.size(); ++s) {
    Quotient q = climb(f, a, top[s].at, size, h, s);
    if (q.value > a.hunted.value) a.hunted = q;
  }
  a.hunt_evaluations = f.evaluations - before;
  a.hunt_starts = top.size();
  return a;
}

std::string audit_text(const Audit& a) {
  std::string out = "bounds: " + format_vec(a.lo) + " .. " + format_vec(a.hi) +
                    (a.framed ? " (the scene's finite part, widened by a quarter)\n" : " (a cube about the origin)\n");
  out += "derived bound: L <= " + number_text(a.derived) + " (" + exactness_name(a.cls) + ")\n";
  out += "largest sampled |grad|: " + number_text(a.largest) + " at " + format_vec(a.where) + " (" +
         std::to_string(a.samples) + " samples, central differences in double)\n";
  out += "largest difference quotient hunted: " + measured_text(a.hunted.value) + " at " + format_vec(a.hunted.at()) +
         ", a pair " + measured_text(a.hunted.apart()) + " apart (climbed from " +
         std::to_string(a.hunt_starts) + " of the largest samples, " + std::to_string(a.hunt_evaluations) +
         " evaluations)\n";
  auto ratio = [](double x, double y) { return number_text(std::round(x / y * 1000) / 1000); };
  if (a.derived > 0 && a.derived < INFINITY)
    out += "sampled / derived: " + ratio(a.largest, a.derived) + ", hunted / derived: " + ratio(a.hunted.value, a.derived) + "\n";
  if (a.jumps) out += std::to_string(a.jumps) + " samples straddle a jump of the field (no gradient there): skipped\n";
  if (a.setting > 0) {
    out += "render.lipschitz = " + number_text(a.setting);
    if (a.step_scale != 1) out += " with step_scale " + number_text(a.step_scale) + ": every step d / " + number_text(a.setting_bound());
    out += a.setting_too_low() ? ": below the hunted quotient, so steps can pass through the surface\n"
                               : ": at or above the hunted quotient\n";
  }
  if (a.exceeded()) out += "a measured gradient or quotient exceeds the derived bound: the bound is wrong there (please report)\n";
  return out;
}

}  // namespace sdf::render
