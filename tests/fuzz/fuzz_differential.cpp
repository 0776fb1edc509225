// Fuzz target: differential. Any scene that checks cleanly is evaluated by
// the float and the double interpreter at points fixed by the input; they
// must agree within the forward error bound of error_bound.h. A difference
// beyond it is a bug in an op's semantics, the interpreter or the bound.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "compile.h"
#include "error_bound.h"
#include "interp.h"
#include "tape.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  sdf::Compilation c = sdf::compile("fuzz.sdf", text);
  if (!c.scene) return 0;
  const sdf::Scene& s = *c.scene;
  sdf::Tape tape = sdf::make_tape(s.ir, s.root);
  sdf::Evaluator<float> ef(tape);
  sdf::Evaluator<double> ed(tape);
  std::vector<double> params;
  for (size_t i = 0; i < s.params.size(); ++i) {
    params.push_back(s.params[i].value);
    ef.set_param(i, params.back());
    ed.set_param(i, params.back());
  }
  std::mt19937 rng(static_cast<unsigned>(size));
  std::uniform_real_distribution<double> u(-3, 3);
  for (int k = 0; k < 24; ++k) {
    double x = k < 4 ? (k == 1) : u(rng), y = k < 4 ? (k == 2) : u(rng), z = k < 4 ? (k == 3) : u(rng);
    double d = ed.eval_one(x, y, z);
    float f = ef.eval_one(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    sdf::ErrorBound b = sdf::float_error_bound(s.ir, s.root, params, x, y, z, 0);
    if (std::isnan(d) || std::isinf(b.error)) continue;
    double diff = std::isnan(f) ? INFINITY : std::fabs(double(f) - d);
    if (diff > b.error * 1.0001 + 1e-30) {
      std::fprintf(stderr, "float %.9g vs double %.17g at (%g, %g, %g): |diff| %.3g > bound %.3g\n%s\n", f, d, x, y,
                   z, diff, b.error, text.c_str());
      std::abort();
    }
  }
  return 0;
}
