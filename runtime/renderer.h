// Rendering and probing with a GL context.
//
// render() draws a fragment shader over a width x height framebuffer object
// in tiles (one draw per tile, finished before the next, so no draw runs long
// enough for a driver watchdog) and reads back RGBA8, top row first. probe()
// draws the probe shader over a float texture of points and reads back one
// float per point (four with the gradient). Shader compile and link failures
// return the driver's log.
//
// A render can be stopped between tiles: while it draws, render() sets
// cancel->armed, and after each tile's glFinish it stops when
// cancel->requested is nonzero, returning nullopt with the log "cancelled"
// (the caller tells this from a failure by cancel->requested). Outside the
// tile loop (the shader compile, the read-back) armed is 0, so a signal
// handler knows the render cannot stop soon and may exit at once.
#pragma once
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gl_context.h"

namespace sdf::gl {

struct Uniforms {
  double time = 0;
  std::vector<std::pair<std::string, double>> params;  // uniform name, value
};

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // top row first
};

// Written by a signal handler, read by render(): lock-free atomics only.
struct Cancel {
  std::atomic<int> requested{0};  // nonzero (a signal number, say): stop
  std::atomic<int> armed{0};      // set by render() while it can stop soon
};

struct RenderOptions {
  int width = 1280, height = 720;
  int tile = 256;
  Uniforms uniforms;
  Cancel* cancel = nullptr;  // none: the render runs to its end
};

std::optional<Image> render(const Context& ctx, const std::string& vertex, const std::string& fragment,
                            const RenderOptions& options, std::string& log);

// xyz holds 3 floats per point; returns channels floats per point.
std::optional<std::vector<float>> probe(const Context& ctx, const std::string& vertex, const std::string& fragment,
                                        const std::vector<float>& xyz, int channels, const Uniforms& uniforms,
                                        std::string& log);

}  // namespace sdf::gl
