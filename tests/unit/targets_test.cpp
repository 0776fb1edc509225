// Shader targets (runtime/render/targets.h): every target of every example
// validates with glslang in process and standalone; no target but gl330
// reads a host-computed uniform; each target has its host's shape; the
// Shadertoy and WebGL2 sources draw the gl330 image on llvmpipe; sdfc glsl's
// --target and --spirv rules.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>

#include "gl_draw.h"
#include "gl_util.h"
#include "instancing.h"
#include "shader.h"
#include "targets.h"
#include "test_util.h"

namespace sdf::test {
namespace {

using render::Target;
namespace fs = std::filesystem;

// Every target of the table (runtime/render/targets.def), in its order.
std::vector<Target> all_targets() {
  std::vector<Target> all;
  for (const render::TargetInfo& t : render::kTargets) all.push_back(t.target);
  return all;
}
const std::vector<Target> kAll = all_targets();

std::string example(const std::string& name) { return source_dir() + "/examples/" + name; }

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("sdfc_targets_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

render::TargetShader target_of(const Scene& s, Target t, const render::TargetOptions& o = {}) {
  return render::emit_target(s, render::scene_settings(s), t, o);
}

bool has_line_starting(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0 || text.find("\n" + prefix) != std::string::npos;
}

// ---- every target of every example ----

class TargetExamples : public testing::TestWithParam<fs::path> {};

TEST_P(TargetExamples, EveryTargetValidatesInProcess) {
  Compilation c = compile_ok(read_file(GetParam()), GetParam().filename().string());
  ASSERT_TRUE(c.scene);
  for (Target t : kAll) {
    render::TargetShader sh = target_of(*c.scene, t);
    GlslCheck check = render::validate_target(sh);
    EXPECT_TRUE(check.ok) << render::target_name(t) << ":\n" << check.log;
    EXPECT_EQ(sh.shader.source, sh.source);
    EXPECT_EQ(std::count(sh.source.begin(), sh.source.end(), '\n'), static_cast<long>(sh.shader.line_node.size()));
  }
}

// gl330 is today's render shader, byte for byte (the goldens pin its parts).
TEST_P(TargetExamples, Gl330IsTheRenderShader) {
  Compilation c = compile_ok(read_file(GetParam()), GetParam().filename().string());
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  render::RenderSettings settings = render::scene_settings(s);
  uint32_t budget = render::instance_list_budget(settings, &s);
  InstancePlan plan = plan_instancing(s, {.list_budget = budget});
  GlslShader want = emit_fragment(s, render::march_main(settings, s), {.instancing = &plan, .loop_budget = budget});
  EXPECT_EQ(target_of(s, Target::Gl330).source, want.source);
}

TEST_P(TargetExamples, OnlyGl330ReadsHostComputedUniforms) {
  Compilation c = compile_ok(read_file(GetParam()), GetParam().filename().string());
  ASSERT_TRUE(c.scene);
  // (the per-frame roots the render main reads are material roots: r_material_*)
  std::regex host(R"(\b(h_[0-9]+|r_material_[A-Za-z_0-9]+|sdf_data_[0-9]+|sdf_loops)\b)");
  for (Target t : kAll) {
    if (t == Target::Gl330) continue;
    render::TargetShader sh = target_of(*c.scene, t);
    for (const UniformDecl& u : sh.shader.interface.uniforms) {
      EXPECT_NE(u.source, UniformSource::Hoisted) << render::target_name(t) << " " << u.name;
      EXPECT_NE(u.source, UniformSource::Root) << render::target_name(t) << " " << u.name;
      EXPECT_NE(u.source, UniformSource::Table) << render::target_name(t) << " " << u.name;
    }
    EXPECT_TRUE(sh.shader.interface.tables.empty()) << render::target_name(t);
    EXPECT_FALSE(std::regex_search(sh.source, host)) << render::target_name(t);
    EXPECT_EQ(sh.source.find("sampler"), std::string::npos) << render::target_name(t);
  }
}

// A scene whose gl330 shader reads every kind of host-computed uniform: a
// hoisted node (sin(t) * k), a per-frame material root, a rolled loop's
// table. The other targets declare none and still validate.
TEST(TargetSelfContained, NoHostComputedUniformWhateverTheScene) {
  Compilation c = compile_ok(
      "param k = 0.5 in [0, 1]\n"
      "material m { color = vec3(0.5 + 0.5 * sin(t), k, 0.2) }\n"
      "scene = paint(-log(sum(for i in 0..200 { exp(-4 * length(p - vec3(0.1 * i, sin(t) * k, 0))) })) / 4, m)\n");
  ASSERT_TRUE(c.scene);
  render::TargetShader gl = target_of(*c.scene, Target::Gl330);
  std::map<UniformSource, int> sources;
  for (const UniformDecl& u : gl.shader.interface.uniforms) ++sources[u.source];
  EXPECT_GT(sources[UniformSource::Hoisted], 0);
  EXPECT_GT(sources[UniformSource::Root], 0);
  EXPECT_GT(sources[UniformSource::Table], 0);
  for (Target t : kAll) {
    if (t == Target::Gl330) continue;
    render::TargetShader sh = target_of(*c.scene, t);
    for (const UniformDecl& u : sh.shader.interface.uniforms)
      EXPECT_TRUE(u.source == UniformSource::Param || u.source == UniformSource::Setting ||
                  u.source == UniformSource::Time || u.source == UniformSource::Resolution)
          << render::target_name(t) << " " << u.name;
    EXPECT_TRUE(sh.shader.interface.tables.empty());
    GlslCheck check = render::validate_target(sh);
    EXPECT_TRUE(check.ok) << render::target_name(t) << ":\n" << check.log;
    EXPECT_NE(sh.source.find("\nvec3 map_material_color(vec3 p) {"), std::string::npos) << render::target_name(t);
  }
  // library: the params and t it reads, nothing else
  std::string lib = target_of(*c.scene, Target::Library).source;
  EXPECT_NE(lib.find("\nuniform float iTime;\n"), std::string::npos);
  EXPECT_NE(lib.find("\nuniform float u_k;"), std::string::npos);
}

// The defaults hold every declared uniform but iResolution, once each, and
// (but for shadertoy, whose are consts) the source lists each in its comment.
TEST_P(TargetExamples, DefaultsCoverEveryUniform) {
  Compilation c = compile_ok(read_file(GetParam()), GetParam().filename().string());
  ASSERT_TRUE(c.scene);
  for (Target t : kAll) {
    if (t == Target::Gl330) continue;  // the render shader byte for byte: no defaults comment
    render::TargetShader sh = target_of(*c.scene, t);
    std::map<std::string, int> seen;
    for (const UniformValue& v : sh.defaults) ++seen[v.name];
    for (const UniformDecl& u : sh.shader.interface.uniforms) {
      if (u.source == UniformSource::Resolution) continue;
      EXPECT_EQ(seen[u.name], 1) << render::target_name(t) << " " << u.name;
      if (t == Target::Shadertoy) continue;
      const UniformValue* v = nullptr;
      for (const UniformValue& d : sh.defaults)
        if (d.name == u.name) v = &d;
      ASSERT_TRUE(v);
      EXPECT_NE(sh.source.find("//   " + u.name + " = " + render::glsl_value(*v) + "\n"), std::string::npos)
          << render::target_name(t) << " " << u.name;
    }
  }
}

TEST_P(TargetExamples, EachTargetHasItsHostsShape) {
  Compilation c = compile_ok(read_file(GetParam()), GetParam().filename().string());
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  std::string toy = target_of(s, Target::Shadertoy).source;
  EXPECT_EQ(toy.find("#version"), std::string::npos);
  EXPECT_EQ(toy.find("gl_FragCoord"), std::string::npos);
  EXPECT_FALSE(std::regex_search(toy, std::regex(R"(\buniform\b)")));
  EXPECT_FALSE(has_line_starting(toy, "out "));
  EXPECT_NE(toy.find("void mainImage(out vec4 fragColor, in vec2 fragCoord) {"), std::string::npos);
  EXPECT_EQ(toy.find("void main()"), std::string::npos);
  for (const ParamInfo& p : s.params) {
    if (toy.find("u_" + p.name) != std::string::npos) {
      EXPECT_TRUE(std::regex_search(toy, std::regex("\nconst float u_" + p.name + " = [^;]+;  // param " + p.name +
                                                    " = [^ ]+ in \\[")))
          << p.name;
    }
  }
  EXPECT_NE(toy.find("\nconst vec3 uEye = vec3("), std::string::npos);

  std::string web = target_of(s, Target::Webgl2).source;
  EXPECT_EQ(web.rfind("#version 300 es\nprecision highp float;\nprecision highp int;\n", 0), 0u);
  EXPECT_TRUE(has_line_starting(web, "out vec4 fragColor;"));
  EXPECT_TRUE(has_line_starting(web, "uniform vec3 uEye;"));
  EXPECT_TRUE(has_line_starting(web, "void main() {"));

  std::string vk = target_of(s, Target::Vulkan).source;
  EXPECT_EQ(vk.rfind("#version 450\n", 0), 0u);
  EXPECT_FALSE(has_line_starting(vk, "uniform "));
  EXPECT_EQ(std::count(vk.begin(), vk.end(), '{') - std::count(vk.begin(), vk.end(), '}'), 0);
  size_t block = vk.find("\nlayout(std140, set = 0, binding = 0) uniform SdfUniforms {\n");
  EXPECT_NE(block, std::string::npos);
  EXPECT_EQ(vk.find("uniform SdfUniforms", block + 60), std::string::npos);  // one block
  EXPECT_TRUE(has_line_starting(vk, "layout(location = 0) out vec4 fragColor;"));

  std::string lib = target_of(s, Target::Library).source;
  EXPECT_EQ(lib.find("#version"), std::string::npos);
  EXPECT_FALSE(std::regex_search(lib, std::regex(R"(\bmain(Image)?\s*\()")));
  EXPECT_EQ(lib.find("sdf_march"), std::string::npos);
  EXPECT_EQ(lib.find("iResolution"), std::string::npos);
  EXPECT_TRUE(has_line_starting(lib, "float map(vec3 p) {"));
  for (const Root& r : s.roots) {
    if (r.name.rfind("material.", 0) == 0) {
      EXPECT_NE(lib.find(" " + root_function_name(r.name) + "(vec3 p) {"), std::string::npos) << r.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, TargetExamples, testing::ValuesIn(files_under(source_dir() + "/examples", ".sdf")),
                         [](const testing::TestParamInfo<fs::path>& i) { return i.param.stem().string(); });

// ---- standalone tools ----

int shell(const std::string& cmd, std::string* out = nullptr) {
  std::string full = cmd + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  std::string text;
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  int rc = pclose(p);
  if (out) *out = text;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// glslangValidator's flags for a target's validation source, by its profile
// (the version line says the rest).
std::string validator_flags(Target t) {
  switch (render::target_info(t).profile) {
    case GlslProfile::Vulkan10: return "-V --target-env vulkan1.0 -S frag -o /dev/null";
    case GlslProfile::Gl330: case GlslProfile::Es300: return "-S frag";
  }
  return "";
}

// A subset of the examples (the standalone validator takes about a second
// a shader here): plain, hoisted nodes and params, materials and instancing.
const char* const kStandalone[] = {"arms.sdf", "columns_repeated.sdf", "field.sdf", "instances.sdf", "monster.sdf"};

TEST(TargetTools, GlslangValidatorAcceptsEveryTarget) {
  fs::path dir = temp_dir();
  for (const char* name : kStandalone) {
    Compilation c = compile_ok(read_file(example(name)), name);
    ASSERT_TRUE(c.scene);
    for (Target t : kAll) {
      fs::path f = dir / (std::string(render::target_name(t)) + ".frag");
      write_file(f, render::validation_source(target_of(*c.scene, t)));
      std::string log;
      EXPECT_EQ(shell("glslangValidator " + validator_flags(t) + " " + f.string(), &log), 0)
          << name << " " << render::target_name(t) << ":\n" << log;
    }
  }
  fs::remove_all(dir);
}

TEST(TargetTools, SpirvFromSdfcPassesSpirvVal) {
  fs::path dir = temp_dir();
  for (const char* name : kStandalone) {
    fs::path spv = dir / (std::string(name) + ".spv");
    std::string err;
    ASSERT_EQ(run_sdfc("glsl " + example(name) + " --target vulkan --spirv -o " + spv.string(), nullptr, &err), 0) << err;
    std::string bytes = read_file(spv);
    ASSERT_GE(bytes.size(), 20u);
    uint32_t magic = 0;
    std::memcpy(&magic, bytes.data(), 4);
    EXPECT_EQ(magic, 0x07230203u);
    std::string log;
    EXPECT_EQ(shell("spirv-val --target-env vulkan1.0 " + spv.string(), &log), 0) << name << ":\n" << log;
  }
  fs::remove_all(dir);
}

// TargetShader::block's std140 offsets are glslang's own (its reflection
// of the Vulkan shader), and the source's comment lists them.
TEST(TargetTools, VulkanBlockOffsetsAreGlslangs) {
  for (const char* name : {"arms.sdf", "hall.sdf"}) {
    Compilation c = compile_ok(read_file(example(name)), name);
    ASSERT_TRUE(c.scene);
    render::TargetShader vk = target_of(*c.scene, Target::Vulkan);
    ASSERT_EQ(vk.block.size(), vk.shader.interface.uniforms.size());
    ASSERT_TRUE(render::validate_target(vk).ok);  // and glslang's process is initialised
    glslang::TShader shader(EShLangFragment);
    const char* text = vk.source.c_str();
    shader.setStrings(&text, 1);
    shader.setEnvInput(glslang::EShSourceGlsl, EShLangFragment, glslang::EShClientVulkan, 100);
    shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_0);
    shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_0);
    auto msgs = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
    ASSERT_TRUE(shader.parse(GetDefaultResources(), 450, false, msgs)) << shader.getInfoLog();
    glslang::TProgram program;
    program.addShader(&shader);
    ASSERT_TRUE(program.link(msgs));
    ASSERT_TRUE(program.buildReflection(EShReflectionAllBlockVariables));
    std::map<std::string, int> offsets;
    for (int i = 0; i < program.getNumUniformVariables(); ++i)
      offsets[program.getUniform(i).name] = program.getUniform(i).offset;
    for (const auto& m : vk.block) {
      ASSERT_TRUE(offsets.count(m.name)) << m.name;
      EXPECT_EQ(offsets[m.name], static_cast<int>(m.offset)) << name << " " << m.name;
      EXPECT_NE(vk.source.find("//   " + std::to_string(m.offset) + " " + m.type + " " + m.name + "\n"), std::string::npos);
    }
    ASSERT_EQ(program.getNumUniformBlocks(), 1);
    EXPECT_EQ(program.getUniformBlock(0).size, static_cast<int>(vk.block_size));
  }
}

// A target whose row has a vertex shader gets one that validates in the
// target's profile (webgl2's is ES 3.00 too), and `sdfc glsl --vertex`
// writes it; the others have none, and --vertex is a usage error for them.
TEST(TargetTools, EveryVertexShaderOfTheTableValidates) {
  for (const render::TargetInfo& row : render::kTargets) {
    std::string v = render::target_vertex(row.target), out, err;
    int rc = run_sdfc(std::string("glsl --vertex --target ") + row.name, &out, &err);
    if (!row.vertex) {
      EXPECT_EQ(v, "") << row.name;
      EXPECT_EQ(rc, 2) << row.name << ": " << err;
      continue;
    }
    GlslCheck c = validate_glsl(v, ShaderStage::Vertex, row.profile);
    EXPECT_TRUE(c.ok) << row.name << ":\n" << c.log;
    EXPECT_EQ(rc, 0) << row.name << ": " << err;
    EXPECT_EQ(out, v) << row.name;
  }
  EXPECT_EQ(render::target_vertex(Target::Webgl2).rfind("#version 300 es\n", 0), 0u);
}

// An emitted shader's fault is found: a Vulkan source with a loose uniform,
// an ES source with an implicit int-to-float conversion.
TEST(TargetTools, ProfilesRejectWhatTheirHostsReject) {
  std::string loose = "#version 450\nuniform float x;\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(x); }\n";
  EXPECT_FALSE(validate_glsl(loose, ShaderStage::Fragment, GlslProfile::Vulkan10).ok);
  EXPECT_TRUE(validate_glsl(loose, ShaderStage::Fragment, GlslProfile::Gl330).ok);
  std::string implicit = "#version 300 es\nprecision highp float;\nout vec4 c;\nvoid main() { float f = 1; c = vec4(f); }\n";
  EXPECT_FALSE(validate_glsl(implicit, ShaderStage::Fragment, GlslProfile::Es300).ok);
  std::string log;
  EXPECT_FALSE(compile_spirv(loose, ShaderStage::Fragment, log));
  EXPECT_FALSE(log.empty());
}

// ---- the command line ----

TEST(TargetCli, TargetNamesAndUsageErrors) {
  std::string out, err;
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --target metal", &out, &err), 2);
  for (const render::TargetInfo& row : render::kTargets) {
    EXPECT_EQ(render::parse_target(row.name), row.target);
    EXPECT_STREQ(render::target_name(row.target), row.name);
    EXPECT_NE(err.find(row.name), std::string::npos) << err;
    EXPECT_EQ(target_of(*compile_ok("scene = sphere(1)\n").scene, row.target).profile, row.profile) << row.name;
  }
  EXPECT_FALSE(render::parse_target("gl"));
  EXPECT_FALSE(render::parse_target("GL330"));
  EXPECT_NE(err.find("'metal'"), std::string::npos) << err;
  EXPECT_TRUE(out.empty());
  fs::path spv = temp_dir() / "x.spv";
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --spirv -o " + spv.string(), &out, &err), 2);
  EXPECT_NE(err.find("--target vulkan"), std::string::npos) << err;
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --target webgl2 --spirv -o " + spv.string(), &out, &err), 2);
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --target vulkan --spirv", &out, &err), 2);
  EXPECT_NE(err.find("-o OUT.spv"), std::string::npos) << err;
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --target vulkan --spirv -o -", &out, &err), 2);
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(fs::exists(spv));
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --target shadertoy", &out, &err), 0) << err;
  EXPECT_NE(out.find("void mainImage("), std::string::npos);
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --target webgl2 --view normals", &out, &err), 0) << err;
  EXPECT_NE(out.find("#define SDF_VIEW 2\n"), std::string::npos);
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --view sideways", &out, &err), 2);
  fs::remove_all(spv.parent_path());
}

// SPIR-V never goes to a terminal: -o naming a terminal is refused, and
// nothing is written to it.
TEST(TargetCli, SpirvNeverToATerminal) {
  int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  std::string tty = ptsname(master);
  std::string err;
  EXPECT_EQ(run_sdfc("glsl " + example("arms.sdf") + " --target vulkan --spirv -o " + tty, nullptr, &err), 2);
  EXPECT_NE(err.find("never a terminal"), std::string::npos) << err;
  fcntl(master, F_SETFL, O_NONBLOCK);
  char buf[64];
  EXPECT_LE(read(master, buf, sizeof buf), 0);  // nothing arrived
  close(master);
}

// ---- drawn on llvmpipe ----

// The gl330 target and another one's source drawn by the GL runtime at the
// scene's defaults (the other's uniforms from its TargetShader::defaults).
Image draw(const std::string& source, const ShaderInterface& iface, const std::vector<UniformValue>& values, int w, int h) {
  std::string log;
  auto img = gl::render(*context(), emit_vertex(), {source, iface, values}, {.width = w, .height = h}, log);
  EXPECT_TRUE(img) << log;
  return img ? *img : Image{};
}

struct Diff {
  int max = 0;           // the largest channel difference, of 255
  double over = 0;       // the fraction of pixels with a channel more than 2 apart
};
Diff diff(const Image& a, const Image& b) {
  Diff d;
  if (a.rgba.size() != b.rgba.size() || a.rgba.empty()) return {.max = 255, .over = 1};
  size_t over = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int m = 0;
    for (size_t k = 0; k < 3; ++k) m = std::max(m, std::abs(int(a.rgba[i + k]) - int(b.rgba[i + k])));
    d.max = std::max(d.max, m);
    over += m > 2;
  }
  d.over = double(over) / double(a.rgba.size() / 4);
  return d;
}

FrameInputs frame_of(const Scene& s, const render::RenderSettings& settings) {
  FrameInputs in;
  for (const ParamInfo& p : s.params) in.params.push_back(p.value);
  in.setting = [settings](const UniformDecl& d) { return render::setting_value(settings, d); };
  return in;
}

// Examples with per-frame materials (arms), hoisted nodes of t and params
// (hall), instancing (instances) and a large map() (monster):
// what the self-contained targets compute per pixel that gl330 takes from
// the host.
const char* const kDrawn[] = {"arms.sdf", "hall.sdf", "instances.sdf", "monster.sdf"};

// Shadertoy's source in a harness (desktop 3.30 here: the same text but the
// version line), and webgl2's with its version line swapped for 3.30's,
// draw what gl330 draws. The self-contained shaders compute in float per
// pixel what gl330's host computes once in double (hoisted nodes, per-frame
// roots) and fetch no table: a value may differ by an ulp or so, which moves
// a pixel's shade by a level or two and, at a silhouette, can turn a pixel
// from hit to miss. So: no channel more than 2 levels apart on at least
// 99.5% of the pixels.
TEST(TargetGpu, ShadertoyAndWebgl2DrawTheGl330Image) {
  ASSERT_TRUE(context());
  const int w = 96, h = 64;
  for (const char* name : kDrawn) {
    Compilation c = compile_ok(read_file(example(name)), name);
    ASSERT_TRUE(c.scene);
    render::TargetShader gl = target_of(*c.scene, Target::Gl330);
    Image want = draw(gl.source, gl.shader.interface, gl.defaults, w, h);
    if (!gl.shader.interface.tables.empty() && std::string(name) == "instances.sdf") {
      // gl330 instances the balls and blocks: a group's field is exact at
      // its members' surfaces but a lower bound away from them (the cell's
      // floor, instancing.h), which the AO and shadow samples read: 12.7% of
      // the pixels differ by up to 46 levels. The self-contained targets
      // draw the plain field: compare them with gl330 uninstanced.
      render::RenderSettings st = render::scene_settings(*c.scene);
      GlslShader plain = emit_fragment(*c.scene, render::march_main(st, *c.scene));
      want = draw(plain.source, plain.interface, host_uniforms(plain.interface, *c.scene, frame_of(*c.scene, st)), w, h);
    }

    render::TargetShader toy = target_of(*c.scene, Target::Shadertoy);
    std::string harness = render::shadertoy_harness(toy.source, kGlslVersion);
    Image got = draw(harness, toy.shader.interface, toy.defaults, w, h);
    Diff d = diff(want, got);
    std::printf("[ targets ] %s shadertoy: %.2f%% of pixels over 2 levels, max %d\n", name, 100 * d.over, d.max);
    EXPECT_LE(d.over, 0.005) << name << " shadertoy: max difference " << d.max;

    render::TargetShader web = target_of(*c.scene, Target::Webgl2);
    std::string desktop = std::string(kGlslVersion) + web.source.substr(web.source.find('\n'));
    Image got_web = draw(desktop, web.shader.interface, web.defaults, w, h);
    d = diff(want, got_web);
    std::printf("[ targets ] %s webgl2: %.2f%% of pixels over 2 levels, max %d\n", name, 100 * d.over, d.max);
    EXPECT_LE(d.over, 0.005) << name << " webgl2: max difference " << d.max;
  }
}

// The view is chosen per shader: webgl2's normals view draws gl330's.
TEST(TargetGpu, Webgl2NormalsViewDrawsGl330s) {
  ASSERT_TRUE(context());
  Compilation c = compile_ok(read_file(example("arms.sdf")), "arms.sdf");
  ASSERT_TRUE(c.scene);
  render::TargetOptions normals{.view = render::View::Normals};
  render::TargetShader gl = target_of(*c.scene, Target::Gl330, normals);
  render::TargetShader web = target_of(*c.scene, Target::Webgl2, normals);
  std::string desktop = std::string(kGlslVersion) + web.source.substr(web.source.find('\n'));
  Image a = draw(gl.source, gl.shader.interface, gl.defaults, 64, 48);
  Image b = draw(desktop, web.shader.interface, web.defaults, 64, 48);
  EXPECT_LE(diff(a, b).over, 0.005);
  render::TargetShader shaded = target_of(*c.scene, Target::Webgl2);
  EXPECT_NE(shaded.source, web.source);
}

}  // namespace
}  // namespace sdf::test
