// Fuzz target: the range analysis is sound. Any scene that checks cleanly is
// evaluated, every node of it, by the float and the double interpreter at 24
// points fixed by the input (with far and tiny ones) and its params at their
// defaults; every value must lie in its node's Ir::range. A value outside is
// a bug in an op's range rule (interval.h) or in the widening of ir.cpp.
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
#include "tape.h"

namespace {

template <class T>
void check(const sdf::Scene& s, const std::vector<std::array<double, 3>>& pts, const std::string& text) {
  std::vector<sdf::NodeId> all;
  for (sdf::NodeId i = 0; i < s.ir.size(); ++i) all.push_back(i);
  sdf::Tape tape = sdf::make_tape(s.ir, all);
  sdf::Evaluator<T> ev(tape);
  ev.set_params(s.param_defaults());
  std::vector<T> out(all.size());
  std::vector<T*> outs;
  for (T& o : out) outs.push_back(&o);
  for (auto [x, y, z] : pts) {
    T px = T(x), py = T(y), pz = T(z);
    ev.eval_all(&px, &py, &pz, 1, outs.data());
    for (size_t n = 0; n < all.size(); ++n) {
      const sdf::Interval& r = s.ir.range(all[n]);
      if (r.contains(static_cast<double>(out[n]))) continue;
      std::fprintf(stderr, "node %%%zu = %.9g outside [%.9g, %.9g]%s at (%g, %g, %g)\n%s\n", n, double(out[n]), r.lo,
                   r.hi, r.nan ? " or NaN" : "", x, y, z, text.c_str());
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  sdf::Compilation c = sdf::compile("fuzz.sdf", text);
  if (!c.scene || c.scene->ir.size() > 4000) return 0;
  std::vector<std::array<double, 3>> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1e30, -1e20, 3}, {1e-30, 0, -1e-40}};
  std::mt19937 rng(static_cast<unsigned>(size));
  std::uniform_real_distribution<double> u(-3, 3), e(-30, 30);
  while (pts.size() < 20) pts.push_back({u(rng), u(rng), u(rng)});
  while (pts.size() < 24) pts.push_back({std::pow(10.0, e(rng)), -std::pow(10.0, e(rng)), u(rng)});
  check<double>(*c.scene, pts, text);
  check<float>(*c.scene, pts, text);
  return 0;
}
