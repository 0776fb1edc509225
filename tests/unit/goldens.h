// The examples with whole-output goldens: tests/golden/NAME.ir (the IR dump,
// examples_test.cpp) and tests/golden/NAME.frag (the scene's part of the
// render shader, glsl_test.cpp). A few small ones, so that a change to the
// lowering or the emitter shows as a diff a reviewer reads; between them
// they hold a single distance with per-frame material roots (arms), a param
// uniform, a twist and a checkered material field (twisted_column), painted
// fields in a smooth subtract (field), two lights over a small loop
// (soft_shadows), a repeat with detail under a param (columns_detail) and
// turned shapes in a union of four materials (combination). What the larger examples'
// shaders must hold is pinned by `// glsl-contains:` and `// ir-contains:`
// lines in tests/lang/emit (tests/README.md). Every example, golden or not,
// still checks, validates and agrees in float and double.
#pragma once
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "test_util.h"

namespace sdf::test {

inline constexpr std::array<const char*, 6> kGoldenExamples = {
    "arms", "columns_detail", "combination", "field", "soft_shadows", "twisted_column"};

// Their paths, examples/NAME.sdf.
inline std::vector<std::filesystem::path> golden_examples() {
  std::vector<std::filesystem::path> out;
  for (const char* name : kGoldenExamples)
    out.push_back(std::filesystem::path(source_dir()) / "examples" / (std::string(name) + ".sdf"));
  return out;
}

}  // namespace sdf::test
