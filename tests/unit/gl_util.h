// For the tests that probe the shader on a GL context (llvmpipe here and in
// CI): the one context of the test process, and a scene's distances at a list
// of points from the probe shader and from the float interpreter, both with
// the scene's param defaults, so a test compares them point by point.
#pragma once
#include <vector>

#include "gl_context.h"
#include "scene.h"

namespace sdf::test {

// Made once, current on return; null where no GL context can be made.
gl::Context* context();
// xyz holds x, y, z triples; one distance per point.
std::vector<float> gpu_distances(const Scene& s, const std::vector<float>& xyz);
std::vector<float> cpu_distances(const Scene& s, const std::vector<float>& xyz);

}  // namespace sdf::test
