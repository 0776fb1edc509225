// sdfc_numerics_bench: how far the float evaluation of every example is from
// its double evaluation, against the forward error bound.
//
// Table `errors` (the default): for each example, N points (default 20000,
// a fixed seed) uniform over the scene's bounding region, grown by a quarter
// of its size on each side: the bounds automatic framing finds
// (render/framing.h), or [-4, 4]^3 when it finds nothing finite. The
// points are float numbers, so both interpreters see the same point. At each
// point: the float and the double interpreter (compiler/interp.h), params at
// their defaults and t = 0, and float_error_bound (tests/oracle/error_bound.h).
// Printed per example, as a markdown table: the largest |float - double|,
// where it was and the bound there; the largest |float - double| / bound
// over the points (above 1 would be a bound that does not hold); the median
// bound; the points where either value or the bound is not finite.
//
// Table `far`: the far-from-origin pixel differences. A repeated column
// field (period 2 along x, a floor), 160x90, the eye 6 units in front of a
// column and moved along x by a whole number of periods (0, 1e3, 1e5, 1e7,
// 4e7), the view direction the same. Per distance and backend (GL on this
// machine's context, the CPU renderer): the share of pixels whose colour
// differs by more than 8/255 in a channel from the origin render, with the
// remedy (camera-relative evaluation, render/relative.h: what sdfc
// render does) and without it (the plain scene and the world-space eye), and
// the non-finite pixels without it (the stats view).
//
// Table `probe`: the GPU probe against the float interpreter on 36 primitive
// scenes (12 shapes, 3 parameter sets each), at 4,000 points uniform in
// [-3, 3]^3 and 1,000 near the origin and the axes (a fixed seed): per scene,
// the points whose float bits differ, the largest difference in ULP and in
// absolute value; then how many scenes agree bit for bit.
//
//   build/tests/sdfc_numerics_bench [--table errors|far|probe] [--points N] [--seed S] [EXAMPLE...]
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "compile.h"
#include "cpu.h"
#include "error_bound.h"
#include "frame.h"
#include "framing.h"
#include "gl_context.h"
#include "gl_draw.h"
#include "host_uniforms.h"
#include "interp.h"
#include "relative.h"
#include "renderer.h"
#include "shader.h"
#include "tape.h"

namespace {

namespace fs = std::filesystem;
using Point = std::array<double, 3>;

struct Options {
  std::string table = "errors";
  size_t points = 20000;
  uint64_t seed = 2026;
  std::vector<std::string> names;
};

struct Region {
  Point lo{-4, -4, -4}, hi{4, 4, 4};
  bool framed = false;
};

struct Row {
  double max_err = 0, bound_there = 0, worst_ratio = 0, median_bound = 0;
  Point where{};
  size_t non_finite = 0;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr, "sdfc_numerics_bench: %s\nusage: sdfc_numerics_bench [--table errors|far|probe] [--points N] "
                       "[--seed S] [EXAMPLE...]\n", why.c_str());
  std::exit(2);
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    bool has_value = i + 1 < argc;
    if (a == "--table" && has_value) o.table = argv[++i];
    else if (a == "--points" && has_value) o.points = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--seed" && has_value) o.seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!a.empty() && a[0] == '-') usage("unknown option '" + a + "'");
    else o.names.push_back(a);
  }
  if (o.table != "errors" && o.table != "far" && o.table != "probe") usage("unknown table '" + o.table + "'");
  if (o.points == 0) usage("--points must be a positive whole number");
  return o;
}

std::vector<std::string> example_names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".sdf") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::optional<sdf::Scene> load(const fs::path& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  sdf::Compilation c = sdf::compile(path.filename().string(), ss.str());
  if (!c.scene) return std::nullopt;
  return std::move(*c.scene);
}

std::vector<double> default_params(const sdf::Scene& s) {
  std::vector<double> v = s.param_defaults();
  return v;
}

// The framing's bounds grown by a quarter of their size (at least 0.1) on
// each side, else [-4, 4]^3.
Region region_of(const sdf::Scene& s) {
  sdf::render::Framing f = sdf::render::frame_scene(s, sdf::FrameInputs{.time = 0, .params = default_params(s)}, 1.0);
  Region r;
  if (!f.found) return r;
  r.framed = true;
  for (int k = 0; k < 3; ++k) {
    double pad = std::max(0.25 * (f.hi[k] - f.lo[k]), 0.1);
    r.lo[k] = f.lo[k] - pad;
    r.hi[k] = f.hi[k] + pad;
  }
  return r;
}

// Uniform points in the region, each coordinate a float number.
std::vector<Point> sample(const Region& r, size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Point> pts(n);
  for (Point& p : pts)
    for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(r.lo[k] + (r.hi[k] - r.lo[k]) * u(rng));
  return pts;
}

template <class T>
std::vector<T> evaluate(const sdf::Scene& s, const sdf::Tape& tape, const std::vector<Point>& pts) {
  size_t n = pts.size();
  std::vector<T> x(n), y(n), z(n), out(n);
  for (size_t i = 0; i < n; ++i)
    x[i] = static_cast<T>(pts[i][0]), y[i] = static_cast<T>(pts[i][1]), z[i] = static_cast<T>(pts[i][2]);
  sdf::Evaluator<T> ev(tape);
  ev.set_time(0);
  ev.set_params(s.param_defaults());
  ev.eval(x.data(), y.data(), z.data(), n, out.data());
  return out;
}

Row measure(const sdf::Scene& s, const std::vector<Point>& pts) {
  sdf::Tape tape = sdf::make_tape(s.ir, s.distance());
  std::vector<float> f = evaluate<float>(s, tape, pts);
  std::vector<double> d = evaluate<double>(s, tape, pts);
  std::vector<double> params = default_params(s), bounds;
  Row row;
  for (size_t i = 0; i < pts.size(); ++i) {
    sdf::ErrorBound b = sdf::float_error_bound(s.ir, s.distance(), params, pts[i][0], pts[i][1], pts[i][2], 0);
    double err = std::fabs(static_cast<double>(f[i]) - d[i]);
    if (!std::isfinite(err) || !std::isfinite(b.error)) {
      ++row.non_finite;
      continue;
    }
    bounds.push_back(b.error);
    if (err > row.max_err || (err == row.max_err && row.bound_there == 0))
      row.max_err = err, row.where = pts[i], row.bound_there = b.error;
    double ratio = err == 0 ? 0 : b.error > 0 ? err / b.error : INFINITY;
    row.worst_ratio = std::max(row.worst_ratio, ratio);
  }
  if (!bounds.empty()) {
    std::nth_element(bounds.begin(), bounds.begin() + bounds.size() / 2, bounds.end());
    row.median_bound = bounds[bounds.size() / 2];
  }
  return row;
}

std::string region_text(const Region& r) {
  if (!r.framed) return "[-4, 4]^3 (nothing framed)";
  char buf[160];
  std::snprintf(buf, sizeof buf, "(%.3g, %.3g, %.3g)..(%.3g, %.3g, %.3g)", r.lo[0], r.lo[1], r.lo[2], r.hi[0], r.hi[1],
                r.hi[2]);
  return buf;
}

int errors_table(const Options& o, const fs::path& dir) {
  std::printf("sdfc_numerics_bench: float vs double interpreter against float_error_bound, %zu points per example "
              "(seed %llu), params at defaults, t = 0\n\n", o.points, static_cast<unsigned long long>(o.seed));
  std::printf("| example | region sampled | max \\|float - double\\| | at (x, y, z) | bound there | "
              "max \\|float - double\\| / bound | median bound | non-finite points |\n");
  std::printf("|---|---|---:|---|---:|---:|---:|---:|\n");
  for (const std::string& name : o.names) {
    std::optional<sdf::Scene> s = load(dir / (name + ".sdf"));
    if (!s) {
      std::fprintf(stderr, "sdfc_numerics_bench: %s does not compile\n", name.c_str());
      return 1;
    }
    Region r = region_of(*s);
    Row row = measure(*s, sample(r, o.points, o.seed));
    std::printf("| %s | %s | %.3g | (%.6g, %.6g, %.6g) | %.3g | %.3g | %.3g | %zu |\n", name.c_str(),
                region_text(r).c_str(), row.max_err, row.where[0], row.where[1], row.where[2], row.bound_there,
                row.worst_ratio, row.median_bound, row.non_finite);
    std::fflush(stdout);
  }
  return 0;
}

// ---- Table far.

constexpr int kFarW = 160, kFarH = 90;
constexpr const char* kFarScene =
    "scene = union(repeat(capsule(vec3(0, -1, 0), vec3(0, 1, 0), 0.3), vec3(2, 0, 0)), plane(vec3(0, 1, 0), 1))\n";

sdf::render::RenderSettings far_settings(double x, sdf::render::View view) {
  sdf::render::RenderSettings s;
  s.camera = {.eye = {x, 0.5, 6}, .target = {x, 0, 0}, .up = {0, 1, 0}, .fov = 60};
  s.camera_given = true;
  s.view = view;
  return s;
}

// One render of the plain scene, without the remedy (no origin, no plan:
// what sdfc render never draws). ctx null: the CPU renderer.
sdf::Image plain_image(const sdf::gl::Context* ctx, const sdf::Scene& s, const sdf::render::RenderSettings& st) {
  sdf::render::RenderSettings rs = sdf::render::relative_settings(st, {0, 0, 0}, s);
  sdf::FrameInputs in{.time = 0};
  in.setting = [&rs](const sdf::UniformDecl& d) { return sdf::render::setting_value(rs, d); };
  if (!ctx) return *sdf::render::render_cpu(s, rs, in, {.width = kFarW, .height = kFarH});
  sdf::GlslShader frag = sdf::emit_fragment(s, sdf::render::march_main(rs, s));
  std::vector<sdf::UniformValue> u = sdf::host_uniforms(frag.interface, s, in);
  std::string log;
  auto img = sdf::gl::render(*ctx, sdf::emit_vertex(), {frag.source, frag.interface, u}, {.width = kFarW, .height = kFarH}, log);
  if (!img) std::fprintf(stderr, "sdfc_numerics_bench: GL render failed: %s\n", log.c_str());
  return img ? *img : sdf::Image{};
}

// One render: relative, as sdfc render draws it (render/frame.h, these
// settings as they are); else the plain scene. ctx null: the CPU renderer.
sdf::Image far_image(const sdf::gl::Context* ctx, const sdf::Scene& world, const sdf::render::RenderSettings& st,
                     bool relative) {
  if (!relative) return plain_image(ctx, world, st);
  sdf::render::FramePlan plan =
      sdf::render::plan_frame(world, {.width = kFarW, .height = kFarH, .settings = st, .frame_camera = false});
  if (!ctx) return *sdf::render::CpuRenderer(plan).draw(plan.first, plan.inputs(0));
  sdf::render::GlRenderer r(plan, {.shader_budget = 0});
  r.attach(*ctx);
  auto img = r.draw(plan.first, plan.inputs(0));
  if (!img) std::fprintf(stderr, "sdfc_numerics_bench: GL render failed: %s\n", r.failure().message.c_str());
  return img ? *img : sdf::Image{};
}

// Percent of pixels differing by more than 8/255 in a channel.
double differing_percent(const sdf::Image& a, const sdf::Image& b) {
  size_t n = a.rgba.size() / 4, diff = 0;
  if (n == 0 || b.rgba.size() != a.rgba.size()) return 100.0;
  for (size_t i = 0; i < n; ++i) {
    bool d = false;
    for (size_t c = 0; c < 3; ++c) d |= std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c])) > 8;
    diff += d;
  }
  return 100.0 * double(diff) / double(n);
}

int far_table() {
  sdf::Compilation c = sdf::compile("far.sdf", kFarScene);
  if (!c.scene) return 1;
  std::string why;
  auto ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (!ctx) std::fprintf(stderr, "sdfc_numerics_bench: no GL context (%s): GL columns left out\n", why.c_str());
  std::printf("sdfc_numerics_bench --table far: repeated columns (period 2 along x) and a floor, %dx%d, eye (X, 0.5, 6) "
              "looking at (X, 0, 0); %% of pixels differing by more than 8/255 from the render at X = 0%s\n\n",
              kFarW, kFarH, ctx ? (", GL: " + ctx->describe()).c_str() : "");
  std::printf("| X | GL, remedy | GL, none | GL, none: non-finite | CPU, remedy | CPU, none | CPU, none: non-finite |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|\n");
  using sdf::render::View;
  const sdf::gl::Context* backends[2] = {ctx.get(), nullptr};
  sdf::Image origin[2];
  for (int b = 0; b < 2; ++b)
    if (b == 1 || ctx) origin[b] = far_image(backends[b], *c.scene, far_settings(0, View::Shaded), true);
  for (double x : {0.0, 1e3, 1e5, 1e7, 4e7}) {
    char head[32];
    std::snprintf(head, sizeof head, "| %g", x);
    std::string row = head;
    for (int b = 0; b < 2; ++b) {
      if (b == 0 && !ctx) { row += " | - | - | -"; continue; }
      double with = differing_percent(origin[b], far_image(backends[b], *c.scene, far_settings(x, View::Shaded), true));
      double without = differing_percent(origin[b], far_image(backends[b], *c.scene, far_settings(x, View::Shaded), false));
      sdf::render::RenderStats st = sdf::render::stats_of(far_image(backends[b], *c.scene, far_settings(x, View::Stats), false).rgba);
      char buf[128];
      std::snprintf(buf, sizeof buf, " | %.2f%% | %.2f%% | %.2f%%", with, without,
                    100.0 * double(st.non_finite) / double(std::max<size_t>(1, st.pixels)));
      row += buf;
    }
    std::printf("%s |\n", row.c_str());
    std::fflush(stdout);
  }
  return 0;
}

// Twelve shapes, three parameter sets each.
const char* const kPrimitives[][3] = {
    {"sphere(1)", "sphere(0.37)", "sphere(2.5)"},
    {"box(vec3(1))", "box(vec3(0.5, 1, 1.5))", "box(vec3(0.1, 2, 0.3))"},
    {"round_box(vec3(1), 0.1)", "round_box(vec3(0.5, 1, 1.5), 0.3)", "round_box(vec3(0.2), 0.05)"},
    {"torus(1, 0.25)", "torus(2, 0.5)", "torus(0.7, 0.1)"},
    {"plane()", "plane(vec3(1, 2, 3), 0.5)", "plane(vec3(0.3, -1, 0.2), -0.7)"},
    {"capsule(vec3(-1, 0, 0), vec3(1, 0, 0), 0.3)", "capsule(vec3(0.1, -1, 0.4), vec3(-0.3, 1.2, 0.2), 0.5)",
     "capsule(vec3(0), vec3(0, 2, 0), 0.1)"},
    {"segment(vec3(-1, 0, 0), vec3(1, 0, 0))", "segment(vec3(0.1, -1, 0.4), vec3(-0.3, 1.2, 0.2))",
     "segment(vec3(0), vec3(1, 1, 1))"},
    {"axis()", "axis(vec3(1, 2, 3))", "axis(vec3(0.3, -1, 0.2))"},
    {"cylinder(1)", "cylinder(0.3)", "cylinder(2.2)"},
    {"capped_cylinder(1, 1)", "capped_cylinder(0.3, 2)", "capped_cylinder(1.5, 0.2)"},
    {"cone(1, 2)", "cone(0.5, 1)", "cone(2, 0.7)"},
    {"ellipsoid(vec3(1, 2, 3))", "ellipsoid(vec3(0.5, 0.5, 1))", "ellipsoid(vec3(2, 0.3, 1))"},
};

// The distance between two floats in ULP (their order as integers).
double ulps(float a, float b) {
  auto ordered = [](float f) {
    int32_t i;
    std::memcpy(&i, &f, 4);
    return i >= 0 ? int64_t(i) : -int64_t(i & 0x7fffffff);
  };
  return double(std::llabs(ordered(a) - ordered(b)));
}

int probe_table(uint64_t seed) {
  std::string why;
  auto ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (!ctx) {
    std::fprintf(stderr, "sdfc_numerics_bench: no GL context (%s)\n", why.c_str());
    return 1;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> wide(-3, 3), near(-0.01f, 0.01f);
  std::vector<float> xyz, x, y, z;
  for (int i = 0; i < 5000; ++i)
    for (int k = 0; k < 3; ++k) xyz.push_back(i < 4000 ? wide(rng) : near(rng) * (rng() % 2 ? 100.0f : 1.0f));
  for (size_t i = 0; i < xyz.size(); i += 3) x.push_back(xyz[i]), y.push_back(xyz[i + 1]), z.push_back(xyz[i + 2]);
  std::printf("sdfc_numerics_bench --table probe: the GPU probe against the float interpreter, %zu points, %s\n\n",
              x.size(), ctx->describe().c_str());
  std::printf("| scene | points differing | largest ULP | largest absolute |\n|---|---:|---:|---:|\n");
  int same = 0, scenes = 0;
  for (const auto& shape : kPrimitives)
    for (const char* text : shape) {
      sdf::Compilation c = sdf::compile("prim.sdf", std::string("scene = ") + text + "\n");
      if (!c.scene) return 1;
      sdf::GlslShader frag = sdf::emit_fragment(*c.scene, sdf::gl::probe_main(false));
      sdf::FrameInputs in;
      std::string log;
      auto gpu = sdf::gl::probe(*ctx, sdf::emit_vertex(),
                                {frag.source, frag.interface, sdf::host_uniforms(frag.interface, *c.scene, in)}, xyz, 1, log);
      if (!gpu) {
        std::fprintf(stderr, "sdfc_numerics_bench: %s: %s\n", text, log.c_str());
        return 1;
      }
      sdf::Tape tape = sdf::make_tape(c.scene->ir, c.scene->distance());
      sdf::Evaluator<float> ev(tape);
      std::vector<float> cpu(x.size());
      ev.eval(x.data(), y.data(), z.data(), x.size(), cpu.data());
      size_t differ = 0;
      double worst_ulps = 0, worst_abs = 0;
      for (size_t i = 0; i < cpu.size(); ++i) {
        if (std::memcmp(&cpu[i], &(*gpu)[i], 4) == 0) continue;
        ++differ;
        worst_ulps = std::max(worst_ulps, ulps(cpu[i], (*gpu)[i]));
        worst_abs = std::max(worst_abs, double(std::fabs(cpu[i] - (*gpu)[i])));
      }
      ++scenes;
      same += differ == 0;
      std::printf("| `%s` | %zu | %.0f | %.3g |\n", text, differ, worst_ulps, worst_abs);
      std::fflush(stdout);
    }
  std::printf("\n%d of %d scenes agree bit for bit.\n", same, scenes);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o = parse_options(argc, argv);
  if (o.table == "far") return far_table();
  if (o.table == "probe") return probe_table(o.seed);
  fs::path dir = fs::path(SDFC_SOURCE_DIR) / "examples";
  if (o.names.empty()) o.names = example_names(dir);
  return errors_table(o, dir);
}
