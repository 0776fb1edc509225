// Shader targets (render/targets.h): every target of every example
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
#include <sstream>

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>

#include "browser_util.h"
#include "escape.h"
#include "gl_draw.h"
#include "gl_util.h"
#include "instancing.h"
#include "render_test_util.h"
#include "shader.h"
#include "targets.h"
#include "test_util.h"
#ifdef SDFC_HAVE_VULKAN
#include "vulkan_util.h"
#endif

namespace sdf::test {
namespace {

using render::Target;
namespace fs = std::filesystem;

// Every target of the table (render/targets.def), in its order.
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

// gl330 is today's render shader, byte for byte (the goldens pin its parts),
// but for GLSL 3.30: its version line, and no `precise` (GLSL 4.00's).
TEST_P(TargetExamples, Gl330IsTheRenderShader) {
  Compilation c = compile_ok(read_file(GetParam()), GetParam().filename().string());
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  render::RenderSettings settings = render::scene_settings(s);
  uint32_t budget = render::instance_list_budget(settings, &s);
  InstancePlan plan = plan_instancing(s, {.list_budget = budget});
  std::string render = emit_fragment(s, render::march_main(settings, s), {.instancing = &plan, .loop_budget = budget}).source;
  std::string gl330 = target_of(s, Target::Gl330).source;
  ASSERT_EQ(render.rfind(std::string(kGlslPreciseVersion) + "\n", 0), 0u);
  ASSERT_EQ(gl330.rfind(std::string(kGlslVersion) + "\n", 0), 0u);
  std::string want = std::string(kGlslVersion) + render.substr(std::strlen(kGlslPreciseVersion));
  for (size_t at; (at = want.find("precise float ")) != std::string::npos;) want.erase(at, std::strlen("precise "));
  EXPECT_EQ(gl330, want);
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

// The floats of group k's table as a self-contained source embeds it: its
// arrays sdf_table_K_0, sdf_table_K_1, ... in order.
std::vector<float> embedded_floats(const std::string& source, size_t k) {
  std::vector<float> out;
  std::regex number(R"(-?[0-9][0-9.]*(e[-+]?[0-9]+)?)");
  for (size_t c = 0;; ++c) {
    size_t at = source.find("\nvec4 sdf_table_" + std::to_string(k) + "_" + std::to_string(c) + "[");
    if (at == std::string::npos) return out;
    at = source.find("](", at) + 2;
    std::string body = std::regex_replace(source.substr(at, source.find("\n);", at) - at), std::regex("vec4\\("), " ");
    for (std::sregex_iterator it(body.begin(), body.end(), number), end; it != end; ++it)
      out.push_back(std::strtof(it->str().c_str(), nullptr));
  }
}

// The targets with a march draw instances.sdf's unions instanced as gl330
// does: each group's function, and its table in the source, the very floats
// of gl330's texture. The library's map() is the plain union, and its header
// says that the render's is not.
TEST(TargetSelfContained, CarriesTheRendersInstancing) {
  Compilation c = compile_ok(read_file(example("instances.sdf")), "instances.sdf");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  render::RenderSettings settings = render::scene_settings(s);
  InstancePlan plan = plan_instancing(s, {.list_budget = render::instance_list_budget(settings, &s)});
  ASSERT_EQ(plan.groups.size(), 2u);
  for (Target t : {Target::Shadertoy, Target::Webgl2, Target::Vulkan}) {
    std::string source = target_of(s, t).source;
    for (size_t k = 0; k < plan.groups.size(); ++k) {
      std::vector<float> want = instance_table(plan.groups[k]);
      want.resize(4 * table_layout(plan.groups[k]).texels);
      EXPECT_EQ(embedded_floats(source, k), want) << render::target_name(t) << " group " << k;
      std::string g = std::to_string(k);
      EXPECT_NE(source.find("float g" + g + " = sdf_group_" + g + "(p);"), std::string::npos) << render::target_name(t);
    }
  }
  std::string lib = render::emit_render_target(s, Target::Library).source;
  EXPECT_EQ(lib.find("sdf_group_"), std::string::npos);
  EXPECT_NE(lib.find("// sdfc render draws 2 large unions of this map() instanced"), std::string::npos);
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

// ---- drawn as sdfc render draws ----
//
// Every target of every example, written by `sdfc glsl --size` for the
// render's size and drawn by a host that knows only what the target
// publishes (its source, and for webgl2 and vulkan the defaults and block
// offsets in its comment block), against `sdfc render` at that size: the
// hit bits of the stats views equal (render::kPixelHit) and the shaded
// images at least 60 dB apart on the pixels both hit. webgl2 and the
// Shadertoy wrapper are drawn in headless Chromium on Mesa's GL (ANGLE's GL
// backend on llvmpipe), vulkan on lavapipe.

constexpr int kW = 96, kH = 54;
const std::string kSize = " --size " + std::to_string(kW) + "x" + std::to_string(kH);
constexpr double kMinPsnr = 60;

struct Views {
  Image stats, shaded;
};

// sdfc render's stats and shaded images of every example, rendered once.
const std::map<std::string, Views>& rendered() {
  static std::map<std::string, Views> out = [] {
    std::map<std::string, Views> m;
    fs::path dir = temp_dir();
    for (const fs::path& f : files_under(source_dir() + "/examples", ".sdf")) {
      for (const char* view : {"stats", "shaded"}) {
        fs::path png = dir / (f.stem().string() + "_" + view + ".png");
        std::string err;
        EXPECT_EQ(run_sdfc("render " + f.string() + kSize + " --view " + view + " -o " + png.string(), nullptr, &err), 0)
            << err;
        (view[1] == 't' ? m[f.stem().string()].stats : m[f.stem().string()].shaded) = read_png(png).value_or(Image{});
      }
    }
    return m;
  }();
  return out;
}

// sdfc glsl's output for an example (extra: more flags).
std::string glsl_of(const std::string& name, const std::string& target, const std::string& view,
                    const std::string& extra = "") {
  std::string out, err;
  EXPECT_EQ(run_sdfc("glsl " + example(name + ".sdf") + " --target " + target + " --view " + view + kSize + extra,
                     &out, &err), 0) << err;
  return out;
}

void expect_render_image(const std::string& name, const std::string& target, const Views& got) {
  const Views& want = rendered().at(name);
  Comparison c = compare(got.stats, want.stats, got.shaded, want.shaded);
  std::printf("[ targets ] %s %s: hit masks agree on %.2f%%, PSNR %.1f dB\n", name.c_str(), target.c_str(),
              100 * c.mask_agree, c.psnr);
  EXPECT_EQ(c.mask_agree, 1.0) << name << " " << target << ": PSNR " << c.psnr << " dB";
  EXPECT_GE(c.psnr, kMinPsnr) << name << " " << target << ": masks agree on " << 100 * c.mask_agree << "%";
}

// The first run of comment lines of a target's source (after its #version
// and precision lines, if any).
std::vector<std::string> comment_block(const std::string& source) {
  std::vector<std::string> out;
  std::istringstream in(source);
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("//", 0) == 0) out.push_back(l);
    else if (!out.empty()) break;
  }
  return out;
}

// "//   NAME = VALUE" lines of a target's comment block: each uniform's
// default, its components as numbers ("vec3((-1.0), 2.0, 0.5)").
std::map<std::string, std::vector<float>> published_defaults(const std::string& source) {
  std::map<std::string, std::vector<float>> out;
  std::regex line(R"(^//   (\w+) = (.*)$)");
  for (const std::string& l : comment_block(source)) {
    std::smatch m;
    if (!std::regex_match(l, m, line)) continue;
    std::string v = m[2];
    size_t open = v.find('(');
    std::string args = open != std::string::npos && std::isalpha(static_cast<unsigned char>(v[0])) ? v.substr(open) : v;
    for (char& ch : args) ch = ch == '(' || ch == ')' || ch == ',' ? ' ' : ch;
    std::istringstream nums(args);
    for (float x; nums >> x;) out[m[1]].push_back(x);
  }
  return out;
}

// The vulkan target's uniform block filled as a host fills it from the
// comment block: "// SdfUniforms (std140, N bytes)" and "//   OFFSET TYPE
// NAME" lines, each member's default, iResolution the image's size.
std::vector<uint8_t> vulkan_block(const std::string& source, int w, int h) {
  std::map<std::string, std::vector<float>> values = published_defaults(source);
  values["iResolution"] = {float(w), float(h), 1};
  std::smatch m;
  EXPECT_TRUE(std::regex_search(source, m, std::regex(R"(// SdfUniforms \(std140, (\d+) bytes\))")));
  std::vector<uint8_t> bytes(m.empty() ? 0 : std::stoul(m[1]));
  std::regex member(R"(^//   (\d+) (ivec|vec|int|float)(\d?) (\w+)$)");
  for (const std::string& l : comment_block(source)) {
    if (!std::regex_match(l, m, member)) continue;
    size_t at = std::stoul(m[1]), n = m[3].length() ? std::stoul(m[3]) : 1;
    bool integer = m[2].str()[0] == 'i';
    const std::vector<float>& v = values[m[4]];
    EXPECT_EQ(v.size(), n) << "no default for " << m[4];
    for (size_t k = 0; k < n && k < v.size() && at + 4 * k + 4 <= bytes.size(); ++k) {
      int32_t i = static_cast<int32_t>(v[k]);
      std::memcpy(&bytes[at + 4 * k], integer ? static_cast<const void*>(&i) : &v[k], 4);
    }
  }
  return bytes;
}

#ifdef SDFC_HAVE_VULKAN
Image vulkan_image(const std::string& name, const std::string& view) {
  fs::path spv = temp_dir() / (name + "_" + view + ".spv");
  glsl_of(name, "vulkan", view, " --spirv -o " + spv.string());
  std::string bytes = read_file(spv);
  std::vector<uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), words.size() * 4);
  std::string log;
  auto img = vulkan_draw(words, vulkan_block(glsl_of(name, "vulkan", view), kW, kH), kW, kH, log);
  EXPECT_TRUE(img) << name << ": " << log;
  return img.value_or(Image{});
}
#endif

TEST(TargetDrawnVulkan, EveryExampleDrawsTheRenderImage) {
#ifndef SDFC_HAVE_VULKAN
  GTEST_SKIP() << "built without the Vulkan loader and headers (setup.sh installs mesa-vulkan-drivers, libvulkan-dev)";
#else
  for (const auto& [name, want] : rendered())
    expect_render_image(name, "vulkan", {.stats = vulkan_image(name, "stats"), .shaded = vulkan_image(name, "shaded")});
#endif
}

// The library exports what a host must set to draw render's image: its
// SDF_STEP_SCALE is the step scale the vulkan target (drawn above) reads,
// and map_step() is there exactly when the scene is stepped by bounds
// (twisted_column's twist; combination's plain shapes are not).
TEST(TargetLibrary, ExportsTheRendersStepScaleAndStepField) {
  for (const auto& f : files_under(source_dir() + "/examples", ".sdf")) {
    std::string name = f.stem().string(), lib = glsl_of(name, "library", "shaded");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(lib, m, std::regex(R"(const float SDF_STEP_SCALE = ([-0-9.e]+);)"))) << name;
    std::vector<float> want = published_defaults(glsl_of(name, "vulkan", "shaded"))["uStepScale"];
    ASSERT_EQ(want.size(), 1u) << name;
    EXPECT_EQ(std::stof(m[1]), want[0]) << name;
  }
  EXPECT_NE(glsl_of("twisted_column", "library", "shaded").find("float map_step(vec3 p)"), std::string::npos);
  EXPECT_EQ(glsl_of("combination", "library", "shaded").find("map_step"), std::string::npos);
}

// One page that draws every job with WebGL2 at kW x kH and writes each
// image (rows from the top, base64) to <pre id="ID">, the page's own errors
// to <pre id="errors">, then <pre id="done">.
struct PageJob {
  std::string id, fragment;
  std::map<std::string, std::vector<float>> values;
};

std::string json_values(const std::map<std::string, std::vector<float>>& values) {
  std::string out = "{";
  for (const auto& [name, v] : values) {
    out += (out.size() > 1 ? "," : "") + json_string(name) + ":[";
    for (size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + glsl_float(v[i]);
    out += "]";
  }
  return out + "}";
}

std::string target_page(const std::vector<PageJob>& jobs) {
  std::string data = "[";
  for (const PageJob& j : jobs)
    data += (data.size() > 1 ? "," : "") + std::string("{\"id\":") + json_string(j.id) +
            ",\"fs\":" + json_string(j.fragment) + ",\"values\":" + json_values(j.values) + "}";
  data += "]";
  std::string page = read_file(source_dir() + "/tests/unit/target_page.html");
  size_t at = page.find("/*JOBS*/null");
  page.replace(at, 12, data);
  at = page.find("/*VERTEX*/null");
  return page.replace(at, 14, json_string(render::target_vertex(Target::Webgl2)));
}

TEST(TargetDrawnBrowser, Webgl2AndShadertoyDrawTheRenderImage) {
  ASSERT_FALSE(chromium_binary().empty()) << "no chromium on PATH (setup.sh installs it)";
  std::vector<PageJob> jobs;
  for (const auto& [name, want] : rendered()) {
    for (const char* view : {"stats", "shaded"}) {
      std::string web = glsl_of(name, "webgl2", view);
      jobs.push_back({.id = name + "-webgl2-" + view, .fragment = web, .values = published_defaults(web)});
      std::string toy = render::shadertoy_harness(glsl_of(name, "shadertoy", view));
      jobs.push_back({.id = name + "-shadertoy-" + view, .fragment = toy, .values = {{"iTime", {0}}}});
    }
  }
  fs::path page = temp_dir() / "targets.html";
  write_file(page, target_page(jobs));
  Browser b = load_in_chromium(page, "size=" + std::to_string(kW) + "x" + std::to_string(kH), 600, BrowserGl::MesaGl);
  ASSERT_TRUE(b.finished) << "chromium did not finish in time";
  ASSERT_NE(pre_text(b.dom, "done"), "") << "chromium (wait status " << b.status << ") gave no page";
  EXPECT_EQ(pre_text(b.dom, "errors"), "");
  auto image = [&](const std::string& id) {
    return Image{.width = kW, .height = kH, .rgba = base64_decode(pre_text(b.dom, id))};
  };
  for (const auto& [name, want] : rendered())
    for (const char* target : {"webgl2", "shadertoy"})
      expect_render_image(name, target, {.stats = image(name + "-" + target + "-stats"),
                                         .shaded = image(name + "-" + target + "-shaded")});
}

}  // namespace
}  // namespace sdf::test
