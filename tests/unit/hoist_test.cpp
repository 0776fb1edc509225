// Uniform hoisting (compiler/hoist.h): what is hoisted and what is not; the
// float interpreter and the shader (on a real GL context) read the same
// double-computed values, so a large t keeps its digits on both; the tape and
// the shader no longer compute what is hoisted; the real binary renders
// distinct frames at t = 1e6.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "error_bound.h"
#include "hoist.h"
#include "tape.h"
#include "render_test_util.h"
#include "test_util.h"

namespace sdf::test {
namespace {

const char* kMoving = "scene = translate(sphere(1), vec3(0, sin(t), 0))\n";

// The float interpreter's distance at one point and time.
float cpu_distance(const Scene& s, float x, float y, float z, double t) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ev(tape);
  ev.set_params(s.param_defaults());
  ev.set_time(t);
  return ev.eval_one(x, y, z);
}

// The probe shader's distance at one point and time.
float gpu_distance(const Scene& s, float x, float y, float z, double t) {
  std::vector<float> d = gpu_probe(s, {x, y, z}, t);
  return d.empty() ? NAN : d[0];
}

// The body of the shader's map().
std::string map_body(const GlslShader& sh) {
  size_t begin = sh.source.find("float map(vec3 p) {");
  size_t end = sh.source.find("\n}", begin);
  EXPECT_NE(begin, std::string::npos);
  return sh.source.substr(begin, end - begin);
}

std::vector<const UniformDecl*> hoisted_uniforms(const GlslShader& sh) {
  std::vector<const UniformDecl*> out;
  for (const UniformDecl& u : sh.interface.uniforms)
    if (u.source == UniformSource::Hoisted) out.push_back(&u);
  return out;
}

TEST(Hoist, TimeOnlySubexpressionIsOneUniformAndNotInMap) {
  Compilation c = compile_ok(kMoving);
  const Scene& s = *c.scene;
  std::vector<NodeId> h = hoisted_nodes(s.ir, {s.distance()});
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(s.ir.node(h[0]).op, Op::Sin);
  GlslShader sh = probe_shader(s);
  auto hu = hoisted_uniforms(sh);
  ASSERT_EQ(hu.size(), 1u);
  EXPECT_EQ(hu[0]->name, hoisted_uniform_name(0));  // named by its place among the hoisted nodes
  EXPECT_EQ(hu[0]->index, h[0]);                   // which the host computes
  EXPECT_NE(hu[0]->comment.find("sin"), std::string::npos) << hu[0]->comment;
  std::string body = map_body(sh);
  EXPECT_NE(body.find(hu[0]->name), std::string::npos) << body;
  EXPECT_EQ(body.find("sin("), std::string::npos) << body;
  EXPECT_EQ(body.find("iTime"), std::string::npos) << body;
  // Declared once.
  std::string decl = "uniform float " + hu[0]->name + ";";
  size_t at = sh.source.find(decl);
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(sh.source.find(decl, at + 1), std::string::npos);
}

TEST(Hoist, ParamOnlyExpressionIsHoisted) {
  Compilation c = compile_ok(
      "param r = 1 in [0.1, 2]\n"
      "scene = smooth_union(sphere(1), translate(box(vec3(1)), vec3(1.5, 0, 0)), k: r * 0.5)\n");
  const Scene& s = *c.scene;
  bool mul = false;
  for (NodeId h : hoisted_nodes(s.ir, {s.distance()})) {
    EXPECT_FALSE(s.ir.varies(h));
    const Node& n = s.ir.node(h);
    mul |= n.op == Op::Mul && (s.ir.node(n.a).op == Op::Param || s.ir.node(n.b).op == Op::Param);
  }
  EXPECT_TRUE(mul) << "r * 0.5 is not hoisted";
  std::string body = map_body(probe_shader(s));
  EXPECT_EQ(body.find("u_r"), std::string::npos) << body;
}

// Nothing that reads p, no constant and no leaf is hoisted; every hoisted
// node is used by a node that reads p (or is the result).
TEST(Hoist, NothingThatReadsThePointIsHoisted) {
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    Compilation c = compile_ok(read_file(path), path.filename().string());
    if (!c.scene) continue;
    const Ir& ir = c.scene->ir;
    std::vector<NodeId> roots = c.scene->root_nodes();
    std::vector<NodeId> h = hoisted_nodes(ir, roots);
    std::vector<char> is_h(ir.size(), 0), used(ir.size(), 0);
    for (NodeId id : h) is_h[id] = 1;
    for (NodeId r : roots) used[r] = 1;
    std::vector<char> live = ir.reached(roots);
    for (NodeId i = 0; i < ir.size(); ++i) {
      const Node& n = ir.node(i);
      if (!live[i] || !ir.varies(i)) continue;
      for (NodeId o : {n.a, n.b, n.c}) used[o] |= op_info(n.op).arity > 0;
    }
    for (NodeId id : h) {
      EXPECT_FALSE(ir.varies(id)) << path;
      EXPECT_FALSE(op_info(ir.node(id).op).leaf) << path;
      EXPECT_TRUE(used[id]) << path << " node " << id;
    }
  }
}

TEST(Hoist, TapeReadsHoistedNodesFromItsFrameProgram) {
  Compilation c = compile_ok(kMoving);
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  ASSERT_TRUE(tape.frame);
  ASSERT_EQ(tape.hoisted.size(), 1u);
  for (const Instr& in : tape.code) EXPECT_NE(in.op, Op::Sin);
  EXPECT_EQ(tape.reg_t, 0u);  // only the frame program reads t
  std::string dump = dump_tape(tape, {});
  EXPECT_NE(dump.find("; frame: once per frame, in double\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find(" = sin f"), std::string::npos) << dump;
  EXPECT_NE(dump.find(" = frame f"), std::string::npos) << dump;
}

// The float interpreter's hoisted value is the double one rounded once; the
// double interpreter is unchanged by hoisting (same ops on the same doubles).
TEST(Hoist, LargeTimeKeepsItsDigitsOnTheInterpreter) {
  Compilation c = compile_ok("scene = min(sphere(1), sin(t))\n");
  const Scene& s = *c.scene;
  for (double t : {1e6, 1e9, 123456789.125}) {
    EXPECT_EQ(cpu_distance(s, 100, 0, 0, t), static_cast<float>(std::sin(t))) << t;
    EXPECT_EQ(eval_at(s, 100, 0, 0, true, t), std::sin(t)) << t;
  }
  Compilation m = compile_ok(kMoving);
  float a = cpu_distance(*m.scene, 0, 0, 0, 1e6), b = cpu_distance(*m.scene, 0, 0, 0, 1e6 + 1.0 / 30);
  EXPECT_NE(a, b);
  EXPECT_NEAR(a, std::fabs(std::sin(1e6)) - 1, 1e-6);
  EXPECT_NEAR(b, std::fabs(std::sin(1e6 + 1.0 / 30)) - 1, 1e-6);
}

// The error bound treats a hoisted node as an input: at t = 1e6 the float
// interpreter is within a bound of a few ULPs of the double one, and inside it.
TEST(Hoist, ErrorBoundHoldsAtLargeTime) {
  Compilation c = compile_ok(kMoving);
  const Scene& s = *c.scene;
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  for (double t : {1e6, 1e6 + 1.0 / 30, 1e9}) {
    ef.set_time(t);
    ed.set_time(t);
    for (double y : {-1.5, -0.25, 0.0, 0.75, 2.0}) {
      double d = ed.eval_one(0.5, y, 0.25);
      float f = ef.eval_one(0.5f, static_cast<float>(y), 0.25f);
      ErrorBound b = float_error_bound(s.ir, s.distance(), {}, 0.5, y, 0.25, t);
      EXPECT_EQ(b.value, d) << t;
      EXPECT_LE(std::fabs(static_cast<double>(f) - d), b.error) << t << " " << y;
      EXPECT_LT(b.error, 1e-6) << t << " " << y;
    }
  }
}

// The same frame program computes the time only once per change.
TEST(Hoist, FrameProgramFollowsTimeAndParams) {
  Compilation c = compile_ok("param r = 1 in [0, 4]\nscene = translate(sphere(r * 2), vec3(sin(t), 0, 0))\n");
  const Scene& s = *c.scene;
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<float> ev(tape);
  ev.set_param(0, 1);
  ev.set_time(0);
  EXPECT_FLOAT_EQ(ev.eval_one(0, 0, 0), -2);
  ev.set_param(0, 2);
  EXPECT_FLOAT_EQ(ev.eval_one(0, 0, 0), -4);
  ev.set_time(M_PI / 2);
  EXPECT_FLOAT_EQ(ev.eval_one(0, 0, 0), -3);
}

TEST(Hoist, GpuLargeTimeAgreesWithTheInterpreter) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok("scene = min(sphere(1), sin(t))\n");
  for (double t : {1e6, 1e9}) {
    float want = static_cast<float>(std::sin(t));
    EXPECT_EQ(gpu_distance(*c.scene, 100, 0, 0, t), want) << t;
    EXPECT_EQ(cpu_distance(*c.scene, 100, 0, 0, t), want) << t;
  }
  Compilation m = compile_ok(kMoving);
  double t0 = 1e6, t1 = 1e6 + 1.0 / 30;
  float g0 = gpu_distance(*m.scene, 0, 0.5f, 0, t0), g1 = gpu_distance(*m.scene, 0, 0.5f, 0, t1);
  EXPECT_NE(g0, g1);
  EXPECT_EQ(g0, cpu_distance(*m.scene, 0, 0.5f, 0, t0));
  EXPECT_EQ(g1, cpu_distance(*m.scene, 0, 0.5f, 0, t1));
}

TEST(Hoist, GpuRenderAtLargeTimeGivesDistinctFrames) {
  REQUIRE_RENDER_GL();
  std::filesystem::path d = std::filesystem::temp_directory_path() / ("sdfc_hoist_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  write_file(d / "s.sdf", "scene = translate(sphere(0.5), vec3(2 * sin(t * 10), 0, 0))\n");
  std::string err;
  ASSERT_EQ(run_sdfc("render " + (d / "s.sdf").string() + " --size 32x32 --time 1e6 --frames 3 --fps 30 -o " +
                         (d / "f_%d.png").string(),
                     nullptr, &err),
            0)
      << err;
  std::string f0 = read_file(d / "f_0.png"), f1 = read_file(d / "f_1.png"), f2 = read_file(d / "f_2.png");
  EXPECT_FALSE(f0.empty());
  EXPECT_NE(f0, f1);
  EXPECT_NE(f1, f2);
  EXPECT_NE(f0, f2);
  std::filesystem::remove_all(d);
}

}  // namespace
}  // namespace sdf::test
