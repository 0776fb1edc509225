// A small Vulkan host for the tests (targets_test.cpp): SPIR-V of sdfc's
// vulkan target and the uniform block's bytes -> the RGBA image it draws.
//
// It draws as a host with no sdfc would: an offscreen R8G8B8A8_UNORM image,
// one fullscreen triangle from a vertex shader of its own (GLSL 450 compiled
// by glslang in process: the vulkan target has no vertex shader of sdfc's),
// the fragment shader's block (set 0, binding 0) bound as one uniform buffer,
// then the image copied to host memory, rows from the top. The first
// physical device is used (lavapipe where Mesa's is the only driver; set
// VK_ICD_FILENAMES to pick another).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "image.h"

namespace sdf::test {

// The image, or nullopt with `log` saying which step failed (no Vulkan
// loader or driver, a shader the driver refused, ...).
std::optional<Image> vulkan_draw(const std::vector<uint32_t>& fragment_spirv, const std::vector<uint8_t>& uniforms,
                                 int width, int height, std::string& log);

}  // namespace sdf::test
