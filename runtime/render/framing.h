// Automatic framing: a camera that fills the frame with the scene's finite part.
#pragma once
#include <string>

#include "host_uniforms.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

struct Framing {
  Camera camera;
  bool found = false;             // false: nothing finite was found; camera is the default
  Vec3 lo{}, hi{};                // the bounds found
  std::string how;                // one line for --verbose: where the camera is and why
};

Framing frame_scene(const Scene& scene, const FrameInputs& frame, double aspect, const Camera& defaults = {});

}  // namespace sdf::render
