// libsdfc, rendering: a Scene -> an RGBA8 image, as `sdfc render` draws it.
//
// The camera, lights and march are the scene's (its render and camera
// blocks over sdfc's defaults); without a camera block the camera frames the
// scene's finite part, as `sdfc render` does. Backend Gl draws with the
// headless GL runtime (EGL: a GPU, or llvmpipe in software), Cpu with the
// CPU renderer (the same algorithm over the interpreter, on every core),
// Auto tries Gl and falls back to Cpu when no GL context can be made.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "sdfc/compile.h"
#include "sdfc/export.h"

namespace sdfc {

enum class Backend { Auto, Gl, Cpu };

struct RenderOptions {
  int width = 320, height = 240;  // each side 1 to 16384, at most 64 Mpixels
  Backend backend = Backend::Auto;
  Frame frame = {};
};

struct Image {
  std::string error = {};  // empty on success
  int width = 0, height = 0;
  std::vector<uint8_t> rgba = {};  // width * height * 4 bytes, top row first
  // What drew it: "cpu", or the GL context's description ("EGL surfaceless:
  // llvmpipe ...").
  std::string backend = {};
  bool ok() const { return error.empty(); }
};

SDFC_API Image render(const Scene& scene, const RenderOptions& options = {});

}  // namespace sdfc
