// The fuzzers' dictionary: the language's tables -> tests/fuzz/sdf.dict.
//
// Reads the tables the compiler itself uses: the lexer's keywords and
// punctuation (lexer.h), the checker's input names (checker.h), the
// built-ins with their parameters' names (builtins.h) and the settings
// blocks' entries (blocks.h); adds a few fixed seeds (whole statements,
// swizzles, comments, numbers at float's edges) that no table holds. Gives
// the dictionary as libFuzzer reads it (-dict=): one quoted entry a line,
// each once, in the order above, deterministic. The committed file is this
// function's output: tests/unit/fuzz_dict_test.cpp compares the two, so a
// new keyword, built-in or entry cannot be left out of the fuzzers' words
// (regenerate with `cmake --build build --target fuzz-dict`).
#pragma once
#include <string>

namespace sdf {

std::string fuzz_dictionary();

}  // namespace sdf
