// Render settings: everything the renderer decides that the scene does not.
//
// This folder is the renderer: render policy (camera, lights, sky, fog, the
// march and its budgets, the colour of an error) lives here and nowhere
// else, implemented once as GLSL (march.glsl, drawn by the GL runtime) and,
// as the same documented algorithm, on the CPU. The compiler gives the scene's
// functions; the GL runtime (runtime/gl_draw.h) only dispatches draws.
#pragma once
#include <array>
#include <cstdint>

namespace sdf::render {

// The colour of a pixel whose ray met a NaN distance, or whose colour is not
// finite (sdfc's NaN rule, README): magenta, so it cannot pass for sky.
inline constexpr std::array<uint8_t, 3> kNanColor = {255, 0, 255};

struct Camera {
  std::array<double, 3> eye = {3.0, 2.2, 4.0};
  std::array<double, 3> target = {0.0, 0.0, 0.0};
  std::array<double, 3> up = {0.0, 1.0, 0.0};
  double fov = 58.10920819815429;   // vertical field of view, degrees: a focal length of 1.8
};

struct March {
  int max_steps = 192;     // a compile-time loop bound (llvmpipe stops a shader after 65,535 iterations)
  double far = 40.0;       // distance along the ray at which a ray is sky
  double hit_eps = 4e-4;   // a hit when d < hit_eps * max(t, 1)
  double normal_eps = 5e-4;
};

struct RenderSettings {
  Camera camera;
  March march;
};

}  // namespace sdf::render
