// Several named roots (scene.h): a scene with a colour field and a per-frame
// camera value beside its distance. The tape computes every root in one pass,
// the emitter writes one function per field root over only the nodes it
// reaches, a per-frame root becomes a uniform the host computes, and the
// shader's interface names all of it.
#include <gtest/gtest.h>

#include "gl_draw.h"
#include "glsl_validate.h"
#include "host_uniforms.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// distance = length(p) - 1; color = (x*0.5+0.5, 0.25, sin(z)); camera.eye = (3 + t, 2, 4)
Scene three_roots() {
  Scene s{.ir = Ir{}, .roots = {}, .params = {}, .node_span = {}};
  Ir& ir = s.ir;
  NodeId x = ir.input(Op::X), y = ir.input(Op::Y), z = ir.input(Op::Z), t = ir.input(Op::Time);
  NodeId len = ir.make(Op::Sqrt, ir.make(Op::Add, ir.make(Op::Mul, x, x),
                                         ir.make(Op::Add, ir.make(Op::Mul, y, y), ir.make(Op::Mul, z, z))));
  NodeId d = ir.make(Op::Sub, len, ir.constant(1));
  NodeId r = ir.make(Op::Add, ir.make(Op::Mul, x, ir.constant(0.5)), ir.constant(0.5));
  NodeId b = ir.make(Op::Sin, z);
  NodeId ex = ir.make(Op::Add, t, ir.constant(3));
  s.roots = {{.name = "distance", .type = Type::Float, .nodes = {d, 0, 0}},
             {.name = "color", .type = Type::Vec3, .nodes = {r, ir.constant(0.25), b}},
             {.name = "camera.eye", .type = Type::Vec3, .nodes = {ex, ir.constant(2), ir.constant(4)}}};
  std::vector<NodeId> ids = s.root_nodes();
  s.ir = ir.compact(ids);
  size_t k = 0;
  for (Root& root : s.roots)
    for (int c = 0; c < root.size(); ++c) root.nodes[static_cast<size_t>(c)] = ids[k++];
  s.node_span.assign(s.ir.size(), Span{0, 0});
  return s;
}

std::string body_of(const std::string& src, const std::string& head) {
  size_t a = src.find(head);
  if (a == std::string::npos) return {};
  return src.substr(a, src.find("\n}\n", a) - a);
}

TEST(Roots, FieldOrPerFrame) {
  Scene s = three_roots();
  EXPECT_TRUE(s.is_field(s.roots[0]));
  EXPECT_TRUE(s.is_field(s.roots[1]));
  EXPECT_FALSE(s.is_field(s.roots[2]));
  EXPECT_EQ(s.find_root("color"), &s.roots[1]);
  EXPECT_EQ(s.find_root("material"), nullptr);
}

TEST(Roots, OneTapeComputesEveryRootAsItsOwnTapeDoes) {
  Scene s = three_roots();
  Tape all = make_tape(s.ir, s.root_nodes());
  ASSERT_EQ(all.results.size(), 7u);
  Evaluator<double> ev(all);
  ev.set_time(0.5);
  std::vector<double> out(7);
  std::vector<double*> outs;
  for (double& o : out) outs.push_back(&o);
  double x = 0.3, y = -0.2, z = 0.9;
  ev.eval_all(&x, &y, &z, 1, outs.data());
  EXPECT_DOUBLE_EQ(out[0], std::sqrt(x * x + y * y + z * z) - 1);
  EXPECT_DOUBLE_EQ(out[1], x * 0.5 + 0.5);
  EXPECT_DOUBLE_EQ(out[2], 0.25);
  EXPECT_DOUBLE_EQ(out[3], std::sin(z));
  EXPECT_DOUBLE_EQ(out[4], 3.5);
  // the distance alone, from its own tape, is the same number
  Tape one = make_tape(s.ir, s.distance());
  Evaluator<double> ev1(one);
  EXPECT_EQ(ev1.eval_one(x, y, z), out[0]);
  EXPECT_LT(one.code.size(), all.code.size());
}

// The probe's main with the extra roots it is said to read.
GlslShader reading(const Scene& s, std::vector<std::string> roots) {
  ShaderMain m = gl::probe_main(false);
  m.roots = std::move(roots);
  return emit_fragment(s, m);
}

TEST(Roots, OneFunctionPerFieldRootAndAUniformPerFrameRoot) {
  Scene s = three_roots();
  GlslShader sh = reading(s, {"color", "camera.eye"});
  GlslCheck check = validate_glsl(sh.source, ShaderStage::Fragment);
  EXPECT_TRUE(check.ok) << check.log << sh.source;
  std::string map = body_of(sh.source, "float map(vec3 p) {");
  std::string color = body_of(sh.source, "vec3 map_color(vec3 p) {");
  ASSERT_FALSE(map.empty());
  ASSERT_FALSE(color.empty());
  EXPECT_EQ(map.find("sin("), std::string::npos) << "map() holds only the nodes the distance reaches";
  EXPECT_NE(color.find("sin("), std::string::npos);
  EXPECT_NE(color.find("return vec3("), std::string::npos);
  EXPECT_EQ(sh.source.find("map_camera_eye"), std::string::npos);
  EXPECT_NE(sh.source.find("uniform vec3 r_camera_eye;"), std::string::npos);
  // the interface says all of it
  EXPECT_EQ(sh.interface.root_functions, (std::vector<std::string>{"map", "map_color", ""}));
  const UniformDecl* eye = sh.interface.find(UniformSource::Root, 2);
  ASSERT_TRUE(eye);
  EXPECT_EQ(eye->name, "r_camera_eye");
  EXPECT_EQ(eye->type, "vec3");
  EXPECT_TRUE(sh.interface.find(UniformSource::Time));
  EXPECT_TRUE(sh.interface.find(UniformSource::Resolution));
  EXPECT_TRUE(sh.interface.find("uPoints"));  // the main's own, declared through the interface
}

// Only what the main reads is emitted: the probe reads the distance alone,
// the renderer the material roots but not the camera's (the host reads those).
TEST(Roots, OnlyTheRootsTheMainReadsAreEmitted) {
  Scene s = three_roots();
  GlslShader probe = probe_shader(s);
  EXPECT_EQ(probe.source.find("map_color"), std::string::npos);
  EXPECT_EQ(probe.source.find("r_camera_eye"), std::string::npos);
  EXPECT_EQ(probe.interface.root_functions, (std::vector<std::string>{"map", "", ""}));
  EXPECT_TRUE(validate_glsl(probe.source, ShaderStage::Fragment).ok);
  GlslShader render = render_shader(s);
  EXPECT_EQ(render.source.find("r_camera_eye"), std::string::npos);
}

TEST(Roots, TheHostComputesPerFrameRootsAtTheFramesTime) {
  Scene s = three_roots();
  GlslShader sh = reading(s, {"camera.eye"});
  std::vector<UniformValue> v = host_uniforms(sh.interface, s, {.time = 1.25});
  auto find = [&](const std::string& name) -> const UniformValue* {
    for (const UniformValue& u : v)
      if (u.name == name) return &u;
    return nullptr;
  };
  const UniformValue* eye = find("r_camera_eye");
  ASSERT_TRUE(eye);
  EXPECT_EQ(eye->size, 3);
  EXPECT_FLOAT_EQ(eye->v[0], 4.25f);
  EXPECT_FLOAT_EQ(eye->v[2], 4.0f);
  const UniformValue* t = find("iTime");
  ASSERT_TRUE(t);
  EXPECT_FLOAT_EQ(t->v[0], 1.25f);
  EXPECT_FALSE(find("iResolution"));  // the GL runtime's, per draw
  EXPECT_FALSE(find("uPoints"));      // the GL runtime's texture unit
}

}  // namespace
}  // namespace sdf::test
