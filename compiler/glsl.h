// GLSL emitter: checked IR -> a self-contained GLSL fragment shader.
//
// Takes a Scene; gives `#version 330 core` source with Shadertoy's uniforms
// (iResolution, iTime), one uniform per param (u_NAME), the scene's map() as
// straight-line SSA named after IR node ids, the helpers of ops.def that the
// scene uses and nothing else, then a main(): the preview raymarcher or the
// point probe. Output is deterministic byte for byte. The emitter shares only
// the IR and the op table with the interpreter. The line table maps each SSA
// line of map() back to its IR node (and so to the scene's source).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "checker.h"

namespace sdf {

enum class ShaderKind {
  Render,         // the preview raymarcher
  Probe,          // map() at points from a texture, into a float target
  ProbeGradient,  // ... with the central-difference gradient
};

struct GlslOptions {
  ShaderKind kind = ShaderKind::Render;
  std::string scene_name = "scene";  // for the header comment
  double gradient_eps = 1e-3;
};

struct GlslShader {
  std::string source;
  // line_node[i] is the IR node defined on line i + 1 of source, or -1.
  std::vector<int> line_node;
};

GlslShader emit_fragment(const Scene& scene, const GlslOptions& options = {});
std::string emit_vertex();

// The scene span behind a driver's compile log: the first "0:LINE" it names,
// when that line of the shader defines an IR node that has a span.
std::optional<Span> span_of_driver_log(const Scene& scene, const GlslShader& shader, const std::string& log);

// The GLSL spelling of a float constant: 9 significant digits, always with a
// '.' or an exponent, negative values in parentheses.
std::string glsl_float(double v);

}  // namespace sdf
