// Instancing (compiler/instancing.h) and its shader (glsl.h
// GlslOptions::instancing): which unions are grouped, that the shader's size
// stops growing with the members, and on llvmpipe that the instanced map()
// equals the interpreter's plain distance wherever that is below the
// group's threshold, is never above it, and renders the same hit mask.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "glsl_validate.h"
#include "instancing.h"
#include "render_test_util.h"
#include "tape.h"

namespace sdf::test {
namespace {

// A union of n random spheres and n random boxes (none when 0) in a cube of
// half-size `half`, over a floor when asked.
std::string random_scene(size_t spheres, size_t boxes, double half, bool floor, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-half, half), size(0.1, 0.4);
  std::string s = "scene = union(";
  auto v = [&] { return "vec3(" + std::to_string(pos(rng)) + ", " + std::to_string(0.5 + 0.1 * pos(rng)) + ", " + std::to_string(pos(rng)) + ")"; };
  std::string sep;
  for (size_t i = 0; i < spheres; ++i, sep = ", ") s += sep + "translate(sphere(" + std::to_string(size(rng)) + "), " + v() + ")";
  for (size_t i = 0; i < boxes; ++i, sep = ", ")
    s += sep + "translate(box(vec3(" + std::to_string(size(rng)) + ", " + std::to_string(size(rng)) + ", 0.2)), " + v() + ")";
  if (floor) s += sep + "plane(vec3(0, 1, 0), 0)";
  return s + ")\n";
}

std::string for_loop_scene(int n) {
  return "scene = union(plane(vec3(0, 1, 0), 0), union(for i in 0.." + std::to_string(n) +
         " { translate(sphere(0.3), vec3(mod(i, 20) - 9.5, 0.4, floor(i / 20) - 9.5)) }))\n";
}

size_t largest(const SpineSplit& s) {
  size_t n = 0;
  for (const InstanceGroup& g : s.groups) n = std::max(n, g.members.size());
  return n;
}

TEST(Instancing, FindsTheGroupOfAForLoop) {
  Compilation c = compile_ok(for_loop_scene(400));
  SpineSplit s = find_groups(*c.scene);
  ASSERT_FALSE(s.groups.empty());
  // A few members whose offset is 0 have another shape (p.x - 0 is p.x).
  EXPECT_GE(largest(s), 360u);
  const InstanceGroup& g = s.groups[0];
  EXPECT_LE(g.nodes.size(), 16u);
  size_t varying = 0;
  for (char u : g.uniform_slot) varying += !u;
  EXPECT_GE(varying, 2u);  // x and z differ; the radius and y are the same everywhere
  EXPECT_LT(varying, g.slots);
}

TEST(Instancing, FindsSpheresAndBoxesApartAndNotDissimilarShapes) {
  const size_t spheres = kMinGroupMembers + 24, boxes = kMinGroupMembers + 14;
  Compilation c = compile_ok(random_scene(spheres, boxes, 10, true));
  SpineSplit s = find_groups(*c.scene);
  ASSERT_EQ(s.groups.size(), 2u);
  EXPECT_EQ(s.groups[0].members.size() + s.groups[1].members.size(), spheres + boxes);
  EXPECT_EQ(largest(s), spheres);
  EXPECT_EQ(s.rest.size(), 1u);  // the floor
  // kMinGroupMembers of a shape form a group, one fewer do not.
  Compilation under = compile_ok(random_scene(kMinGroupMembers - 1, kMinGroupMembers - 1, 10, true));
  EXPECT_TRUE(find_groups(*under.scene).groups.empty());
  Compilation at = compile_ok(random_scene(kMinGroupMembers, kMinGroupMembers - 1, 10, false));
  ASSERT_EQ(find_groups(*at.scene).groups.size(), 1u);
  EXPECT_EQ(find_groups(*at.scene).groups[0].members.size(), kMinGroupMembers);
}

TEST(Instancing, LeavesEveryExampleAsItWas) {
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    if (path.filename() == "instances.sdf") continue;
    Compilation c = compile_ok(read_file(path), path.filename().string());
    InstancePlan plan = plan_instancing(*c.scene);
    EXPECT_FALSE(plan.active()) << path;
    ShaderMain m = render::march_main({}, *c.scene);
    EXPECT_EQ(emit_fragment(*c.scene, m, {.instancing = &plan}).source, emit_fragment(*c.scene, m).source) << path;
  }
}

TEST(Instancing, ShaderSizeDoesNotGrowWithTheMembers) {
  std::vector<size_t> bytes;
  for (size_t n : {1000u, 10000u}) {
    Compilation c = compile_ok(random_scene(n, 0, 0.2 * std::sqrt(double(n)), true));
    InstancePlan plan = plan_instancing(*c.scene);
    ASSERT_EQ(plan.groups.size(), 1u) << plan.notes.size();
    EXPECT_LE(plan.groups[0].grid.max_list, kMaxList);
    GlslShader g = emit_fragment(*c.scene, render::march_main({}, *c.scene), {.instancing = &plan});
    GlslCheck check = validate_glsl(g.source, ShaderStage::Fragment);
    EXPECT_TRUE(check.ok) << check.log;
    ASSERT_EQ(g.interface.tables.size(), 1u);
    EXPECT_NE(g.interface.find(UniformSource::Table, 0), nullptr);
    bytes.push_back(g.source.size());
  }
  EXPECT_LT(std::abs(double(bytes[1]) - double(bytes[0])), 2048.0);
}

TEST(Instancing, LoopBudgetFallsBackToStraightLineCode) {
  Compilation c = compile_ok(for_loop_scene(100));
  // Just over and just under the shortest list a group may loop over.
  InstancePlan at = plan_instancing(*c.scene, {.list_budget = kMinList});
  EXPECT_TRUE(at.active());
  EXPECT_LE(at.groups[0].grid.max_list, kMinList);
  InstancePlan under = plan_instancing(*c.scene, {.list_budget = kMinList - 1});
  EXPECT_FALSE(under.active());
  ASSERT_EQ(under.notes.size(), 1u);
  EXPECT_NE(under.notes[0].find("straight-line"), std::string::npos) << under.notes[0];
  GlslShader g = emit_fragment(*c.scene, render::march_main({}, *c.scene), {.instancing = &under});
  EXPECT_EQ(g.source.find("sdf_group"), std::string::npos);
  // A render whose march alone nearly fills llvmpipe's loop limit leaves no budget.
  render::RenderSettings s;
  s.march.max_steps = 60000;
  EXPECT_LT(render::instance_list_budget(s, &*c.scene), kMinList);
  s.march.max_steps = 192;
  EXPECT_GE(render::instance_list_budget(s, &*c.scene), kMaxList);
}

TEST(Instancing, VerboseRenderAndDumpReportTheGroups) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("sdfc_instancing_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_file(dir / "loop.sdf", for_loop_scene(200));
  std::string out, err;
  EXPECT_EQ(run_sdfc("dump --stage bounds " + (dir / "loop.sdf").string(), &out, &err), 0) << err;
  EXPECT_NE(out.find("group 0 template"), std::string::npos) << out;
  EXPECT_NE(out.find("grid "), std::string::npos) << out;
  EXPECT_NE(out.find("member 0 "), std::string::npos) << out;
  EXPECT_EQ(run_sdfc("glsl " + (dir / "loop.sdf").string(), &out, &err), 0) << err;
  EXPECT_NE(out.find("float sdf_group_0(vec3 p)"), std::string::npos);
  fs::remove_all(dir);
}

TEST(InstancingGpu, VerboseRenderSaysPerGroup) {
  REQUIRE_RENDER_GL();
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("sdfc_instancing_gpu_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_file(dir / "loop.sdf", for_loop_scene(200));
  std::string out, err;
  EXPECT_EQ(run_sdfc("render --verbose --size 64x36 -o " + (dir / "a.png").string() + " " + (dir / "loop.sdf").string(),
                     &out, &err), 0) << err;
  EXPECT_NE(err.find("sdfc: group 0: "), std::string::npos) << err;
  EXPECT_NE(err.find("a map() call evaluates ~"), std::string::npos) << err;
  fs::remove_all(dir);
}

// The probe with the instanced map() at the points.
std::vector<float> instanced_probe(const Scene& s, const InstancePlan& plan, const std::vector<float>& xyz) {
  GlslShader frag = emit_fragment(s, gl::probe_main(false), {.instancing = &plan});
  std::vector<UniformValue> values = default_uniforms(s, frag);
  std::string log;
  auto d = gl::probe(*render_context(), emit_vertex(), {frag.source, frag.interface, values}, xyz, 1, log);
  EXPECT_TRUE(d) << log;
  return d ? *d : std::vector<float>();
}

TEST(InstancingGpu, EqualsThePlainDistanceBelowTheThreshold) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(random_scene(300, 200, 6, true));
  InstancePlan plan = plan_instancing(*c.scene);
  ASSERT_EQ(plan.groups.size(), 2u);
  double m = std::min(plan.groups[0].grid.threshold, plan.groups[1].grid.threshold);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-7, 7), h(-0.5f, 1.5f);
  std::vector<float> xyz;
  for (int i = 0; i < 200000; ++i) xyz.insert(xyz.end(), {u(rng), h(rng), u(rng)});
  std::vector<float> gpu = instanced_probe(*c.scene, plan, xyz);
  ASSERT_EQ(gpu.size(), xyz.size() / 3);
  std::vector<float> x, y, z, cpu(gpu.size());
  for (size_t i = 0; i < gpu.size(); ++i) x.push_back(xyz[3 * i]), y.push_back(xyz[3 * i + 1]), z.push_back(xyz[3 * i + 2]);
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<float> ev(tape);
  ev.eval(x.data(), y.data(), z.data(), x.size(), cpu.data());
  size_t below = 0, differ = 0, above = 0;
  for (size_t i = 0; i < gpu.size(); ++i) {
    double plain = cpu[i];
    double tol = std::max(2e-6, 4e-6 * std::fabs(plain));
    if (gpu[i] > plain + tol) ++above;
    if (plain < m) {
      ++below;
      differ += std::fabs(gpu[i] - plain) > tol;
    }
  }
  EXPECT_GT(below, 20000u);
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(above, 0u);
}

// A union of spheres 4 apart in rows of 50 whose height is a param's
// (k * 0.5: computed per point in a self-contained shader, hoisted else).
std::string spaced_spheres(int n) {
  return "param k = 0.5 in [0, 1]\nscene = union(for i in 0.." + std::to_string(n) +
         " {\n  translate(sphere(0.3 + 0.1 * mod(i, 3)), vec3(mod(i, 50) * 4 + 1, k * 0.5, floor(i / 50) * 4 + 1)) })\n";
}

// A self-contained shader (the shader targets') embeds a group's table in
// arrays of at most 4,096 texels, the largest WebGL accepts, read through
// one function; the ES 3.00 source validates.
TEST(Instancing, EmbeddedTablesSplitIntoArrays) {
  Compilation c = compile_ok(spaced_spheres(1000));
  InstancePlan plan = plan_instancing(*c.scene);
  ASSERT_EQ(plan.groups.size(), 1u);
  ASSERT_GT(table_layout(plan.groups[0]).texels, 4096u);
  GlslShader es = emit_fragment(*c.scene, gl::probe_main(false),
                                {.instancing = &plan, .self_contained = true, .version = "#version 300 es",
                                 .preamble = {"precision highp float;", "precision highp int;"}});
  EXPECT_NE(es.source.find("\nvec4 sdf_table_0_0[4096] = vec4[4096]("), std::string::npos);
  EXPECT_NE(es.source.find("\nvec4 sdf_table_0_1["), std::string::npos);
  EXPECT_NE(es.source.find("  if (at < 4096) return sdf_table_0_0[at];\n  return sdf_table_0_1[at - 4096];\n"), std::string::npos);
  EXPECT_EQ(es.source.find("sampler2D sdf_data"), std::string::npos);
  GlslCheck check = validate_glsl(es.source, ShaderStage::Fragment, GlslProfile::Es300);
  EXPECT_TRUE(check.ok) << check.log;
}

// On llvmpipe a self-contained shader's map() equals the one that reads
// the table from a texture, bit for bit, with a template that reads a param.
TEST(InstancingGpu, EmbeddedTablesEqualTheTextures) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(spaced_spheres(200));
  InstancePlan plan = plan_instancing(*c.scene);
  ASSERT_EQ(plan.groups.size(), 1u);
  GlslShader embedded = emit_fragment(*c.scene, gl::probe_main(false), {.instancing = &plan, .self_contained = true});
  EXPECT_EQ(embedded.source.find("sampler2D sdf_data"), std::string::npos);
  EXPECT_NE(embedded.source.find(" = (u_k * 0.5);"), std::string::npos) << "the shared node computed in the member";
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> x(-1, 200), y(-1, 1.5), z(-1, 16);
  std::vector<float> xyz;
  for (int i = 0; i < 100000; ++i) xyz.insert(xyz.end(), {x(rng), y(rng), z(rng)});
  std::string log;
  auto got = gl::probe(*render_context(), emit_vertex(), {embedded.source, embedded.interface, default_uniforms(*c.scene, embedded)},
                       xyz, 1, log);
  ASSERT_TRUE(got) << log;
  std::vector<float> want = instanced_probe(*c.scene, plan, xyz);
  ASSERT_EQ(got->size(), want.size());
  size_t differ = 0, near = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    differ += std::memcmp(&(*got)[i], &want[i], sizeof(float)) != 0;
    near += want[i] < plan.groups[0].grid.threshold;
  }
  EXPECT_GT(near, 5000u);
  EXPECT_EQ(differ, 0u);
}

TEST(InstancingGpu, RendersTheSameHitMaskAsStraightLineCode) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(random_scene(1000, 0, 6, true));
  render::RenderSettings world;
  world.camera.eye = {0, 4, 9};
  world.camera.target = {0, 0, 0};
  world.view = render::View::Stats;
  auto [s, settings] = as_drawn(*c.scene, world, true, 90);
  InstancePlan plan = plan_instancing(s, {.list_budget = render::instance_list_budget(settings, &s)});
  ASSERT_TRUE(plan.active());
  std::vector<Image> images;
  for (const InstancePlan* p : std::vector<const InstancePlan*>{nullptr, &plan}) {
    GlslShader frag = emit_fragment(s, render::march_main(settings, s), {.instancing = p});
    std::vector<UniformValue> values = host_uniforms(frag.interface, s, frame_of(s, settings));
    std::string log;
    auto img = gl::render(*render_context(), emit_vertex(), {frag.source, frag.interface, values}, {.width = 160, .height = 90}, log);
    ASSERT_TRUE(img) << log;
    images.push_back(*img);
  }
  size_t n = images[0].rgba.size() / 4, agree = 0, hits = 0;
  for (size_t i = 0; i < n; ++i) {
    bool a = images[0].rgba[i * 4 + 2] & render::kPixelHit, b = images[1].rgba[i * 4 + 2] & render::kPixelHit;
    agree += a == b;
    hits += a;
  }
  EXPECT_GT(hits, n / 4);
  EXPECT_GE(double(agree) / double(n), 0.999);
}

}  // namespace
}  // namespace sdf::test
