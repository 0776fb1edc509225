// Fuzz target: the generated-scene differential. The input's bytes are the
// choices of the scene grammar (tests/unit/scene_gen.h), so every input is a
// well-formed scene; one that checks is evaluated by the float and the double
// interpreter and the probe shader on llvmpipe at 32 points, and, when the
// first byte is a multiple of 8, drawn by the CPU renderer and the shader
// (tests/unit/scene_diff.h says what agreeing means; here the same count of
// non-finite pixels, as arbitrary scenes leave the GPU domains). A disagreement aborts
// with the scene's text. Run it with -detect_leaks=0 (Mesa's threads, as for
// the GL tests: tests/README.md).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "../unit/scene_diff.h"
#include "../unit/scene_gen.h"
#include "compile.h"
#include "gl_context.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static std::string why;
  static std::unique_ptr<sdf::gl::Context> ctx = sdf::gl::make_context(sdf::gl::Backend::Auto, why);
  if (!ctx) {
    std::fprintf(stderr, "no GL context: %s\n", why.c_str());
    std::abort();
  }
  size_t at = 0;
  sdf::test::SceneGen gen([&]() -> uint32_t { return at < size ? data[at++] : 0; });
  std::string text = gen.scene();
  sdf::Compilation c = sdf::compile("generated.sdf", text);
  if (!c.scene) return 0;
  static const sdf::test::Points3 points = sdf::test::differential_points();
  std::string bad = sdf::test::interpreter_disagreement(*c.scene, points);
  if (bad.empty()) bad = sdf::test::probe_disagreement(*ctx, *c.scene, points);
  if (bad.empty() && size > 0 && data[0] % 8 == 0) bad = sdf::test::render_disagreement(*ctx, *c.scene, false);
  if (!bad.empty()) {
    std::fprintf(stderr, "%s\n%s", bad.c_str(), text.c_str());
    std::abort();
  }
  return 0;
}
