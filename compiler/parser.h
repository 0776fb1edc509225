// Parser: tokens -> syntax tree.
//
// A recursive-descent parser with one function per rule of grammar/sdf.ebnf.
// Syntax errors go to the sink; the parser resynchronises at the next
// statement so one mistake gives one error. Nesting deeper than
// ParseLimits::max_depth is an error (E0202), never a stack overflow.
#pragma once
#include <vector>

#include "ast.h"
#include "diagnostics.h"
#include "lexer.h"

namespace sdf {

struct ParseLimits {
  int max_depth = 256;
};

ast::Program parse(const std::vector<Token>& tokens, DiagSink& sink, ParseLimits limits = {});

}  // namespace sdf
