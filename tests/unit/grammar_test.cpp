// The grammar is a document: every rule of grammar/sdf.ebnf has its parser
// function, which carries the rule as a comment, and vice versa.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "test_util.h"

namespace sdf::test {
namespace {

std::set<std::string> rules_in(const std::string& text, const std::regex& re) {
  std::set<std::string> out;
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) out.insert((*it)[1]);
  return out;
}

TEST(Grammar, EveryRuleHasItsParserFunction) {
  std::string ebnf = read_file(source_dir() + "/grammar/sdf.ebnf");
  std::string parser = read_file(source_dir() + "/compiler/parser.cpp");
  auto rules = rules_in(ebnf, std::regex(R"(^([a-z_]+)\s+=)", std::regex::multiline));
  auto commented = rules_in(parser, std::regex(R"(// ([a-z_]+) = )"));
  ASSERT_GE(rules.size(), 20u);
  EXPECT_EQ(rules, commented);
}

TEST(Grammar, ParserCommentsQuoteTheRulesVerbatim) {
  std::string ebnf = read_file(source_dir() + "/grammar/sdf.ebnf");
  std::string parser = read_file(source_dir() + "/compiler/parser.cpp");
  std::regex rule(R"(^([a-z_]+\s+=.*;)\s*$)", std::regex::multiline);
  for (std::sregex_iterator it(ebnf.begin(), ebnf.end(), rule), end; it != end; ++it) {
    std::string text = std::regex_replace(std::string((*it)[1]), std::regex(R"(\s+)"), " ");
    std::string flat = std::regex_replace(parser, std::regex(R"([ ]+)"), " ");
    EXPECT_NE(flat.find("// " + text), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace sdf::test
