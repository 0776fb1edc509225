// Every example checks cleanly, evaluates to finite distances in float and
// double that agree and dumps deterministically; the few of goldens.h match
// their golden IR dump (tests/golden/NAME.ir). Regenerate the goldens after
// an intended change with SDFC_UPDATE_GOLDEN=1.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <set>

#include "goldens.h"
#include "tape.h"
#include "test_util.h"

namespace sdf::test {
namespace {

class ExampleTest : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(ExampleTest, ChecksCleanly) {
  Compilation c = compile(GetParam().filename().string(), read_file(GetParam()));
  EXPECT_TRUE(c.diags.all().empty()) << (c.diags.all().empty() ? "" : render_diagnostic(*c.source, c.diags.all()[0], false));
  EXPECT_TRUE(c.scene);
}

TEST_P(ExampleTest, EvaluatesFiniteAndFloatAgreesWithDouble) {
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  Tape tape = make_tape(c.scene->ir, c.scene->distance());
  Evaluator<float> ef(tape);
  Evaluator<double> ed(tape);
  ef.set_params(c.scene->param_defaults());
  ed.set_params(c.scene->param_defaults());
  // the origin and the axes, where lengths vanish and atan2 meets (0, 0)
  for (auto [x, y, z] : {std::array<double, 3>{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}}) {
    ASSERT_TRUE(std::isfinite(ed.eval_one(x, y, z))) << x << " " << y << " " << z;
    ASSERT_TRUE(std::isfinite(ef.eval_one(float(x), float(y), float(z)))) << x << " " << y << " " << z;
  }
  double worst = 0;
  for (double x = -2; x <= 2; x += 0.23)
    for (double y = -2; y <= 2; y += 0.29)
      for (double z = -2; z <= 2; z += 0.31) {
        double d = ed.eval_one(x, y, z);
        float f = ef.eval_one(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
        ASSERT_TRUE(std::isfinite(d) && std::isfinite(f)) << x << " " << y << " " << z;
        worst = std::max(worst, std::fabs(f - d) / std::max(1.0, std::fabs(d)));
      }
  EXPECT_LT(worst, 1e-5);
  std::printf("[ largest float-double difference ] %s: %.3g\n", GetParam().filename().c_str(), worst);
}

// The examples with whole goldens (goldens.h).
class GoldenExample : public testing::TestWithParam<std::filesystem::path> {};

TEST_P(GoldenExample, MatchesItsGoldenIr) {
  Compilation c = compile_ok(read_file(GetParam()));
  ASSERT_TRUE(c.scene);
  std::string ir = dump_ir(c.scene->ir, c.scene->distance(), c.scene->param_names());
  auto golden = std::filesystem::path(source_dir()) / "tests/golden" / GetParam().filename().replace_extension(".ir");
  if (std::getenv("SDFC_UPDATE_GOLDEN")) write_file(golden, ir);
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " is missing; run with SDFC_UPDATE_GOLDEN=1";
  EXPECT_EQ(read_file(golden), ir) << "the IR of " << GetParam() << " changed; if intended, regenerate the goldens";
}

TEST_P(ExampleTest, DumpsAreDeterministic) {
  std::string text = read_file(GetParam());
  Compilation a = compile_ok(text), b = compile_ok(text);
  ASSERT_TRUE(a.scene && b.scene);
  EXPECT_EQ(dump_ir(a.scene->ir, a.scene->distance(), {}), dump_ir(b.scene->ir, b.scene->distance(), {}));
  EXPECT_EQ(dump_tape(make_tape(a.scene->ir, a.scene->distance()), {}), dump_tape(make_tape(b.scene->ir, b.scene->distance()), {}));
  EXPECT_EQ(ast::dump(a.program, *a.source), ast::dump(b.program, *b.source));
}

std::string name_of(const testing::TestParamInfo<std::filesystem::path>& info) {
  return info.param.stem().string();
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleTest, testing::ValuesIn(files_under(source_dir() + "/examples", ".sdf")),
                         name_of);
INSTANTIATE_TEST_SUITE_P(Examples, GoldenExample, testing::ValuesIn(golden_examples()), name_of);

// The golden folder holds the whole goldens of goldens.h and no other: an
// example taken off the list takes its goldens with it.
TEST(Examples, TheGoldensAreTheListedExamples) {
  std::set<std::string> want, got;
  for (const auto& e : golden_examples()) EXPECT_TRUE(std::filesystem::exists(e)) << e;
  for (const char* name : kGoldenExamples) {
    want.insert(std::string(name) + ".ir");
    want.insert(std::string(name) + ".frag");
  }
  for (const char* ext : {".ir", ".frag"})
    for (const auto& g : files_under(source_dir() + "/tests/golden", ext)) got.insert(g.filename().string());
  EXPECT_EQ(got, want);
}

// The gallery (examples/README.md, written by examples/gallery.sh) shows
// every example, with each of its "// gallery:" lines as an image that
// exists: a new example or a new line without a rerun of the gallery fails.
TEST(Examples, TheGalleryShowsEveryExample) {
  std::filesystem::path root(source_dir());
  std::string gallery = read_file(root / "examples/README.md");
  for (const auto& e : files_under(source_dir() + "/examples", ".sdf")) {
    std::string name = e.stem().string();
    EXPECT_NE(gallery.find("## `" + name + ".sdf`"), std::string::npos) << name << " is not in examples/README.md";
    std::string text = read_file(e);
    size_t lines = 0;
    for (size_t at = text.find("// gallery:"); at != std::string::npos; at = text.find("// gallery:", at + 1)) ++lines;
    size_t images = 0;
    for (size_t at = gallery.find("(../docs/gallery/" + name); at != std::string::npos;
         at = gallery.find("(../docs/gallery/" + name, at + 1)) {
      size_t end = gallery.find(')', at);
      std::string png = gallery.substr(at + 4, end - at - 4);  // docs/gallery/NAME....png
      std::string stem = std::filesystem::path(png).stem().string();
      if (stem != name && stem.rfind(name + "_", 0) != 0) continue;
      if (stem != name && std::filesystem::exists(root / "examples" / (stem + ".sdf"))) continue;  // another example
      ++images;
      EXPECT_TRUE(std::filesystem::exists(root / png)) << png;
    }
    EXPECT_EQ(images, std::max<size_t>(lines, 1)) << name << ": one image per gallery line";
  }
}

}  // namespace
}  // namespace sdf::test
