// Host uniforms: a shader's interface and one frame -> the values to set.
//
// Takes the ShaderInterface the emitter returned, the scene, the frame's time
// and param values, and the settings of whoever owns the shader's main; gives
// one value per uniform whose source the host knows: time, params, per-frame
// roots and hoisted nodes (evaluated here by the interpreter in double, then
// rounded to float: the float interpreter rounds the same double values) and
// settings. Resolution, Points and Table are left to the GL runtime, which alone
// knows the size of each draw and the texture units of the points and tables.
#pragma once
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "glsl.h"

namespace sdf {

struct UniformValue {
  std::string name = {};
  int size = 1;  // components: 1 to 4
  bool integer = false;
  std::array<float, 4> v{};
};

struct FrameInputs {
  double time = 0;
  std::vector<double> params = {};  // one per scene param, in order
  // The value of a Setting uniform, by name; nullopt leaves it unset.
  std::function<std::optional<UniformValue>(const UniformDecl&)> setting = {};
};

// The per-frame roots of the scene at this frame, in double: values[i] holds
// root i's components (empty for field roots).
std::vector<std::vector<double>> frame_root_values(const Scene& scene, const FrameInputs& frame);

std::vector<UniformValue> host_uniforms(const ShaderInterface& iface, const Scene& scene, const FrameInputs& frame);

}  // namespace sdf
