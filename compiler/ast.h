// Syntax tree: what the user wrote, with a span on every node.
//
// Made by the parser, read by the checker. Names are not resolved here and no
// node carries a type: the checker produces the IR from this tree.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "source.h"

namespace sdf::ast {

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

// let (lazy: evaluated where it is used, at that point) or fix (evaluated
// once where its scope is entered, then fixed across domain operations).
struct Let {
  std::string name;
  Span name_span;
  ExprPtr value;
  bool fixed = false;
};

// An argument of a call: positional (empty name), named (`k: 0.1`) or a for
// loop standing for one argument per trip (`for_loop` set).
struct Arg {
  std::string name;
  Span name_span;
  ExprPtr value;
  bool is_for = false;
};

enum class ExprKind {
  Number,   // number
  Name,     // name
  Unary,    // op, args[0]
  Binary,   // op, args[0], args[1]
  Call,     // name (callee), name_span, args
  Swizzle,  // name (components), name_span, args[0]
  Block,    // lets, body
  For,      // name (variable), name_span, args[0] (from), args[1] (to), body (a Block)
};

struct Expr {
  ExprKind kind;
  Span span;
  double number = 0;
  char op = 0;
  std::string name;
  Span name_span;
  std::vector<Arg> args;
  std::vector<Let> lets;
  ExprPtr body;
  int depth = 1;  // height of this subtree, bounded by the parser's nesting limit
};

struct FnParam {
  std::string name;
  Span span;
  ExprPtr default_value;  // may be null
};

enum class StmtKind { Param, Fn, Let, Scene, Block };

struct Stmt {
  StmtKind kind;
  Span span;
  std::string name = {};        // param/fn/let name; the keyword of a settings block ("camera", ...)
  Span name_span = {};
  ExprPtr value = {};           // param default, fn body, let value, scene field
  ExprPtr lo = {}, hi = {};     // param range
  std::vector<FnParam> params = {};  // fn parameters
  std::vector<Let> entries = {};     // a settings block's entries
  std::string label = {};            // a settings block's name (material) or label (light); may be empty
  Span label_span = {};
  bool fixed = false;                // a let written 'fix'
};

struct Program {
  std::vector<Stmt> stmts;
};

// A readable dump, one node per line, indented by depth.
std::string dump(const Program& prog, const Source& src);

}  // namespace sdf::ast
