// Interval pruning of the tape (compiler/prune.h) and its cells
// (render/cells.h): a pruned tape gives the full tape's bits at every
// point of its box, in float and in double, on every example, random op trees
// and unions of many primitives; it is short where only one primitive can win;
// the CPU renderer's images are byte-identical with pruning on and off; the
// cells' memory budget is honoured just at and just under the bytes they need.
#include <gtest/gtest.h>

#include <cstring>
#include <ctime>
#include <random>

#include "cells.h"
#include "cpu.h"
#include "prune.h"
#include "render_test_util.h"
#include "scene_settings.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// A random box: its centre in [-reach, reach]^3, its half widths 10^[-3, 0.5].
Box random_box(std::mt19937& rng, double reach) {
  std::uniform_real_distribution<double> c(-reach, reach), e(-3, 0.5);
  auto side = [&] {
    double m = c(rng), h = std::pow(10.0, e(rng));
    return Interval{m - h, m + h, false};
  };
  return {side(), side(), side()};
}

// n points of T inside the box, corners included.
template <class T>
std::vector<std::array<T, 3>> points_in(const Box& b, std::mt19937& rng, size_t n) {
  const Interval* s[3] = {&b.x, &b.y, &b.z};
  auto inside = [](double lo, double hi, double v) {
    T t = static_cast<T>(v);
    if (double(t) < lo) t = std::nextafter(t, T(INFINITY));
    if (double(t) > hi) t = std::nextafter(t, T(-INFINITY));
    return t;
  };
  std::vector<std::array<T, 3>> pts;
  for (size_t i = 0; i < n; ++i) {
    std::array<T, 3> p;
    for (int k = 0; k < 3; ++k) {
      double u = std::uniform_real_distribution<double>(s[k]->lo, s[k]->hi)(rng);
      if (i < 8) u = (i >> k) & 1 ? s[k]->hi : s[k]->lo;
      p[size_t(k)] = inside(s[k]->lo, s[k]->hi, u);
    }
    pts.push_back(p);
  }
  return pts;
}

struct Frame {
  std::vector<double> params;
  double time = 0;
};

template <class T>
void set_frame(Evaluator<T>& ev, const Frame& f) {
  ev.set_time(f.time);
  for (size_t i = 0; i < f.params.size(); ++i) ev.set_param(i, f.params[i]);
}

template <class T>
bool same_bits(T a, T b) { return std::memcmp(&a, &b, sizeof(T)) == 0; }

// The pruned tape's values against the full tape's, evaluated both by an
// Evaluator of its own and by the full tape's Evaluator (eval_derived);
// returns the points that differ.
template <class T>
size_t differences(const Tape& full, const Tape& pruned, const Frame& f, const Box& box, std::mt19937& rng,
                   std::string& why) {
  auto pts = points_in<T>(box, rng, 48);
  std::vector<T> x, y, z;
  for (auto& p : pts) x.push_back(p[0]), y.push_back(p[1]), z.push_back(p[2]);
  Evaluator<T> a(full), b(pruned);
  set_frame(a, f), set_frame(b, f);
  std::vector<T> fa(x.size()), fb(x.size()), fd(x.size());
  a.eval(x.data(), y.data(), z.data(), x.size(), fa.data());
  b.eval(x.data(), y.data(), z.data(), x.size(), fb.data());
  a.eval_derived(pruned, x.data(), y.data(), z.data(), x.size(), fd.data());
  size_t bad = 0;
  for (size_t i = 0; i < x.size(); ++i)
    if (!same_bits(fa[i], fb[i]) || !same_bits(fa[i], fd[i])) {
      if (!bad++) why = "at (" + std::to_string(x[i]) + ", " + std::to_string(y[i]) + ", " + std::to_string(z[i]) +
                        "): full " + std::to_string(fa[i]) + ", pruned " + std::to_string(fb[i]);
    }
  return bad;
}

// Prunes over `boxes` random boxes and checks both precisions; returns the
// instructions kept over those of the full tape, summed over the boxes.
double check_boxes(const Tape& full, const Frame& f, std::mt19937& rng, int boxes, double reach,
                   const std::string& name) {
  Evaluator<double> ev(full);
  set_frame(ev, f);
  TapeUniforms u = uniforms_of(ev);
  size_t kept = 0, all = 0;
  for (int i = 0; i < boxes; ++i) {
    Box box = random_box(rng, reach);
    Tape pruned = prune_tape(full, box, u);
    std::string why;
    EXPECT_EQ(differences<float>(full, pruned, f, box, rng, why), 0u) << name << " float " << why;
    EXPECT_EQ(differences<double>(full, pruned, f, box, rng, why), 0u) << name << " double " << why;
    EXPECT_LE(pruned.code.size(), full.code.size());
    EXPECT_LE(pruned.num_regs, full.num_regs);
    kept += pruned.code.size(), all += full.code.size();
  }
  return all ? double(kept) / double(all) : 1;
}

Frame defaults(const Scene& s) {
  Frame f{.params = {}, .time = 0.7};
  f.params = s.param_defaults();
  return f;
}

TEST(Prune, EveryExampleGivesTheFullTapesBitsInsideItsBoxes) {
  std::mt19937 rng(11);
  double kept = 0;
  int n = 0;
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    Compilation c = compile_ok(read_file(path));
    ASSERT_TRUE(c.scene) << path;
    Tape full = make_tape(c.scene->ir, c.scene->distance());
    kept += check_boxes(full, defaults(*c.scene), rng, 30, 4, path.filename().string());
    ++n;
  }
  EXPECT_LT(kept / n, 0.95) << "boxes the size of a shape should prune some examples' unions";
}

NodeId leaf(Ir& ir, std::mt19937& rng) {
  const double consts[] = {0.0, -0.0, 1.0, -2.5, 0.5, 1e-30, 3e38, -1e20, 7.0, 1e-40};
  switch (std::uniform_int_distribution<int>(0, 6)(rng)) {
    case 0: return ir.input(Op::X);
    case 1: return ir.input(Op::Y);
    case 2: return ir.input(Op::Z);
    case 3: return ir.input(Op::Time);
    case 4: return ir.param(0);
    default: return ir.constant(consts[std::uniform_int_distribution<int>(0, 9)(rng)]);
  }
}

// min and max of random trees over every op, shifted apart so that some
// branches lose: NaN, infinities, -0 and ties included.
TEST(Prune, RandomTreesGiveTheFullTapesBitsInsideTheirBoxes) {
  std::mt19937 rng(5);
  size_t pruned_some = 0;
  for (int tree = 0; tree < 150; ++tree) {
    Ir ir;
    NodeId root = ir.constant(tree % 2 ? 0.0 : -0.0);
    for (int k = 0; k < 6; ++k) {
      NodeId t = ir.make(Op::Add, random_op_tree(ir, rng, 4, leaf), ir.constant(std::ldexp(1.0, 3 * k - 6)));
      root = ir.make(k % 3 == 2 ? Op::Max : Op::Min, root, t);
    }
    Tape full = make_tape(ir, root);
    Frame f{.params = {std::uniform_real_distribution<double>(-3, 3)(rng)}, .time = double(tree % 4)};
    pruned_some += check_boxes(full, f, rng, 6, 3, "tree " + std::to_string(tree)) < 1;
  }
  EXPECT_GT(pruned_some, 10u);
}

// n random spheres (or boxes over a floor) in a cube of side 2 size; with a
// camera looking at them.
std::string random_union(int n, bool boxes, unsigned seed, double size = 4) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> p(-size, size), r(0.05, 0.3);
  std::string s = "camera { eye = vec3(0, " + std::to_string(size * 0.8) + ", " + std::to_string(size * 2.6) +
                  "); target = vec3(0, 0, 0) }\nrender { far = " + std::to_string(size * 6) + " }\nscene = union(";
  if (boxes) s += "plane(vec3(0, 1, 0), " + std::to_string(size) + "),\n";
  for (int i = 0; i < n; ++i) {
    char buf[200];
    double a = p(rng), b = p(rng), c = p(rng), k = r(rng);
    if (boxes) std::snprintf(buf, sizeof buf, "translate(box(vec3(%.4f, %.4f, %.4f)), vec3(%.4f, %.4f, %.4f))", k, k * 0.7, k * 1.3, a, b, c);
    else std::snprintf(buf, sizeof buf, "translate(sphere(%.4f), vec3(%.4f, %.4f, %.4f))", k, a, b, c);
    s += std::string(i ? ",\n" : "") + buf;
  }
  return s + ")\n";
}

TEST(Prune, LargeUnionsGiveTheFullTapesBitsInsideTheirBoxes) {
  std::mt19937 rng(3);
  for (bool boxes : {false, true}) {
    Compilation c = compile_ok(random_union(1000, boxes, 1));
    ASSERT_TRUE(c.scene);
    Tape full = make_tape(c.scene->ir, c.scene->distance());
    double kept = check_boxes(full, defaults(*c.scene), rng, 20, 4, boxes ? "boxes" : "spheres");
    EXPECT_LT(kept, 0.5) << "boxes within the union's extent keep a fraction of it";
  }
}

// A lattice of 1,000 spheres 2 apart: a small box beside one of them keeps
// about one sphere, a box as large as the lattice keeps them all.
TEST(Prune, ABoxNearOneSphereKeepsAboutOneSphere) {
  std::string s = "scene = union(";
  for (int n = 0; n < 1000; ++n)
    s += (n ? ", " : "") + std::string("translate(sphere(0.5), vec3(") + std::to_string(2 * (n % 10)) + ", " +
         std::to_string(2 * (n / 10 % 10)) + ", " + std::to_string(2 * (n / 100)) + "))";
  s += ")\n";
  Compilation c = compile_ok(s);
  ASSERT_TRUE(c.scene);
  Tape full = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<double> ev(full);
  TapeUniforms u = uniforms_of(ev);
  size_t per_sphere = full.code.size() / 1000;
  Tape near = prune_tape(full, {{6.6, 6.8, false}, {8.0, 8.2, false}, {9.9, 10.1, false}}, u);
  std::printf("[ prune ] full tape %zu instructions, near one sphere %zu\n", full.code.size(), near.code.size());
  EXPECT_LE(near.code.size(), 2 * per_sphere + 2);
  EXPECT_GE(near.code.size(), per_sphere);
  EXPECT_LT(near.constants.size(), 10u);
  Tape all = prune_tape(full, {{-1, 20, false}, {-1, 20, false}, {-1, 20, false}}, u);
  EXPECT_EQ(all.code.size(), full.code.size());
  std::string why;
  std::mt19937 rng(1);
  Box box{{6.6, 6.8, false}, {8.0, 8.2, false}, {9.9, 10.1, false}};
  EXPECT_EQ(differences<float>(full, near, {}, box, rng, why), 0u) << why;
}


// Points of a scene's neighbourhood: most within the union, some beyond the
// cells' cube, one NaN.
template <class T>
void scatter(std::mt19937& rng, size_t n, std::vector<T>& x, std::vector<T>& y, std::vector<T>& z) {
  std::uniform_real_distribution<double> in(-5, 5), out(-400, 400);
  for (size_t i = 0; i < n; ++i) {
    bool far = i % 50 == 0;
    x.push_back(T(far ? out(rng) : in(rng))), y.push_back(T(in(rng))), z.push_back(T(far ? out(rng) : in(rng)));
  }
  x.push_back(T(NAN)), y.push_back(0), z.push_back(0);
}

template <class T>
size_t cell_differences(const Tape& full, const render::Cells& cells, const std::vector<T>& x, const std::vector<T>& y,
                        const std::vector<T>& z, render::CellCounts& counts) {
  Evaluator<T> ev(full);
  typename render::Cells::Scratch<T> scratch;
  std::vector<T> a(x.size()), b(x.size());
  ev.eval(x.data(), y.data(), z.data(), x.size(), a.data());
  cells.eval(ev, scratch, x.data(), y.data(), z.data(), x.size(), b.data(), counts);
  size_t bad = 0;
  for (size_t i = 0; i < x.size(); ++i) bad += !same_bits(a[i], b[i]);
  return bad;
}

struct Union {
  Compilation c;
  Tape full;
  TapeUniforms u;
};
Union union_of(int n, bool boxes) {
  Union s{.c = compile_ok(random_union(n, boxes, 7)), .full = {}, .u = {}};
  s.full = make_tape(s.c.scene->ir, s.c.scene->distance());
  Evaluator<double> ev(s.full);
  s.u = uniforms_of(ev);
  return s;
}

TEST(Cells, GiveTheFullTapesBitsAndSkipMostOfItsInstructions) {
  Union s = union_of(1000, true);
  std::mt19937 rng(2);
  std::vector<float> x, y, z;
  scatter(rng, 4000, x, y, z);
  std::vector<double> dx(x.begin(), x.end()), dy(y.begin(), y.end()), dz(z.begin(), z.end());
  render::Cells cells(s.full, s.u, 64);
  render::CellCounts counts, last;
  for (int round = 0; round < 6; ++round) {
    last = {};
    EXPECT_EQ(cell_differences(s.full, cells, x, y, z, last), 0u);
    EXPECT_EQ(cell_differences(s.full, cells, dx, dy, dz, last), 0u);
    counts.executed += last.executed, counts.full += last.full;
  }
  EXPECT_EQ(counts.full, 12 * x.size() * s.full.code.size());
  EXPECT_LT(double(last.executed), 0.2 * double(last.full));
  EXPECT_GT(cells.cells(), 100u);
  EXPECT_LE(cells.shortest(), cells.longest());
  EXPECT_LE(cells.longest(), s.full.code.size());
}

// The budget as given, just at the bytes a set of points needs and one byte
// under: every cell, then one fewer; with none, the root alone. The bits
// stay the full tape's.
TEST(Cells, TheirBudgetIsHonouredJustAtAndJustUnder) {
  Union s = union_of(300, false);
  std::mt19937 rng(4);
  std::vector<float> x, y, z;
  scatter(rng, 2000, x, y, z);
  render::CellCounts counts;
  render::Cells all(s.full, s.u, 64, SIZE_MAX);
  for (int round = 0; round < 6; ++round) ASSERT_EQ(cell_differences(s.full, all, x, y, z, counts), 0u);
  size_t need = all.bytes(), made = all.cells();
  ASSERT_GT(made, 10u);
  render::Cells at(s.full, s.u, 64, need), under(s.full, s.u, 64, need - 1), none(s.full, s.u, 64, 0);
  for (int round = 0; round < 6; ++round) {
    EXPECT_EQ(cell_differences(s.full, at, x, y, z, counts), 0u);
    EXPECT_EQ(cell_differences(s.full, under, x, y, z, counts), 0u);
    EXPECT_EQ(cell_differences(s.full, none, x, y, z, counts), 0u);
  }
  EXPECT_EQ(at.cells(), made);
  EXPECT_EQ(at.bytes(), need);
  EXPECT_EQ(under.cells(), made - 1);
  EXPECT_LT(under.bytes(), need);
  EXPECT_EQ(none.cells(), 1u);
  EXPECT_GT(render::kCellCacheBytes, size_t{1} << 20);
}

// The CPU renderer with pruning on and off, camera-relative as the driver
// draws.
Image cpu_render(const Scene& world, const render::RenderSettings& settings, int w, int h, bool prune,
                 render::CpuCounters* counters = nullptr) {
  auto [s, st] = as_drawn(world, settings, true, h);
  auto img = render::render_cpu(s, st, frame_of(s, st),
                                {.width = w, .height = h, .counters = counters, .prune = prune, .prune_from = 0});
  EXPECT_TRUE(img);
  return img ? *img : Image{};
}

render::RenderSettings settings_of(const Scene& s, render::Precision p = render::Precision::Float) {
  render::RenderSettings st;
  render::apply_scene_blocks(s, {}, st);
  st.precision = p;
  return st;
}

TEST(CpuPrune, ExampleImagesAreByteIdenticalWithAndWithoutPruning) {
  for (const char* name : {"combination", "arms", "hall", "columns_repeated", "monster"}) {
    Compilation c = compile_ok(read_file(source_dir() + "/examples/" + name + ".sdf"));
    ASSERT_TRUE(c.scene) << name;
    render::RenderSettings st = settings_of(*c.scene);
    EXPECT_EQ(cpu_render(*c.scene, st, 64, 36, true).rgba, cpu_render(*c.scene, st, 64, 36, false).rgba) << name;
  }
  Compilation c = compile_ok(read_file(source_dir() + "/examples/combination.sdf"));
  render::RenderSettings st = settings_of(*c.scene, render::Precision::Double);
  EXPECT_EQ(cpu_render(*c.scene, st, 48, 27, true).rgba, cpu_render(*c.scene, st, 48, 27, false).rgba) << "double";
}

TEST(CpuPrune, ALargeUnionsImageIsByteIdenticalAndSkipsMostInstructions) {
  for (bool boxes : {false, true}) {
    Compilation c = compile_ok(random_union(1000, boxes, 9));
    ASSERT_TRUE(c.scene);
    render::RenderSettings st = settings_of(*c.scene);
    render::CpuCounters on, off;
    Image a = cpu_render(*c.scene, st, 80, 45, true, &on), b = cpu_render(*c.scene, st, 80, 45, false, &off);
    EXPECT_EQ(a.rgba, b.rgba) << (boxes ? "boxes" : "spheres");
    EXPECT_EQ(on.field_evals, off.field_evals);
    EXPECT_EQ(on.full_instructions, off.instructions);
    EXPECT_EQ(off.instructions, off.full_instructions);
    EXPECT_LT(double(on.instructions), 0.5 * double(on.full_instructions));
    EXPECT_GT(on.cells, 10u);
    EXPECT_EQ(off.cells, 0u);
    std::printf("[ prune ] %s: %.2f%% of the instructions run, %llu cells, tapes %llu-%llu of %llu\n",
                boxes ? "boxes" : "spheres", 100.0 * double(on.instructions) / double(on.full_instructions),
                (unsigned long long)on.cells, (unsigned long long)on.shortest_tape,
                (unsigned long long)on.longest_tape, (unsigned long long)on.full_tape);
  }
}

// The renderer prunes a distance of at least prune_from instructions
// (kPruneFromTape by default): just at its length, and one over.
TEST(CpuPrune, PrunesATapeOfAtLeastItsThresholdsLength) {
  Compilation c = compile_ok(random_union(60, false, 5));
  ASSERT_TRUE(c.scene);
  render::RenderSettings st = settings_of(*c.scene);
  auto [s, rs] = as_drawn(*c.scene, st, true, 18);
  size_t length = make_tape(s.ir, s.distance()).code.size();
  render::CpuCounters at, over, plain;
  render::render_cpu(s, rs, frame_of(s, rs), {.width = 32, .height = 18, .counters = &at, .prune_from = length});
  render::render_cpu(s, rs, frame_of(s, rs), {.width = 32, .height = 18, .counters = &over, .prune_from = length + 1});
  render::render_cpu(s, rs, frame_of(s, rs), {.width = 32, .height = 18, .counters = &plain});
  EXPECT_GT(at.cells, 0u);
  EXPECT_EQ(over.cells, 0u);
  EXPECT_EQ(plain.cells, 0u);
  EXPECT_LT(length, render::kPruneFromTape) << "60 spheres stay under the default";
}

TEST(CpuPrune, VerboseSaysTheShareSkipped) {
  auto dir = std::filesystem::temp_directory_path() / "sdfc_prune_test";
  std::filesystem::create_directories(dir);
  write_file(dir / "u.sdf", random_union(300, false, 3));
  std::string err;
  EXPECT_EQ(run_sdfc("render " + (dir / "u.sdf").string() + " --backend cpu --verbose --size 48x27 -o " +
                     (dir / "u.png").string(), nullptr, &err), 0) << err;
  EXPECT_NE(err.find("sdfc: cpu: pruning skipped "), std::string::npos) << err;
  EXPECT_NE(err.find("% of the distance's instructions ("), std::string::npos) << err;
  write_file(dir / "one.sdf", "scene = sphere(1)\n");
  EXPECT_EQ(run_sdfc("render " + (dir / "one.sdf").string() + " --backend cpu --verbose --size 16x9 -o " +
                     (dir / "one.png").string(), nullptr, &err), 0) << err;
  EXPECT_NE(err.find("sdfc: cpu: no pruning"), std::string::npos) << err;
  std::filesystem::remove_all(dir);
}

// Not a check: CPU seconds of a 320x180 frame of unions of n random spheres
// and boxes, with pruning and without. Run it with
// --gtest_also_run_disabled_tests --gtest_filter='CpuPrune.DISABLED_*'.
TEST(CpuPrune, DISABLED_MeasureUnionFrames) {
  const char* env = std::getenv("SDFC_PRUNE_SIZES");
  std::vector<int> sizes = {10, 100, 1000, 10000};
  if (env) {
    sizes.clear();
    for (std::string t = env; !t.empty();) {
      size_t k = t.find(',');
      sizes.push_back(std::stoi(t.substr(0, k)));
      t = k == std::string::npos ? "" : t.substr(k + 1);
    }
  }
  for (bool boxes : {false, true})
    for (int n : sizes) {
      Compilation c = compile_ok(random_union(n, boxes, 1, 4 * std::cbrt(n / 100.0 + 1)));
      ASSERT_TRUE(c.scene);
      render::RenderSettings st = settings_of(*c.scene);
      double secs[2];
      render::CpuCounters k[2];
      for (int prune = 1; prune >= 0; --prune) {
        if (!prune && n > 1000 && !std::getenv("SDFC_PRUNE_FULL")) { secs[0] = NAN; continue; }
        std::clock_t t0 = std::clock();
        cpu_render(*c.scene, st, 320, 180, prune, &k[prune]);
        secs[prune] = double(std::clock() - t0) / CLOCKS_PER_SEC;
      }
      std::printf("[ measure ] %-7s n=%-6d pruned %.3f s  full %.3f s  ratio %.1fx  run %.2f%%  cells %llu  tapes %llu-%llu of %llu\n",
                  boxes ? "boxes" : "spheres", n, secs[1], secs[0], secs[0] / secs[1],
                  100.0 * double(k[1].instructions) / double(k[1].full_instructions), (unsigned long long)k[1].cells,
                  (unsigned long long)k[1].shortest_tape, (unsigned long long)k[1].longest_tape,
                  (unsigned long long)k[1].full_tape);
      std::fflush(stdout);
    }
}

}  // namespace
}  // namespace sdf::test
