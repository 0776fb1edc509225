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

// A per-point read of t that float cannot hold at this frame: a node that
// reads x, y or z, with an operand that does not, reads t and is at least
// kCoarseTime in magnitude here (float's spacing there is 1/128 or more), so
// the field moves in steps rather than smoothly. Periodic functions of t keep
// their digits (Ir::make reduces sin(p.x + t) to sin(p.x + mod(t, 2 pi)), and
// what does not read the point is computed in double): these are the rest,
// a translation by t or a product p.x * t.
inline constexpr double kCoarseTime = 65536;
struct CoarseTimeRead {
  NodeId node;   // the per-point node
  double value;  // its operand's value at this frame
};
std::vector<CoarseTimeRead> coarse_time_reads(const Scene& scene, const std::vector<NodeId>& results,
                                              const FrameInputs& frame);

std::vector<UniformValue> host_uniforms(const ShaderInterface& iface, const Scene& scene, const FrameInputs& frame);

}  // namespace sdf
