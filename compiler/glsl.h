// GLSL emitter: checked IR -> a self-contained GLSL fragment shader.
//
// Takes a Scene and the main part of a shader (a ShaderMain: the text after
// the scene's functions, with the uniforms it declares, owned by whoever draws:
// the render home's raymarcher, the runtime's probe); gives GLSL 3.30 core
// source and its interface as data. The source holds the scene's part: the
// uniforms (resolution, time, one per param that the emitted functions read
// per point, one per per-frame root the main reads, one `h_K` per hoisted
// node of the emitted field roots, K its place among them: hoist.h), the
// helpers of ops.def that the emitted functions compute per point and nothing
// else, one function per field root (`float map(vec3 p)` for the distance,
// `vec3 map_color(vec3 p)` for a root "color", ...) as straight-line SSA over
// the nodes that root reaches below its hoisted nodes; then a marker line and
// the main's part: its defines, its uniforms and its text. The SSA names are
// local to each function, dense in the order its lines define them (v0, v1,
// ...; a rolled loop's body w0, w1, ... and its state sL_J, L the loop's place
// in the function), so a node added elsewhere renames nothing in a function
// that does not compute it. Output is deterministic byte for byte. The
// emitter shares only the IR and the op table with the interpreter. The line
// table maps each SSA line back to its IR node (and so to the scene's
// source). By default GLSL 3.30 core for sdfc's own runtime;
// GlslOptions shape it for another host (render/targets.h): its version and
// precision lines, each uniform loose, in one block, a const or left out, no
// main part, and self-contained (nothing the host must compute).
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scene.h"

namespace sdf {

// The version line of the vertex shader and of the gl330 target, whose
// hosts may be OpenGL 3.3.
inline constexpr const char* kGlslVersion = "#version 330 core";
// The version line of the fragment shaders sdfc draws with (render, probe):
// GLSL 4.00, for `precise` (GlslOptions::precise). OpenGL 4.0 is what every
// driver sdfc runs on gives a 3.3 core request (llvmpipe gives 4.5).
inline constexpr const char* kGlslPreciseVersion = "#version 400 core";

// Where a uniform's value comes from; a host fills each uniform by its source.
enum class UniformSource : uint8_t {
  Resolution,  // vec3: width, height, 1 (z is a run-time one the driver cannot fold)
  Time,        // float: the frame's time in seconds
  Param,       // float: the value of param `index`
  Root,        // the per-frame root `index` of the scene, computed on the host
  Hoisted,     // float: IR node `index` (hoist.h), computed on the host in double
  Points,      // sampler2D on texture unit 0: the probe's points
  Setting,     // a setting of whoever owns the main, found by name
  Table,       // sampler2D on texture unit 1 + `index`: ShaderInterface::tables[index]
};

struct UniformDecl {
  std::string name = {};  // as spelled in GLSL
  std::string type = {};  // "float", "vec3", "int", "sampler2D", ...
  UniformSource source = UniformSource::Setting;
  uint32_t index = 0;    // the param, root or hoisted node, for those sources
  std::string comment = {};  // written after the declaration
};

// Data a shader reads with texelFetch: RGBA32F texels, width x height, row
// major (an instanced group's cells, lists and constants: instancing.h).
struct ShaderTable {
  int width = 0, height = 0;
  std::vector<float> rgba;
};

// What a fragment shader expects from its host and gives back.
struct ShaderInterface {
  std::vector<UniformDecl> uniforms;
  std::vector<ShaderTable> tables;  // the Table uniforms' data, by index
  std::string output = "fragColor";  // the one vec4 output
  // The GLSL function of each root of the scene ("map", "map_color"), or ""
  // for a per-frame root (a uniform instead) and for a root the main does not
  // read (not emitted).
  std::vector<std::string> root_functions;
  const UniformDecl* find(UniformSource source, uint32_t index = 0) const;
  const UniformDecl* find(const std::string& name) const;
};

// The part of a shader after the scene's functions.
struct ShaderMain {
  std::string name = {};  // "render", "probe": for messages
  std::vector<std::string> defines = {};  // "NAME VALUE", written as #define lines before the main
  std::vector<UniformDecl> uniforms = {};  // the main's own uniforms
  std::string text = {};  // GLSL: main() and what it needs
  // Call sites of map() in text; each is a full copy of map() once a driver
  // inlines it (shader_budget.h). Checked against the text by a test.
  size_t map_calls = 1;
  // The roots besides the distance that text reads: each field root gets its
  // function and each per-frame root its uniform; no other root is emitted.
  std::vector<std::string> roots = {};
  // False: text never calls map() (a render that marches and shades by
  // another root), so map() is not emitted.
  bool reads_distance = true;
};

struct InstancePlan;

// How a target's source declares one uniform (render/targets.h): a plain
// `uniform` (GL, WebGL2), a member of the one uniform block (Vulkan), a
// `const` with a value (Shadertoy: params and settings at the scene's
// values), or nothing (an input the host predeclares, or one a library
// function never reads). The interface lists the uniform whatever its form.
enum class UniformForm : uint8_t { Loose, Block, Const, Omitted };
struct UniformSpelling {
  UniformForm form = UniformForm::Loose;
  std::string value = {};  // Const: the GLSL expression of its value
};

struct GlslOptions {
  std::string scene_name = "scene";  // for the header comment
  // Groups of the distance's union written as a loop over a table and a
  // grid (instancing.h) instead of straight-line code; the plan must be of
  // this scene. None: every member straight-line (the probe's cross-checks).
  const InstancePlan* instancing = nullptr;
  // The loop iterations that rolled loops (reroll.h) may take per map()
  // call, all together, with the instanced groups' list loops: llvmpipe stops
  // an invocation after 65,535 in all (render/shader.h instance_list_budget
  // gives the render's share). A loop that would not fit stays unrolled. The
  // default is for a main that calls map() once and loops no other way.
  uint64_t loop_budget = 65535;
  // A run of trips rolls when it has at least this many unrolled SSA lines
  // (reroll.h kRollMinLines; the loop benchmark sets 0 to roll every match).
  size_t roll_min_lines = 128;
  // Self-contained: the shader's only inputs are resolution, time, the
  // params and the main's settings, for a host with no sdfc interpreter.
  // No node is hoisted (t and params are read per point), a per-frame root
  // the main reads is a function like a field root (of p, which it does not
  // read), no loop is rolled, and each instanced group's table is in the
  // source: the floats of instance_table() (without its padding) as global
  // vec4 arrays `sdf_table_K_C` of at most 4,096 texels (64 KB, the largest
  // private variable WebGL accepts), read by `vec4 sdf_table_K(int at)`
  // where the render reads its texture. Not `const`: glslang copies a
  // const array into a local at each index by a variable, and lavapipe's
  // compile of those copies ran for over ten minutes on instances.sdf. No Root, Hoisted or Table
  // uniform is declared.
  bool self_contained = false;
  // The version line ("" for none) and the lines after it (precision).
  std::string version = kGlslPreciseVersion;
  // Whether the links of chains of products and of sums are declared
  // `precise`, so the driver computes them in the order the interpreter
  // does (Mesa reassociates p.x*p.x*...*p.x otherwise). The version must
  // allow it: GLSL 4.00 or later (GLSL ES 3.00 and GLSL 3.30 have none).
  bool precise = true;
  std::vector<std::string> preamble = {};
  // How each uniform is declared; empty: every one Loose.
  using SpellUniform = std::function<UniformSpelling(const UniformDecl&)>;
  SpellUniform spell_uniform = {};
  // What opens the block the Block uniforms are members of, without the
  // brace: "layout(std140, set = 0, binding = 0) uniform SdfUniforms". The
  // block holds the scene's uniforms and the main's, in the interface's
  // order, and stands where the scene's uniforms would.
  std::string block = {};
  // The declaration of the output ("" for none: the main declares it).
  std::string output = "out vec4 fragColor;";
  // Whether the main's part (its marker, defines, uniforms, text) is
  // written; without it the source is the scene's functions only.
  bool main_part = true;
  // Whether iResolution and iTime are declared when no emitted function
  // reads them (a main may); false: declared only where read.
  bool declare_unused_inputs = true;
};

struct GlslShader {
  std::string source;
  // line_node[i] is the IR node defined on line i + 1 of source, or -1.
  std::vector<int> line_node;
  ShaderInterface interface;
  size_t map_calls = 1;  // the main's
  // The loop iterations of map()'s rolled loops per call (reroll.h), and the
  // loops that matched, were large enough to roll and did not fit the
  // budget (GlslOptions::loop_budget): left unrolled.
  uint64_t rolled_iterations = 0;
  size_t unrolled_for_budget = 0;
};

GlslShader emit_fragment(const Scene& scene, const ShaderMain& main, const GlslOptions& options = {});
// The fullscreen triangle every fragment shader here is drawn with.
std::string emit_vertex();

// The line that separates the scene's part of a shader (uniforms, helpers,
// root functions) from the main's part (its defines, uniforms and text):
// "// ---- main: NAME ----".
std::string main_marker(const std::string& main_name);

// The GLSL function name of a root: "map" for "distance", else "map_" and
// the name with '.' as '_'.
std::string root_function_name(const std::string& root);
// The uniform holding a per-frame root: "r_" and the name with '.' as '_'.
std::string root_uniform_name(const std::string& root);
// The uniform of the hoisted node at `ordinal` among a shader's hoisted
// nodes (in id order): "h_" and the ordinal. Its UniformDecl's index is the node.
std::string hoisted_uniform_name(uint32_t ordinal);
// The uniform of a param.
std::string param_uniform_name(const std::string& param);

// The scene span behind a driver's compile log: the first "0:LINE" it names,
// when that line of the shader defines an IR node that has a span.
std::optional<Span> span_of_driver_log(const Scene& scene, const GlslShader& shader, const std::string& log);

// The GLSL spelling of a float constant: 9 significant digits, always with a
// '.' or an exponent, negative values in parentheses.
std::string glsl_float(double v);

}  // namespace sdf
