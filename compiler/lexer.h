// Lexer: source text -> tokens.
//
// Takes a Source whose text is valid UTF-8 (see first_invalid_utf8); gives the
// whole token list at once, ending in Eof, with NEWLINE separators inserted by
// the rule in grammar/sdf.ebnf. Lexical errors go to the sink and the bad
// characters are skipped, so the parser still sees a sensible stream.
#pragma once
#include <string_view>
#include <vector>

#include "diagnostics.h"
#include "source.h"

namespace sdf {

enum class Tok {
  Eof, Newline, Number, Ident, String,
  LParen, RParen, LBrace, RBrace, LBracket, RBracket,
  Comma, Colon, Semicolon, Assign, Plus, Minus, Star, Slash, Dot, DotDot,
  KwLet, KwFn, KwParam, KwIn, KwFor, KwScene, KwCamera, KwLight, KwMaterial, KwBackground, KwRender, KwFix,
  KwImport,
  // conditions
  Less, LessEq, Greater, GreaterEq, EqEq, NotEq, KwAnd, KwOr, KwNot, KwIf, KwThen, KwElse,
  Arrow,  // "->": before an iterate's value
};

const char* tok_name(Tok t);  // "')'", "a number", ...
// The reserved words, in the lexer's table order ("let", "fn", ...): what the
// editor grammar (editors/tmlanguage.h) highlights as keywords.
std::vector<std::string_view> keyword_texts();

struct Token {
  Tok kind;
  Span span;
  std::string_view text;
  double number = 0;  // for Number
};

// A String token's text holds its quotes; this is what lies between them.
// There are no escapes: a string is the bytes between two '"' on one line,
// with no '\\' and no control character in between (so a path reads as
// written).
std::string_view string_value(const Token& t);

struct LexLimits {
  size_t max_token_length = 256;
};

// Lexes the main file of src.
std::vector<Token> lex(const Source& src, DiagSink& sink, LexLimits limits = {});
// Lexes one file's text; spans are offsets in that text (an imported file's
// tokens are moved to its base by the import loader).
std::vector<Token> lex(std::string_view text, DiagSink& sink, LexLimits limits = {});

}  // namespace sdf
