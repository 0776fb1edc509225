// The AST dump: one node per line, indented two spaces per level, each with
// its line:col, so a diff points at the construct that changed.
#include <charconv>
#include <string>

#include "ast.h"

namespace sdf::ast {
namespace {

class Dumper {
 public:
  explicit Dumper(const Source& src) : src_(src) {}

  void line(int indent, const std::string& text, Span span) {
    // a node from an imported file names the file: @lib.sdf:3:1
    size_t file = src_.file_index(span.begin);
    std::string where = file == 0 ? "" : src_.file(file).name() + ":";
    LineCol lc = src_.line_col(span.begin);
    out_ += std::string(static_cast<size_t>(indent) * 2, ' ') + text + " @" + where + std::to_string(lc.line) + ":" +
            std::to_string(lc.col) + "\n";
  }

  void expr(const Expr& e, int indent) {
    switch (e.kind) {
      case ExprKind::Number: line(indent, "number " + number_text(e.number), e.span); break;
      case ExprKind::Name: line(indent, "name " + e.name, e.span); break;
      case ExprKind::Unary: line(indent, std::string("unary ") + op_spelling(e.op), e.span); break;
      case ExprKind::Binary: line(indent, std::string("binary ") + op_spelling(e.op), e.span); break;
      case ExprKind::Call: line(indent, "call " + e.name, e.span); break;
      case ExprKind::Swizzle: line(indent, "swizzle ." + e.name, e.span); break;
      case ExprKind::Block: line(indent, "block", e.span); break;
      case ExprKind::For: line(indent, "for " + e.name, e.span); break;
      case ExprKind::If: line(indent, "if", e.span); break;
      case ExprKind::Iterate:
        line(indent, "iterate " + e.name + (e.op == 'u' ? " until" : e.op == 'w' ? " while" : ""), e.span);
        break;
    }
    for (const Let& l : e.lets) {
      line(indent + 1, (l.fixed ? "fix " : "let ") + l.name, l.name_span);
      expr(*l.value, indent + 2);
    }
    for (const Arg& a : e.args) {
      if (!a.name.empty()) {
        line(indent + 1, "arg " + a.name, a.name_span);
        expr(*a.value, indent + 2);
      } else {
        expr(*a.value, indent + 1);
      }
    }
    for (const Let& l : e.steps) {
      line(indent + 1, (l.assign ? "set " : "let ") + l.name, l.name_span);
      expr(*l.value, indent + 2);
    }
    if (e.body) expr(*e.body, indent + 1);
  }

  void stmt(const Stmt& s) {
    switch (s.kind) {
      case StmtKind::Param:
        line(0, "param " + s.name, s.span);
        expr(*s.value, 1);
        expr(*s.lo, 1);
        expr(*s.hi, 1);
        break;
      case StmtKind::Fn: {
        std::string sig = "fn " + s.name + "(";
        for (size_t i = 0; i < s.params.size(); ++i) sig += (i ? ", " : "") + s.params[i].name;
        line(0, sig + ")", s.span);
        for (const FnParam& p : s.params)
          if (p.default_value) {
            line(1, "default " + p.name, p.span);
            expr(*p.default_value, 2);
          }
        expr(*s.value, 1);
        break;
      }
      case StmtKind::Let: line(0, (s.fixed ? "fix " : "let ") + s.name, s.span); expr(*s.value, 1); break;
      case StmtKind::Scene: line(0, "scene", s.span); expr(*s.value, 1); break;
      case StmtKind::Import: line(0, "import \"" + s.name + "\"", s.span); break;
      case StmtKind::Block:
        line(0, s.name + (s.label.empty() ? "" : " " + s.label), s.span);
        for (const Let& e : s.entries) {
          line(1, "entry " + e.name, e.name_span);
          expr(*e.value, 2);
        }
        break;
    }
  }

  std::string out_;

 private:
  const Source& src_;
};

}  // namespace

std::string dump(const Program& prog, const Source& src) {
  Dumper d(src);
  for (const Stmt& s : prog.stmts) d.stmt(s);
  return d.out_;
}

}  // namespace sdf::ast
