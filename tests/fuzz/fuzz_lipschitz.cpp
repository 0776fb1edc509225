// Fuzz target: the Lipschitz bounds are sound. Any scene that checks cleanly
// is bounded over a box fixed by the input (lipschitz.h), and every node's
// gradient, measured by central differences in double at 16 points of the
// box (at steps h and h / 4, a node whose estimate grows as the step shrinks
// being at a jump), must stay within its node's bound. A gradient above its
// bound is a bug in an op's gradient rule (ops.def) or in lipschitz.cpp.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "compile.h"
#include "interp.h"
#include "lipschitz.h"
#include "tape.h"

namespace {

void check(const sdf::Scene& s, const sdf::Box& box, std::mt19937& rng, const std::string& text) {
  sdf::Lipschitz l = sdf::lipschitz(s.ir, box);
  std::vector<sdf::NodeId> all;
  for (sdf::NodeId i = 0; i < s.ir.size(); ++i) all.push_back(i);
  sdf::Tape tape = sdf::make_tape(s.ir, all);
  sdf::Evaluator<double> ev(tape);
  ev.set_params(s.param_defaults());
  std::vector<double> hi(all.size()), lo(all.size());
  std::vector<double*> phi, plo;
  for (size_t i = 0; i < all.size(); ++i) phi.push_back(&hi[i]), plo.push_back(&lo[i]);
  auto gradient = [&](std::array<double, 3> p, double h, std::vector<double>& g2) {
    g2.assign(all.size(), 0);
    for (size_t axis = 0; axis < 3; ++axis) {
      std::array<double, 3> a = p, b = p;
      a[axis] += h;
      b[axis] -= h;
      ev.eval_all(&a[0], &a[1], &a[2], 1, phi.data());
      ev.eval_all(&b[0], &b[1], &b[2], 1, plo.data());
      for (size_t n = 0; n < all.size(); ++n) g2[n] += std::pow((hi[n] - lo[n]) / (2 * h), 2);
    }
  };
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> coarse, fine;
  for (int k = 0; k < 16; ++k) {
    std::array<double, 3> p = {box.x.lo + (box.x.hi - box.x.lo) * u(rng), box.y.lo + (box.y.hi - box.y.lo) * u(rng),
                               box.z.lo + (box.z.hi - box.z.lo) * u(rng)};
    gradient(p, 1e-6, coarse);
    gradient(p, 2.5e-7, fine);
    for (size_t n = 0; n < all.size(); ++n) {
      double gc = std::sqrt(coarse[n]), gf = std::sqrt(fine[n]), b = l.bound(static_cast<sdf::NodeId>(n));
      if (!std::isfinite(gc) || !std::isfinite(gf) || gf > 2 * gc + 1e-6) continue;  // NaN, or a jump
      double g = std::min(gc, gf);
      if (g <= b * (1 + 1e-6) + 1e-5 * (1 + b)) continue;
      std::fprintf(stderr, "node %%%zu: |grad| %.9g above its bound %.9g at (%g, %g, %g)\n%s\n", n, g, b, p[0], p[1],
                   p[2], text.c_str());
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  sdf::Compilation c = sdf::compile("fuzz.sdf", text);
  if (!c.scene || c.scene->ir.size() > 2000) return 0;
  std::mt19937 rng(static_cast<unsigned>(size));
  double half = size % 3 == 0 ? 0.5 : size % 3 == 1 ? 3 : 20;
  check(*c.scene, sdf::Box::cube(half), rng, text);
  return 0;
}
