// The GLSL renderer: render settings -> the main of a render shader.
//
// Gives the raymarcher of march.glsl as a ShaderMain for the emitter: its
// compile-time constants as defines, its run-time settings as uniforms, and
// the values of those uniforms for a frame. The emitter writes the scene's
// functions before it; the GL runtime draws it.
#pragma once
#include <optional>

#include "glsl.h"
#include "host_uniforms.h"
#include "settings.h"

namespace sdf::render {

// Call sites of map() in march.glsl (the march and the normal's loop of six
// taps, one call site: a loop the driver cannot unroll); a test checks them.
inline constexpr size_t kMarchMapCalls = 2;

ShaderMain march_main(const RenderSettings& settings);
// The value of one of march_main's uniforms under these settings.
std::optional<UniformValue> setting_value(const RenderSettings& settings, const UniformDecl& decl);

}  // namespace sdf::render
