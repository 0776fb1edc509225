// libsdfc, evaluating: a Scene's distance at a batch of points on the CPU.
//
// The compiler's batch interpreter, as `sdfc eval` runs it: float gives the
// values a GPU shader computes (the same rounding, denormals flushed),
// double is the reference. One thread per call; calls on one Scene may run
// on several threads at once.
#pragma once
#include <cstddef>

#include "sdfc/compile.h"
#include "sdfc/export.h"

namespace sdfc {

// The distance at n points: xyz holds x0, y0, z0, x1, ... (3n values), out
// receives n distances. Errors: a bad Frame (unknown param, out of range, a
// time that is not finite).
SDFC_API Status evaluate(const Scene& scene, const float* xyz, size_t n, float* out, const Frame& frame = {});
SDFC_API Status evaluate(const Scene& scene, const double* xyz, size_t n, double* out, const Frame& frame = {});

}  // namespace sdfc
