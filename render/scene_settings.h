// Scene settings: the scene's camera, light, background and render blocks
// -> the render settings of one frame.
//
// The checker makes each entry a scene root named BLOCK.ENTRY ("camera.eye",
// "background.fog_density", "render.steps") or, for lights, light.N.ENTRY
// with N the light's place in the file. Entries may depend on t and the
// params, so they are evaluated per frame (with the interpreter, in double).
// Precedence: the defaults of settings.h, then the scene's blocks, then the
// command line (the driver applies it after this).
#pragma once
#include <string>
#include <vector>

#include "host_uniforms.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

// Applies the scene's blocks at this frame onto settings. A camera block
// sets camera_given; light blocks replace the default lights.
void apply_scene_blocks(const Scene& scene, const FrameInputs& frame, RenderSettings& settings);

// The root names apply_scene_blocks reads (lights as "light.N.ENTRY" with
// N = 0): a test checks the checker's table against it.
const std::vector<std::string>& scene_block_entries();

}  // namespace sdf::render
