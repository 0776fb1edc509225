// Settings blocks and materials (compiler/blocks.h, checker.cpp): the
// table's defaults are the renderer's, each given entry becomes a root of the
// expected name and type whose value the interpreter computes at a time and
// params, materials travel through combinations as documented, a scene that
// paints nothing has no material roots, and the IR dump shows every root.
#include <gtest/gtest.h>

#include <map>

#include "blocks.h"
#include "glsl_validate.h"
#include "ir_dump.h"
#include "settings.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

std::vector<double> def(BlockKind b, const char* name) {
  const EntryDecl* e = find_entry(b, name);
  EXPECT_NE(e, nullptr) << block_name(b) << "." << name;
  return e ? e->def : std::vector<double>{};
}
std::vector<double> v3(const render::Vec3& v) { return {v[0], v[1], v[2]}; }
std::vector<double> v1(double x) { return {x}; }

TEST(Blocks, DefaultsAreTheRenderersDefaults) {
  render::RenderSettings s;
  render::Light light;
  using B = BlockKind;
  EXPECT_EQ(def(B::Camera, "eye"), v3(s.camera.eye));
  EXPECT_EQ(def(B::Camera, "target"), v3(s.camera.target));
  EXPECT_EQ(def(B::Camera, "up"), v3(s.camera.up));
  EXPECT_EQ(def(B::Camera, "fov"), v1(s.camera.fov));
  EXPECT_EQ(def(B::Light, "direction"), v3(light.direction));
  EXPECT_EQ(def(B::Light, "position"), v3(light.position));
  EXPECT_EQ(def(B::Light, "color"), v3(light.color));
  EXPECT_EQ(def(B::Light, "intensity"), v1(light.intensity));
  EXPECT_EQ(def(B::Light, "softness"), v1(light.softness));
  EXPECT_EQ(def(B::Light, "shadows"), v1(light.shadows ? 1 : 0));
  EXPECT_EQ(def(B::Material, "color"), v3(s.material.color));
  EXPECT_EQ(def(B::Material, "specular"), v1(s.material.specular));
  EXPECT_EQ(def(B::Material, "roughness"), v1(s.material.roughness));
  EXPECT_EQ(def(B::Material, "bump"), v1(0));
  EXPECT_EQ(def(B::Background, "sky"), v3(s.background.sky));
  EXPECT_EQ(def(B::Background, "horizon"), v3(s.background.horizon));
  EXPECT_EQ(def(B::Background, "fog_color"), v3(s.background.fog_color));
  EXPECT_EQ(def(B::Background, "fog_density"), v1(s.background.fog_density));
  const render::March& m = s.march;
  const render::Lighting& l = s.lighting;
  EXPECT_EQ(def(B::Render, "steps"), v1(m.max_steps));
  EXPECT_EQ(def(B::Render, "far"), v1(m.far));
  EXPECT_EQ(def(B::Render, "hit"), v1(m.hit_eps));
  EXPECT_EQ(def(B::Render, "min_step"), v1(m.min_step));
  EXPECT_EQ(def(B::Render, "relax"), v1(m.relax));
  EXPECT_EQ(def(B::Render, "march"), v1(static_cast<double>(m.method)));
  EXPECT_EQ(def(B::Render, "step_scale"), v1(m.step_scale));
  EXPECT_EQ(def(B::Render, "aa"), v1(s.aa));
  EXPECT_EQ(def(B::Render, "ao"), v1(l.ao));
  EXPECT_EQ(def(B::Render, "ao_samples"), v1(l.ao_samples));
  EXPECT_EQ(def(B::Render, "ao_delta"), v1(l.ao_delta));
  EXPECT_EQ(def(B::Render, "shadows"), v1(l.shadows));
  EXPECT_EQ(def(B::Render, "shadow_steps"), v1(l.shadow_steps));
  EXPECT_EQ(def(B::Render, "specular"), v1(l.specular));
  EXPECT_EQ(def(B::Render, "fog"), v1(l.fog));
  EXPECT_EQ(def(B::Render, "bump"), v1(l.bump));
  EXPECT_EQ(def(B::Render, "normal_taps"), v1(l.normal_taps));
  EXPECT_EQ(def(B::Render, "normal_eps"), v1(l.normal_eps));
  EXPECT_EQ(def(B::Render, "gamma"), v1(l.gamma));
  EXPECT_EQ(block_entries().size(), 46u) << "an entry was added: check its default above (knobs_test checks every render knob's)";
}

TEST(Blocks, TableIsConsistent) {
  for (const EntryDecl& e : block_entries()) {
    std::string who = std::string(block_name(e.block)) + "." + e.name;
    EXPECT_EQ(e.def.size(), e.type == EntryType::Vec3 ? 3u : 1u) << who;
    for (double d : e.def) EXPECT_TRUE(e.range.contains(d)) << who << ": the default is out of range";
    EXPECT_EQ(e.reads_p, e.block == BlockKind::Material) << who;
    EXPECT_EQ(e.constant, e.block == BlockKind::Render) << who;
    EXPECT_NE(std::string(e.doc), "") << who;
    EXPECT_EQ(find_entry(e.block, e.name), &e) << who << " is declared twice";
    EXPECT_NE(describe_blocks().find("  " + describe(e) + "\n"), std::string::npos) << who;
  }
  EXPECT_EQ(describe(*find_entry(BlockKind::Camera, "fov")),
            "fov: float in (0, 180) = 58.10920819815429 -- vertical field of view, degrees (the default is a focal "
            "length of 1.8)");
  EXPECT_EQ(find_entry(BlockKind::Render, "normal_taps")->range.text(), "4 or 6");
  EXPECT_TRUE(find_entry(BlockKind::Render, "step_scale")->range.contains(1));
  EXPECT_FALSE(find_entry(BlockKind::Render, "step_scale")->range.contains(0));
}

std::vector<std::string> root_names(const Scene& s) {
  std::vector<std::string> names;
  for (const Root& r : s.roots) names.push_back(r.name);
  return names;
}

TEST(Blocks, EntriesBecomeRootsInFileOrder) {
  Compilation c = compile_ok(R"(
param k = 1 in [0.5, 2]
camera { eye = vec3(0, 1, -3 - t); fov = 40 * k }
light key { direction = vec3(1, 1, 0); intensity = 2 * k }
light { position = vec3(0, 4, sin(t)) }
light {}
background { sky = 0.2; fog_density = 0 }
render { steps = 256; normal_taps = 4 }
scene = sphere(1)
)");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  EXPECT_EQ(root_names(s), (std::vector<std::string>{"distance", "camera.eye", "camera.fov", "light.0.direction",
                                                      "light.0.intensity", "light.1.position", "light.2.direction",
                                                      "background.sky", "background.fog_density", "render.steps",
                                                      "render.normal_taps"}));
  EXPECT_EQ(s.find_root("camera.eye")->type, Type::Vec3);
  EXPECT_EQ(s.find_root("camera.fov")->type, Type::Float);
  EXPECT_EQ(s.find_root("render.steps")->type, Type::Float);
  for (size_t i = 1; i < s.roots.size(); ++i) EXPECT_FALSE(s.is_field(s.roots[i])) << s.roots[i].name;
  EXPECT_EQ(root_at(s, "camera.eye", 0, 0, 0, 2.5), (std::vector<double>{0, 1, -5.5}));
  EXPECT_EQ(root_at(s, "camera.fov", 0, 0, 0, 0, {{0, 1.5}}), (std::vector<double>{60}));
  EXPECT_EQ(root_at(s, "light.0.intensity", 0, 0, 0, 0, {{0, 0.75}}), (std::vector<double>{1.5}));
  EXPECT_EQ(root_at(s, "light.1.position", 0, 0, 0, 1), (std::vector<double>{0, 4, std::sin(1.0)}));
  EXPECT_EQ(root_at(s, "light.2.direction"), (std::vector<double>{0.6, 0.8, 0.4}));
  EXPECT_EQ(root_at(s, "background.sky"), (std::vector<double>{0.2, 0.2, 0.2}));
  EXPECT_EQ(root_at(s, "render.steps"), (std::vector<double>{256}));
  // The root's span is the entry's name.
  const Root* fov = s.find_root("camera.fov");
  EXPECT_EQ(c.source->text().substr(fov->span.begin, fov->span.end - fov->span.begin), "fov");
}

// Two unit spheres at x = -2 (red) and x = +2 (blue).
constexpr const char* kRedBlue = R"(
material red { color = vec3(1, 0, 0); specular = 0.5 }
material blue { color = vec3(0, 0, 1); roughness = 0.1 }
let a = paint(translate(sphere(1), vec3(-2, 0, 0)), red)
let b = paint(translate(sphere(1), vec3(2, 0, 0)), blue)
)";

using V = std::vector<double>;

TEST(Materials, UnionPicksTheNearerSidesMaterial) {
  Compilation c = compile_ok(std::string(kRedBlue) + "scene = union(a, b)\n");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  EXPECT_EQ(root_names(s), (std::vector<std::string>{"distance", "material.color", "material.specular",
                                                      "material.roughness"}));
  EXPECT_EQ(s.find_root("material.color")->type, Type::Vec3);
  EXPECT_TRUE(s.is_field(*s.find_root("material.color")));
  for (double x : {-3.0, -2.0, -0.5, -1e-3}) {
    EXPECT_EQ(root_at(s, "material.color", x, 0.3, 0), (V{1, 0, 0})) << x;
    EXPECT_EQ(root_at(s, "material.specular", x, 0.3, 0), (V{0.5})) << x;
    EXPECT_EQ(root_at(s, "material.roughness", x, 0.3, 0), (V{0.5})) << x;  // red's default
  }
  for (double x : {1e-3, 0.5, 2.0, 7.0}) {
    EXPECT_EQ(root_at(s, "material.color", x, 0.3, 0), (V{0, 0, 1})) << x;
    EXPECT_EQ(root_at(s, "material.specular", x, 0.3, 0), (V{0.25})) << x;
    EXPECT_EQ(root_at(s, "material.roughness", x, 0.3, 0), (V{0.1})) << x;
  }
  EXPECT_EQ(root_at(s, "material.color", 0, 0, 0), (V{1, 0, 0}));  // a tie: the first side
}

TEST(Materials, UnpaintedSideHasTheDefaultMaterial) {
  Compilation c = compile_ok(std::string(kRedBlue) + "scene = union(a, translate(box(1), vec3(0, 5, 0)))\n");
  ASSERT_TRUE(c.scene);
  render::Material m;
  EXPECT_EQ(root_at(*c.scene, "material.color", 0, 5, 0), v3(m.color));
  EXPECT_EQ(root_at(*c.scene, "material.specular", 0, 5, 0), v1(m.specular));
  EXPECT_EQ(root_at(*c.scene, "material.color", -2, 0, 0), (V{1, 0, 0}));
}

TEST(Materials, SmoothUnionMixesByTheBlendFactor) {
  Compilation c = compile_ok(std::string(kRedBlue) + "scene = smooth_union(a, b, k: 1.5)\n");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  // The factor of builtins.cpp: h = max(k - |da - db|, 0) / k, m = h^2 / 2,
  // the weight of b is m where a is nearer and 1 - m where b is.
  for (double x : {-2.5, -1.0, -0.4, -0.1, 0.0, 0.2, 0.7, 1.5, 3.0}) {
    double da = std::hypot(x + 2, 0.5) - 1, db = std::hypot(x - 2, 0.5) - 1;
    double h = std::max(1.5 - std::fabs(da - db), 0.0) / 1.5, m = h * h / 2;
    double w = db < da ? 1 - m : m;
    V col = root_at(s, "material.color", x, 0.5, 0);
    ASSERT_EQ(col.size(), 3u);
    EXPECT_NEAR(col[0], 1 - w, 1e-12) << x;
    EXPECT_EQ(col[1], 0) << x;
    EXPECT_NEAR(col[2], w, 1e-12) << x;
    EXPECT_NEAR(root_at(s, "material.specular", x, 0.5, 0)[0], 0.5 * (1 - w) + 0.25 * w, 1e-12) << x;
  }
  EXPECT_NEAR(root_at(s, "material.color", 0, 0.5, 0)[0], 0.5, 1e-12);  // equal distances: half and half
}

TEST(Materials, SmoothUnionWithZeroRadiusIsTheUnionsChoice) {
  Compilation c = compile_ok(std::string(kRedBlue) + "param k = 0 in [0, 1]\nscene = smooth_union(a, b, k: k)\n");
  ASSERT_TRUE(c.scene);
  EXPECT_EQ(root_at(*c.scene, "material.color", -0.1, 0, 0), (V{1, 0, 0}));
  EXPECT_EQ(root_at(*c.scene, "material.color", 0.1, 0, 0), (V{0, 0, 1}));
}

TEST(Materials, TranslateMovesAFieldOfColour) {
  Compilation c = compile_ok(R"(
material stripes { color = vec3(fract(p.x), step(0, p.y), 0) }
scene = translate(paint(sphere(1), stripes), vec3(10.25, -3, 0))
)");
  ASSERT_TRUE(c.scene);
  for (double dx : {-0.6, -0.3, 0.1, 0.45})
    for (double dy : {-0.5, 0.5}) {
      V col = root_at(*c.scene, "material.color", 10.25 + dx, -3 + dy, 0.2);
      ASSERT_EQ(col.size(), 3u);
      double local_x = (10.25 + dx) - 10.25;
      EXPECT_NEAR(col[0], local_x - std::floor(local_x), 1e-12) << dx;
      EXPECT_EQ(col[1], dy < 0 ? 0 : 1) << dy;
    }
}

TEST(Materials, SubtractColoursTheCarvedFace) {
  Compilation c = compile_ok(std::string(kRedBlue) + "scene = subtract(paint(box(1), red), paint(sphere(1.2), blue))\n");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  // On the carved face (the sphere's surface inside the box) and near it.
  for (double r : {1.1, 1.15, 1.2}) EXPECT_EQ(root_at(s, "material.color", r * 0.8, r * 0.6, 0), (V{0, 0, 1})) << r;
  // The box's own faces near its corners, which the sphere does not reach.
  EXPECT_EQ(root_at(s, "material.color", 1, 0.95, 0.95), (V{1, 0, 0}));
  EXPECT_EQ(root_at(s, "material.color", 0.95, 1, 0.95), (V{1, 0, 0}));
}

TEST(Materials, SceneWithoutPaintHasNoMaterialRoots) {
  for (const char* text : {"scene = sphere(1)\n", "material red { color = vec3(1, 0, 0) }\nscene = sphere(1)\n",
                           "material red { color = vec3(1, 0, 0) }\ncamera { fov = 30 }\nscene = intersect(union(sphere(1), box(2)), sphere(9))\n"}) {
    Compilation c = compile_ok(text);
    ASSERT_TRUE(c.scene) << text;
    for (const Root& r : c.scene->roots) EXPECT_EQ(r.name.rfind("material.", 0), std::string::npos) << text;
  }
  // A scene that is a union of unpainted shapes has the default palette's
  // colours (blocks.h kPalette), not an unpainted material's; one of more
  // than kPaletteMembers members, a loop of copies, keeps none.
  Compilation two = compile_ok("material red { color = vec3(1, 0, 0) }\nscene = union(sphere(1), box(2))\n");
  ASSERT_TRUE(two.scene);
  EXPECT_EQ(root_at(*two.scene, "material.color", 1.9, 0, 0), (V{0.34, 0.52, 0.78}));
  Compilation many = compile_ok("scene = union(for i in 0..17 { translate(sphere(0.2), vec3(i, 0, 0)) })\n");
  ASSERT_TRUE(many.scene);
  EXPECT_EQ(many.scene->find_root("material.color"), nullptr);
  // Bump only where some material bumps.
  Compilation c = compile_ok(std::string(kRedBlue) + "scene = union(a, b)\n");
  EXPECT_EQ(c.scene->find_root("material.bump"), nullptr);
  Compilation bumped = compile_ok("material m { bump = 0.02 * noise(8 * p) }\nscene = union(paint(sphere(1), m), translate(box(0.5), vec3(0, 3, 0)))\n");
  ASSERT_TRUE(bumped.scene);
  ASSERT_NE(bumped.scene->find_root("material.bump"), nullptr);
  EXPECT_EQ(root_at(*bumped.scene, "material.bump", 0, 3, 0), (V{0}));  // the box is nearer: unbumped
  EXPECT_NE(root_at(*bumped.scene, "material.bump", 0.1, 0.2, 0.3), (V{0}));
}

TEST(Materials, PaintingAddsNoNodesToTheDistance) {
  std::string body = "scene = union(translate(sphere(1), vec3(-2, 0, 0)), translate(sphere(1), vec3(2, 0, 0)))\n";
  Compilation plain = compile_ok(body);
  Compilation painted = compile_ok(std::string(kRedBlue) + "scene = union(a, b)\n");
  ASSERT_TRUE(plain.scene && painted.scene);
  Tape t1 = make_tape(plain.scene->ir, plain.scene->distance());
  Tape t2 = make_tape(painted.scene->ir, painted.scene->distance());
  EXPECT_EQ(t1.code.size(), t2.code.size());
}

TEST(IrDump, SceneDumpAddsOneLinePerFurtherRoot) {
  Compilation plain = compile_ok("param r = 1 in [0, 2]\nscene = sphere(r)\n");
  ASSERT_TRUE(plain.scene);
  const Scene& p = *plain.scene;
  EXPECT_EQ(dump_ir(p), dump_ir(p.ir, p.distance(), p.param_names()));
  Compilation c = compile_ok("camera { eye = vec3(1, 2, t) }\nrender { steps = 64 }\nscene = sphere(1)\n");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  std::string text = dump_ir(s);
  std::string base = dump_ir(s.ir, s.distance(), s.param_names());
  ASSERT_EQ(text.substr(0, base.size()), base);
  const Root& eye = *s.find_root("camera.eye");
  const Root& steps = *s.find_root("render.steps");
  EXPECT_EQ(text.substr(base.size()), "root camera.eye %" + std::to_string(eye.nodes[0]) + " %" +
                                          std::to_string(eye.nodes[1]) + " %" + std::to_string(eye.nodes[2]) +
                                          "\nroot render.steps %" + std::to_string(steps.nodes[0]) + "\n");
}

// Bad input in blocks is a located error, never a crash: every truncation
// of every block and material case (the sanitizer builds run this too).
TEST(Blocks, EveryTruncationOfEveryBlockCase) {
  int files = 0;
  for (const char* dir : {"/tests/lang/blocks", "/tests/lang/materials"})
    for (const auto& path : files_under(source_dir() + dir, ".sdf")) {
      ++files;
      std::string text = read_file(path);
      for (size_t n = 0; n < text.size(); n += 3) {
        Compilation c = compile("cut.sdf", text.substr(0, n));
        if (!c.diags.has_errors()) {
          EXPECT_TRUE(c.scene) << path << " cut at " << n;
        }
        for (const Diagnostic& d : c.diags.all()) {
          EXPECT_LE(d.span.end, c.source->text().size() + 1) << path << " cut at " << n;
          (void)render_diagnostic(*c.source, d, false);
        }
      }
    }
  EXPECT_GE(files, 20);
}

// The backends take every root the blocks make: the render shader of a
// scene with every block and painted materials passes glslang, and the host
// computes each per-frame root at the frame's time.
TEST(Blocks, ShaderAndHostTakeEveryRoot) {
  Compilation c = compile_ok(R"(
param k = 1 in [0.5, 2]
camera { eye = vec3(0, 1, -3 - t); fov = 40 * k }
light { direction = vec3(1, 1, 0) }
light { position = vec3(0, 4, 0); intensity = k }
background { sky = 0.2 }
render { steps = 64 }
material checker { color = vec3(mod(floor(p.x) + floor(p.z), 2)); bump = 0.01 * noise(4 * p) }
material red { color = vec3(1, 0, 0); specular = 0.8 }
scene = smooth_union(paint(plane(h: 1), checker), paint(sphere(1), red), k: 0.3)
)");
  ASSERT_TRUE(c.scene);
  const Scene& s = *c.scene;
  for (const char* name : {"material.color", "material.specular", "material.bump"})
    EXPECT_TRUE(s.is_field(*s.find_root(name))) << name;
  GlslShader sh = render_shader(s);
  GlslCheck check = validate_glsl(sh.source, ShaderStage::Fragment);
  EXPECT_TRUE(check.ok) << check.log;
  std::vector<std::vector<double>> values = frame_root_values(s, {.time = 2.0, .params = {1.5}});
  ASSERT_EQ(values.size(), s.roots.size());
  std::map<std::string, V> want = {
      {"camera.eye", {0, 1, -5}}, {"camera.fov", {60}}, {"light.1.intensity", {1.5}}, {"render.steps", {64}}};
  for (size_t i = 0; i < s.roots.size(); ++i) {
    const std::string& name = s.roots[i].name;
    auto it = want.find(name);
    if (it != want.end()) {
      EXPECT_EQ(values[i], it->second) << name;
      want.erase(it);
    }
    EXPECT_EQ(values[i].empty(), s.is_field(s.roots[i])) << name;
  }
  EXPECT_TRUE(want.empty());
  EXPECT_EQ(s.roots.size(), 12u);  // distance, 4 material fields, 7 entries
}

}  // namespace
}  // namespace sdf::test
