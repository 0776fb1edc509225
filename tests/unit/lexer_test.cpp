#include <gtest/gtest.h>

#include "lexer.h"

namespace sdf {
namespace {

std::vector<Tok> kinds(const std::string& text, DiagSink* out = nullptr) {
  Source src("t.sdf", text);
  DiagSink sink;
  std::vector<Tok> k;
  for (const Token& t : lex(src, sink)) k.push_back(t.kind);
  if (out) *out = sink;
  return k;
}

TEST(Lexer, NumbersAndRanges) {
  Source src("t.sdf", "0..6 .5 1. 2e3 1.5e-2");
  DiagSink sink;
  auto toks = lex(src, sink);
  ASSERT_FALSE(sink.has_errors());
  ASSERT_EQ(toks.size(), 8u);
  EXPECT_EQ(toks[0].number, 0);
  EXPECT_EQ(toks[1].kind, Tok::DotDot);
  EXPECT_EQ(toks[2].number, 6);
  EXPECT_EQ(toks[3].number, 0.5);
  EXPECT_EQ(toks[4].number, 1.0);
  EXPECT_EQ(toks[5].number, 2000);
  EXPECT_DOUBLE_EQ(toks[6].number, 0.015);
}

TEST(Lexer, NewlinesSeparateOnlyAfterAnExpressionOutsideParens) {
  using T = Tok;
  EXPECT_EQ(kinds("a\nb"), (std::vector<T>{T::Ident, T::Newline, T::Ident, T::Eof}));
  EXPECT_EQ(kinds("a +\nb"), (std::vector<T>{T::Ident, T::Plus, T::Ident, T::Eof}));
  EXPECT_EQ(kinds("f(a\n,b)"), (std::vector<T>{T::Ident, T::LParen, T::Ident, T::Comma, T::Ident, T::RParen, T::Eof}));
  EXPECT_EQ(kinds("f({a\nb})"),
            (std::vector<T>{T::Ident, T::LParen, T::LBrace, T::Ident, T::Newline, T::Ident, T::RBrace, T::RParen, T::Eof}));
  EXPECT_EQ(kinds("a /* x\n y */ b"), (std::vector<T>{T::Ident, T::Newline, T::Ident, T::Eof}));
}

TEST(Lexer, KeywordsAndComments) {
  using T = Tok;
  EXPECT_EQ(kinds("let fn param in for scene // let\n"),
            (std::vector<T>{T::KwLet, T::KwFn, T::KwParam, T::KwIn, T::KwFor, T::KwScene, T::Eof}));
}

TEST(Lexer, ErrorsCarryTheirSpan) {
  DiagSink sink;
  kinds("a $ b", &sink);
  ASSERT_EQ(sink.all().size(), 1u);
  EXPECT_EQ(sink.all()[0].id, DiagId::E0101);
  EXPECT_EQ(sink.all()[0].span.begin, 2u);
  EXPECT_EQ(sink.all()[0].span.end, 3u);
}

TEST(Lexer, NumberOutOfFloatRange) {
  DiagSink sink;
  kinds("1e39 3e38", &sink);
  ASSERT_EQ(sink.all().size(), 1u);
  EXPECT_EQ(sink.all()[0].id, DiagId::E0104);
}

}  // namespace
}  // namespace sdf
