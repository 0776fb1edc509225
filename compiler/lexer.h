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
  Eof, Newline, Number, Ident,
  LParen, RParen, LBrace, RBrace, LBracket, RBracket,
  Comma, Colon, Semicolon, Assign, Plus, Minus, Star, Slash, Dot, DotDot,
  KwLet, KwFn, KwParam, KwIn, KwFor, KwScene, KwCamera, KwLight, KwMaterial, KwBackground, KwRender, KwFix,
};

const char* tok_name(Tok t);  // "')'", "a number", ...

struct Token {
  Tok kind;
  Span span;
  std::string_view text;
  double number = 0;  // for Number
};

struct LexLimits {
  size_t max_token_length = 256;
};

std::vector<Token> lex(const Source& src, DiagSink& sink, LexLimits limits = {});

}  // namespace sdf
