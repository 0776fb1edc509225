// Checker: arguments written as in another language (teach). A blend radius
// given positionally as iq's functions take it, a vector given as its
// separate components, a call of iq's or hg_sdf's rewritten as sdfc's, and
// C's '&&' and '||' between shapes, each reported with the fix that sdfc
// reads, where that fix is certain to check.
#include <cstring>

#include "checker_internal.h"

namespace sdf::check_detail {

// ---- arguments written as in another language (teach) ----

std::string Checker::text_of(Span span) const {
  return std::string(src_.text(span));
}

static bool is_number_literal(const Expr& e) {
  return e.kind == ExprKind::Number || (e.kind == ExprKind::Unary && e.args[0].value->kind == ExprKind::Number);
}

// smooth_union(a, b, 0.2), as iq's functions take k: a number last among a
// combining call's shapes while none of its other parameters is given.
bool Checker::positional_blend(const Expr& e, const BuiltinDecl& d) {
  if (!d.flags.variadic || d.params.size() < 2 || e.args.empty()) return false;
  const ast::Arg& last = e.args.back();
  if (last.is_for || !last.name.empty() || !is_number_literal(*last.value)) return false;
  for (const ast::Arg& a : e.args)
    if (!a.name.empty()) return false;
  std::string k = d.params[1].name, value = text_of(last.value->span);
  Diagnostic* diag = sink_.report(DiagId::E0430, last.value->span,
                                  std::string(d.name) + " takes " + k + " by name: a number among its shapes is read as a shape");
  if (diag) {
    diag->help = "write '" + k + ": " + value + "'";
    bool negative = last.value->kind == ExprKind::Unary && last.value->op == '-';
    if (negative) diag->help += " (" + k + " must be >= 0)";  // the fix would be E0501
    else diag->fixes.push_back({last.value->span, k + ": " + value});
  }
  return true;
}

// translate(s, 1, 0, 0): a vec2 or vec3 parameter given its components as
// separate positional floats, where those are exactly the surplus arguments.
bool Checker::split_vector(const Expr& e, const Env* env, const BuiltinDecl& d) {
  if (d.flags.variadic) return false;
  std::vector<const ast::Arg*> pos;
  for (const ast::Arg& a : e.args) {
    if (a.is_for || !a.name.empty()) break;
    pos.push_back(&a);
  }
  if (pos.size() <= d.params.size()) return false;
  size_t surplus = pos.size() - d.params.size();
  std::vector<std::pair<size_t, size_t>> groups;  // (parameter, first argument)
  auto is_float = [&](const ast::Arg* a) {
    if (is_number_literal(*a->value)) return true;
    Value v = type_of(arg_thunk(a->value.get(), env));
    return !v.ok() || v.type == Type::Float;  // an argument in error (reported) does not hide the split
  };
  for (size_t i = 0, j = 0; i < d.params.size() && j < pos.size(); ++i) {
    PType t = d.params[i].type;
    size_t n = t == PType::Vec3 ? 3 : t == PType::Vec2 ? 2 : 1;
    bool split = n > 1 && surplus >= n - 1 && j + n <= pos.size();
    for (size_t k = 0; split && k < n; ++k) split = is_float(pos[j + k]);
    if (split) {
      groups.push_back({i, j});
      surplus -= n - 1;
    }
    j += split ? n : 1;
  }
  if (surplus != 0 || groups.empty()) return false;
  for (auto [i, j] : groups) {
    const char* vec = d.params[i].type == PType::Vec3 ? "vec3" : "vec2";
    size_t n = d.params[i].type == PType::Vec3 ? 3 : 2;
    Span span = Span::cover(pos[j]->value->span, pos[j + n - 1]->value->span);
    std::string fixed = std::string(vec) + "(" + text_of(span) + ")";
    Diagnostic* diag = sink_.report(DiagId::E0431, span,
                                    "argument '" + std::string(d.params[i].name) + "' of " + d.name + " is a " + vec +
                                        ", but its components are given as " + std::to_string(n) + " separate arguments");
    if (diag) {
      diag->help = "use " + fixed;
      diag->fixes.push_back({span, fixed});
    }
  }
  return true;
}

// "$2.y" of a rewrite: the component of a vec2(...) or vec3(...) literal
// as written, otherwise the argument's y.
std::string Checker::component_text(const Expr& e, char comp) const {
  size_t i = static_cast<size_t>(comp - 'x');
  bool literal = e.kind == ExprKind::Call && (e.name == "vec2" || e.name == "vec3") &&
                 e.args.size() == (e.name == "vec2" ? 2u : 3u) && i < e.args.size();
  for (size_t k = 0; literal && k < e.args.size(); ++k) literal = !e.args[k].is_for && e.args[k].name.empty();
  if (literal) return text_of(e.args[i].value->span);
  bool bare = e.kind == ExprKind::Name || e.kind == ExprKind::Call || e.kind == ExprKind::Swizzle;
  std::string text = text_of(e.span);
  return (bare ? text : "(" + text + ")") + "." + comp;
}

static bool is_point(const Expr& e) {
  const Expr& base = e.kind == ExprKind::Swizzle ? *e.args[0].value : e;
  return base.kind == ExprKind::Name && base.name == "p";
}

// A foreign call as its row's rewrite writes it in sdfc (foreign_names.h),
// or "" where the call does not fit: an argument named or a loop, a count
// other than the highest position the rewrite names, or an argument the
// rewrite leaves out that is not the point p (sdSphere(q, 1) is not
// sphere(1)). A name that is not called takes a rewrite without arguments.
std::string Checker::foreign_rewrite(const Expr& e, bool call, std::string_view rule) const {
  if (!call) return rule.find_first_of("$(") == std::string_view::npos ? std::string(rule) : "";
  std::vector<const Expr*> args;
  for (const ast::Arg& a : e.args) {
    if (a.is_for || !a.name.empty()) return "";
    args.push_back(a.value.get());
  }
  std::string out;
  std::vector<bool> used(args.size());
  size_t highest = 0;
  for (size_t i = 0; i < rule.size(); ++i) {
    if (rule[i] != '$') { out += rule[i]; continue; }
    size_t n = static_cast<size_t>(rule[++i] - '0');
    highest = std::max(highest, n);
    if (n == 0 || n > args.size()) return "";
    used[n - 1] = true;
    bool comp = i + 2 < rule.size() && rule[i + 1] == '.' && std::strchr("xyz", rule[i + 2]);
    out += comp ? component_text(*args[n - 1], rule[i + 2]) : text_of(args[n - 1]->span);
    if (comp) i += 2;
  }
  if (highest != args.size()) return "";
  for (size_t n = 0; n < args.size(); ++n)
    if (!used[n] && !is_point(*args[n])) return "";
  return out;
}

// The span of C's '&&', '&', '||' or '|' in the text between two operands
// (the lexer's stand-in for 'and' or 'or'; outside comments such a
// character is nothing else), or an empty span where none is written.
static Span c_spelled(std::string_view text, uint32_t begin, uint32_t end) {
  for (uint32_t i = begin; i < end; ++i) {
    if (text.substr(i, 2) == "//") i = static_cast<uint32_t>(std::min<size_t>(text.find('\n', i), end));
    else if (text.substr(i, 2) == "/*") i = static_cast<uint32_t>(std::min<size_t>(text.find("*/", i + 2), end) + 1);
    else if (text[i] == '&' || text[i] == '|') return {i, i + (i + 1 < end && text[i + 1] == text[i] ? 2u : 1u)};
  }
  return {};
}

// a && b, a || b: the lexer reports E0101 and reads the operator as 'and'
// or 'or'; compile() then checks the scene on a sink of its own to learn
// this E0101's help and fix-it (the scene is not checked otherwise after a
// lexical error): 'and' or 'or' where both sides are conditions;
// intersect(a, b) or union(a, b) between shapes (floats that read p); for
// anything else the help alone. True (the value is in error, with no E0420
// beside it) unless both sides are conditions.
bool Checker::c_operator(const Expr& e, const Value& a, const Value& b) {
  const Expr& lhs = *e.args[0].value;
  const Expr& rhs = *e.args[1].value;
  Span op = c_spelled(src_.text(), lhs.span.end, rhs.span.begin);
  if (op.end == 0) return false;
  std::string c_op(src_.text(op));
  Diagnostic* d = sink_.report(DiagId::E0101, op, "unexpected character '" + c_op + "': there is no '" + c_op + "' operator");
  bool conditions = a.type == Type::Bool && b.type == Type::Bool;
  bool shapes = a.type == Type::Float && b.type == Type::Float && (ir_.varies(a.c[0]) || ir_.varies(b.c[0]));
  std::string sdfc_op = ast::op_spelling(e.op), call = e.op == '&' ? "intersect" : "union";
  std::string fixed = call + "(" + text_of(lhs.span) + ", " + text_of(rhs.span) + ")";
  if (!d) return !conditions;
  if (conditions) {
    d->help = "write '" + sdfc_op + "'";
    d->fixes.push_back({op, sdfc_op});
  } else if (shapes) {
    d->help = "between shapes, write " + fixed + (e.op == '&' ? " (where both are)" : " (where either is)") + "; '" +
              sdfc_op + "' joins conditions";
    d->fixes.push_back({e.span, fixed});
  } else {
    d->help = "'" + sdfc_op + "' joins conditions, as in x > 0 " + sdfc_op + " y > 0; between shapes, " + call + "(a, b)";
  }
  return !conditions;
}

}  // namespace sdf::check_detail
