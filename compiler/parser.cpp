#include "parser.h"

#include <cstdio>
#include <string>
#include <utility>
#include <string_view>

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
          error_here("expected a line break or ';' after the statement, found " + std::string(tok_name(peek().kind)),
                     unparenthesized_call_help());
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
  [[noreturn]] void error_here(const std::string& msg, const std::string& help = "") {
    Diagnostic* d = after_lex_error() ? nullptr : sink_.report(DiagId::E0201, peek().span, msg);
    if (d) d->help = help;
    throw ParseError{};
  }
  // 'sphere 1', Curv's 'cube 2 >> colour red': a name with a value after it
  // and no parentheses. The help for the E0201 there, or "".
  std::string unparenthesized_call_help() const {
    if (pos_ == 0 || toks_[pos_ - 1].kind != Tok::Ident || !starts_expression(peek().kind)) return "";
    std::string name(toks_[pos_ - 1].text);
    for (size_t i = pos_; toks_[i].kind != Tok::Newline && toks_[i].kind != Tok::Eof; ++i)
      if (toks_[i].kind == Tok::Greater && toks_[i + 1].kind == Tok::Greater)
        return "this reads as Curv ('shape >> colour c'): sdfc calls take parentheses, as box(vec3(1)) for Curv's "
               "cube 2 (box takes the half-extents), and colour is a material: paint(shape, NAME) with a "
               "'material NAME { color = vec3(1, 0, 0) }' block";
    return "a call takes its arguments in parentheses: write " + name + "(" + std::string(peek().text) + ")";
  }
  // '(sphere 1 ...)': libfive's Scheme. The help for the E0201 there, or "".
  std::string scheme_help(Span open) const {
    if (pos_ < 2 || toks_[pos_ - 2].span.begin != open.begin || toks_[pos_ - 1].kind != Tok::Ident ||
        !starts_expression(peek().kind))
      return "";
    std::string name(toks_[pos_ - 1].text);
    return "this reads as libfive's Scheme ('(" + name + " 1 #[0 0 0])'): sdfc writes calls as " + name +
           "(1) and vectors as vec3(0, 0, 0); move a shape with translate(shape, vec3(x, y, z))";
  }
  // A lexical error just before this token (a character the lexer dropped)
  // is what the parser trips on: its E0201 would only echo the E01xx.
  bool after_lex_error() const {
    uint32_t from = pos_ > 0 ? toks_[pos_ - 1].span.end : 0, to = peek().span.end;
    for (auto it = sink_.all().rbegin(); it != sink_.all().rend(); ++it) {
      std::string_view code = diag_info(it->id).code;
      if (code.substr(0, 3) == "E01" && it->span.begin >= from && it->span.begin <= to) return true;
    }
    return false;
  }
  // The source text of a span (tokens view the source).
  std::string_view text(Span span) const {
    const char* base = toks_[0].text.data() - toks_[0].span.begin;
    return {base + span.begin, span.end - span.begin};
  }
  // A fragment of source for a help line: itself, or "..." when long.
  std::string quote(Span span) const {
    std::string_view t = text(span);
    return t.size() <= 40 ? std::string(t) : "...";
  }
  // A diagnostic with a help line and at most one fix-it (empty span: none).
  Diagnostic* teach(DiagId id, Span span, const std::string& msg, const std::string& help, Span fix_span = {},
                    const std::string& fix = "") {
    Diagnostic* d = sink_.report(id, span, msg);
    if (!d) return nullptr;
    d->help = help;
    if (fix_span.end != 0) d->fixes.push_back({fix_span, fix});
    return d;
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
          k == Tok::KwMaterial || k == Tok::KwBackground || k == Tok::KwRender || k == Tok::KwImport)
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

  // statement = param_decl | fn_decl | let_decl | scene_decl | settings_block | import_decl ;
  ast::Stmt statement() {
    switch (peek().kind) {
      case Tok::KwImport: return import_decl();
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
        if (glsl_statement_ahead()) return glsl_statement();
        if (peek(1).kind == Tok::Assign)
          error_here("expected a statement; to define '" + std::string(peek().text) + "', write 'let " +
                     std::string(peek().text) + " = ...'",
                     "a value cannot change once defined: where '" + std::string(peek().text) +
                         "' is defined already, define a new name with its new value");
        if (peek(1).kind == Tok::Dot && peek(2).kind == Tok::Ident && peek(3).kind == Tok::Assign)
          error_here("'" + std::string(peek().text) + "." + std::string(peek(2).text) +
                         " = ...' assigns to a component, but values cannot change once defined",
                     "define a new value with the component replaced, as in 'let " + std::string(peek().text) +
                         "2 = vec3(NEW, " + std::string(peek().text) + ".y, " + std::string(peek().text) + ".z)'");
        [[fallthrough]];
      default:
        error_here(std::string("expected a statement (param, fn, let, fix, scene, import, or a camera, light, material, background or render block), found ") + tok_name(peek().kind));
    }
  }

  // ---- GLSL pasted into a scene (teach): one error per construct ----

  static bool glsl_type(std::string_view t) {
    for (std::string_view g : {"float", "int", "uint", "bool", "vec2", "vec3", "vec4", "ivec2", "ivec3", "mat2", "mat3",
                               "mat4", "void"})
      if (t == g) return true;
    return false;
  }
  bool glsl_declaration_ahead() const {
    return at(Tok::Ident) && glsl_type(peek().text) && peek(1).kind == Tok::Ident && peek(2).kind == Tok::Assign;
  }
  bool glsl_statement_ahead() const {
    if (glsl_declaration_ahead()) return true;
    if (peek().text == "return" || peek().text == "uniform") return true;
    return glsl_type(peek().text) && peek(1).kind == Tok::Ident && peek(2).kind == Tok::LParen;
  }

  // A top-level GLSL declaration reads as the let it means; return, uniform
  // and a function are reported and skipped.
  ast::Stmt glsl_statement() {
    if (glsl_declaration_ahead()) {
      ast::Let let = glsl_let();
      ast::Stmt s{.kind = ast::StmtKind::Let, .span = let.name_span, .name = let.name, .name_span = let.name_span,
                  .value = std::move(let.value)};
      s.span = Span::cover(s.name_span, s.value->span);
      return s;
    }
    const Token& t = peek();
    if (t.text == "return") {
      teach(DiagId::E0222, t.span, "'return' is GLSL: a field is an expression, not a list of statements",
            "drop 'return': write the scene as 'scene = EXPRESSION'");
      throw ParseError{};
    }
    if (t.text == "uniform") {
      teach(DiagId::E0224, t.span, "'uniform' is GLSL: sdfc's tunable values are params",
            "use param: 'param NAME = DEFAULT in [LO, HI]'");
      throw ParseError{};
    }
    glsl_function();
  }

  // A GLSL declaration ('float d = length(p) - 1.0') reads as the let it means.
  ast::Let glsl_let() {
    const Token& type = advance();
    const Token& name = advance();
    teach(DiagId::E0221, type.span,
          "'" + std::string(type.text) + " " + std::string(name.text) + " = ...' is GLSL: sdfc's definitions have no types",
          "write 'let " + std::string(name.text) + " = ...'", type.span, "let");
    advance();  // '='
    return {std::string(name.text), name.span, expr()};
  }

  // float map(vec3 p) { ... }: reported once with the header sdfc wants,
  // then skipped to the end of its body.
  [[noreturn]] void glsl_function() {
    const Token& type = advance();
    const Token& name = advance();
    advance();  // '('
    std::string params;
    std::string_view last;
    while (!at(Tok::RParen) && !at(Tok::Eof) && !at(Tok::LBrace)) {
      const Token& t = advance();
      if (t.kind == Tok::Ident) last = t.text;
      if ((t.kind == Tok::Comma || at(Tok::RParen)) && !last.empty())
        params += (params.empty() ? "" : ", ") + std::string(std::exchange(last, {}));
    }
    Span header = Span::cover(type.span, peek().span);
    bool closed = accept(Tok::RParen);
    // sdfc's functions read the point p as every scene does: a parameter p
    // would be E0307, so such a header gets the help and no fix-it
    bool reads_p = false;
    std::string kept;
    for (size_t at = 0; at < params.size();) {
      size_t comma = std::min(params.find(", ", at), params.size());
      std::string one = params.substr(at, comma - at);
      reads_p |= one == "p";
      if (one != "p") kept += (kept.empty() ? "" : ", ") + one;
      at = comma + 2;
    }
    if (reads_p) closed = false;
    std::string fn = "fn " + std::string(name.text) + "(" + kept + ") =";
    teach(DiagId::E0223, Span::cover(type.span, name.span),
          "'" + std::string(type.text) + " " + std::string(name.text) + "(...) { ... }' is a GLSL function: sdfc's functions are 'fn NAME(PARAMS) = EXPRESSION'",
          "write '" + fn + " ...', the body one expression (a block '{ let d = ...; d }' where it needs definitions)" +
              (reads_p ? "; leave p out of the parameters and the calls: every function reads the point p" : ""),
          closed ? header : Span{}, fn);
    if (at(Tok::LBrace)) skip_braces();
    throw ParseError{};
  }
  void skip_braces() {
    int depth = 0;
    do {
      if (at(Tok::LBrace)) ++depth;
      if (at(Tok::RBrace)) --depth;
      advance();
    } while (depth > 0 && !at(Tok::Eof));
  }

  // import_decl = "import" STRING ;
  ast::Stmt import_decl() {
    ast::Stmt s{.kind = ast::StmtKind::Import, .span = advance().span};
    const Token& path = expect(Tok::String, "after 'import', as in 'import \"shapes.sdf\"'");
    s.name = std::string(string_value(path));
    s.name_span = path.span;
    s.span = Span::cover(s.span, path.span);
    return s;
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
    ast::Let let{.name = std::string(name.text), .name_span = name.span, .value = nullptr, .fixed = fixed};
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
    ast::Let e{.name = std::string(name.text), .name_span = name.span, .value = nullptr};
    expect(Tok::Assign, "after the entry's name");
    e.value = expr();
    return e;
  }

  // expr = if_expr | disjunction ;
  ExprPtr expr() { return at(Tok::KwIf) ? if_expr() : disjunction(); }

  // if_expr = "if" expr "then" expr "else" expr ;
  ExprPtr if_expr() {
    DepthGuard guard(*this);
    Span kw = advance().span;
    ExprPtr cond = expr();
    expect(Tok::KwThen, "after the condition of 'if', as in 'if c then a else b'");
    ExprPtr yes = expr();
    if (!at(Tok::KwElse)) {
      Diagnostic* d = sink_.report(DiagId::E0212, Span::cover(kw, yes->span),
                                   std::string("this 'if' has no 'else' (found ") + tok_name(peek().kind) +
                                       "): a field has a value everywhere, so each 'if' needs both branches");
      if (d) d->help = "add one: 'if c then a else b'";
      throw ParseError{};
    }
    advance();
    ExprPtr no = expr();
    auto e = node(ExprKind::If, Span::cover(kw, no->span));
    for (ExprPtr* part : {&cond, &yes, &no}) {
      adopt_depth(*e, **part);
      e->args.push_back({{}, {}, std::move(*part), false});
    }
    return e;
  }

  // disjunction = conjunction { "or" conjunction } ;
  ExprPtr disjunction() {
    ExprPtr lhs = conjunction();
    Span first = lhs->span;
    int ops = 0;
    while (at(Tok::KwOr)) {
      count_link(ops, "a chain of more than %d 'or'", max_chain() + 1, first, advance());
      lhs = binary('|', std::move(lhs), conjunction());
    }
    return lhs;
  }

  // conjunction = negation { "and" negation } ;
  ExprPtr conjunction() {
    ExprPtr lhs = negation();
    Span first = lhs->span;
    int ops = 0;
    while (at(Tok::KwAnd)) {
      count_link(ops, "a chain of more than %d 'and'", max_chain() + 1, first, advance());
      lhs = binary('&', std::move(lhs), negation());
    }
    return lhs;
  }

  // negation = "not" negation | comparison ;
  ExprPtr negation() {
    if (!at(Tok::KwNot)) return comparison();
    DepthGuard guard(*this);
    Span kw = advance().span;
    ExprPtr operand = negation();
    auto e = node(ExprKind::Unary, Span::cover(kw, operand->span));
    e->op = '!';
    adopt_depth(*e, *operand);
    e->args.push_back({{}, {}, std::move(operand), false});
    return e;
  }

  // The AST's char for a comparison token (ast.h), 0 for any other token.
  static char comparison_op(Tok k) {
    switch (k) {
      case Tok::Less: return '<';
      case Tok::LessEq: return 'l';
      case Tok::Greater: return '>';
      case Tok::GreaterEq: return 'g';
      case Tok::EqEq: return 'e';
      case Tok::NotEq: return 'n';
      default: return 0;
    }
  }

  // comparison = additive [ ( "<" | "<=" | ">" | ">=" | "==" | "!=" ) additive ] ;
  // Comparisons do not chain: 'a < b < c' is an error that says what to write.
  ExprPtr comparison() {
    ExprPtr lhs = additive();
    char op = comparison_op(peek().kind);
    if (!op) return lhs;
    advance();
    ExprPtr rhs = additive();
    if (comparison_op(peek().kind)) chained(*lhs, op, *rhs);
    return binary(op, std::move(lhs), std::move(rhs));
  }

  // 'a < b < c': one error, with the two comparisons it may mean.
  [[noreturn]] void chained(const Expr& a, char op, const Expr& b) {
    const Token& second = advance();
    Span at = second.span;
    ExprPtr c = additive();
    Diagnostic* d = sink_.report(DiagId::E0210, at, std::string("comparisons do not chain: ") + tok_name(second.kind) +
                                                        " follows a comparison");
    std::string x = text(a.span, "a"), y = text(b.span, "b"), z = text(c->span, "c");
    if (d)
      d->help = "to test both, write '" + x + " " + ast::op_spelling(op) + " " + y + " and " + y + " " +
                ast::op_spelling(comparison_op(second.kind)) + " " + z + "'";
    throw ParseError{};
  }

  // The source text of a span of tokens (the tokens' text views share the
  // source's buffer), or fallback when it is too long to quote in a help line.
  std::string text(Span span, const char* fallback) const {
    const char* base = toks_.front().text.data() - toks_.front().span.begin;
    std::string_view t(base + span.begin, span.end - span.begin);
    return t.size() <= 40 && t.find('\n') == std::string_view::npos ? std::string(t) : fallback;
  }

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

  // primary = NUMBER | iterate_expr | call_or_name | "(" expr ")" | block ;
  ExprPtr primary() {
    switch (peek().kind) {
      case Tok::Number: {
        const Token& t = advance();
        auto e = node(ExprKind::Number, t.span);
        e->number = t.number;
        return e;
      }
      case Tok::Ident:
        if (peek().text == "return" && starts_expression(peek(1).kind)) return dropped_return();
        // 'iterate' is a word only before '(' NAME '=': a call's named arguments take ':'.
        if (at_word("iterate") && peek(1).kind == Tok::LParen && peek(2).kind == Tok::Ident &&
            peek(3).kind == Tok::Assign)
          return iterate_expr();
        return call_or_name();
      case Tok::LParen: {
        Span open = advance().span;
        ExprPtr e = expr();
        if (!at(Tok::RParen))
          error_here(std::string("expected ')' to close the parenthesis, found ") + tok_name(peek().kind),
                     scheme_help(open));
        Span close = advance().span;
        e->span = Span::cover(open, close);
        return e;
      }
      case Tok::LBrace: return block();
      case Tok::KwIf: {
        Diagnostic* d = sink_.report(DiagId::E0211, peek().span, "an 'if' as an operand must stand in parentheses");
        if (d) d->help = "write '(if c then a else b)'";
        throw ParseError{};
      }
      case Tok::KwFor:
        sink_.report(DiagId::E0203, peek().span,
                     "a for loop can only stand among the arguments of a combining call, as in 'union(for i in 0..6 { ... })'");
        throw ParseError{};
      default:
        error_here(std::string("expected an expression, found ") + tok_name(peek().kind));
    }
  }

  static bool starts_expression(Tok k) {
    return k == Tok::Ident || k == Tok::Number || k == Tok::LParen || k == Tok::LBrace || k == Tok::Minus;
  }
  // { let d = 1; return d }: reported, and read as the expression after it.
  ExprPtr dropped_return() {
    const Token& ret = advance();
    teach(DiagId::E0222, ret.span, "'return' is GLSL: a field is an expression, not a list of statements",
          "drop 'return': a block's value is its last expression", {ret.span.begin, peek().span.begin}, "");
    return expr();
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
    if (at(Tok::Ident) && peek(1).kind == Tok::Assign) return equals_argument();
    return {{}, {}, expr(), false};
  }

  // sphere(r = 1): reported, and read as the named argument it means.
  ast::Arg equals_argument() {
    const Token& name = advance();
    const Token& eq = advance();
    ExprPtr value = expr();
    std::string n(name.text);
    teach(DiagId::E0220, eq.span, "a named argument takes ':', not '='",
          "write '" + n + ": " + quote(value->span) + "'", {name.span.begin, value->span.begin}, n + ": ");
    return {n, name.span, std::move(value), false};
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

  bool at_word(std::string_view word) const { return at(Tok::Ident) && peek().text == word; }

  // iterate_expr = "iterate" "(" state_init { "," state_init } ")" "for" IDENT "in" expr ".." expr [ exit_test ] iterate_body "->" expr ;
  ExprPtr iterate_expr() {
    DepthGuard guard(*this);
    Span kw = advance().span;
    auto e = node(ExprKind::Iterate, kw);
    advance();  // '('
    e->lets.push_back(state_init());
    while (accept(Tok::Comma)) e->lets.push_back(state_init());
    expect(Tok::RParen, "to close the state variables, as in 'iterate (z = p, dr = 1) for i in 0..8 { ... } -> dr'");
    expect(Tok::KwFor, "after the state variables: the trips, as in 'iterate (z = p) for i in 0..8 { ... } -> z.x'");
    const Token& var = expect(Tok::Ident, "as the loop variable, as in 'for i in 0..8'");
    e->name = std::string(var.text);
    e->name_span = var.span;
    expect(Tok::KwIn, "after the loop variable");
    e->args.push_back({{}, {}, expr(), false});
    expect(Tok::DotDot, "between the bounds of the trips, as in '0..8'");
    e->args.push_back({{}, {}, expr(), false});
    if (at_word("until") || at_word("while")) exit_test(*e);
    iterate_body(*e);
    if (!at(Tok::Arrow))
      error_here(std::string("expected '->' after the iterate's body, then its value (an expression of the final state, "
                             "as in '} -> length(z)', on the same line as the '}'), found ") + tok_name(peek().kind));
    advance();
    e->body = expr();
    e->span = Span::cover(kw, e->body->span);
    for (const ast::Let& l : e->lets) adopt_depth(*e, *l.value);
    for (const ast::Arg& a : e->args) adopt_depth(*e, *a.value);
    for (const ast::Let& l : e->steps) adopt_depth(*e, *l.value);
    adopt_depth(*e, *e->body);
    return e;
  }

  // state_init = IDENT "=" expr ;
  ast::Let state_init() {
    const Token& name = expect(Tok::Ident, "as a state variable, as in 'iterate (z = p, dr = 1)'");
    ast::Let s{.name = std::string(name.text), .name_span = name.span, .value = nullptr};
    expect(Tok::Assign, "after the state variable's name: its initial value, as in 'z = p'");
    s.value = expr();
    return s;
  }

  // exit_test = ( "until" | "while" ) expr ;
  void exit_test(Expr& iter) {
    iter.op = peek().text == "until" ? 'u' : 'w';
    advance();
    iter.args.push_back({{}, {}, expr(), false});
  }

  // iterate_body = "{" { separator } { iterate_step { separator } } "}" ;
  void iterate_body(Expr& iter) {
    if (!at(Tok::LBrace))
      error_here(std::string("expected '{' to open the iterate's body, found ") + tok_name(peek().kind));
    advance();
    DepthGuard guard(*this);
    skip_separators();
    while (!at(Tok::RBrace) && !at(Tok::Eof)) {
      iter.steps.push_back(iterate_step());
      if (!at(Tok::RBrace)) {
        if (!at(Tok::Newline) && !at(Tok::Semicolon))
          error_here(std::string("expected a line break or '}' after the line, found ") + tok_name(peek().kind));
        skip_separators();
      }
    }
    expect(Tok::RBrace, "to close the iterate's body");
  }

  // iterate_step = let_decl | IDENT "=" expr ;
  ast::Let iterate_step() {
    if (at(Tok::KwLet)) return let_decl();
    if (!at(Tok::Ident) || peek(1).kind != Tok::Assign) {
      sink_.report(DiagId::E0215, peek().span,
                   "a line of an iterate's body is 'let NAME = ...' or 'STATE = ...' (the state variable's value for "
                   "the next trip); the iterate's value comes after the body, as in '} -> length(z)'");
      throw ParseError{};
    }
    const Token& name = advance();
    advance();
    ast::Let s{.name = std::string(name.text), .name_span = name.span, .value = expr(), .assign = true};
    return s;
  }

  // block = "{" { separator } { let_decl separator { separator } } expr { separator } "}" ;
  ExprPtr block() {
    DepthGuard guard(*this);
    Span open = expect(Tok::LBrace, "to open a block").span;
    auto e = node(ExprKind::Block, open);
    skip_separators();
    while (at(Tok::KwLet) || at(Tok::KwFix) || glsl_declaration_ahead()) {
      e->lets.push_back(at(Tok::KwLet) || at(Tok::KwFix) ? let_decl() : glsl_let());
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
