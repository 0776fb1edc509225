// Scene: what the checker gives every later stage.
//
// A checked scene is one compacted IR arena and its named roots: the outputs
// the backends compute from it. roots[0] is always "distance", the field that
// is marched. Further roots (a material's colour beside the distance, a camera
// or a light computed from t and the params) share the arena, so a node used
// by several roots exists once. A root is a field when it reads the point
// (x, y or z): the GLSL emitter writes it as a function of p and the
// interpreter evaluates it per point; otherwise it is a per-frame value, which
// a host computes once (at the frame's time and params) and passes as a
// uniform. Params keep their declared index even if no root uses them.
#pragma once
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "ir.h"
#include "lower_math.h"
#include "source.h"

namespace sdf {

struct ParamInfo {
  std::string name;
  double value = 0;  // the default
  double lo = 0, hi = 0;
  Span span;
};

struct Root {
  std::string name;         // "distance", "color", "camera.eye", ...
  Type type = Type::Float;  // float, vec2 or vec3: that many components
  std::array<NodeId, 3> nodes{};
  Span span = {};  // where the scene defined it
  int size() const { return static_cast<int>(type); }
};

// One octave of an fbm (builtins.cpp): the node of its term amplitude_i *
// noise(q * lacunarity^i), that amplitude (its value when a constant, else
// its node) and i, so a renderer can cap the octaves or fade them by level
// of detail (render/detail.h) without recognising patterns in the IR.
struct Octave {
  NodeId term = 0;
  NodeId amplitude = Ir::kNoNode;  // kNoNode when the amplitude is a constant
  double amplitude_value = 0;      // that constant
  int index = 0;
};

// The octaves whose term (and amplitude node) a compaction kept, renumbered
// by its remap (Ir::compact).
std::vector<Octave> remap_octaves(const std::vector<Octave>& octaves, const std::vector<NodeId>& remap);

struct Scene {
  Ir ir;
  std::vector<Root> roots;  // roots[0] is "distance"
  std::vector<ParamInfo> params;
  // node_span[id]: the innermost expression whose value first made node id,
  // so a backend can point a problem in its output back at the scene.
  std::vector<Span> node_span;
  // The fbm octaves that reach a root, in the order they were lowered.
  std::vector<Octave> octaves = {};

  NodeId distance() const { return roots[0].nodes[0]; }
  const Root* find_root(std::string_view name) const;  // nullptr when absent
  // The nodes root reaches read x, y or z: it is a field, not a per-frame
  // value.
  bool is_field(const Root& root) const;
  // Every component node of every root, in order: for compact() and tapes.
  std::vector<NodeId> root_nodes() const;
  std::vector<std::string> param_names() const;
  // The params' default values, by index: the scene's default frame
  // (render/frame.h default_frame) and every evaluator's starting values.
  std::vector<double> param_defaults() const;
  bool uses_time() const;
};

}  // namespace sdf
