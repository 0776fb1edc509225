// The GLSL emitter, without a GPU: every example's shader passes glslang (the
// library, and the standalone glslangValidator as an independent check) and
// ends with its main's golden (one per main, tests/golden/main_NAME.glsl);
// the few examples of goldens.h match their golden (tests/golden/NAME.frag:
// the scene's part of the shader, up to the main's marker line); a shader
// holds only what its scene needs, and every op of the table has a spelling
// that compiles.
#include <gtest/gtest.h>

#include <cstdlib>

#include "gl_draw.h"
#include "glsl.h"
#include "glsl_validate.h"
#include "goldens.h"
#include "shader.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// The mains a scene is emitted with: the renderer's and the probe's.
struct NamedMain {
  const char* golden;
  ShaderMain main;
};
std::vector<NamedMain> mains() {
  return {{"main_render", render::march_main({})},
          {"main_probe", gl::probe_main(false)},
          {"main_probe_gradient", gl::probe_main(true)}};
}

GlslShader shader_of(const std::filesystem::path& path, const ShaderMain& main) {
  Compilation c = compile_ok(read_file(path));
  if (!c.scene) return {};
  return emit_fragment(*c.scene, main, {.scene_name = path.filename().string()});
}

// The render shader as sdfc renders the scene: the main reads the scene's
// material roots.
GlslShader render_shader_of(const std::filesystem::path& path) {
  Compilation c = compile_ok(read_file(path));
  if (!c.scene) return {};
  return emit_fragment(*c.scene, render::march_main({}, *c.scene), {.scene_name = path.filename().string()});
}

bool validator_accepts(const std::string& source, const char* stage, std::string& out) {
  auto path = std::filesystem::temp_directory_path() / ("sdfc_glsl_" + std::to_string(::getpid()) + "." + stage);
  write_file(path, source);
  std::string cmd = "glslangValidator -S " + std::string(stage) + " " + path.string() + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while (p && (n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  int status = p ? ::pclose(p) : -1;
  std::filesystem::remove(path);
  return status == 0;
}

class GlslExample : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(GlslExample, PassesGlslangAndTheStandaloneValidator) {
  std::vector<GlslShader> shaders{render_shader_of(GetParam())};
  for (const NamedMain& m : mains()) shaders.push_back(shader_of(GetParam(), m.main));
  for (const GlslShader& s : shaders) {
    GlslCheck check = validate_glsl(s.source, ShaderStage::Fragment);
    EXPECT_TRUE(check.ok) << check.log;
    std::string out;
    EXPECT_TRUE(validator_accepts(s.source, "frag", out)) << out;
  }
}

// The shader in two parts: the scene's own (header, uniforms, helpers and
// root functions, up to the main's marker line) and the main's. A golden pins
// each, so a template edit changes one file, not every golden.
std::pair<std::string, std::string> split_at_main(const std::string& src, const std::string& main_name) {
  size_t at = src.find(main_marker(main_name) + "\n");
  if (at == std::string::npos) return {src, ""};
  return {src.substr(0, at), src.substr(at)};
}

void check_golden(const std::filesystem::path& golden, const std::string& text, const std::string& what) {
  if (std::getenv("SDFC_UPDATE_GOLDEN")) write_file(golden, text);
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing; run with SDFC_UPDATE_GOLDEN=1";
  EXPECT_EQ(read_file(golden), text) << what << " changed; if intended, regenerate the goldens";
}

// Only the examples of goldens.h have a whole golden.
class GlslGolden : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(GlslGolden, MatchesItsGolden) {
  std::string frag = split_at_main(render_shader_of(GetParam()).source, "render").first;
  auto golden = std::filesystem::path(source_dir()) / "tests/golden" / GetParam().filename().replace_extension(".frag");
  check_golden(golden, frag, "the GLSL of " + GetParam().string());
}

INSTANTIATE_TEST_SUITE_P(Examples, GlslGolden, testing::ValuesIn(golden_examples()),
                         [](const auto& p) { return p.param.stem().string(); });

// Every example ends with the same main's part, pinned once per main.
TEST_P(GlslExample, EndsWithItsMainsGolden) {
  for (const NamedMain& m : mains()) {
    std::string rest = split_at_main(shader_of(GetParam(), m.main).source, m.main.name).second;
    ASSERT_FALSE(rest.empty()) << m.golden;
    check_golden(std::filesystem::path(source_dir()) / "tests/golden" / (std::string(m.golden) + ".glsl"), rest, m.golden);
  }
}

TEST_P(GlslExample, IsDeterministicAndMapsLinesToNodes) {
  GlslShader a = render_shader_of(GetParam()), b = render_shader_of(GetParam());
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(static_cast<size_t>(std::count(a.source.begin(), a.source.end(), '\n')), a.line_node.size());
  EXPECT_GT(std::count_if(a.line_node.begin(), a.line_node.end(), [](int n) { return n >= 0; }), 5);
}

INSTANTIATE_TEST_SUITE_P(Examples, GlslExample, testing::ValuesIn(files_under(source_dir() + "/examples", ".sdf")),
                         [](const auto& p) { return p.param.stem().string(); });

std::string map_body(const std::string& src) {
  size_t a = src.find("float map(vec3 p) {");
  size_t b = src.find("\n}\n", a);
  return src.substr(a, b - a);
}

TEST(Glsl, EmitsOnlyWhatTheSceneUses) {
  Compilation plain = compile_ok("scene = sphere(1)\n");
  std::string s = render_shader(*plain.scene).source;
  EXPECT_EQ(s.find("sdf_noise"), std::string::npos);
  EXPECT_EQ(s.find("sdf_mod"), std::string::npos);
  EXPECT_EQ(map_body(s).find("iTime"), std::string::npos);
  EXPECT_EQ(s.find("uniform float u_"), std::string::npos);

  Compilation rich = compile_ok("param r = 1 in [0, 2]\nscene = repeat(sphere(r + 0.1 * sin(t)), vec3(2)) + 0.1 * noise(p)\n");
  std::string r = render_shader(*rich.scene).source;
  EXPECT_NE(r.find("float sdf_noise("), std::string::npos);
  EXPECT_NE(r.find("float sdf_repeat("), std::string::npos);
  EXPECT_EQ(r.find("float sdf_mod("), std::string::npos);
  EXPECT_EQ(map_body(r).find("iTime"), std::string::npos);  // r + 0.1 * sin(t) is hoisted (hoist.h)
  EXPECT_NE(map_body(r).find("h_"), std::string::npos);
  EXPECT_EQ(r.find("uniform float u_r;"), std::string::npos);  // r only reaches the hoisted node: no uniform
  EXPECT_EQ(r.find("sdf_atan2"), std::string::npos);
}

// The text of the function that opens with `head`, up to its closing brace.
std::string function_text(const std::string& src, const std::string& head) {
  size_t a = src.find(head);
  if (a == std::string::npos) return {};
  return src.substr(a, src.find("\n}\n", a) - a);
}

// SSA names are local to each function: a node added to the distance
// renames nothing in a material root's function, though it moves every
// later IR node's id.
TEST(Glsl, NamesAreLocalToEachFunction) {
  std::string material = "material m { color = vec3(0.5 + 0.5 * sin(8 * p.y), 0.2, 0.3) }\n";
  Compilation a = compile_ok(material + "scene = paint(sphere(1), m)\n");
  Compilation b = compile_ok(material + "scene = paint(sphere(1) + 0.1 * sin(3 * p.x), m)\n");
  ASSERT_TRUE(a.scene && b.scene);
  ASSERT_NE(a.scene->find_root("material.color")->nodes[0], b.scene->find_root("material.color")->nodes[0]);
  std::string sa = render_shader(*a.scene).source, sb = render_shader(*b.scene).source;
  std::string color = "vec3 map_material_color(vec3 p) {";
  ASSERT_FALSE(function_text(sa, color).empty()) << sa;
  EXPECT_EQ(function_text(sa, color), function_text(sb, color));
  EXPECT_NE(function_text(sa, "float map(vec3 p) {"), function_text(sb, "float map(vec3 p) {"));
  EXPECT_NE(function_text(sb, "float map(vec3 p) {").find("float v0 = "), std::string::npos);
}

TEST(Glsl, FloatLiteralsRoundTrip) {
  EXPECT_EQ(glsl_float(1), "1.0");
  EXPECT_EQ(glsl_float(-0.5), "(-0.5)");
  EXPECT_EQ(glsl_float(0.1), "0.100000001");
  EXPECT_EQ(glsl_float(1e-7), "1.00000001e-07");
  EXPECT_EQ(glsl_float(3e38), "3.00000001e+38");
  for (double v : {0.1, 1.0 / 3, 6.283185307179586, 1e-20, 12345.678})
    EXPECT_EQ(std::stof(glsl_float(v)), static_cast<float>(v));
}

// Every op of the table, in one scene built straight in the IR, compiles.
TEST(Glsl, EveryOpHasASpellingThatCompiles) {
  Scene s{.ir = Ir{}, .roots = {{.name = "distance"}}, .params = {}, .node_span = {}};
  NodeId x = s.ir.input(Op::X), y = s.ir.input(Op::Y), z = s.ir.input(Op::Z);
  NodeId acc = s.ir.input(Op::Time);
  int ops = 0;
  for (int i = 0; i < kOpCount; ++i) {
    if (kOpInfo[i].leaf) continue;
    NodeId v = s.ir.make(static_cast<Op>(i), x, y, z);
    acc = s.ir.make(Op::Add, acc, v);
    ++ops;
  }
  s.roots[0].nodes[0] = acc;
  std::string src = render_shader(s).source;
  GlslCheck check = validate_glsl(src, ShaderStage::Fragment);
  EXPECT_TRUE(check.ok) << check.log << src;
  EXPECT_GE(ops, 20);
  for (int i = 0; i < kOpCount; ++i) {
    if (kOpInfo[i].leaf) continue;
    std::string g = kOpInfo[i].glsl;
    std::string head = g.substr(0, g.find('$'));
    EXPECT_NE(src.find(head), std::string::npos) << kOpInfo[i].name << ": " << head;
  }
}

TEST(Glsl, DriverLogsMapBackToTheScene) {
  Compilation c = compile_ok("let a = 1\nscene = sphere(a) + sin(p.x)\n");
  GlslShader s = render_shader(*c.scene);
  size_t line = 0;
  for (size_t i = 0; i < s.line_node.size(); ++i) {
    int n = s.line_node[i];
    if (n >= 0 && c.scene->ir.node(static_cast<NodeId>(n)).op == Op::Sin) line = i + 1;
  }
  ASSERT_GT(line, 0u);
  auto mesa = span_of_driver_log(*c.scene, s, "0:" + std::to_string(line) + "(12): error: something\n");
  auto nvidia = span_of_driver_log(*c.scene, s, "0(" + std::to_string(line) + ") : error C1008: something\n");
  ASSERT_TRUE(mesa && nvidia);
  EXPECT_EQ(c.source->text().substr(mesa->begin, mesa->end - mesa->begin), "sin(p.x)");
  EXPECT_EQ(mesa->begin, nvidia->begin);
  EXPECT_FALSE(span_of_driver_log(*c.scene, s, "0:1(1): error in the header\n"));
}

// llvmpipe silently stops a shader after 65,535 loop iterations in total:
// the raymarcher's loops are bounded statically, far below that.
TEST(Glsl, LoopsPerPixelStayUnderLlvmpipesLimit) {
  Compilation c = compile_ok("scene = sphere(1)\n");
  std::string s = render_shader(*c.scene).source;
  std::string def = "#define SDF_MAX_STEPS ";
  size_t at = s.find(def);
  ASSERT_NE(at, std::string::npos);
  int steps = std::atoi(s.c_str() + at + def.size());
  EXPECT_GT(steps, 0);
  EXPECT_LE(steps, 65535);
  // every loop is bounded; the worst case over all of them (render::
  // loop_iterations, tested in render_lighting_test.cpp) is under the limit
  EXPECT_LE(render::loop_iterations({}, &*c.scene), 65535u);
  EXPECT_GT(render::loop_iterations({}, &*c.scene), static_cast<uint64_t>(steps));
}

TEST(Glsl, VertexShaderPassesBoth) {
  std::string v = emit_vertex();
  EXPECT_TRUE(validate_glsl(v, ShaderStage::Vertex).ok);
  std::string out;
  EXPECT_TRUE(validator_accepts(v, "vert", out)) << out;
  EXPECT_FALSE(validate_glsl("#version 330 core\nvoid main() { undefined(); }\n", ShaderStage::Fragment).ok);
}

}  // namespace
}  // namespace sdf::test
