// GL dispatch: drawing a generated shader with a GL context.
//
// This is the GL side of drawing only; what is drawn (camera, lighting, the
// march) is the render home's (render/). render() draws a fragment
// shader over a width x height framebuffer object
// in tiles (one draw per tile, finished before the next, so no draw runs long
// enough for a driver watchdog) and reads back RGBA8, top row first. probe()
// draws the probe shader over a float texture of points and reads back one
// float per point (four with the gradient). Uniforms are set from the shader's
// interface: Resolution, Points and the tables (texture units 1 and up,
// uploaded at a program's first draw) here, every other one from the host's
// values (host_uniforms.h). Shader compile and link failures return the
// driver's log.
//
// A Drawer compiles and links one program and draws it as often as asked:
// an animation compiles its shader once, not once per frame. render() and
// probe() below make a Drawer for one draw.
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
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gl_context.h"
#include "glsl.h"
#include "host_uniforms.h"
#include "image.h"

namespace sdf::gl {

// A fragment shader with its interface and the host's values for one draw.
struct FragmentShader {
  const std::string& source;
  const ShaderInterface& interface;
  const std::vector<UniformValue>& values;
};

using sdf::Cancel;
using sdf::Image;

struct RenderOptions {
  int width = 1280, height = 720;
  int tile = 256;
  Cancel* cancel = nullptr;  // none: the render runs to its end
};

class Program;

// One linked program of a vertex and a fragment shader on a context that
// must outlive it (the program is deleted through the context's API). ok() is false when the compile or the link failed (log says
// why, in the driver's words) or the context is the null backend.
class Drawer {
 public:
  Drawer(const Context& ctx, const std::string& vertex, const std::string& fragment, std::string& log);
  ~Drawer();
  Drawer(const Drawer&) = delete;
  Drawer& operator=(const Drawer&) = delete;
  bool ok() const { return program_ != nullptr; }

  // Draws the program over a width x height image with these uniforms (the
  // interface and values of the shader it was made from). Not ok(): nullopt.
  std::optional<Image> render(const ShaderInterface& interface, const std::vector<UniformValue>& values,
                              const RenderOptions& options, std::string& log) const;
  // The probe's draw (see probe() below) with this program.
  std::optional<std::vector<float>> probe(const ShaderInterface& interface, const std::vector<UniformValue>& values,
                                          const std::vector<float>& xyz, int channels, std::string& log) const;

 private:
  const Context& ctx_;
  std::unique_ptr<Program> program_;
};

std::optional<Image> render(const Context& ctx, const std::string& vertex, const FragmentShader& fragment,
                            const RenderOptions& options, std::string& log);

// The probe's main: map() at the points of a float texture (with gradient,
// also the central-difference gradient with step eps).
ShaderMain probe_main(bool gradient, double eps = 1e-3);

// xyz holds 3 floats per point; returns 1 float per point, 4 with the
// gradient (the channels of the shader's main).
std::optional<std::vector<float>> probe(const Context& ctx, const std::string& vertex, const FragmentShader& fragment,
                                        const std::vector<float>& xyz, int channels, std::string& log);

}  // namespace sdf::gl
