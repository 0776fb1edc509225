// The CPU renderer: the algorithm of march.glsl over the interpreter.
//
// Renders the same image as the GLSL renderer from the same Scene, settings
// and frame: rays in packets evaluated by Evaluator<float> in batches (the
// interpreter's structure of arrays), image rows shared between threads on
// every core. trace_pixel() replays one pixel's primary ray and prints each
// step and the lighting terms.
#pragma once
#include <optional>
#include <string>

#include "host_uniforms.h"
#include "image.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

struct CpuOptions {
  int width = 1280, height = 720;
  int threads = 0;  // 0: every core
  Cancel* cancel = nullptr;
};

// nullopt only when cancelled.
std::optional<Image> render_cpu(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame,
                                const CpuOptions& options);

// Pixel (x, y), x from the left and y from the top, of a width x height image:
// each step of its primary ray (t, distance, the IR node that decided the
// distance and its scene span, as scene.node_span gives it), then the
// lighting terms.
std::string trace_pixel(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame, int width,
                        int height, int x, int y);

}  // namespace sdf::render
