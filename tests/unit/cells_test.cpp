// Per-cell values (docs/tour.md, "Per-cell values"): hash, the cell index inside
// repeat and polar, fix, and repeat's neighbours option. The language tests
// (tests/lang/cells) pin single values; these check properties over many
// points: cells differ, float and double agree bit for bit where they should,
// the GPU gives the interpreter's bits, and neighbours are sound.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "gl_context.h"
#include "gl_util.h"
#include "gl_draw.h"
#include "ops.h"
#include "render_test_util.h"
#include "scene_settings.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

// The repro: a value of floor(p.x / 3) used inside warp. A let is
// re-evaluated at warp's point (the same at x = 0 and x = 3); a fix keeps
// the scene point's value (0 and 1).
TEST(Cells, FixKeepsAValueAcrossADomainOperationAndLetDoesNot) {
  const std::string body = " id = floor(p.x / 3)\nscene = warp(sphere(1 + id), vec3(mod(p.x, 3), p.y, p.z))\n";
  Compilation let = compile_ok("let" + body), fix = compile_ok("fix" + body);
  ASSERT_TRUE(let.scene && fix.scene);
  for (bool dbl : {false, true}) {
    EXPECT_EQ(eval_at(*let.scene, 0, 0, 0, dbl), eval_at(*let.scene, 3, 0, 0, dbl));
    EXPECT_DOUBLE_EQ(eval_at(*fix.scene, 0, 0, 0, dbl), -1);
    EXPECT_DOUBLE_EQ(eval_at(*fix.scene, 3, 0, 0, dbl), -2);
  }
}

// The one-liner: a box per cell with a hashed height. Probed from
// above each cell centre, the heights differ from cell to cell, lie in
// [1, 3), are 1 + 2 hash(cell) with cell = (i, 0, j), and float agrees with
// double.
TEST(Cells, HeightsVaryAcrossCellsAndFloatAgreesWithDouble) {
  Compilation c = compile_ok("scene = repeat(box(vec3(0.4, 1 + 2 * hash(cell), 0.4)), vec3(2, 0, 2))\n");
  ASSERT_TRUE(c.scene);
  std::set<long> heights;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j) {
      double d = eval_at(*c.scene, 2 * i, 10, 2 * j, true);
      double f = eval_at(*c.scene, 2 * i, 10, 2 * j, false);
      double h = 10 - d;
      double want = 1 + 2 * cpu::hash(cpu::hash<double>(i, 0, j), 0.0, 0.0);
      EXPECT_NEAR(h, want, 1e-12) << i << ", " << j;
      EXPECT_NEAR(f, d, 2e-6) << i << ", " << j;
      EXPECT_GE(h, 1);
      EXPECT_LT(h, 3);
      heights.insert(std::lround(h * 1e4));
    }
  EXPECT_GT(heights.size(), 160u) << "of 169 cells (a 24-bit hash rounded to 1e-4 collides about once)";
}

// hash gives the same bits in float and double (whole numbers and any float
// the two hold alike: the points are floats), stays in [0, 1), and -0 hashes
// as 0.
TEST(Cells, HashIsTheSameBitsInFloatAndDoubleAndInTheUnitInterval) {
  std::vector<Compilation> scenes;
  for (const char* s : {"hash(floor(p))", "hash(p.x, seed: 5)", "hash(p.yz)", "hash(floor(p.xz), seed: p.y)"})
    scenes.push_back(compile_ok(std::string("scene = ") + s + "\n"));
  Compilation one = compile_ok("scene = hash(p)\n");
  ASSERT_TRUE(one.scene);
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-100, 100);
  std::set<double> values;
  for (int i = 0; i < 2000; ++i) {
    float x = u(rng), y = u(rng), z = u(rng);
    for (const Compilation& c : scenes) {
      ASSERT_TRUE(c.scene);
      EXPECT_EQ(eval_at(*c.scene, x, y, z, true), eval_at(*c.scene, x, y, z, false)) << x << ", " << y << ", " << z;
    }
    double h = eval_at(*one.scene, x, y, z, true);
    EXPECT_GE(h, 0);
    EXPECT_LT(h, 1);
    values.insert(h);
  }
  EXPECT_GT(values.size(), 1990u);
  EXPECT_EQ(eval_at(*one.scene, -0.0, 1, -0.0, true), eval_at(*one.scene, 0.0, 1, 0.0, true));
  EXPECT_EQ(eval_at(*one.scene, -0.0, 1, -0.0, false), eval_at(*one.scene, 0.0, 1, 0.0, false));
}

// polar's cell is the sector 0..n-1: sampled all around, every sector shows.
TEST(Cells, PolarCellIsTheSectorIndex) {
  Compilation c = compile_ok("scene = polar(length(p) - 10 * cell, 7)\n");
  ASSERT_TRUE(c.scene);
  std::set<long> cells;
  for (int k = 0; k < 7; ++k) {
    double a = 6.283185307179586 * k / 7;
    double d = eval_at(*c.scene, 2 * std::cos(a), 0, 2 * std::sin(a), true);
    EXPECT_NEAR(d, 2 - 10.0 * k, 1e-9) << "sector " << k;
    cells.insert(std::lround((2 - d) / 10));
  }
  EXPECT_EQ(cells.size(), 7u);
}

TEST(Cells, CellOutsideRepeatIsALocatedError) {
  Compilation c = compile("cell.sdf", "let r = 0.5\nscene = sphere(r + hash(cell))\n");
  ASSERT_FALSE(c.scene);
  ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0320"});
  const Diagnostic& d = c.diags.all()[0];
  LineCol at = c.source->line_col(d.span.begin);
  EXPECT_EQ(at.line, 2u);
  EXPECT_EQ(at.col, 25u);
  EXPECT_NE(d.message.find("repeat"), std::string::npos) << d.message;
}

// A city coloured per block in one line (issue 27): a material painted
// inside the repeat reads `cell`, the copy's index the distance used.
const char* kColouredCity =
    "material block { color = vec3(hash(cell), hash(cell, seed: 1), 0.5); specular = 0 }\n"
    "camera { eye = vec3(1, 16, 7); target = vec3(1, 0, 1); fov = 50 }\n"
    "scene = repeat(paint(box(vec3(0.6)), block), vec3(2, 0, 2))\n";

// On top of each box, at its centre and near two corners, the
// colour is the hash of its cell (i, 0, j), with cell = round(p / 2).
TEST(Cells, AMaterialReadsTheCellOfTheCopyItPaints) {
  Compilation c = compile_ok(kColouredCity);
  ASSERT_TRUE(c.scene);
  std::set<long> reds;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j)
      for (double dx : {0.0, 0.59, -0.59}) {
        std::vector<double> colour = root_at(*c.scene, "material.color", 2 * i + dx, 0.6, 2 * j - dx);
        double h = cpu::hash<double>(i, 0, j);
        ASSERT_EQ(colour.size(), 3u);
        EXPECT_EQ(colour[0], cpu::hash(h, 0.0, 0.0)) << i << ", " << j;
        EXPECT_EQ(colour[1], cpu::hash(h, 1.0, 0.0)) << i << ", " << j;
        EXPECT_EQ(colour[2], 0.5);
        reds.insert(std::lround(colour[0] * 1e4));
      }
  EXPECT_GT(reds.size(), 110u) << "of 121 cells";
}

// A city whose boxes reach past their cells (offsets up to 0.5 and half
// widths up to 0.8 in cells of half width 1), against a brute-force union of
// the 17 x 17 boxes around the origin. Each box contains its cell's centre
// and the points lie below every roof, so the nearest box is always within
// the 3 x 3 cells around the point: neighbours: 2 is never above the true
// distance, neighbours: 0 is somewhere.
const char* kBox =
    "fn b(c) = translate(box(vec3(0.5 + 0.3 * hash(c, 2), 1 + 2 * hash(c), 0.5 + 0.3 * hash(c, 2))),\n"
    "                    vec3(hash(c, 1) - 0.5, 0, hash(c, 3) - 0.5))\n";

TEST(Cells, NeighboursAreSoundWhereTheNearestCopyIsAdjacent) {
  Compilation brute = compile_ok(std::string(kBox) +
                                 "scene = union(for i in -8..9 { union(for j in -8..9 { translate(b(vec3(i, 0, j)), "
                                 "vec3(2 * i, 0, 2 * j)) }) })\n");
  ASSERT_TRUE(brute.scene);
  std::vector<Compilation> cities;
  for (int nb = 0; nb <= 2; ++nb)
    cities.push_back(compile_ok(std::string(kBox) + "scene = repeat(b(cell), vec3(2, 0, 2), neighbours: " +
                                std::to_string(nb) + ")\n"));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xz(-10, 10), y(-0.5, 0.9);
  int over[3] = {0, 0, 0};
  for (int i = 0; i < 4000; ++i) {
    double px = xz(rng), py = y(rng), pz = xz(rng);
    double truth = eval_at(*brute.scene, px, py, pz, true);
    for (int nb = 0; nb <= 2; ++nb) {
      ASSERT_TRUE(cities[nb].scene);
      double d = eval_at(*cities[nb].scene, px, py, pz, true);
      EXPECT_GE(d, truth - 1e-9) << "a min over cells is never below the union";
      over[nb] += d > truth + 1e-9;
    }
  }
  std::printf("[ overestimates of 4000 ] neighbours 0: %d, 1: %d, 2: %d\n", over[0], over[1], over[2]);
  EXPECT_GT(over[0], 0);
  EXPECT_LE(over[1], over[0]);
  EXPECT_EQ(over[2], 0);
}

// ---- on the GPU ----



// hash of whole numbers and of cell ids: the shader's bits are the float
// interpreter's, and so are the city's heights (probed above each cell).
TEST(CellsGpu, HashAndCellHeightsAreTheInterpretersBits) {
  ASSERT_TRUE(context()) << "no GL context";
  Compilation h = compile_ok("scene = hash(floor(p)) + hash(p.xz, seed: 9) * 0.5\n");
  Compilation city = compile_ok(read_file(source_dir() + "/examples/city.sdf"));
  ASSERT_TRUE(h.scene && city.scene);
  std::vector<float> xyz;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-50, 50);
  for (int i = 0; i < 3000; ++i) xyz.insert(xyz.end(), {u(rng), u(rng), u(rng)});
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) xyz.insert(xyz.end(), {2.0f * static_cast<float>(i) + 0.25f, 7.0f, 2.0f * static_cast<float>(j) - 0.25f});
  for (const Compilation* c : {&h, &city}) {
    std::vector<float> gpu = gpu_distances(*c->scene, xyz), cpu = cpu_distances(*c->scene, xyz);
    ASSERT_EQ(gpu.size(), cpu.size());
    size_t differ = 0;
    double worst = 0;
    for (size_t k = 0; k < gpu.size(); ++k) {
      double e = std::fabs(static_cast<double>(gpu[k]) - cpu[k]);
      worst = std::max(worst, e);
      differ += c == &h ? gpu[k] != cpu[k] : e > 4e-6 + 64 * std::fabs(cpu[k]) * FLT_EPSILON;
    }
    std::printf("[ GPU vs CPU ] %s: %zu points, largest difference %.3g\n", c == &h ? "hash" : "city.sdf", gpu.size(), worst);
    EXPECT_EQ(differ, 0u);
  }
}

// The coloured city drawn by the shader and by the CPU renderer in the
// material view: the same hit mask and colours (PSNR of at least 40 dB), and
// the blocks in many colours (unlit, a block is one colour: distinct colours
// among the hit pixels, of the 120 or so blocks in view).
TEST(CellsGpu, ACityColouredByCellRendersAlikeOnGlAndCpu) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(kColouredCity);
  ASSERT_TRUE(c.scene);
  render::RenderSettings material, stats;
  render::apply_scene_blocks(*c.scene, {}, material);
  material.view = render::View::Material;
  stats = material;
  stats.view = render::View::Stats;
  Image gs = gpu_image(*c.scene, stats, 160, 120), cs = cpu_image(*c.scene, stats, 160, 120);
  Image gi = gpu_image(*c.scene, material, 160, 120), ci = cpu_image(*c.scene, material, 160, 120);
  ASSERT_EQ(gi.rgba.size(), ci.rgba.size());
  Comparison cmp = compare(gs, cs, gi, ci);
  std::set<std::array<uint8_t, 3>> colours[2];
  for (size_t i = 0; i * 4 < gi.rgba.size(); ++i)
    for (int side = 0; side < 2; ++side) {
      const Image& img = side ? ci : gi;
      if ((side ? cs : gs).rgba[i * 4 + 2] & render::kPixelHit)
        colours[side].insert({img.rgba[i * 4], img.rgba[i * 4 + 1], img.rgba[i * 4 + 2]});
    }
  std::printf("[ coloured city ] hit mask agrees on %.3f%%, PSNR %.1f dB, colours GL %zu CPU %zu\n", 100 * cmp.mask_agree,
              cmp.psnr, colours[0].size(), colours[1].size());
  EXPECT_GE(cmp.mask_agree, 0.999);
  EXPECT_GE(cmp.psnr, 40.0);
  EXPECT_GE(colours[0].size(), 80u);
  EXPECT_GE(colours[1].size(), 80u);
}

}  // namespace
}  // namespace sdf::test
