// Fuzz target: differential. Any scene that checks cleanly is evaluated by
// the float and the double interpreter at 24 points fixed by the input; they
// must agree within the forward error bound of error_bound.h. A difference
// beyond it is a bug in an op's semantics, the interpreter or the bound.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "compile.h"
#include "error_bound.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  sdf::Compilation c = sdf::compile("fuzz.sdf", text);
  if (!c.scene) return 0;
  std::vector<std::array<double, 3>> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::mt19937 rng(static_cast<unsigned>(size));
  std::uniform_real_distribution<double> u(-3, 3);
  while (points.size() < 24) points.push_back({u(rng), u(rng), u(rng)});
  std::string bad = sdf::check_float_bound(*c.scene, points).violation;
  if (!bad.empty()) {
    std::fprintf(stderr, "%s\n%s\n", bad.c_str(), text.c_str());
    std::abort();
  }
  return 0;
}
