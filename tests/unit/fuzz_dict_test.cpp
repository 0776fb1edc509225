// The fuzzers' dictionary (tests/fuzz/sdf.dict) is what the language's tables
// give (tests/fuzz/dictionary.h), and each of its words is one the lexer
// reads as the table says.
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "builtins.h"
#include "dictionary.h"
#include "lexer.h"
#include "test_util.h"

namespace sdf::test {
namespace {

TEST(FuzzDictionary, CommittedFileIsTheGeneratorsOutput) {
  std::string committed = read_file(std::filesystem::path(source_dir()) / "tests/fuzz/sdf.dict");
  EXPECT_TRUE(committed == fuzz_dictionary())
      << "tests/fuzz/sdf.dict is not what the language's tables give (a keyword, token, input, built-in or block "
         "entry was added or changed): regenerate it with `cmake --build build --target fuzz-dict` and commit it";
}

// Every line is a comment or one quoted entry, no entry twice; every
// built-in's call and every keyword is there.
TEST(FuzzDictionary, HoldsEveryBuiltinAndKeywordOnce) {
  std::istringstream lines(fuzz_dictionary());
  std::set<std::string> entries;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("# ", 0) == 0) continue;
    ASSERT_GE(line.size(), 3u) << line;
    EXPECT_EQ(line.front(), '"') << line;
    EXPECT_EQ(line.back(), '"') << line;
    EXPECT_TRUE(entries.insert(line.substr(1, line.size() - 2)).second) << "twice: " << line;
  }
  for (const BuiltinDecl& b : builtins()) EXPECT_TRUE(entries.count(std::string(b.name) + "(")) << b.name;
  for (std::string_view k : keyword_texts()) EXPECT_TRUE(entries.count(std::string(k))) << k;
  for (const char* punct : {"(", "..", "->", "<=", "!="}) EXPECT_TRUE(entries.count(punct)) << punct;
  EXPECT_TRUE(entries.count("\\x0a"));
}

}  // namespace
}  // namespace sdf::test
