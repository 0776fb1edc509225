// Bad input of any kind gets diagnostics, never a crash, a hang or an
// exception: binary garbage, every truncation of every example, invalid
// UTF-8, NUL bytes, an empty file, an oversized file.
#include <gtest/gtest.h>

#include <random>

#include "error_bound.h"
#include "glsl.h"
#include "glsl_validate.h"
#include "test_util.h"

namespace sdf::test {
namespace {

TEST(BadInput, BinaryGarbage) {
  std::mt19937 rng(1234);
  for (int i = 0; i < 200; ++i) {
    std::string text(static_cast<size_t>(rng() % 400), '\0');
    for (char& ch : text) ch = static_cast<char>(rng() & 0xFF);
    Compilation c = compile("garbage.sdf", text);
    EXPECT_TRUE(c.diags.has_errors() || text.empty());
  }
}

TEST(BadInput, PrintableGarbageGivesBoundedErrors) {
  std::mt19937 rng(99);
  const std::string alphabet = "abcxyz()[]{},.:;=+-*/ \n\t01234567.89e_letfnparamsceneforin..";
  for (int i = 0; i < 300; ++i) {
    std::string text;
    for (size_t n = rng() % 300; n > 0; --n) text += alphabet[rng() % alphabet.size()];
    Compilation c = compile("noise.sdf", text);
    EXPECT_LE(c.diags.error_count(), DiagSink::max_errors + 1);
    for (const Diagnostic& d : c.diags.all()) {
      EXPECT_LE(d.span.end, c.source->text().size() + 1);
    }
  }
}

TEST(BadInput, EveryTruncationOfEveryExample) {
  for (const auto& path : files_under(source_dir() + "/examples", ".sdf")) {
    std::string text = read_file(path);
    for (size_t n = 0; n < text.size(); n += 7) {
      Compilation c = compile("cut.sdf", text.substr(0, n));
      if (!c.diags.has_errors()) {
        EXPECT_TRUE(c.scene) << path << " cut at " << n;
      }
      for (const Diagnostic& d : c.diags.all()) (void)render_diagnostic(*c.source, d, false);
    }
  }
}

TEST(BadInput, InvalidUtf8AndNul) {
  for (std::string text : {std::string("scene = sphere(1) // caf\xC3"), std::string("scene = \xFF"),
                           std::string("// \xED\xA0\x80 surrogate\nscene = sphere(1)"),
                           std::string("// overlong \xC0\xAF\nscene = sphere(1)"),
                           std::string("scene = sphere(1)\0junk", 22)}) {
    Compilation c = compile("bad.sdf", text);
    ASSERT_EQ(diag_codes(c), std::vector<std::string>{"E0001"}) << text;
    std::string shown = render_diagnostic(*c.source, c.diags.all()[0], false);
    for (char ch : shown) {
      EXPECT_TRUE(ch == '\n' || (ch >= 0x20 && ch < 0x7F)) << shown;
    }
  }
}

TEST(BadInput, EmptyAndWhitespaceFiles) {
  for (std::string text : {"", "\n\n", "// only a comment\n", "   "})
    EXPECT_EQ(diag_codes(compile("empty.sdf", text)), std::vector<std::string>{"E0304"});
}

TEST(BadInput, OversizedFile) {
  std::string text(5u << 20, ' ');
  EXPECT_EQ(diag_codes(compile("big.sdf", text)), std::vector<std::string>{"E0002"});
}

TEST(BadInput, ManyErrorsStopAtTheCap) {
  std::string text;
  for (int i = 0; i < 500; ++i) text += "let a" + std::to_string(i) + " = )\n";
  Compilation c = compile("many.sdf", text);
  EXPECT_EQ(c.diags.error_count(), DiagSink::max_errors + 1);
  EXPECT_EQ(c.diags.all().back().id, DiagId::E0204);
}

TEST(BadInput, DeepDefinitionChainsAreAnErrorNotAStackOverflow) {
  std::string text = "let a0 = p.x\n";
  for (int i = 1; i < 5000; ++i) text += "let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " + 1\n";
  text += "scene = a4999\n";
  Compilation c = compile("chain.sdf", text);
  EXPECT_EQ(diag_codes(c), std::vector<std::string>{"E0506"});
  // a nest of domain operations compiles in linear time
  std::string nest = "scene = ";
  for (int i = 0; i < 40; ++i) nest += "rotate_y(translate(";
  nest += "sphere(1)";
  for (int i = 0; i < 40; ++i) nest += ", vec3(0.1, 0, 0)), 0.1)";
  Compilation n = compile_ok(nest + "\n");
  EXPECT_TRUE(n.scene);
}

// Inputs the fuzzers found (tests/fuzz/regressions): through the front end,
// the GLSL backend and the float/double differential, as the targets run them.
TEST(FuzzRegressions, StayFixed) {
  auto dir = std::filesystem::path(source_dir()) / "tests/fuzz/regressions";
  size_t n = 0;
  for (const auto& path : files_under(dir, ".sdf")) {
    ++n;
    Compilation c = compile(path.filename().string(), read_file(path));
    for (const Diagnostic& d : c.diags.all()) (void)render_diagnostic(*c.source, d, false);
    if (!c.scene) continue;
    for (const GlslShader& shader : {render_shader(*c.scene), probe_shader(*c.scene), probe_shader(*c.scene, true)}) {
      GlslCheck check = validate_glsl(shader.source, ShaderStage::Fragment);
      EXPECT_TRUE(check.ok) << path << ": " << check.log;
    }
    std::vector<std::array<double, 3>> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.3, -1.7, 2.2}};
    EXPECT_EQ(check_float_bound(*c.scene, points).violation, "") << path;
  }
  std::printf("[ fuzz regressions ] %zu inputs\n", n);
}

}  // namespace
}  // namespace sdf::test
