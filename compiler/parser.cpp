#include "parser.h"

#include <cstdio>
#include <string>

namespace sdf {
namespace {

using ast::Expr;
using ast::ExprKind;
using ast::ExprPtr;

struct ParseError {};  // unwinds to the statement loop, which resynchronises

class Parser {
 public:
  Parser(const std::vector<Token>& toks, DiagSink& sink, ParseLimits limits)
      : toks_(toks), sink_(sink), limits_(limits) {}

  // program = { separator } { statement { separator } } EOF ;
  ast::Program program() {
    ast::Program prog;
    skip_separators();
    while (!at(Tok::Eof) && !sink_.stopped()) {
      size_t start = pos_;
      try {
        prog.stmts.push_back(statement());
        if (!at(Tok::Eof) && !at(Tok::Newline) && !at(Tok::Semicolon))
          error_here("expected a line break or ';' after the statement, found " + std::string(tok_name(peek().kind)));
      } catch (ParseError&) {
        in_signs_ = false;
        synchronize();
        if (pos_ == start) advance();  // always make progress
      }
      skip_separators();
    }
    return prog;
  }

 private:
  // ---- token helpers ----
  const Token& peek(size_t ahead = 0) const {
    size_t i = pos_ + ahead;
    return i < toks_.size() ? toks_[i] : toks_.back();
  }
  bool at(Tok k) const { return peek().kind == k; }
  const Token& advance() {
    const Token& t = peek();
    if (pos_ + 1 < toks_.size()) ++pos_;
    return t;
  }
  bool accept(Tok k) {
    if (!at(k)) return false;
    advance();
    return true;
  }
  [[noreturn]] void error_here(const std::string& msg) {
    sink_.report(DiagId::E0201, peek().span, msg);
    throw ParseError{};
  }
  const Token& expect(Tok k, const char* context) {
    if (!at(k))
      error_here(std::string("expected ") + tok_name(k) + " " + context + ", found " + tok_name(peek().kind));
    return advance();
  }

  // separator = NEWLINE | ";" ;
  void skip_separators() {
    while (at(Tok::Newline) || at(Tok::Semicolon)) advance();
  }

  // Skips to the next statement: past a separator outside any bracket opened
  // since the error, or to a keyword that only starts statements.
  void synchronize() {
    int depth = 0;
    while (!at(Tok::Eof)) {
      Tok k = peek().kind;
      if (k == Tok::KwParam || k == Tok::KwFn || k == Tok::KwScene || k == Tok::KwCamera || k == Tok::KwLight ||
          k == Tok::KwMaterial || k == Tok::KwBackground || k == Tok::KwRender)
        return;
      if ((k == Tok::Newline || k == Tok::Semicolon) && depth <= 0) return;
      if (k == Tok::LParen || k == Tok::LBrace || k == Tok::LBracket) ++depth;
      if (k == Tok::RParen || k == Tok::RBrace || k == Tok::RBracket) --depth;
      advance();
    }
  }

  struct DepthGuard {
    Parser& p;
    explicit DepthGuard(Parser& parser) : p(parser) {
      if (++p.depth_ > p.limits_.max_depth) {
        p.sink_.report(DiagId::E0202, p.peek().span,
                       "expression nested too deeply: the nesting limit is " + std::to_string(p.limits_.max_depth));
        p.depth_ = 0;  // let the unwinding statement loop continue cleanly
        throw ParseError{};
      }
    }
    ~DepthGuard() { if (p.depth_ > 0) --p.depth_; }
  };

  ExprPtr node(ExprKind kind, Span span) {
    auto e = std::make_unique<Expr>();
    e->kind = kind;
    e->span = span;
    return e;
  }
  // Records a child's height and enforces the nesting limit on the tree
  // itself, so long left-leaning chains (1+1+1+...) are bounded too.
  void adopt_depth(Expr& parent, const Expr& child) {
    if (child.depth + 1 > parent.depth) parent.depth = child.depth + 1;
    if (parent.depth > limits_.max_depth) {
      sink_.report(DiagId::E0202, parent.span,
                   "expression nested too deeply: the nesting limit is " + std::to_string(limits_.max_depth) +
                       " levels, and each operator of a chain such as 'a + b + c' adds one");
      throw ParseError{};
    }
  }

  // A chain of one operator class (a sum, a product, a run of '.' or of
  // signs) is one level of the tree per operator, so the chain alone may hold
  // at most max_depth - 1 operators. Said as what it is, not as nesting.
  int max_chain() const { return limits_.max_depth - 1; }
  // what holds one %d, the count in the message ("a sum of more than %d terms").
  void count_link(int& ops, const char* what, int count, Span first, const Token& op) {
    if (++ops <= max_chain()) return;
    chain_too_long(what, count, first, op.span);
  }
  [[noreturn]] void chain_too_long(const char* what, int count, Span first, Span at) {
    char buf[64];
    std::snprintf(buf, sizeof buf, what, count);
    Diagnostic* d = sink_.report(DiagId::E0202, at,
                                 std::string(buf) + ": the limit on operator chains is " + std::to_string(max_chain()) +
                                     " operators");
    if (d) d->notes.push_back({first, "the chain starts here"});
    throw ParseError{};
  }

  // statement = param_decl | fn_decl | let_decl | scene_decl | settings_block ;
  ast::Stmt statement() {
    switch (peek().kind) {
      case Tok::KwParam: return param_decl();
      case Tok::KwFn: return fn_decl();
      case Tok::KwLet: case Tok::KwFix: {
        ast::Let let = let_decl();
        ast::Stmt s{.kind = ast::StmtKind::Let, .span = let.name_span, .name = let.name, .name_span = let.name_span,
                    .value = std::move(let.value), .fixed = let.fixed};
        s.span = Span::cover(s.name_span, s.value->span);
        return s;
      }
      case Tok::KwScene: return scene_decl();
      case Tok::KwCamera: case Tok::KwLight: case Tok::KwMaterial: case Tok::KwBackground: case Tok::KwRender:
        return settings_block();
      case Tok::Plus: case Tok::Minus: case Tok::Star: case Tok::Slash:
        error_here(std::string("a line cannot start with ") + tok_name(peek().kind) +
                   "; to continue an expression, end the previous line with the operator or wrap it in parentheses");
      case Tok::Ident:
        if (peek(1).kind == Tok::Assign)
          error_here("expected a statement; to define '" + std::string(peek().text) + "', write 'let " +
                     std::string(peek().text) + " = ...'");
        [[fallthrough]];
      default:
        error_here(std::string("expected a statement (param, fn, let, fix, scene, or a camera, light, material, background or render block), found ") + tok_name(peek().kind));
    }
  }

  // param_decl = "param" IDENT "=" expr "in" "[" expr "," expr "]" ;
  ast::Stmt param_decl() {
    ast::Stmt s{.kind = ast::StmtKind::Param, .span = advance().span};
    const Token& name = expect(Tok::Ident, "after 'param'");
    s.name = std::string(name.text);
    s.name_span = name.span;
    expect(Tok::Assign, "after the param's name");
    s.value = expr();
    expect(Tok::KwIn, "before the param's range, as in 'param r = 1 in [0, 2]'");
    expect(Tok::LBracket, "to open the param's range");
    s.lo = expr();
    expect(Tok::Comma, "between the bounds of the range");
    s.hi = expr();
    s.span = Span::cover(s.span, expect(Tok::RBracket, "to close the param's range").span);
    return s;
  }

  // fn_decl = "fn" IDENT "(" [ fn_param { "," fn_param } ] ")" "=" expr ;
  ast::Stmt fn_decl() {
    ast::Stmt s{.kind = ast::StmtKind::Fn, .span = advance().span};
    const Token& name = expect(Tok::Ident, "after 'fn'");
    s.name = std::string(name.text);
    s.name_span = name.span;
    expect(Tok::LParen, "after the function's name");
    if (!at(Tok::RParen)) {
      s.params.push_back(fn_param());
      while (accept(Tok::Comma)) s.params.push_back(fn_param());
    }
    expect(Tok::RParen, "to close the parameter list");
    expect(Tok::Assign, "before the function's body, as in 'fn f(x) = x * 2'");
    s.value = expr();
    s.span = Span::cover(s.span, s.value->span);
    return s;
  }

  // fn_param = IDENT [ "=" expr ] ;
  ast::FnParam fn_param() {
    const Token& name = expect(Tok::Ident, "as a parameter name");
    ast::FnParam p{std::string(name.text), name.span, nullptr};
    if (accept(Tok::Assign)) p.default_value = expr();
    return p;
  }

  // let_decl = ( "let" | "fix" ) IDENT "=" expr ;
  ast::Let let_decl() {
    bool fixed = advance().kind == Tok::KwFix;
    const Token& name = expect(Tok::Ident, fixed ? "after 'fix'" : "after 'let'");
    ast::Let let{std::string(name.text), name.span, nullptr, fixed};
    expect(Tok::Assign, fixed ? "after the name in 'fix'" : "after the name in 'let'");
    let.value = expr();
    return let;
  }

  // scene_decl = "scene" "=" expr ;
  ast::Stmt scene_decl() {
    ast::Stmt s{.kind = ast::StmtKind::Scene, .span = advance().span, .name = "scene"};
    s.name_span = s.span;
    expect(Tok::Assign, "after 'scene'");
    s.value = expr();
    s.span = Span::cover(s.span, s.value->span);
    return s;
  }

  // settings_block = camera_block | light_block | material_block | background_block | render_block ;
  ast::Stmt settings_block() {
    switch (peek().kind) {
      case Tok::KwCamera: return camera_block();
      case Tok::KwLight: return light_block();
      case Tok::KwMaterial: return material_block();
      case Tok::KwBackground: return background_block();
      case Tok::KwRender: return render_block();
      default: error_here(std::string("expected a camera, light, material, background or render block, found ") + tok_name(peek().kind));
    }
  }
  ast::Stmt block_head() {
    const Token& kw = advance();
    return {.kind = ast::StmtKind::Block, .span = kw.span, .name = std::string(kw.text), .name_span = kw.span};
  }

  // camera_block = "camera" entries ;
  ast::Stmt camera_block() {
    ast::Stmt s = block_head();
    entries(s);
    return s;
  }

  // light_block = "light" [ IDENT ] entries ;
  ast::Stmt light_block() {
    ast::Stmt s = block_head();
    if (at(Tok::Ident)) {
      s.label = std::string(peek().text);
      s.label_span = advance().span;
    }
    entries(s);
    return s;
  }

  // material_block = "material" IDENT entries ;
  ast::Stmt material_block() {
    ast::Stmt s = block_head();
    const Token& name = expect(Tok::Ident, "after 'material': the material's name, as in 'material stone { ... }'");
    s.label = std::string(name.text);
    s.label_span = name.span;
    entries(s);
    return s;
  }

  // background_block = "background" entries ;
  ast::Stmt background_block() {
    ast::Stmt s = block_head();
    entries(s);
    return s;
  }

  // render_block = "render" entries ;
  ast::Stmt render_block() {
    ast::Stmt s = block_head();
    entries(s);
    return s;
  }

  // entries = "{" { separator } { entry { separator } } "}" ;
  void entries(ast::Stmt& s) {
    expect(Tok::LBrace, ("to open the " + s.name + " block").c_str());
    DepthGuard guard(*this);
    skip_separators();
    while (!at(Tok::RBrace) && !at(Tok::Eof)) {
      s.entries.push_back(entry());
      if (!at(Tok::RBrace)) {
        if (!at(Tok::Newline) && !at(Tok::Semicolon))
          error_here(std::string("expected a line break or '}' after the entry, found ") + tok_name(peek().kind));
        skip_separators();
      }
    }
    s.span = Span::cover(s.span, expect(Tok::RBrace, "to close the block").span);
  }

  // entry = IDENT "=" expr ;
  ast::Let entry() {
    const Token& name = expect(Tok::Ident, "as the entry's name");
    ast::Let e{std::string(name.text), name.span, nullptr};
    expect(Tok::Assign, "after the entry's name");
    e.value = expr();
    return e;
  }

  // expr = additive ;
  ExprPtr expr() { return additive(); }

  ExprPtr binary(char op, ExprPtr lhs, ExprPtr rhs) {
    auto e = node(ExprKind::Binary, Span::cover(lhs->span, rhs->span));
    e->op = op;
    adopt_depth(*e, *lhs);
    adopt_depth(*e, *rhs);
    e->args.push_back({{}, {}, std::move(lhs), false});
    e->args.push_back({{}, {}, std::move(rhs), false});
    return e;
  }

  // additive = multiplicative { ( "+" | "-" ) multiplicative } ;
  ExprPtr additive() {
    ExprPtr lhs = multiplicative();
    Span first = lhs->span;
    int ops = 0;
    while (at(Tok::Plus) || at(Tok::Minus)) {
      count_link(ops, "a sum of more than %d terms", max_chain() + 1, first, peek());
      char op = advance().kind == Tok::Plus ? '+' : '-';
      lhs = binary(op, std::move(lhs), multiplicative());
    }
    return lhs;
  }

  // multiplicative = unary { ( "*" | "/" ) unary } ;
  ExprPtr multiplicative() {
    ExprPtr lhs = unary();
    Span first = lhs->span;
    int ops = 0;
    while (at(Tok::Star) || at(Tok::Slash)) {
      count_link(ops, "a product of more than %d factors", max_chain() + 1, first, peek());
      char op = advance().kind == Tok::Star ? '*' : '/';
      lhs = binary(op, std::move(lhs), unary());
    }
    return lhs;
  }

  // unary = ( "-" | "+" ) unary | postfix ;
  ExprPtr unary() {
    DepthGuard guard(*this);
    if (at(Tok::Minus) || at(Tok::Plus)) {
      if (!in_signs_) check_sign_run();
      in_signs_ = true;
      const Token& t = advance();
      ExprPtr operand = unary();
      auto e = node(ExprKind::Unary, Span::cover(t.span, operand->span));
      e->op = t.kind == Tok::Minus ? '-' : '+';
      adopt_depth(*e, *operand);
      e->args.push_back({{}, {}, std::move(operand), false});
      return e;
    }
    in_signs_ = false;
    return postfix();
  }

  // Looks ahead over a run of signs ('- - -x'), once at its first sign.
  void check_sign_run() {
    auto sign = [](Tok k) { return k == Tok::Minus || k == Tok::Plus; };
    size_t n = 0;
    while (n <= static_cast<size_t>(max_chain()) && sign(peek(n).kind)) ++n;
    if (n > static_cast<size_t>(max_chain()))
      chain_too_long("more than %d signs in a row", max_chain(), peek().span, peek(n - 1).span);
  }

  // postfix = primary { "." IDENT } ;
  ExprPtr postfix() {
    ExprPtr e = primary();
    Span first = e->span;
    int ops = 0;
    while (at(Tok::Dot)) {
      count_link(ops, "more than %d '.' in one chain", max_chain(), first, advance());
      const Token& comp = expect(Tok::Ident, "after '.', as in 'p.xz'");
      auto s = node(ExprKind::Swizzle, Span::cover(e->span, comp.span));
      s->name = std::string(comp.text);
      s->name_span = comp.span;
      adopt_depth(*s, *e);
      s->args.push_back({{}, {}, std::move(e), false});
      e = std::move(s);
    }
    return e;
  }

  // primary = NUMBER | call_or_name | "(" expr ")" | block ;
  ExprPtr primary() {
    switch (peek().kind) {
      case Tok::Number: {
        const Token& t = advance();
        auto e = node(ExprKind::Number, t.span);
        e->number = t.number;
        return e;
      }
      case Tok::Ident: return call_or_name();
      case Tok::LParen: {
        Span open = advance().span;
        ExprPtr e = expr();
        Span close = expect(Tok::RParen, "to close the parenthesis").span;
        e->span = Span::cover(open, close);
        return e;
      }
      case Tok::LBrace: return block();
      case Tok::KwFor:
        sink_.report(DiagId::E0203, peek().span,
                     "a for loop can only stand among the arguments of a combining call, as in 'union(for i in 0..6 { ... })'");
        throw ParseError{};
      default:
        error_here(std::string("expected an expression, found ") + tok_name(peek().kind));
    }
  }

  // call_or_name = IDENT [ "(" [ arguments ] ")" ] ;
  ExprPtr call_or_name() {
    const Token& name = advance();
    if (!at(Tok::LParen)) {
      auto e = node(ExprKind::Name, name.span);
      e->name = std::string(name.text);
      return e;
    }
    advance();
    auto e = node(ExprKind::Call, name.span);
    e->name = std::string(name.text);
    e->name_span = name.span;
    if (!at(Tok::RParen)) arguments(*e);
    e->span = Span::cover(name.span, expect(Tok::RParen, "to close the argument list").span);
    for (const ast::Arg& a : e->args) adopt_depth(*e, *a.value);
    return e;
  }

  // arguments = argument { "," argument } [ "," ] ;
  void arguments(Expr& call) {
    call.args.push_back(argument());
    while (accept(Tok::Comma)) {
      if (at(Tok::RParen)) break;
      call.args.push_back(argument());
    }
  }

  // argument = for_loop | IDENT ":" expr | expr ;
  ast::Arg argument() {
    if (at(Tok::KwFor)) return {{}, peek().span, for_loop(), true};
    if (at(Tok::Ident) && peek(1).kind == Tok::Colon) {
      const Token& name = advance();
      advance();
      return {std::string(name.text), name.span, expr(), false};
    }
    return {{}, {}, expr(), false};
  }

  // for_loop = "for" IDENT "in" expr ".." expr block ;
  ExprPtr for_loop() {
    DepthGuard guard(*this);
    Span kw = advance().span;
    const Token& var = expect(Tok::Ident, "as the loop variable, as in 'for i in 0..6 { ... }'");
    auto e = node(ExprKind::For, kw);
    e->name = std::string(var.text);
    e->name_span = var.span;
    expect(Tok::KwIn, "after the loop variable");
    ExprPtr from = expr();
    expect(Tok::DotDot, "between the bounds of the loop, as in '0..6'");
    ExprPtr to = expr();
    if (!at(Tok::LBrace)) error_here(std::string("expected '{' to open the loop's body, found ") + tok_name(peek().kind));
    e->body = block();
    e->span = Span::cover(kw, e->body->span);
    adopt_depth(*e, *from);
    adopt_depth(*e, *to);
    adopt_depth(*e, *e->body);
    e->args.push_back({{}, {}, std::move(from), false});
    e->args.push_back({{}, {}, std::move(to), false});
    return e;
  }

  // block = "{" { separator } { let_decl separator { separator } } expr { separator } "}" ;
  ExprPtr block() {
    DepthGuard guard(*this);
    Span open = expect(Tok::LBrace, "to open a block").span;
    auto e = node(ExprKind::Block, open);
    skip_separators();
    while (at(Tok::KwLet) || at(Tok::KwFix)) {
      e->lets.push_back(let_decl());
      adopt_depth(*e, *e->lets.back().value);
      if (!at(Tok::Newline) && !at(Tok::Semicolon))
        error_here(std::string("expected a line break or ';' after the let, found ") + tok_name(peek().kind));
      skip_separators();
    }
    if (at(Tok::RBrace)) error_here("a block must end with an expression: the value of the block");
    e->body = expr();
    adopt_depth(*e, *e->body);
    skip_separators();
    e->span = Span::cover(open, expect(Tok::RBrace, "to close the block").span);
    return e;
  }

  const std::vector<Token>& toks_;
  DiagSink& sink_;
  ParseLimits limits_;
  size_t pos_ = 0;
  int depth_ = 0;
  bool in_signs_ = false;  // inside a run of signs already checked
};

}  // namespace

ast::Program parse(const std::vector<Token>& tokens, DiagSink& sink, ParseLimits limits) {
  return Parser(tokens, sink, limits).program();
}

}  // namespace sdf
