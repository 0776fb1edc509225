// Checker: the symbolic evaluation of expressions at the point p. Thunks
// forced and memoised per point, structural sharing of equal expressions,
// the limits on depth, work and size, names and their "unknown" diagnostics,
// arithmetic, swizzles, blocks, and conditions (not, and, or, comparisons,
// if) with the errors that tell a condition from a number.
#include "checker_internal.h"

namespace sdf::check_detail {

// ---- evaluation ----

// Memoised per point; a value that did not read the point (directly or
// through what it forced) is kept once for every point.
Value Checker::force(Thunk* t) {
  if (t->is_value) return t->value;
  if (auto it = fixed_.find(t); it != fixed_.end()) return it->second;
  MemoKey key{t, p_[0], p_[1], p_[2], cell_.type, cell_[0], cell_[1], cell_[2]};
  if (auto it = memo_.find(key); it != memo_.end()) {
    uses_p_ = true;
    cell_read_ |= cell_deferred() && !it->second.ok();  // as when it was evaluated (or harmlessly: see material_entry)
    return it->second;
  }
  bool outer = std::exchange(uses_p_, false);
  Value v = eval(*t->expr, t->env);
  if (uses_p_) memo_.emplace(key, v);
  else fixed_.emplace(t, v);
  uses_p_ |= outer;
  return v;
}

// An argument: a thunk, or for a name bound to a value (a loop variable) one
// thunk per value, so f(i) in two places shares one memoised call.
Thunk* Checker::arg_thunk(const Expr* e, const Env* env) {
  if (e->kind == ExprKind::Name)
    if (const Binding* b = lookup(env, e->name); b && b->kind == Binding::Kind::Val) {
      if (b->def) b->def->used = true;
      return interned_value_thunk(b->value);
    }
  return thunk_for(e, env);
}

// The first expression structurally equal to e (spans aside): its kind,
// operator, number, name, and the canonical forms of its parts.
const Expr* Checker::canon(const Expr* e) {
  if (auto it = canon_.find(e); it != canon_.end()) return it->second;
  std::string key{static_cast<char>(e->kind), e->op};
  auto part = [&](std::string_view name, const Expr* sub) {
    key.append(name).push_back('\0');
    const Expr* c = sub ? canon(sub) : nullptr;
    key.append(reinterpret_cast<const char*>(&c), sizeof c);
  };
  key.append(reinterpret_cast<const char*>(&e->number), sizeof e->number).append(e->name).push_back('\0');
  for (const ast::Arg& a : e->args) part(a.is_for ? "for " + a.name : a.name, a.value.get());
  for (const ast::Let& l : e->lets) part(l.name, l.value.get());
  for (const ast::Let& l : e->steps) part(std::string(l.assign ? "\1set " : "\1let ") + l.name, l.value.get());
  part("", e->body.get());
  const Expr* c = shapes_.try_emplace(std::move(key), e).first->second;
  canon_.emplace(e, c);
  return c;
}

Value Checker::eval(const Expr& e, const Env* env) {
  if (depth_ >= limits_.max_eval_depth) {
    too_deep(e);
    throw Abort{};
  }
  if (++steps_ > limits_.max_eval_steps) {
    error(DiagId::E0508, e.span,
          "this scene takes too much work to check: more than " + std::to_string(limits_.max_eval_steps) +
              " evaluation steps, here; the limit is " + std::to_string(limits_.max_eval_steps) +
              " (a definition used at many points, or by many calls, is evaluated at each)");
    throw Abort{};
  }
  ++depth_;
  Value v = eval_node(e, env);
  --depth_;
  for (int i = 0; i < v.size(); ++i) {
    if (v[i] >= node_span_.size()) node_span_.resize(v[i] + 1, Span{0, 0});
    Span& s = node_span_[v[i]];
    if (s.end == 0) s = e.span;
  }
  if (ir_.overflowed()) {
    error(DiagId::E0503, e.span,
          "the scene is too large: its IR passed the limit of " + std::to_string(ir_.limits().max_nodes) +
              " nodes here (loops unroll; lower their counts)");
    throw Abort{};
  }
  if (lm::is_const(ir_, v)) {
    for (int i = 0; i < v.size(); ++i) {
      double x = ir_.const_value(v[i]);
      if (!std::isfinite(x)) {
        error(DiagId::E0504, e.span, std::string("this expression is ") + (std::isnan(x) ? "NaN" : "infinite") +
                                         " (computed at compile time)");
        return Value::error();
      }
    }
  }
  return v;
}

// The depth counts nested expressions through every definition on the way,
// so a chain of lets is usually what reaches it: say which.
void Checker::too_deep(const Expr& e) {
  std::string limit = std::to_string(limits_.max_eval_depth);
  std::string msg = "too deep to evaluate: ";
  if (chain_.size() > 1)
    msg += "a chain of " + std::to_string(chain_.size()) + " definitions, each using the next (from '" +
           std::string(chain_.front()->name) + "' to '" + std::string(chain_.back()->name) + "'), nests " + limit +
           " expressions here";
  else
    msg += "expressions nest " + limit + " deep here";
  msg += "; the limit is " + limit + " nested expressions, counted through every let and call on the way";
  Diagnostic* d = sink_.report(DiagId::E0506, e.span, msg);
  if (d && chain_.size() > 1)
    d->notes.push_back({chain_.front()->span, "the chain starts with " + std::string(chain_.front()->kind) + " '" +
                                                  std::string(chain_.front()->name) + "', here"});
}

Value Checker::eval_node(const Expr& e, const Env* env) {
  switch (e.kind) {
    case ExprKind::Number: return lm::num(ir_, e.number);
    case ExprKind::Name: return eval_name(e, env);
    case ExprKind::Unary: return eval_unary(e, env);
    case ExprKind::If: return eval_if(e, env);
    case ExprKind::Binary: return eval_binary(e, env);
    case ExprKind::Swizzle: return eval_swizzle(e, env);
    case ExprKind::Block: return eval_block(e, env);
    case ExprKind::Call: return eval_call(e, env);
    case ExprKind::For:
      error(DiagId::E0203, e.span, "a for loop can only stand among the arguments of a combining call");
      return Value::error();
    case ExprKind::Iterate: return eval_iterate(e, env);
  }
  return Value::error();
}

// Function parameters and loop variables are walked; the top level and the
// lets of a block (which may hold hundreds of thousands of definitions) are
// one look-up in their scope's index each, not a walk.
const Binding* Checker::lookup(const Env* env, std::string_view name) const {
  while (env) {
    if (env->scope) {
      auto it = env->scope->find(name);
      if (it != env->scope->end() && it->second->ordinal <= env->ordinal) return &it->second->b;
      env = env->outside;
      continue;
    }
    if (env->name == name) return &env->b;
    env = env->parent;
  }
  return nullptr;
}

std::vector<std::string_view> Checker::visible_names(const Env* env, bool fns) const {
  std::vector<std::string_view> names;
  for (; env; env = env->parent)
    if ((env->b.kind == Binding::Kind::Fn) == fns) names.push_back(env->name);
  if (fns) {
    for (const BuiltinDecl& d : builtins()) names.push_back(d.name);
  } else {
    for (std::string_view n : kInputs) names.push_back(n);
  }
  return names;
}

// A name from iq, hg_sdf or Shadertoy: what sdfc calls it (with the call
// as sdfc writes it as the fix-it, where the row's rewrite fits the call),
// or why a field cannot read it. False for a name the table does not know.
bool Checker::foreign(const Expr& e, bool call) {
  const ForeignName* f = find_foreign(e.name);
  if (!f) return false;
  Span span = call ? e.name_span : e.span;
  if (!f->sdfc) {
    Diagnostic* d = sink_.report(DiagId::E0330, span, "'" + e.name + "' (" + f->source + ") is not available in a field");
    if (d) d->help = f->note;
    return true;
  }
  Diagnostic* d = sink_.report(call ? DiagId::E0302 : DiagId::E0301, span,
                               std::string(call ? "unknown function '" : "unknown name '") + e.name + "'");
  if (!d) return true;
  const BuiltinDecl* b = find_builtin(f->sdfc);
  d->help = b ? std::string("sdfc calls ") + f->source + " " + e.name + " '" + f->sdfc + "': " + signature(*b) + "; " + f->note
              : std::string("write '") + f->sdfc + "', " + f->note;
  std::string fixed = f->rewrite ? foreign_rewrite(e, call, f->rewrite) : "";
  if (!fixed.empty()) d->fixes.push_back({e.span, fixed});
  return true;
}

// The candidate that differs from name only in letter case ('R' for 'r'),
// or an empty view.
static std::string_view same_but_case(std::string_view name, const std::vector<std::string_view>& candidates) {
  auto lower = [](std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
  };
  for (std::string_view c : candidates)
    if (c != name && lower(c) == lower(name)) return c;
  return {};
}

void Checker::unknown(const Expr& e, const Env* env, bool call) {
  if (foreign(e, call)) return;
  Span span = call ? e.name_span : e.span;
  std::string msg = std::string(call ? "unknown function '" : "unknown name '") + e.name + "'";
  std::vector<std::string_view> names = visible_names(env, call);
  std::string_view cased = same_but_case(e.name, names);
  std::string_view guess = cased.empty() ? closest_name(e.name, names) : cased;
  if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
  Diagnostic* d = sink_.report(call ? DiagId::E0302 : DiagId::E0301, span, msg);
  if (d && !cased.empty()) d->help = "names are case-sensitive: write '" + std::string(cased) + "'";
  auto later = top_level_.find(e.name);
  if (d && later != top_level_.end() && src_.before(span.begin, later->second.begin))
    d->notes.push_back({later->second, "'" + e.name + "' is defined later, here; a definition must come before its use"});
}

Value Checker::eval_name(const Expr& e, const Env* env) {
  if (e.name == "p") return point();
  if (e.name == "t") return Value::scalar(ir_.input(Op::Time));
  const Binding* b = lookup(env, e.name);  // a definition hides PI, TAU and cell (W0010)
  if (!b && e.name == "PI") return lm::num(ir_, 3.141592653589793);
  if (!b && e.name == "TAU") return lm::num(ir_, 6.283185307179586);
  if (!b && e.name == "cell") return eval_cell(e);
  if (!b) {
    if (find_builtin(e.name)) {
      error(DiagId::E0309, e.span, "'" + e.name + "' is a built-in function; call it, as in " + e.name + "(...)");
      return Value::error();
    }
    unknown(e, env, false);
    return Value::error();
  }
  if (b->def) b->def->used = true;
  switch (b->kind) {
    case Binding::Kind::Lazy: {
      if (b->def) chain_.push_back(b->def);
      Value v = force(b->thunk);
      if (b->def) chain_.pop_back();
      return v;
    }
    case Binding::Kind::Val: return b->value;
    case Binding::Kind::Param: return Value::scalar(ir_.param(b->param));
    case Binding::Kind::Fn:
      error(DiagId::E0309, e.span, "'" + e.name + "' is a function; call it, as in " + e.name + "(...)");
      return Value::error();
  }
  return Value::error();
}

// `cell` depends on the domain as p does (a value that reads it is memoised
// per point and cell, never kept for every point). Outside repeat and polar
// it is E0320, with a note at the paint when a material's entry read it.
Value Checker::eval_cell(const Expr& e) {
  uses_p_ = true;
  if (cell_.ok()) return cell_;
  if (cell_deferred()) {
    cell_read_ = true;
    return Value::error();
  }
  Diagnostic* d = sink_.report(
      DiagId::E0320, e.span,
      "'cell' exists only inside the shape argument of repeat (the vec3 index of the copy) or polar (the sector "
      "index), and in the entries of a material painted there, as in repeat(box(vec3(0.4, 1 + hash(cell), 0.4)), "
      "vec3(2, 0, 2))");
  if (d && painted_at_)
    d->notes.push_back({painted_at_->span, "material '" + painted_at_->name +
                                               "' is painted here, outside the shape of any repeat or polar; paint the "
                                               "shape inside it, as in repeat(paint(box(0.4), " +
                                               painted_at_->name + "), vec3(2))"});
  return Value::error();
}

Value Checker::eval_binary(const Expr& e, const Env* env) {
  Value a = eval(*e.args[0].value, env);
  Value b = eval(*e.args[1].value, env);
  if (!a.ok() || !b.ok()) return Value::error();
  if (e.op == '&' || e.op == '|') return eval_logic(e, a, b);
  if (std::string_view("<>lgen").find(e.op) != std::string_view::npos) return eval_comparison(e, a, b);
  for (int side = 0; side < 2; ++side) {
    const Value& v = side ? b : a;
    std::string cond = text_at(e.args[static_cast<size_t>(side)].value->span, "c");
    std::string other = text_at(e.args[static_cast<size_t>(1 - side)].value->span, "x");
    std::string help = e.op == '*' ? "to scale by it, write select(" + cond + ", " + other + ", 0)"
                                   : "to count it as 1 or 0, write select(" + cond + ", 1, 0)";
    if (!is_number(v, e.args[static_cast<size_t>(side)].value->span, std::string("'") + e.op + "'", help))
      return Value::error();
  }
  if (a.type != b.type && a.type != Type::Float && b.type != Type::Float) {
    error(DiagId::E0405, e.span, "cannot apply '" + std::string(1, e.op) + "' to " + type_name(a.type) + " and " +
                                     type_name(b.type) + " (sizes must match, or one side must be a float)");
    return Value::error();
  }
  switch (e.op) {
    case '+': return lm::add(ir_, a, b);
    case '-': return lm::sub(ir_, a, b);
    case '*': return lm::mul(ir_, a, b);
    default:
      for (int i = 0; i < b.size(); ++i)
        if (ir_.is_const(b[i], 0.0) || ir_.is_const(b[i], -0.0)) {
          error(DiagId::E0504, e.args[1].value->span, "division by zero");
          return Value::error();
        }
      return lm::div(ir_, a, b);
  }
}

Value Checker::eval_swizzle(const Expr& e, const Env* env) {
  Value v = eval(*e.args[0].value, env);
  if (!v.ok()) return v;
  int idx[3];
  int n = static_cast<int>(e.name.size());
  bool ok = n >= 1 && n <= 3;
  for (int i = 0; ok && i < n; ++i) {
    char c = e.name[static_cast<size_t>(i)];
    idx[i] = c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
    ok = idx[i] >= 0 && idx[i] < v.size();
  }
  if (!is_number(v, e.args[0].value->span, "a swizzle", "a condition has no components")) return Value::error();
  if (!ok || v.type == Type::Float) {
    std::string comps = v.type == Type::Vec2 ? "x and y" : "x, y and z";
    error(DiagId::E0406, e.name_span,
          v.type == Type::Float ? "cannot swizzle a float: '." + e.name + "' needs a vector"
                                : "bad swizzle '." + e.name + "' on a " + type_name(v.type) + ": use 1 to 3 of " + comps);
    return Value::error();
  }
  return lm::swizzle(v, idx, n);
}

// ---- conditions ----

// The source text at span without parentheses around the whole, or fallback
// when it is too long to quote in a help line.
std::string Checker::text_at(Span span, const char* fallback) const {
  std::string_view t = src_.text(span);
  auto wrapped = [](std::string_view s) {  // the first '(' closes at the very end
    if (s.size() < 2 || s.front() != '(' || s.back() != ')') return false;
    int depth = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      depth += s[i] == '(' ? 1 : s[i] == ')' ? -1 : 0;
      if (depth == 0 && i + 1 < s.size()) return false;
    }
    return true;
  };
  while (wrapped(t)) t = t.substr(1, t.size() - 2);
  return t.size() <= 40 && t.find('\n') == std::string_view::npos ? std::string(t) : fallback;
}

// A condition is not a number (E0421): what used it, and how to say it.
bool Checker::is_number(const Value& v, Span span, const std::string& what, const std::string& help) {
  if (v.type != Type::Bool) return true;
  error_help(DiagId::E0421, span, what + " needs a number, not a condition (a condition is true or false)", help);
  return false;
}

// A number is not a condition (E0420): compare it.
bool Checker::is_condition(const Value& v, Span span, const std::string& what) {
  if (!v.ok() || v.type == Type::Bool) return v.ok();
  std::string x = text_at(span, "x");
  std::string help = v.type == Type::Float ? "compare it, e.g. " + x + " > 0"
                                           : "compare a component, e.g. " + x + ".x > 0";
  error_help(DiagId::E0420, span, what + " needs a condition (a comparison such as x > 0), not a " + type_name(v.type), help);
  return false;
}

Value Checker::eval_unary(const Expr& e, const Env* env) {
  Value v = eval(*e.args[0].value, env);
  if (!v.ok()) return v;
  if (e.op == '!') return is_condition(v, e.args[0].value->span, "'not'") ? lm::negate(ir_, v) : Value::error();
  std::string c = text_at(e.args[0].value->span, "c");
  if (!is_number(v, e.args[0].value->span, std::string("'") + e.op + "'", "to negate a condition, write not " + c))
    return Value::error();
  return e.op == '+' ? v : lm::neg(ir_, v);
}

// and, or: conditions on both sides (min and max over 1 and 0).
Value Checker::eval_logic(const Expr& e, const Value& a, const Value& b) {
  if (c_operator(e, a, b)) return Value::error();
  std::string what = std::string("'") + ast::op_spelling(e.op) + "'";
  bool ok = is_condition(a, e.args[0].value->span, what);
  ok = is_condition(b, e.args[1].value->span, what) && ok;
  if (!ok) return Value::error();
  return e.op == '&' ? lm::both(ir_, a, b) : lm::either(ir_, a, b);
}

// < <= > >= == != of two floats; a NaN compares false (ops.def).
Value Checker::eval_comparison(const Expr& e, const Value& a, const Value& b) {
  std::string what = std::string("'") + ast::op_spelling(e.op) + "'";
  const char* help = "compare numbers, and combine conditions with and, or, not";
  if (!is_number(a, e.args[0].value->span, what, help) || !is_number(b, e.args[1].value->span, what, help))
    return Value::error();
  if (a.type != Type::Float || b.type != Type::Float) {
    const Expr& vec = *e.args[a.type != Type::Float ? 0 : 1].value;
    std::string x = text_at(vec.span, "v");
    error_help(DiagId::E0422, vec.span,
               what + " compares floats, but this is a " + type_name(a.type != Type::Float ? a.type : b.type),
               "compare components, e.g. " + x + ".x " + ast::op_spelling(e.op) + " 0, or lengths with length(" + x + ")");
    return Value::error();
  }
  switch (e.op) {
    case '<': return lm::less(ir_, a, b);
    case 'l': return lm::less_eq(ir_, a, b);
    case '>': return lm::less(ir_, b, a);
    case 'g': return lm::less_eq(ir_, b, a);
    case 'e': return lm::equal(ir_, a, b);
    default: return lm::negate(ir_, lm::equal(ir_, a, b));  // 'n': true with a NaN
  }
}

// if c then a else b: both branches are checked and computed (the IR is
// branch-free), and must have one type; a shape keeps the chosen side's
// material.
Value Checker::eval_if(const Expr& e, const Env* env) {
  Value c = eval(*e.args[0].value, env);
  Value a = eval(*e.args[1].value, env);
  Value b = eval(*e.args[2].value, env);
  if (c.ok() && !is_condition(c, e.args[0].value->span, "'if'")) return Value::error();
  if (!c.ok() || !a.ok() || !b.ok()) return Value::error();
  if (a.type != b.type) {
    error_help(DiagId::E0423, e.args[2].value->span,
               std::string("the branches of 'if' differ: 'then' gives a ") + type_name(a.type) + ", 'else' a " +
                   type_name(b.type),
               "give both branches one type (no broadcast here: write vec3(x) for a vec3 of a float x)");
    return Value::error();
  }
  return lm::choose(ir_, mats_, c, a, b);
}

// p and t cannot be redefined (E0307): whoever evaluates the field sets
// them (every domain operation moves p, the renderer sets t), and a name of
// the scene's own would silently cut the scene off from them. Any other
// built-in name (PI, TAU, cell, a built-in function) is hidden by the
// definition within its scope, with warning W0010 and a note naming it.
bool Checker::reserved(std::string_view name, Span span) {
  std::string quoted = "'" + std::string(name) + "'";
  if (name == "p" || name == "t") {
    error(DiagId::E0307, span, quoted + (name == "p" ? " is the point where the field is evaluated, which every domain operation moves"
                                                     : " is the time, which the renderer sets for each frame") +
                                   "; a definition could not follow it, so it cannot be redefined: choose another name");
    return true;
  }
  std::string hidden;
  if (const BuiltinDecl* b = find_builtin(name)) hidden = "the built-in function " + signature(*b);
  else if (name == "cell") hidden = "the built-in 'cell', the index of the copy inside repeat and polar";
  else if (name == "PI" || name == "TAU") hidden = "the built-in constant " + std::string(name);
  else return false;
  Diagnostic* d = sink_.report(DiagId::W0010, span, "this definition of " + quoted + " hides a built-in name where it is visible");
  if (d) {
    d->notes.push_back({{}, "it hides " + hidden, false});
    d->help = "rename it to keep the built-in in reach";
  }
  return false;
}

Value Checker::eval_block(const Expr& e, const Env* env) {
  std::vector<std::pair<Def*, Thunk*>> local;
  std::unordered_set<std::string_view> names;
  const Env* outside = env;
  FrameIndex* index = nullptr;  // made when the block's first frame is new
  for (const ast::Let& l : e.lets) {
    if (reserved(l.name, l.name_span)) continue;
    if (!names.insert(l.name).second) {
      error(DiagId::E0303, l.name_span, "'" + l.name + "' is already defined in this block");
      continue;
    }
    Def* def = define(l.name, l.name_span, l.fixed ? "fix" : "let", true);
    Thunk* th = thunk_for(l.value.get(), env);
    if (l.fixed) th = interned_value_thunk(force(th));  // at the point where the block is entered
    local.push_back({def, th});
    Binding b;
    b.kind = Binding::Kind::Lazy;
    b.thunk = th;
    b.def = def;
    env = bind_indexed(env, l.name, b, index, outside);
  }
  Value v = eval(*e.body, env);
  // Unused lets are still checked, at this point; check_unused warns about
  // the ones no evaluation of the block used.
  for (const auto& [def, th] : local)
    if (!def->used) force(th);
  return v;
}

}  // namespace sdf::check_detail
