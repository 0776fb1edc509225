// Checker: arguments written as in another language (teach). A blend radius
// given positionally as iq's functions take it, and a vector given as its
// separate components, each reported with the fix that sdfc reads.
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
    diag->fixes.push_back({last.value->span, k + ": " + value});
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

}  // namespace sdf::check_detail
