// The shader budget (compiler/shader_budget.h): its measure of a shader, its
// verdicts just under and just over each limit, and the command line's use of
// it: render and probe refuse a shader over the hard limit before any GL work,
// warn above the soft one, and glsl only warns.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "glsl.h"
#include "instancing.h"
#include "shader_budget.h"
#include "relative.h"
#include "render_test_util.h"
#include "tape.h"
#include "targets.h"
#include "frame.h"
#include "test_util.h"

namespace sdf::test {
namespace {

ShaderSize of_lines(size_t inlined) { return {.map_lines = inlined, .inlined_lines = inlined}; }

// Straight-line shaders of n spheres: the union is intersected with a ball
// that holds it, so its distance has no min-spine to instance (instancing.h).
std::string spheres(int n) {
  return "scene = intersect(union(for i in 0.." + std::to_string(n) +
         " { translate(sphere(0.05 + 0.0001 * i), vec3(sin(i * 1.3) * 2, cos(i * 0.7) * 2, sin(i * 0.37) * 2)) }), sphere(10))\n";
}

enum class Main { Render, Probe };

ShaderSize size_of(const std::string& text, Main which = Main::Render) {
  Compilation c = compile_ok(text);
  return measure_shader(*c.scene, which == Main::Render ? render_shader(*c.scene) : probe_shader(*c.scene));
}

// The render shader as `sdfc render` and `sdfc glsl` measure it, at their
// default size: of the scene as drawn (frame.h: about the render's origin,
// within its reach, where lengths are plain sqrt chains).
ShaderSize drawn_size_of(const std::string& text) {
  Compilation c = compile_ok(text);
  render::FramePlan plan = render::plan_frame(*c.scene);
  return measure_shader(plan.drawn, render::frame_shader(plan, plan.drawn_settings(plan.first), "scene").frag);
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("sdfc_budget_" + std::to_string(::getpid()) + "_" + name);
}

std::string temp_scene(const std::string& name, const std::string& text) {
  write_file(temp_path(name), text);
  return temp_path(name).string();
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ShaderBudget, VerdictsJustUnderAndOverEachLimit) {
  EXPECT_EQ(check_shader_budget(of_lines(kSoftInlinedLines)).verdict, BudgetVerdict::Within);
  EXPECT_EQ(check_shader_budget(of_lines(kSoftInlinedLines + 1)).verdict, BudgetVerdict::OverSoft);
  EXPECT_EQ(check_shader_budget(of_lines(kHardInlinedLines)).verdict, BudgetVerdict::OverSoft);
  EXPECT_EQ(check_shader_budget(of_lines(kHardInlinedLines + 1)).verdict, BudgetVerdict::OverHard);
  // A raised budget moves the hard limit; 0 removes it; the soft one stays.
  EXPECT_EQ(check_shader_budget(of_lines(kHardInlinedLines + 1), kHardInlinedLines + 1).verdict, BudgetVerdict::OverSoft);
  EXPECT_EQ(check_shader_budget(of_lines(kHardInlinedLines + 2), kHardInlinedLines + 1).verdict, BudgetVerdict::OverHard);
  EXPECT_EQ(check_shader_budget(of_lines(100 * kHardInlinedLines), 0).verdict, BudgetVerdict::OverSoft);
  // A lowered budget below the soft limit: over it is an error.
  EXPECT_EQ(check_shader_budget(of_lines(10), 10).verdict, BudgetVerdict::Within);
  EXPECT_EQ(check_shader_budget(of_lines(11), 10).verdict, BudgetVerdict::OverHard);
}

// The limits sit where the fitted curve passes about 2 s and about a minute.
TEST(ShaderBudget, LimitsMatchTheMeasuredCurve) {
  double soft = estimated_compile_seconds(of_lines(kSoftInlinedLines));
  double hard = estimated_compile_seconds(of_lines(kHardInlinedLines));
  EXPECT_GT(soft, 1.5);
  EXPECT_LT(soft, 3.0);
  EXPECT_GT(hard, 45.0);
  EXPECT_LT(hard, 90.0);
  EXPECT_LT(estimated_compile_seconds(of_lines(kSoftInlinedLines / 2)), soft);
}

TEST(ShaderBudget, MeasureCountsMapLinesAndInlinedHelpers) {
  Compilation c = compile_ok(spheres(3));
  GlslShader frag = render_shader(*c.scene);
  ShaderSize s = measure_shader(*c.scene, frag);
  EXPECT_EQ(s.map_lines, static_cast<size_t>(std::count_if(frag.line_node.begin(), frag.line_node.end(),
                                                           [](int n) { return n >= 0; })));
  EXPECT_GT(s.inlined_lines, s.map_lines);  // each sphere's length inlines sdf_length
  ShaderSize plain = size_of("scene = min(p.y + 1, p.x * p.x - 2)\n");
  EXPECT_EQ(plain.inlined_lines, plain.map_lines);  // no helpers
  EXPECT_EQ(s.bytes, frag.source.size());
  EXPECT_EQ(s.lines, frag.line_node.size());
  EXPECT_EQ(s.nodes, c.scene->ir.size());
  EXPECT_EQ(s.map_calls, kRenderMapCalls);
  // One copy of map() compiles faster than seven: the probe may be larger.
  ShaderSize probe = size_of(spheres(3), Main::Probe);
  probe.inlined_lines = kHardInlinedLines + 1;
  EXPECT_EQ(check_shader_budget(probe).verdict, BudgetVerdict::OverSoft);
  EXPECT_GT(size_of(spheres(6)).map_lines, s.map_lines);
  // Each noise call is the noise helper inlined: far more than its one line.
  ShaderSize noisy = size_of("scene = sphere(1) + 0.1 * noise(p) + 0.1 * noise(2 * p)\n");
  EXPECT_GT(noisy.inlined_lines, noisy.map_lines + 2 * 20);
  ShaderSize noisier = size_of("scene = sphere(1) + 0.1 * noise(p) + 0.1 * noise(2 * p) + 0.1 * noise(3 * p)\n");
  EXPECT_GT(noisier.inlined_lines - noisier.map_lines, noisy.inlined_lines - noisy.map_lines);
}

// The mains' map_calls against their text: "map(" outside comments, less the
// definition (the probe's two branches are #ifdef SDF_GRADIENT ... #else);
// the render's calls are of sdf_field, which calls map() (or map_march())
// once.
size_t map_call_sites(const std::string& src, const std::string& name = "map(") {
  size_t n = 0, at = 0;
  while (at < src.size()) {
    size_t eol = std::min(src.find('\n', at), src.size());
    std::string line = src.substr(at, eol - at);
    line = line.substr(0, line.find("//"));
    for (size_t k = line.find(name); k != std::string::npos; k = line.find(name, k + 1))
      n += (k == 0 || !(std::isalnum(static_cast<unsigned char>(line[k - 1])) || line[k - 1] == '_'));
    at = eol + 1;
  }
  return n - 1;
}

TEST(ShaderBudget, MapCallsMatchTheTemplates) {
  Compilation c = compile_ok(spheres(2));
  GlslShader render = render_shader(*c.scene);
  EXPECT_EQ(map_call_sites(render.source, "sdf_field("), render.map_calls);
  EXPECT_EQ(map_call_sites(render.source), 1u);  // in sdf_field alone
  size_t probe_both = map_call_sites(probe_shader(*c.scene).source);
  EXPECT_EQ(probe_both, probe_shader(*c.scene).map_calls + probe_shader(*c.scene, true).map_calls);
  // The budget's limits are stated for the render shader at its defaults.
  EXPECT_EQ(render.map_calls, kRenderMapCalls);
}

TEST(ShaderBudget, MessagesNameTheSizeTheEstimateAndTheBudget) {
  BudgetCheck c = check_shader_budget(of_lines(kHardInlinedLines + 1));
  std::string n = std::to_string(kHardInlinedLines + 1);
  EXPECT_TRUE(has(budget_error(c), n + " lines")) << budget_error(c);
  EXPECT_TRUE(has(budget_error(c), "the budget is " + std::to_string(kHardInlinedLines) + " lines")) << budget_error(c);
  EXPECT_TRUE(has(budget_error(c), "--shader-budget")) << budget_error(c);
  EXPECT_TRUE(has(budget_error(c), describe_seconds(c.estimate_s))) << budget_error(c);
  EXPECT_TRUE(has(budget_warning(c), n + " lines")) << budget_warning(c);
  EXPECT_TRUE(has(compile_progress(c), n + " lines")) << compile_progress(c);
  EXPECT_EQ(describe_seconds(12), "12 s");
  EXPECT_EQ(describe_seconds(150), "2.5 minutes");
  EXPECT_EQ(describe_seconds(2 * 3600), "2 hours");
}

// Over the hard budget, render and probe stop before any GL work (-v would
// name the context) and write nothing; a raised budget lets the scene through.
TEST(ShaderBudget, GpuRenderAndProbeRefuseAShaderOverTheBudgetBeforeAnyGlWork) {
  std::string scene = temp_scene("three.sdf", spheres(3));
  size_t lines = drawn_size_of(spheres(3)).inlined_lines, budget = lines - 1;
  std::filesystem::path png = temp_path("three.png");
  std::filesystem::remove(png);
  std::string out, err, flag = " --shader-budget " + std::to_string(budget);
  EXPECT_EQ(run_sdfc("render -v " + scene + " --size 8x8 -o " + png.string() + flag, &out, &err), 1);
  EXPECT_TRUE(has(err, std::to_string(lines) + " lines")) << err;
  EXPECT_TRUE(has(err, "the budget is " + std::to_string(budget) + " lines")) << err;
  EXPECT_FALSE(has(err, "Core Profile")) << err;
  EXPECT_FALSE(std::filesystem::exists(png));
  // The gradient probe compiles map() as often as a render does.
  EXPECT_EQ(run_sdfc("probe -v --gradient " + scene + " --at 0,0,0" + flag, &out, &err), 1);
  EXPECT_TRUE(has(err, "the budget is " + std::to_string(budget) + " lines")) << err;
  EXPECT_TRUE(out.empty());

  int rc = run_sdfc("render " + scene + " --size 8x8 -o " + png.string() + " --shader-budget " + std::to_string(lines), &out, &err);
  if (rc == 3) GTEST_SKIP() << "no GL context here: " << err;
  EXPECT_EQ(rc, 0) << err;
  EXPECT_TRUE(std::filesystem::exists(png));
  // no budget warning (at 8x8 the three small spheres may fall between pixels:
  // the render report may say the camera sees nothing)
  EXPECT_FALSE(has(err, "lines")) << err;
  EXPECT_EQ(run_sdfc("probe " + scene + " --at 0,0,0 --shader-budget 0", &out, &err), 0) << err;
  std::filesystem::remove(png);
}

// glsl compiles nothing with GL: over either limit it warns and writes the
// shader all the same.
TEST(ShaderBudget, GlslOnlyWarns) {
  std::string scene = temp_scene("three_glsl.sdf", spheres(3));
  size_t lines = size_of(spheres(3)).inlined_lines;
  std::filesystem::path frag = temp_path("three.frag");
  std::string out, err;
  EXPECT_EQ(run_sdfc("glsl " + scene + " -o " + frag.string() + " --shader-budget " + std::to_string(lines - 1), &out, &err), 0);
  EXPECT_TRUE(has(err, "warning")) << err;
  EXPECT_TRUE(has(err, "render and html refuse shaders over " + std::to_string(lines - 1) + " lines")) << err;
  EXPECT_TRUE(std::filesystem::exists(frag));
  EXPECT_EQ(run_sdfc("glsl " + scene + " -o " + frag.string(), &out, &err), 0);
  EXPECT_TRUE(err.empty()) << err;
  std::filesystem::remove(frag);
}

// Just over the soft limit: glsl warns with the estimate; just under, no word.
TEST(ShaderBudget, WarnsJustOverTheSoftLimit) {
  int n = static_cast<int>(kSoftInlinedLines / 12);  // about 11 lines a sphere
  while (size_of(spheres(n + 1)).inlined_lines <= kSoftInlinedLines) ++n;
  // glsl measures the drawn scene's shader, a few lines from the plain one
  while (drawn_size_of(spheres(n + 1)).inlined_lines <= kSoftInlinedLines) ++n;
  while (drawn_size_of(spheres(n)).inlined_lines > kSoftInlinedLines) --n;
  ASSERT_GT(drawn_size_of(spheres(n + 1)).inlined_lines, kSoftInlinedLines);
  std::filesystem::path frag = temp_path("soft.frag");
  std::string out, err;
  EXPECT_EQ(run_sdfc("glsl " + temp_scene("under.sdf", spheres(n)) + " -o " + frag.string(), &out, &err), 0);
  EXPECT_FALSE(has(err, "warning")) << err;
  EXPECT_EQ(run_sdfc("glsl " + temp_scene("over.sdf", spheres(n + 1)) + " -o " + frag.string(), &out, &err), 0);
  ShaderSize over = drawn_size_of(spheres(n + 1));
  EXPECT_TRUE(has(err, "warning: this shader has " + std::to_string(over.inlined_lines) + " lines")) << err;
  EXPECT_TRUE(has(err, describe_seconds(estimated_compile_seconds(over)))) << err;
  std::filesystem::remove(frag);
}

// A probe whose compile is expected to pass a second says so while it runs,
// and still answers as the interpreter does.
TEST(ShaderBudget, GpuProbeShowsProgressForASlowCompile) {
  int n = 50;
  while (estimated_compile_seconds(size_of(spheres(n), Main::Probe)) <= kProgressSeconds) n += 50;
  std::string scene = temp_scene("slow.sdf", spheres(n)), out, err, cpu;
  int rc = run_sdfc("probe " + scene + " --at 5,5,5", &out, &err);
  if (rc == 3) GTEST_SKIP() << "no GL context here: " << err;
  ASSERT_EQ(rc, 0) << err;
  EXPECT_TRUE(has(err, "sdfc: compiling the shader: " + std::to_string(size_of(spheres(n), Main::Probe).inlined_lines) + " lines"))
      << err;
  EXPECT_EQ(run_sdfc("eval " + scene + " --at 5,5,5", &cpu), 0);
  EXPECT_NEAR(std::stod(out), std::stod(cpu), 1e-4);
  ASSERT_EQ(run_sdfc("probe " + temp_scene("quick.sdf", spheres(3)) + " --at 5,5,5", &out, &err), 0);
  EXPECT_FALSE(has(err, "compiling the shader")) << err;
}

// Unions of 20,000 members, written small with nested loops (a loop runs at
// most 1024 times): boxes apart on a grid, which instancing takes as one
// group (instancing.h); boxes piled on one another beside 100 spheres apart,
// where the boxes' group falls back to straight-line code and gl330's map()
// takes the min of its 20,000 members and the spheres' instanced group (a
// min once nested 20,000 deep, which glslang's parser ran out of stack on);
// and spheres whose union is intersected with a ball, which instancing does
// not take (no min-spine).
std::string boxes_apart() {
  return "scene = union(for i in 0..20 { union(for j in 0..1000 { translate(box(vec3(0.1)), vec3(i, 0, j * 0.3)) }) })\n";
}
std::string boxes_piled() {
  return "scene = union(union(for i in 0..100 { translate(sphere(0.3), vec3(i, 0, 0)) }),\n"
         "  union(for i in 0..20 { union(for j in 0..1000 {\n"
         "    translate(box(vec3(0.1 + 0.001 * j)), vec3(i * 0.01, 0, j * 0.001)) }) }))\n";
}
std::string spheres_bounded() {
  return "scene = intersect(union(for i in 0..20 { union(for j in 0..1000 {\n"
         "  translate(sphere(0.05 + 0.0001 * j), vec3(sin(j * 1.3) * 2, cos(j * 0.7) * 2 + 0.01 * i, sin(j * 0.37) * 2)) }) }),\n"
         "  sphere(10))\n";
}

std::vector<std::string> target_names() {
  std::vector<std::string> names;
  std::string all = render::target_names();
  for (size_t at = 0; at <= all.size();) {
    size_t bar = std::min(all.find('|', at), all.size());
    names.push_back(all.substr(at, bar - at));
    at = bar + 1;
  }
  return names;
}

// Every target of each 20,000-member union passes glslang (glsl validates
// what it writes: exit 70 and "internal compiler error" when glslang rejects
// it); the piled boxes' gl330 map() does take the min of an instanced group
// and straight-line members, in statements.
TEST(ShaderBudgetSlow, UnionsOf20000MembersPassGlslangOnEveryTarget) {
  std::vector<std::string> targets = target_names();
  ASSERT_EQ(targets.size(), 5u);
  std::filesystem::path frag = temp_path("large.frag");
  for (const auto& [name, text] : {std::pair{"apart", boxes_apart()}, {"piled", boxes_piled()}, {"bounded", spheres_bounded()}}) {
    Compilation c = compile_ok(text);
    ASSERT_GE(c.scene->ir.size(), 20000u) << name;
    std::string scene = temp_scene(std::string(name) + ".sdf", text);
    for (const std::string& t : targets) {
      std::string out, err;
      EXPECT_EQ(run_sdfc("glsl --target " + t + " " + scene + " -o " + frag.string(), &out, &err), 0)
          << name << " " << t << ": " << err.substr(0, 2000);
      EXPECT_FALSE(has(err, "internal compiler error")) << name << " " << t;
      if (std::string(name) == "piled" && t == "gl330") {
        std::string src = read_file(frag);
        EXPECT_TRUE(has(src, "float g0 = sdf_group_0(p);")) << "the spheres are instanced";
        EXPECT_TRUE(has(src, "float m300 = min(")) << "the min of 20,000 members in statements";
      }
    }
  }
  std::filesystem::remove(frag);
}

// The min written in statements is the min of the same members: on llvmpipe
// the probe with 99 spheres instanced and 300 piled boxes straight-line
// (four statements of at most 64 operands, then the return's) equals the float interpreter
// wherever the distance is below the group's threshold, and is never above it.
TEST(ShaderBudgetGpu, MinInStatementsEqualsTheInterpreter) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(
      "scene = union(union(for i in 0..100 { translate(sphere(0.3), vec3(i * 0.5, 0, 0)) }),\n"
      "  union(for i in 0..3 { union(for j in 0..100 { translate(box(vec3(0.1 + 0.001 * j)), vec3(i * 0.01, 0, j * 0.001)) }) }))\n");
  InstancePlan plan = plan_instancing(*c.scene);
  ASSERT_EQ(plan.groups.size(), 1u);
  ASSERT_GE(plan.rest.size(), 300u);
  GlslShader frag = emit_fragment(*c.scene, gl::probe_main(false), {.instancing = &plan});
  ASSERT_TRUE(has(frag.source, "float m3 = min(")) << "the min in statements";
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 51), h(-1, 1);
  std::vector<float> xyz, x, y, z;
  for (int i = 0; i < 100000; ++i) x.push_back(u(rng)), y.push_back(h(rng)), z.push_back(h(rng));
  for (size_t i = 0; i < x.size(); ++i) xyz.insert(xyz.end(), {x[i], y[i], z[i]});
  std::string log;
  auto gpu = gl::probe(*render_context(), emit_vertex(), {frag.source, frag.interface, default_uniforms(*c.scene, frag)}, xyz, 1, log);
  ASSERT_TRUE(gpu) << log;
  std::vector<float> cpu(x.size());
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<float>(tape).eval(x.data(), y.data(), z.data(), x.size(), cpu.data());
  size_t below = 0, differ = 0, above = 0;
  for (size_t i = 0; i < cpu.size(); ++i) {
    double tol = std::max(2e-6, 4e-6 * std::fabs(cpu[i]));
    above += (*gpu)[i] > cpu[i] + tol;
    if (cpu[i] >= plan.groups[0].grid.threshold) continue;
    ++below;
    differ += std::fabs((*gpu)[i] - cpu[i]) > tol;
  }
  EXPECT_GT(below, 10000u);
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(above, 0u);
}

// render --shader-budget 0 of the piled boxes gets past the checks before GL
// (the budget, glslang) to the output, which it cannot write, so that no
// test waits minutes for llvmpipe: exit 1 for the output, never 70.
TEST(ShaderBudgetSlow, RenderWithoutABudgetPassesGlslangForA20000MemberUnion) {
  std::string scene = temp_scene("piled_render.sdf", boxes_piled()), out, err;
  std::string png = (temp_path("no_such_folder") / "x.png").string();
  EXPECT_EQ(run_sdfc("render --shader-budget 0 --size 8x8 " + scene + " -o " + png, &out, &err), 1) << err.substr(0, 2000);
  EXPECT_TRUE(has(err, "cannot write '" + png + "'")) << err.substr(0, 2000);
  EXPECT_FALSE(has(err, "internal compiler error")) << err.substr(0, 2000);
}

// The lines of map() a command's budget error names.
size_t lines_in_error(const std::string& err) {
  std::string key = "too large to compile in reasonable time: ";
  size_t at = err.find(key);
  return at == std::string::npos ? 0 : std::stoul(err.substr(at + key.size()));
}

// html writes a page a browser compiles with its own shader compiler:
// refused over the budget as render is, with no page written; exactly at it,
// and with no budget (0), written.
TEST(ShaderBudgetSlow, HtmlRefusesAShaderOverTheBudget) {
  std::string scene = temp_scene("three_html.sdf", spheres(3)), out, err;
  std::filesystem::path page = temp_path("three.html");
  std::filesystem::remove(page);
  EXPECT_EQ(run_sdfc("html " + scene + " -o " + page.string() + " --shader-budget 1", &out, &err), 1);
  size_t lines = lines_in_error(err);
  ASSERT_GT(lines, 1u) << err;
  EXPECT_TRUE(has(err, "the budget is 1 lines")) << err;
  EXPECT_FALSE(std::filesystem::exists(page));
  EXPECT_EQ(run_sdfc("html " + scene + " -o " + page.string() + " --shader-budget " + std::to_string(lines - 1), &out, &err), 1);
  EXPECT_FALSE(std::filesystem::exists(page));
  EXPECT_EQ(run_sdfc("html " + scene + " -o " + page.string() + " --shader-budget " + std::to_string(lines), &out, &err), 0) << err;
  EXPECT_TRUE(std::filesystem::exists(page));
  std::filesystem::remove(page);
  // The 20,000 piled boxes: over the default budget, and written without one.
  std::string large = temp_scene("piled_html.sdf", boxes_piled());
  EXPECT_EQ(run_sdfc("html " + large + " -o " + page.string(), &out, &err), 1);
  EXPECT_GT(lines_in_error(err), kHardInlinedLines) << err;
  EXPECT_TRUE(has(err, "the budget is " + std::to_string(kHardInlinedLines) + " lines")) << err;
  EXPECT_FALSE(std::filesystem::exists(page));
  EXPECT_EQ(run_sdfc("html " + large + " -o " + page.string() + " --shader-budget 0", &out, &err), 0) << err;
  EXPECT_TRUE(std::filesystem::exists(page));
  std::filesystem::remove(page);
}

}  // namespace
}  // namespace sdf::test
