// The GLSL emitter, without a GPU: every example's shader passes glslang (the
// library, and the standalone glslangValidator as an independent check),
// matches its golden (tests/golden/NAME.frag: the shader up to the end of
// map(); the rest is its template verbatim), holds only what its scene
// needs, and every op of the table has a spelling that compiles.
#include <gtest/gtest.h>

#include <cstdlib>

#include "glsl.h"
#include "glsl_validate.h"
#include "test_util.h"

namespace sdf::test {
namespace {

GlslShader shader_of(const std::filesystem::path& path, ShaderKind kind = ShaderKind::Render) {
  Compilation c = compile_ok(read_file(path));
  if (!c.scene) return {};
  return emit_fragment(*c.scene, {.kind = kind, .scene_name = path.filename().string()});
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
  for (ShaderKind kind : {ShaderKind::Render, ShaderKind::Probe, ShaderKind::ProbeGradient}) {
    GlslShader s = shader_of(GetParam(), kind);
    GlslCheck check = validate_glsl(s.source, ShaderStage::Fragment);
    EXPECT_TRUE(check.ok) << check.log;
    std::string out;
    EXPECT_TRUE(validator_accepts(s.source, "frag", out)) << out;
  }
}

// The shader in two parts: the scene's own (header, uniforms, helpers and
// map(), up to map()'s closing brace) and the template's main(). A golden pins
// the first; the second must be the template file as it is, so a template
// edit changes one file, not every golden.
std::pair<std::string, std::string> split_at_map_end(const std::string& src) {
  size_t map = src.find("float map(vec3 p) {");
  size_t end = map == std::string::npos ? std::string::npos : src.find("\n}\n", map);
  if (end == std::string::npos) return {src, ""};
  return {src.substr(0, end + 3), src.substr(end + 3)};
}

TEST_P(GlslExample, MatchesItsGolden) {
  std::string frag = split_at_map_end(shader_of(GetParam()).source).first;
  auto golden = std::filesystem::path(source_dir()) / "tests/golden" / GetParam().filename().replace_extension(".frag");
  if (std::getenv("SDFC_UPDATE_GOLDEN")) write_file(golden, frag);
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing; run with SDFC_UPDATE_GOLDEN=1";
  EXPECT_EQ(read_file(golden), frag) << "the GLSL of " << GetParam() << " changed; if intended, regenerate the goldens";
}

TEST_P(GlslExample, EndsWithItsTemplateVerbatim) {
  for (auto [kind, file] : {std::pair{ShaderKind::Render, "march.glsl"}, std::pair{ShaderKind::Probe, "probe.glsl"},
                            std::pair{ShaderKind::ProbeGradient, "probe.glsl"}}) {
    std::string rest = split_at_map_end(shader_of(GetParam(), kind).source).second;
    std::string want = "\n" + read_file(std::filesystem::path(source_dir()) / "compiler/glsl" / file);
    if (!want.ends_with("\n")) want += "\n";
    EXPECT_EQ(rest, want) << file;
  }
}

TEST_P(GlslExample, IsDeterministicAndMapsLinesToNodes) {
  GlslShader a = shader_of(GetParam()), b = shader_of(GetParam());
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
  std::string s = emit_fragment(*plain.scene).source;
  EXPECT_EQ(s.find("sdf_noise"), std::string::npos);
  EXPECT_EQ(s.find("sdf_mod"), std::string::npos);
  EXPECT_EQ(map_body(s).find("iTime"), std::string::npos);
  EXPECT_EQ(s.find("uniform float u_"), std::string::npos);

  Compilation rich = compile_ok("param r = 1 in [0, 2]\nscene = repeat(sphere(r + 0.1 * sin(t)), vec3(2)) + 0.1 * noise(p)\n");
  std::string r = emit_fragment(*rich.scene).source;
  EXPECT_NE(r.find("float sdf_noise("), std::string::npos);
  EXPECT_NE(r.find("float sdf_mod("), std::string::npos);
  EXPECT_NE(map_body(r).find("iTime"), std::string::npos);
  EXPECT_NE(r.find("uniform float u_r;"), std::string::npos);
  EXPECT_EQ(r.find("sdf_atan2"), std::string::npos);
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
  Scene s{Ir{}, 0, {}, {}};
  NodeId x = s.ir.input(Op::X), y = s.ir.input(Op::Y), z = s.ir.input(Op::Z);
  NodeId acc = s.ir.input(Op::Time);
  int ops = 0;
  for (int i = 0; i < kOpCount; ++i) {
    if (kOpInfo[i].leaf) continue;
    NodeId v = s.ir.make(static_cast<Op>(i), x, y, z);
    acc = s.ir.make(Op::Add, acc, v);
    ++ops;
  }
  s.root = acc;
  std::string src = emit_fragment(s).source;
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
  GlslShader s = emit_fragment(*c.scene);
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
  std::string s = emit_fragment(*c.scene).source;
  size_t at = s.find("const int SDF_MAX_STEPS = ");
  ASSERT_NE(at, std::string::npos);
  int steps = std::atoi(s.c_str() + at + 26);
  EXPECT_GT(steps, 0);
  EXPECT_LE(steps, 65535);
  // two loops in the whole shader, one after the other: the march and the
  // normal's six taps; map() is straight-line code
  size_t loops = 0;
  for (size_t i = s.find("for ("); i != std::string::npos; i = s.find("for (", i + 1)) ++loops;
  EXPECT_EQ(loops, 2u);
  EXPECT_NE(s.find("i < 6; i++"), std::string::npos);
  EXPECT_LE(steps + 6, 65535);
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
