// The render knobs and presets (render/knobs.h): one table that
// agrees with the checker's render block; every knob settable in the block
// and by --set render.NAME=V with the same effect; bad names and values are
// clear errors; the presets parse, are ordered by cost, fit llvmpipe's loop
// budget and follow the documented precedence.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "knobs.h"
#include "render_test_util.h"
#include "scene_settings.h"

namespace sdf::test {
namespace {

using render::Knob;
using render::KnobKind;
using render::Quality;

// A scene every knob shows on: a bumpy shiny sphere and a box on a plane
// under the default key light (shadows) and sky fill, with fog.
const char* kScene = R"(material bumpy { color = vec3(0.8, 0.6, 0.5); bump = 0.03 * sin(30 * p.x); specular = 0.8 }
camera { eye = vec3(0.3, 1.4, 3.4); target = vec3(0, 0.3, 0) }
scene = union(paint(translate(sphere(0.6), vec3(-0.3, 0.6, 0)), bumpy), translate(box(vec3(0.3)), vec3(0.8, 0.3, -0.4)), plane())
)";

// A Markdown table row's cells, trimmed, without the outer bars.
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line.substr(1));
  while (std::getline(in, cell, '|')) {
    size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  return out;
}

// The rows of every Markdown table in text whose first cell names a render
// knob ("render.NAME", in backticks or not), in order, that name without
// its backticks first.
std::vector<std::vector<std::string>> knob_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.starts_with("|")) continue;
    std::vector<std::string> row = cells(line);
    std::string& name = row[0];
    if (name.size() > 2 && name.front() == '`' && name.back() == '`') name = name.substr(1, name.size() - 2);
    if (name.starts_with("render.")) rows.push_back(row);
  }
  return rows;
}

// A value of the knob other than its default, inside its range.
double other_value(const Knob& k) {
  double d = k.default_value();
  if (k.kind() == KnobKind::Flag) return 1 - d;
  const EntryRange& r = k.range();
  if (r.n_choices > 0) return r.choices[0] == d ? r.choices[1] : r.choices[0];
  for (double v : {d / 4, d * 4, d + 3, d - 3, r.lo, r.hi, 2.0, 0.5}) {
    bool whole = k.kind() == KnobKind::Integer;
    if (v != d && r.contains(v) && (!whole || v == std::floor(v))) return v;
  }
  ADD_FAILURE() << k.name << ": no other value found";
  return d;
}

TEST(Knobs, TheTableIsTheRenderBlocksEntries) {
  std::vector<std::string_view> entries = entry_names(BlockKind::Render);
  ASSERT_EQ(render::knobs().size(), entries.size()) << "a knob or a render entry without the other";
  std::vector<std::string> read;
  for (const std::string& n : render::scene_block_entries())
    if (n.rfind("render.", 0) == 0) read.push_back(n.substr(7));
  ASSERT_EQ(read.size(), entries.size());
  render::RenderSettings defaults;
  for (size_t i = 0; i < entries.size(); ++i) {
    const Knob& k = render::knobs()[i];
    EXPECT_EQ(k.name, entries[i]) << "the knobs are in the render block's order";
    EXPECT_EQ(read[i], k.name) << "scene_settings reads every knob";
    EXPECT_EQ(render::find_knob(k.name), &k);
    EXPECT_EQ(render::knob_value(defaults, k), k.default_value()) << k.name << ": settings.h and blocks.cpp disagree";
    EXPECT_EQ(render::check_knob(k, k.default_value()), "") << k.name;
    if (k.preset) {
      EXPECT_EQ(k.quality[static_cast<size_t>(Quality::Default)], k.default_value()) << k.name;
    }
  }
  EXPECT_EQ(render::check_settings(defaults), "");
}

TEST(Knobs, EveryKnobIsSetByItsNameInTheRenderBlock) {
  for (const Knob& k : render::knobs()) {
    double v = other_value(k);
    Compilation c = compile_ok("render { " + std::string(k.name) + " = " + number_text(v) + " }\nscene = sphere(1)\n");
    render::RenderSettings s;
    render::apply_scene_blocks(*c.scene, {}, s);
    EXPECT_EQ(render::knob_value(s, k), v) << k.name;
    render::RenderSettings t;
    std::string error;
    EXPECT_TRUE(render::set_knob(t, k.name, v, error)) << k.name << ": " << error;
    EXPECT_EQ(render::knob_value(t, k), v) << k.name;
  }
}

TEST(Knobs, OutOfRangeValuesAreNamedErrorsEverywhere) {
  render::RenderSettings s;
  std::string error;
  EXPECT_FALSE(render::set_knob(s, "steps", 0, error));
  EXPECT_EQ(error, "render.steps must be a whole number in [1, 4096], got 0");
  EXPECT_FALSE(render::set_knob(s, "steps", 4097, error));  // just over the limit
  EXPECT_TRUE(render::set_knob(s, "steps", 4096, error)) << error;  // just under
  EXPECT_FALSE(render::set_knob(s, "steps", 10.5, error));
  EXPECT_FALSE(render::set_knob(s, "lipschitz", 0.5, error));
  EXPECT_EQ(error, "render.lipschitz must be 0 or in [1, 1000], got 0.5");
  EXPECT_TRUE(render::set_knob(s, "lipschitz", 0, error));
  EXPECT_TRUE(render::set_knob(s, "lipschitz", 1, error));
  EXPECT_FALSE(render::set_knob(s, "ao", 2, error));
  EXPECT_EQ(error, "render.ao must be 0 or 1, got 2");
  EXPECT_FALSE(render::set_knob(s, "stpes", 4, error));
  EXPECT_EQ(error, "there is no render knob 'stpes' (did you mean 'render.steps'?)");
  EXPECT_FALSE(render::set_knob(s, "zzzzzzzz", 4, error));
  EXPECT_NE(error.find("the knobs are steps, hit, "), std::string::npos) << error;
  EXPECT_EQ(render::knob_value(s, *render::find_knob("steps")), 4096) << "a refused value changes nothing";
  // the checker says the same for the block, located
  Compilation c = compile("t.sdf", "render {\n  steps = 0\n  lipschitz = 0.5\n  shadow_softnes = 3\n}\nscene = sphere(1)\n");
  EXPECT_EQ(diag_codes(c), (std::vector<std::string>{"E0501", "E0501", "E0310"}));
  // and check_settings for settings made in code
  render::RenderSettings bad;
  bad.lighting.shadow_steps = 0;
  EXPECT_EQ(render::check_settings(bad), "render.shadow_steps must be a whole number in [1, 256], got 0");
}

TEST(Knobs, PresetsParseAndAreOrderedByCost) {
  for (Quality q : {Quality::Draft, Quality::Default, Quality::High, Quality::Reference}) {
    Quality back = Quality::Default;
    EXPECT_TRUE(render::parse_quality(render::quality_name(q), back));
    EXPECT_EQ(back, q);
  }
  Quality q;
  EXPECT_FALSE(render::parse_quality("best", q));
  EXPECT_FALSE(render::parse_quality("", q));
  auto with = [](Quality p) {
    render::RenderSettings s;
    render::apply_quality(s, p);
    EXPECT_EQ(render::check_settings(s), "") << render::quality_name(p);
    return s;
  };
  render::RenderSettings d = with(Quality::Draft), n = with(Quality::Default), h = with(Quality::High),
                         r = with(Quality::Reference);
  for (const Knob& k : render::knobs()) {
    if (!k.preset) continue;
    EXPECT_EQ(render::knob_value(n, k), k.default_value()) << k.name << ": default is the defaults";
    // more is dearer and more accurate, except the hit threshold, the
    // relaxation and the level of detail, where less is
    bool less_is_dearer = k.name == std::string_view("hit") || k.name == std::string_view("relax") ||
                          k.name == std::string_view("march") ||
                          k.name == std::string_view("lod") || k.name == std::string_view("min_step");
    double sign = less_is_dearer ? -1 : 1;
    double vd = sign * render::knob_value(d, k), vn = sign * render::knob_value(n, k), vh = sign * render::knob_value(h, k),
           vr = sign * render::knob_value(r, k);
    EXPECT_TRUE(vd <= vn && vn <= vh && vh <= vr) << k.name << ": " << vd << " " << vn << " " << vh << " " << vr;
  }
  EXPECT_LT(d.march.max_steps, n.march.max_steps);
  EXPECT_LT(n.march.max_steps, h.march.max_steps);
  EXPECT_GT(d.march.hit_eps, n.march.hit_eps);
  EXPECT_GT(n.march.hit_eps, h.march.hit_eps);
  EXPECT_GT(h.march.hit_eps, r.march.hit_eps);
  EXPECT_EQ(r.precision, render::Precision::Double);
  EXPECT_EQ(h.precision, render::Precision::Float);
  EXPECT_EQ(r.march.relax, 1);
  EXPECT_EQ(r.march.min_step, 0);
  EXPECT_FALSE(r.detail.lod);
}

// llvmpipe stops an invocation after 65,535 loop iterations: the presets
// the GL renderer draws stay under it with every light casting shadows.
TEST(Knobs, GlPresetsFitTheLoopBudget) {
  for (Quality q : {Quality::Draft, Quality::Default, Quality::High}) {
    render::RenderSettings s;
    render::apply_quality(s, q);
    s.lights.assign(render::kMaxLights, render::Light{});
    EXPECT_LE(render::loop_iterations(s), render::kLlvmpipeLoopLimit) << render::quality_name(q);
  }
}

TEST(Knobs, PresetsGiveWayToTheSceneButReferenceAndSetsDoNot) {
  Compilation c = compile_ok("render { steps = 50; ao_samples = 2; fog = 0 }\nscene = sphere(1)\n");
  const Scene& s = *c.scene;
  auto steps = [&](const render::KnobChoice& choice) { return render::knob_settings(s, {}, choice).march.max_steps; };
  EXPECT_EQ(steps({}), 50);
  EXPECT_EQ(steps({.quality = Quality::Draft, .sets = {}}), 50) << "the scene's block beats draft";
  EXPECT_EQ(steps({.quality = Quality::High, .sets = {}}), 50);
  render::RenderSettings ref = render::knob_settings(s, {}, {.quality = Quality::Reference, .sets = {}});
  EXPECT_EQ(ref.march.max_steps, 4096) << "reference beats the scene's block";
  EXPECT_EQ(ref.lighting.ao_samples, 16);
  EXPECT_FALSE(ref.lighting.fog) << "no preset sets a look knob: the scene's fog = 0 stays";
  const Knob* k = render::find_knob("steps");
  EXPECT_EQ(steps({.quality = Quality::Reference, .sets = {{k, 7}}}), 7) << "--set beats everything";
  EXPECT_EQ(render::knob_settings(s, {}, {.quality = Quality::High, .sets = {}}).march.hit_eps, 1e-4) << "what the scene leaves";
}

// The stats view: steps = 4 leaves rays out of steps that 192 finish, on
// the CPU renderer and the shader alike.
size_t out_of_steps(const Scene& s, const render::KnobChoice& choice, bool gpu) {
  render::RenderSettings st = render::knob_settings(s, {}, choice);
  st.view = render::View::Stats;
  Image img = gpu ? gpu_image(s, st, 32, 24) : cpu_image(s, st, 32, 24);
  return render::stats_of(img.rgba).out_of_steps;
}

TEST(Knobs, FewStepsRunOutOfStepsOnTheCpu) {
  Compilation c = compile_ok(kScene);
  Compilation few = compile_ok(std::string(kScene) + "render { steps = 4 }\n");
  size_t by_default = out_of_steps(*c.scene, {}, false);
  size_t by_set = out_of_steps(*c.scene, {.quality = std::nullopt, .sets = {{render::find_knob("steps"), 4}}}, false);
  EXPECT_GT(by_set, by_default);
  EXPECT_EQ(out_of_steps(*few.scene, {}, false), by_set) << "the block and --set are one knob";
}

// What the stats view counts: every ray's primary steps, summed.
uint64_t total_steps(const Scene& s, const render::KnobChoice& choice) {
  render::RenderSettings st = render::knob_settings(s, {}, choice);
  st.view = render::View::Stats;
  st.aa = 1;
  return render::stats_of(cpu_image(s, st, 32, 24).rgba).total_steps;
}

TEST(Knobs, RelaxationAndThePresetsChangeTheStepsTaken) {
  Compilation c = compile_ok(kScene);
  const Scene& s = *c.scene;
  const render::Knob *relax = render::find_knob("relax"), *march = render::find_knob("march");
  uint64_t plain = total_steps(s, {.quality = std::nullopt, .sets = {{relax, 1}}});
  uint64_t relaxed = total_steps(s, {.quality = std::nullopt, .sets = {{march, 0}, {relax, 1.6}}});
  uint64_t by_default = total_steps(s, {});
  EXPECT_LT(relaxed, plain) << "over-relaxation takes fewer steps";
  EXPECT_LT(by_default, relaxed) << "the accelerated march (the default) takes fewer still";
  uint64_t draft = total_steps(s, {.quality = Quality::Draft, .sets = {}});
  uint64_t high = total_steps(s, {.quality = Quality::High, .sets = {}});
  std::printf("primary steps over 32x24: draft %llu, default %llu, high %llu, plain %llu, relax 1.6 %llu\n",
              static_cast<unsigned long long>(draft), static_cast<unsigned long long>(by_default),
              static_cast<unsigned long long>(high), static_cast<unsigned long long>(plain),
              static_cast<unsigned long long>(relaxed));
  EXPECT_LT(draft, by_default);
  EXPECT_LT(by_default, high);
}

TEST(Knobs, GpuFewStepsRunOutOfSteps) {
  REQUIRE_RENDER_GL();
  Compilation c = compile_ok(kScene);
  size_t by_default = out_of_steps(*c.scene, {}, true);
  size_t few = out_of_steps(*c.scene, {.quality = std::nullopt, .sets = {{render::find_knob("steps"), 4}}}, true);
  EXPECT_GT(few, by_default);
  EXPECT_LT(out_of_steps(*c.scene, {.quality = Quality::High, .sets = {}}, true), few);
}

// Through the real binary: each knob by --set and by the render block draws
// the same picture, and (but for the knobs listed) another than the default.
TEST(KnobsCli, EveryKnobBySetEqualsTheBlockAndChangesThePicture) {
  TempDir d("every");
  write_file(d / "plain.sdf", kScene);
  auto draw = [&](const std::string& scene, const std::string& extra, const std::string& name) {
    std::string err;
    std::string out = d / name;
    int rc = run_sdfc("render " + scene + " --backend cpu --size 40x30 -o " + out + " " + extra, nullptr, &err);
    EXPECT_EQ(rc, 0) << extra << "\n" << err;
    return rc == 0 ? read_file(out) : std::string();
  };
  std::string plain = draw(d / "plain.sdf", "", "plain.png");
  // Not seen in the picture: relax and march (their fallback keeps the
  // surface where plain tracing finds it: only the steps change), lipschitz
  // (every step d / 3 finds the same surface), octaves and lod (no fbm here).
  const std::set<std::string> unseen = {"relax", "march", "lipschitz", "octaves", "lod"};
  for (const Knob& k : render::knobs()) {
    std::string n = k.name;
    // every ray is longer than hit_floor's default here: a floor it shows
    std::string v = n == "hit_floor" ? "20" : number_text(other_value(k));
    write_file(d / (n + ".sdf"), std::string(kScene) + "render { " + n + " = " + v + " }\n");
    std::string by_block = draw(d / (n + ".sdf"), "", n + "_block.png");
    std::string by_set = draw(d / "plain.sdf", "--set render." + n + "=" + v, n + "_set.png");
    EXPECT_TRUE(by_block == by_set) << n << " = " << v << ": the block and --set draw different pictures";
    if (!unseen.count(n)) {
      EXPECT_FALSE(by_set == plain) << n << " = " << v << " changes nothing";
    }
  }
}

TEST(KnobsCli, BadKnobsAndPresetsAreUsageErrors) {
  TempDir d("bad");
  write_file(d / "s.sdf", "param k = 1 in [0, 2]\nscene = sphere(k)\n");
  std::string r = "render " + (d / "s.sdf") + " -o " + (d / "x.png") + " --size 8x8 ";
  auto expect_usage = [](const std::string& args, const std::string& says) {
    std::string err;
    EXPECT_EQ(run_sdfc(args, nullptr, &err), 2) << args << "\n" << err;
    EXPECT_NE(err.find(says), std::string::npos) << args << "\n" << err;
  };
  expect_usage(r + "--set render.stpes=4", "--set render.stpes=4: there is no render knob 'stpes' (did you mean 'render.steps'?)");
  expect_usage(r + "--set render.steps=0", "render.steps must be a whole number in [1, 4096], got 0");
  expect_usage(r + "--set render.steps=lots", "--set render.steps=lots: ");
  expect_usage(r + "--set render.steps=", "--set render.steps=: ");
  expect_usage(r + "--set render.hit=1e999", "--set render.hit=1e999: ");
  expect_usage(r + "--quality best", "--quality must be draft, default, high or reference, got 'best'");
  expect_usage(r + "--quality reference --backend osmesa", "--quality reference renders with the CPU renderer");
  expect_usage(r + "--quality reference --backend gl", "--backend must be");
  expect_usage(r + "--set kk=1", "the scene has no param 'kk' (did you mean 'k'?)");
  std::string t = "trace " + (d / "s.sdf") + " --pixel 1,1 --size 8x8 ";
  expect_usage(t + "--set render.ao=2", "render.ao must be 0 or 1, got 2");
  expect_usage(t + "--quality fast", "--quality must be");
  EXPECT_FALSE(std::filesystem::exists(d / "x.png"));
  // good ones pass, params and knobs together
  EXPECT_EQ(run_sdfc(r + "--backend cpu --set k=0.5 --set render.steps=64 --quality draft"), 0);
  EXPECT_EQ(run_sdfc(r + "--quality reference"), 0) << "reference picks the cpu backend";
  EXPECT_EQ(run_sdfc(t + "--quality high --set render.normal_taps=4"), 0);
}

TEST(KnobsCli, KnobsListsEveryKnobWithEachPresetsValue) {
  std::string out;
  ASSERT_EQ(run_sdfc("knobs", &out), 0);
  for (const Knob& k : render::knobs()) {
    std::string row = "| render." + std::string(k.name) + " | ";
    size_t at = out.find(row);
    ASSERT_NE(at, std::string::npos) << k.name;
    std::string line = out.substr(at, out.find('\n', at) - at);
    EXPECT_NE(line.find(" | " + render::format_knob_value(k, k.default_value()) + " | "), std::string::npos) << line;
    EXPECT_NE(line.find(k.help()), std::string::npos) << line;
    if (k.preset) {
      std::string reference = render::format_knob_value(k, k.quality[static_cast<size_t>(Quality::Reference)]);
      EXPECT_NE(line.find(" | " + reference + " | "), std::string::npos) << line;
    }
  }
}

// docs/rendering.md is true to the knob table: its table has the columns of
// `sdfc knobs`, a row for every knob with the same cells (kind, range,
// default, the presets' values, what it does), no row for a knob that does
// not exist, and no second listing of the render block; the other blocks'
// entries are listed as blocks.cpp describes them.
TEST(KnobsDoc, RenderingMdHasEveryKnobAsTheCodeHasIt) {
  std::string doc = read_file(source_dir() + "/docs/rendering.md");
  std::string table = render::knob_table();
  std::string header = table.substr(0, table.find('\n'));
  EXPECT_NE(doc.find("\n" + header + "\n"), std::string::npos) << "docs/rendering.md lacks the knob table's header " << header;
  std::vector<std::string> columns = cells(header);
  std::map<std::string, std::vector<std::string>> documented;
  for (const std::vector<std::string>& row : knob_rows(doc)) {
    std::string name = row[0];
    EXPECT_NE(render::find_knob(name.substr(7)), nullptr) << "docs/rendering.md has a row for " << name << ", which is no knob";
    EXPECT_TRUE(documented.emplace(name, row).second) << "docs/rendering.md has two rows for " << name;
  }
  std::vector<std::vector<std::string>> code = knob_rows(table);
  ASSERT_EQ(code.size(), render::knobs().size());
  for (const std::vector<std::string>& row : code) {
    auto it = documented.find(row[0]);
    if (it == documented.end()) {
      ADD_FAILURE() << "docs/rendering.md has no row for " << row[0];
      continue;
    }
    ASSERT_EQ(it->second.size(), columns.size()) << row[0] << ": a row of another table";
    for (size_t i = 1; i < columns.size(); ++i)
      EXPECT_EQ(it->second[i], row[i]) << row[0] << ": the " << columns[i] << " in docs/rendering.md is not the code's";
  }
  // the render block once: no listing line of a render entry ("  steps: int ... (constant) -- ...")
  std::istringstream in(doc);
  for (std::string line; std::getline(in, line);)
    EXPECT_EQ(line.find(" (constant) -- "), std::string::npos) << "a second listing of the render block: " << line;
  for (const EntryDecl& e : block_entries())
    if (e.block != BlockKind::Render)
      EXPECT_NE(doc.find("\n  " + describe(e) + "\n"), std::string::npos) << "docs/rendering.md lists " << e.name << " otherwise";
}

}  // namespace
}  // namespace sdf::test
