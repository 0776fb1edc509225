// The CPU renderer: the algorithm of march.glsl over the interpreter.
//
// Renders the same image as the GLSL renderer from the same Scene, settings
// and frame: rays in packets evaluated by Evaluator<float> in batches (the
// interpreter's structure of arrays). With settings.precision Double it
// runs the same algorithm with every step, the lighting and the shading in
// double over Evaluator<double>: the ground truth that --quality reference
// and sdfc tradeoff measure against (cpu_steps.h says where its details
// differ from the float path's). Image rows are shared between threads on
// every core: each thread takes tiles of 32 x 32 pixels and marches all
// their rays together, one eval() over the active rays per step, the
// finished ones compacted out; the normal's taps, the AO samples and each
// light's shadow march likewise. Cancel is checked between tiles. The
// algorithm, step by step, is march.glsl's header comment; the values it
// runs on are march_values() (shader.h), as the shader's uniforms hold
// them (march_values_double() in double). trace_pixel() replays one pixel's
// primary ray, AO samples and shadow marches and prints each step and the
// lighting terms, in the settings' precision.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cells.h"
#include "host_uniforms.h"
#include "image.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

// What a CPU render did, summed over the image (for the benchmark).
struct CpuCounters {
  uint64_t field_evals = 0;    // points at which the distance was evaluated
  uint64_t primary_steps = 0;  // steps of every sample's primary ray
  // The distance's instructions run, times the points they ran on, and what
  // the full tape would have run (equal without pruning).
  uint64_t instructions = 0, full_instructions = 0;
  // With pruning (cells.h): the cells made, the shortest and longest tape a
  // point was evaluated with, the full tape's length.
  uint64_t cells = 0, shortest_tape = 0, longest_tape = 0, full_tape = 0;
};

struct CpuOptions {
  int width = 1280, height = 720;
  int threads = 0;  // 0: every core; as many as parallel.h worker_count allows
  Cancel* cancel = nullptr;
  CpuCounters* counters = nullptr;  // when given, filled
  // Evaluate the distance with its tape pruned per cell of space (cells.h)
  // when it has at least prune_from instructions: the same bits, fewer
  // instructions. Off: the full tape everywhere.
  bool prune = true;
  size_t prune_from = kPruneFromTape;
  // When given, resized to width x height pixels, row by row from the top:
  // each pixel's first sample's primary ray, its t unrounded (in the
  // precision's type, then as a double) and its class bits, as the ray view
  // encodes them to 24 bits (settings.h).
  std::vector<RayPixel>* rays = nullptr;
};

// nullopt only when cancelled.
std::optional<Image> render_cpu(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame,
                                const CpuOptions& options);

// Pixel (x, y), x from the left and y from the top, of a width x height image:
// each step of its primary ray (t, distance, the IR node that decided the
// distance and its scene span, as scene.node_span gives it), then at a hit
// its secondary rays as the renderer's own passes compute them (each AO
// sample's offset, distance and weight; each shadow march's light,
// direction and steps, t, distance and penumbra, and its result), then the
// lighting terms.
std::string trace_pixel(const Scene& scene, const RenderSettings& settings, const FrameInputs& frame, int width,
                        int height, int x, int y);

}  // namespace sdf::render
