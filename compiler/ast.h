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
  bool assign = false;  // a line of an iterate's body: a new value of a state variable
  bool fixed = false;   // `fix NAME = ...`: evaluated where its scope is entered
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
  If,       // args[0] (condition), args[1] (then), args[2] (else)
  // lets (the state variables and their initial values), name (loop
  // variable), name_span, args[0] (from), args[1] (to), args[2] (the exit
  // condition, when op is 'u' for until or 'w' for while), steps (the body's
  // lines, in order), body (the value, an expression of the final state)
  Iterate,
};

// The operator chars of Unary and Binary: + - * / as written; comparisons
// '<' '>' and 'l' (<=), 'g' (>=), 'e' (==), 'n' (!=); '&' (and), '|' (or),
// '!' (not).
inline const char* op_spelling(char op) {
  switch (op) {
    case 'l': return "<=";
    case 'g': return ">=";
    case 'e': return "==";
    case 'n': return "!=";
    case '&': return "and";
    case '|': return "or";
    case '!': return "not";
    case '<': return "<";
    case '>': return ">";
    case '+': return "+";
    case '-': return "-";
    case '*': return "*";
    case '/': return "/";
    default: return "?";
  }
}

struct Expr {
  ExprKind kind;
  Span span;
  double number = 0;
  char op = 0;
  std::string name;
  Span name_span;
  std::vector<Arg> args;
  std::vector<Let> lets;
  std::vector<Let> steps;  // Iterate: the body's lets and assignments
  ExprPtr body;
  int depth = 1;  // height of this subtree, bounded by the parser's nesting limit
};

struct FnParam {
  std::string name;
  Span span;
  ExprPtr default_value;  // may be null
};

// Import: name is the path as written (between the quotes), name_span the
// string's span. The import loader (import.h) replaces each import with the
// definitions it brings before the checker sees the program.
enum class StmtKind { Param, Fn, Let, Scene, Block, Import };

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
