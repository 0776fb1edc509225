// Checker: calls. Loop ranges and for loops among arguments, binding
// arguments by position and name, user functions, and built-ins: the
// Lowering a built-in sees, the conversion of each argument to its declared
// type and range, the W0004 size checks, and the marks of exact distances.
#include "checker_internal.h"

namespace sdf::check_detail {

// ---- the Lowering a built-in sees ----
class CallLowering final : public Lowering {
 public:
  CallLowering(Checker& c, const BuiltinDecl& d, const Expr& call, const Env* env, std::vector<Slot>& slots)
      : c_(c), d_(d), call_(call), env_(env), slots_(slots) {}

  Ir& ir() override { return c_.ir(); }
  Value point() override { return c_.point(); }
  Value arg(size_t i) override { return note(c_.convert(d_, i, c_.force(thunk(i)), slots_[i].span)); }
  Value arg_at(size_t i, const Value& p) override {
    return note(c_.convert(d_, i, c_.force_at(thunk(i), p), slots_[i].span));
  }
  Value arg_at(size_t i, const Value& p, const Value& cell) override {
    return note(c_.convert(d_, i, c_.force_at(thunk(i), p, cell), slots_[i].span));
  }
  Type arg_type(size_t i) override { return note(c_.type_of(thunk(i))).type; }
  size_t rest_count() override { return slots_[0].values.size(); }
  Value rest(size_t j) override {
    return c_.palette_member(call_, j, rest_count(), note(c_.convert(d_, 0, c_.force(slots_[0].values[j]), slots_[0].span)));
  }
  bool one_loop() override { return call_.args.size() == 1 && call_.args[0].is_for; }
  Span call_span() override { return call_.span; }
  void error(DiagId id, Span span, std::string message) override { c_.error(id, span, std::move(message)); }
  Materials& materials() override { return c_.materials(); }
  void octave(NodeId term, NodeId amplitude, int index) override { c_.octave(term, amplitude, index); }
  bool material_arg(size_t i, uint32_t& out) override {
    const Expr* e = arg_expr(i);
    if (e && c_.material_at(*e, out)) return true;
    poisoned_ = true;
    return false;
  }
  bool axis_arg(size_t i, std::array<double, 3>& out) override {
    const Expr* e = arg_expr(i);
    if (!e) {
      std::copy(d_.params[i].def.begin(), d_.params[i].def.end(), out.begin());
      return true;
    }
    std::optional<bool> named = c_.axis_name(*e, env_, out);
    bool ok = named ? *named : c_.axis_value(d_, i, *e, arg(i), out);
    poisoned_ = poisoned_ || !ok;
    return ok;
  }
  bool poisoned() const { return poisoned_; }

 private:
  // The expression given for parameter i (bind_args accepted the call).
  const Expr* arg_expr(size_t i) const {
    size_t positional = 0;
    for (const ast::Arg& a : call_.args) {
      if (a.is_for) continue;
      if (a.name.empty() ? positional++ == i : a.name == d_.params[i].name) return a.value.get();
    }
    return nullptr;
  }
  // A parameter left out gets its declared default, made once per call.
  Thunk* thunk(size_t i) {
    if (slots_[i].values.empty()) slots_[i].values.push_back(default_thunk(i));
    return slots_[i].values[0];
  }
  Thunk* default_thunk(size_t i) {
    const ParamDecl& p = d_.params[i];
    Ir& ir = c_.ir();
    std::array<NodeId, 3> comps{};
    for (size_t k = 0; k < 3; ++k) comps[k] = ir.constant(p.def[k < p.def.size() ? k : 0]);
    Type t = p.def.size() == 1 ? Type::Float : static_cast<Type>(p.def.size());
    return c_.value_thunk({t, comps});
  }
  Value note(const Value& v) {
    if (!v.ok()) poisoned_ = true;
    return v;
  }

  Checker& c_;
  const BuiltinDecl& d_;
  const Expr& call_;
  const Env* env_;
  std::vector<Slot>& slots_;
  bool poisoned_ = false;
};

// ---- calls ----

// The trips from..to of a for loop or an iterate: whole numbers known at
// compile time, counted against the limit on one loop and on all together.
std::optional<std::pair<double, double>> Checker::loop_range(const Expr& from_e, const Expr& to_e, const Env* env) {
  auto from = const_number(from_e, env, "the start of a loop");
  auto to = const_number(to_e, env, "the end of a loop");
  if (!from || !to) return std::nullopt;
  Span range = Span::cover(from_e.span, to_e.span);
  if (*from != std::floor(*from) || *to != std::floor(*to)) {
    error(DiagId::E0501, range, "loop bounds must be whole numbers, got " + number_text(*from) + ".." + number_text(*to));
    return std::nullopt;
  }
  double trips = *to - *from;
  if (trips > limits_.max_loop_trips) {
    error(DiagId::E0502, range,
          "this loop runs " + number_text(trips) + " times; the loop limit is " + std::to_string(limits_.max_loop_trips));
    return std::nullopt;
  }
  total_trips_ += static_cast<long long>(std::max(trips, 0.0));
  if (total_trips_ > limits_.max_total_trips) {
    error(DiagId::E0507, range,
          "the loops of this scene unroll to more than " + std::to_string(limits_.max_total_trips) +
              " trips in all, here; the limit on all loop trips together is " +
              std::to_string(limits_.max_total_trips) + " (nested loops multiply: lower their counts)");
    throw Abort{};
  }
  return std::pair{*from, *to};
}

bool Checker::expand_for(const Expr& loop, const Env* env, std::vector<Thunk*>& out) {
  auto range = loop_range(*loop.args[0].value, *loop.args[1].value, env);
  if (!range) return false;
  auto [from, to] = *range;
  if (reserved(loop.name, loop.name_span)) return false;
  for (double i = from; i < to; ++i) {
    Binding b;
    b.kind = Binding::Kind::Val;
    b.value = lm::num(ir_, i);
    out.push_back(thunk_for(loop.body.get(), bind(env, loop.name, b)));
  }
  return true;
}

bool Checker::bind_args(const Expr& call, const Env* env, const std::vector<std::string_view>& names, bool variadic,
                        const std::string& callee, std::vector<Slot>& slots) {
  slots.assign(names.size(), {});
  bool ok = true, named_seen = false;
  size_t positional = 0;
  Span surplus{0, 0};
  auto extend = [](Slot& slot, Span span) {
    slot.span = slot.values.empty() && slot.span.end == 0 ? span : Span::cover(slot.span, span);
  };
  auto describe = [&] {
    return callee + " takes " + std::to_string(names.size()) + " argument" + (names.size() == 1 ? "" : "s");
  };
  for (const ast::Arg& a : call.args) {
    if (a.is_for) {
      if (!variadic) {
        error(DiagId::E0203, a.value->span, "a for loop can only stand among the arguments of a combining call; " +
                                                callee + " takes fixed arguments");
        ok = false;
        continue;
      }
      extend(slots[0], a.value->span);
      ok &= expand_for(*a.value, env, slots[0].values);
      continue;
    }
    Thunk* th = arg_thunk(a.value.get(), env);
    if (a.name.empty()) {
      if (named_seen) {
        error(DiagId::E0408, a.value->span, "a positional argument cannot follow a named one");
        ok = false;
        continue;
      }
      size_t i = variadic ? 0 : positional++;
      if (i >= names.size()) {  // one error for all the surplus arguments
        surplus = surplus.end == 0 ? a.value->span : Span::cover(surplus, a.value->span);
        ok = false;
        continue;
      }
      extend(slots[i], a.value->span);
      slots[i].values.push_back(th);
      continue;
    }
    named_seen = true;
    size_t i = 0;
    while (i < names.size() && names[i] != a.name) ++i;
    if (i == names.size() || (variadic && i == 0)) {
      std::vector<std::string_view> named(names.begin() + (variadic ? 1 : 0), names.end());
      std::string_view guess = closest_name(a.name, named);
      if (guess.empty() && named.size() == 1) guess = named[0];  // the only one there is: k for 'r: 0.2'
      std::string msg = callee + " has no parameter '" + a.name + "'";
      if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
      error_help(DiagId::E0402, a.name_span, msg, unknown_arg_help(callee, a, guess));
      ok = false;
      continue;
    }
    if (!slots[i].values.empty()) {
      error(DiagId::E0403, a.name_span, "argument '" + a.name + "' of " + callee + " is given twice");
      ok = false;
      continue;
    }
    slots[i].values.push_back(th);
    slots[i].span = a.value->span;
  }
  if (surplus.end != 0) error(DiagId::E0401, surplus, describe() + ", but more were given");
  return ok;
}

Value Checker::eval_call(const Expr& e, const Env* env) {
  const Binding* b = lookup(env, e.name);
  if (b) {
    if (b->def) b->def->used = true;
    if (b->kind == Binding::Kind::Fn) return call_user(e, env, *b);
    error(DiagId::E0308, e.name_span, "'" + e.name + "' is a value, not a function");
    return Value::error();
  }
  if (const BuiltinDecl* d = find_builtin(e.name)) return call_builtin(e, env, *d);
  for (const ast::Stmt* f : active_fns_)
    if (f->name == e.name) {
      error(DiagId::E0306, e.name_span, "function '" + e.name + "' calls itself; recursion is not allowed");
      return Value::error();
    }
  unknown(e, env, true);
  for (const ast::Arg& a : e.args)  // still check the arguments, and count their uses
    if (!a.is_for) eval(*a.value, env);
  return Value::error();
}

Value Checker::call_user(const Expr& e, const Env* env, const Binding& fn) {
  const ast::Stmt& f = *fn.fn;
  if (f.params.size() > static_cast<size_t>(limits_.max_fn_params)) return Value::error();  // E0509, reported
  std::vector<std::string_view> names;
  for (const ast::FnParam& p : f.params) names.push_back(p.name);
  std::vector<Slot> slots;
  if (!bind_args(e, env, names, false, "'" + f.name + "'", slots)) return Value::error();
  const Env* fenv = fn.fn_env;
  bool ok = true;
  for (size_t i = 0; i < f.params.size(); ++i) {
    Thunk* th;
    if (!slots[i].values.empty()) {
      th = slots[i].values[0];
    } else if (f.params[i].default_value) {
      th = thunk_for(f.params[i].default_value.get(), fn.fn_env);
    } else {
      error(DiagId::E0404, e.span, "missing argument '" + f.params[i].name + "' of '" + f.name + "'");
      ok = false;
      continue;
    }
    Binding b;
    b.kind = Binding::Kind::Lazy;
    b.thunk = th;
    fenv = bind(fenv, f.params[i].name, b);
  }
  if (!ok) return Value::error();
  // memoised by (function, argument thunks, point): fenv is interned
  active_fns_.push_back(&f);
  if (fn.def) chain_.push_back(fn.def);
  Value v = force(thunk_for(f.value.get(), fenv));
  if (fn.def) chain_.pop_back();
  active_fns_.pop_back();
  return v;
}

Value Checker::call_builtin(const Expr& e, const Env* env, const BuiltinDecl& d) {
  if (positional_blend(e, d) || split_vector(e, env, d)) return Value::error();
  std::vector<std::string_view> names;
  for (const ParamDecl& p : d.params) names.push_back(p.name);
  std::vector<Slot> slots;
  if (!bind_args(e, env, names, d.flags.variadic, "'" + std::string(d.name) + "'", slots)) return Value::error();
  bool ok = true;
  for (size_t i = 0; i < d.params.size(); ++i) {
    if (!slots[i].values.empty() || !d.params[i].def.empty()) continue;
    if (d.flags.variadic && i == 0)
      error(DiagId::E0404, e.span, std::string(d.name) + " needs at least one value: " + signature(d));
    else
      error(DiagId::E0404, e.span, "missing argument '" + std::string(d.params[i].name) + "' of " + signature(d));
    ok = false;
  }
  if (!ok) return Value::error();
  CallLowering L(*this, d, e, env, slots);
  // Everything but lazy fixed parameters is evaluated here, at the call's
  // point, so that a bad argument stops the call before it lowers.
  std::vector<Value> vals;
  for (size_t i = 0; i < d.params.size(); ++i) {
    PType t = d.params[i].type;
    bool lazy = t == PType::Shape || t == PType::Lazy || t == PType::Material || t == PType::Axis;
    if (d.flags.variadic && i == 0) {
      for (size_t j = 0; j < L.rest_count(); ++j) vals.push_back(L.rest(j));
    } else if (!lazy) {
      vals.push_back(L.arg(i));
    }
  }
  if (L.poisoned()) return Value::error();
  if (d.flags.componentwise) {
    Type vec = Type::Float;
    for (const Value& v : vals) {
      if (v.type == Type::Float) continue;
      if (vec != Type::Float && v.type != vec) {
        error(DiagId::E0405, e.span, std::string(d.name) + ": the arguments mix " + type_name(vec) + " and " +
                                         type_name(v.type) + " (sizes must match, or be a float)");
        return Value::error();
      }
      vec = v.type;
    }
  }
  Value r = d.lower(L);
  if (L.poisoned()) return Value::error();
  mark_exact(d, L, vals, r);
  return r;
}

// A primitive's distance is exact in its point where its arguments do not
// vary with the point (sphere(p.x) is not a sphere's distance).
void Checker::mark_exact(const BuiltinDecl& d, Lowering& L, const std::vector<Value>& args, const Value& r) {
  if (!d.flags.exact || r.type != Type::Float || !ir_.varies(r[0]) || op_info(ir_.node(r[0]).op).leaf) return;
  for (const Value& v : args)
    for (int k = 0; k < v.size(); ++k)
      if (ir_.varies(v[k])) return;
  Value p = L.point();
  ir_.mark_exact(r[0], {p[0], p[1], p[2]});
}

// Converts an argument to its declared type and checks its declared range.
Value Checker::convert(const BuiltinDecl& d, size_t i, const Value& v, Span span) {
  if (!v.ok()) return v;
  const ParamDecl& p = d.params[i];
  std::string who = "argument '" + std::string(p.name) + "' of " + d.name;
  auto mismatch = [&](const char* want) {
    error(DiagId::E0405, span, who + " must be " + want + ", got " + type_name(v.type));
    return Value::error();
  };
  if (p.type == PType::Bool) return is_condition(v, span, who) ? v : Value::error();
  std::string cond = d.flags.variadic && i == 0 ? "c" : text_at(span, "c");  // a variadic slot spans all its values
  if (!is_number(v, span, who, "to pass it as 1 or 0, write select(" + cond + ", 1, 0)"))
    return Value::error();
  Value r = v;
  switch (p.type) {
    case PType::Float: if (v.type != Type::Float) return mismatch("a float"); break;
    case PType::Shape: if (v.type != Type::Float) return mismatch("a shape (a float distance)"); break;
    case PType::Vec2:
    case PType::Vec3: {
      Type want = p.type == PType::Vec2 ? Type::Vec2 : Type::Vec3;
      if (v.type == Type::Float) r = {want, {v[0], v[0], v[0]}};
      else if (v.type != want) return mismatch(p.type == PType::Vec2 ? "a vec2" : "a vec3");
      break;
    }
    case PType::Any:
    case PType::Axis:  // axis_value checks it, with its help
    case PType::Lazy:
    case PType::Material:
    case PType::Bool: break;
  }
  if (p.check == Check::None) return r;
  bool all_const = lm::is_const(ir_, r);
  if ((p.check == Check::Count || p.check == Check::Counts || p.check == Check::Const) && !all_const) {
    error(DiagId::E0407, span, who + " must be known at compile time (a number, not a param or an expression of p)");
    return Value::error();
  }
  auto bad = [&](const std::string& what) {
    error(DiagId::E0501, span, who + " " + what);
    return Value::error();
  };
  if (p.check == Check::NonZero) {
    bool zero = all_const;
    for (int k = 0; zero && k < r.size(); ++k) zero = ir_.const_value(r[k]) == 0;
    return zero ? bad("must not be zero") : r;
  }
  for (int k = 0; k < r.size(); ++k) {
    const Node& n = ir_.node(r[k]);
    std::string comp;
    if (r.size() > 1) comp.append(" (component ").append(1, "xyz"[k]).append(")");
    if (n.op == Op::Param) {
      const ParamInfo& pi = params_[static_cast<size_t>(n.value)];
      std::string range = "param '" + pi.name + "' ranges over [" + number_text(pi.lo) + ", " + number_text(pi.hi) + "]";
      if (p.check == Check::NonNeg && pi.lo < 0) return bad("must be >= 0, but " + range + comp);
      if (p.check == Check::Positive && pi.lo <= 0) return bad("must be > 0, but " + range + comp);
      continue;
    }
    if (n.op != Op::Const) {
      check_size(p, who, r[k], comp, span);
      continue;
    }
    double x = n.value;
    switch (p.check) {
      case Check::NonNeg: if (x < 0) return bad("must be >= 0, got " + number_text(x) + comp); break;
      case Check::Positive: if (x <= 0) return bad("must be > 0, got " + number_text(x) + comp); break;
      case Check::Count:
        if (x != std::floor(x) || x < 1 || x > p.hi)
          return bad("must be a whole number from 1 to " + number_text(p.hi) + ", got " + number_text(x));
        break;
      case Check::Counts:
        if (x != std::floor(x) || x < 0 || x > p.hi)
          return bad("must be whole numbers from 0 to " + number_text(p.hi) + ", got " + number_text(x) + comp);
        break;
      case Check::None:     // returned above
      case Check::NonZero:  // returned above
      case Check::Const: break;
    }
  }
  return r;
}

// The help for a named argument the callee lacks: min and max given a
// blend radius are the smooth combinations; otherwise the guessed name.
std::string Checker::unknown_arg_help(const std::string& callee, const ast::Arg& a, std::string_view guess) const {
  std::string value = text_at(a.value->span, "...");
  if ((callee == "'min'" || callee == "'max'") && (a.name == "k" || a.name == "r"))
    return std::string("to blend shapes over a radius, write ") + (callee == "'min'" ? "smooth_union" : "smooth_intersect") +
           "(a, b, k: " + value + ")";
  if (guess.empty()) return "";
  return "write '" + std::string(guess) + ": " + value + "'";
}

// ---- axes ----

// A bare x, y or z names an axis unless a definition of that name is in
// scope (which then shadows it, as any definition does); another name that
// is neither defined nor an input is an unknown axis. nullopt: not a name
// of an axis, to be evaluated as a value.
std::optional<bool> Checker::axis_name(const Expr& e, const Env* env, std::array<double, 3>& out) {
  if (e.kind != ExprKind::Name || lookup(env, e.name)) return std::nullopt;
  for (size_t k = 0; k < 3; ++k)
    if (e.name == std::string_view("xyz" + k, 1)) {
      out = {0, 0, 0};
      out[k] = 1;
      return true;
    }
  if (std::find(std::begin(kInputs), std::end(kInputs), e.name) != std::end(kInputs)) return std::nullopt;
  std::string msg = "unknown axis '" + e.name + "'";
  std::string lower = e.name;
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (lower.size() == 1 && std::string_view("xyz").find(lower) != std::string_view::npos)
    msg += " (did you mean '" + lower + "'?)";
  error_help(DiagId::E0301, e.span, msg, "an axis is x, y or z, or a constant vec3 such as vec3(1, 1, 0)");
  return false;
}

// An axis given as a value: a constant, finite, non-zero vec3, normalised.
bool Checker::axis_value(const BuiltinDecl& d, size_t i, const Expr& e, const Value& v, std::array<double, 3>& out) {
  if (!v.ok()) return false;
  std::string who = "argument '" + std::string(d.params[i].name) + "' of " + d.name;
  if (v.type != Type::Vec3) {
    bool shadowed = e.kind == ExprKind::Name && e.name.size() == 1 && std::string_view("xyz").find(e.name) != std::string_view::npos;
    std::string help = shadowed ? "'" + e.name + "' here is the definition in scope, not the " + e.name +
                                      " axis; for the axis write its vec3, or rename the definition"
                                : "an axis is x, y or z, or a constant vec3 such as vec3(1, 1, 0)";
    error_help(DiagId::E0405, e.span, who + " must be x, y, z or a vec3, got " + type_name(v.type), help);
    return false;
  }
  if (!lm::is_const(ir_, v)) {
    error_help(DiagId::E0407, e.span, who + " must be known at compile time (a direction, not a param or an expression of p)",
               "the axis sets the operation's frame once; to turn a result by a param, rotate it: rotate(shape, axis, angle)");
    return false;
  }
  for (size_t k = 0; k < 3; ++k) out[k] = ir_.const_value(v[static_cast<int>(k)]);
  double len = std::hypot(out[0], out[1], out[2]);
  if (!(len > 0) || !std::isfinite(len)) {
    error_help(DiagId::E0501, e.span, who + (len == 0 ? " must not be the zero vector" : " must be finite"),
               "give a direction, as in axis: vec3(1, 1, 0), or name one: axis: x");
    return false;
  }
  for (double& c : out) c /= len;
  return true;
}

// W0004: a radius or size (Check::Positive or NonNeg) that is not a
// constant or a param (those are E0501) but an expression that can be
// negative by the range analysis, or that varies smoothly with p: the shape
// is then no longer a distance. A size that depends on p only through
// floor, sign, step or repeat_cell (a per-cell value) is constant within
// each cell.
void Checker::check_size(const ParamDecl& p, const std::string& who, NodeId n, const std::string& comp, Span span) {
  if (p.check != Check::NonNeg && p.check != Check::Positive) return;
  bool positive = p.check == Check::Positive;
  if (ir_.varies(n) && smooth_in_p(n)) {
    Diagnostic* d = sink_.report(DiagId::W0004, span, who + " depends on the point p" + comp +
                                                          ": the shape's value is then no longer its distance");
    if (d) d->help = "give it a value that does not read p, or check the field's steps with 'sdfc audit'";
    return;
  }
  const Interval& r = ir_.range(n);
  if (positive ? r.lo > 0 : r.lo >= 0) return;
  auto short_text = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", x);
    return std::string(buf);
  };
  std::string range = "[" + short_text(r.lo) + ", " + short_text(r.hi) + "]";
  Diagnostic* d = sink_.report(DiagId::W0004, span, who + " must be " + (positive ? "> 0" : ">= 0") +
                                                        ", but can be " + (r.lo < 0 ? "negative" : "zero") +
                                                        ": its values lie in " + range + comp);
  if (d) d->help = positive ? "keep it above 0, e.g. with max(..., 0.001)" : "keep it at or above 0, e.g. with max(..., 0) or abs(...)";
}

// The node reads x, y or z other than only through floor, sign, step or repeat_cell.
// Operands come before their nodes, so the arena is walked once, in order.
bool Checker::smooth_in_p(NodeId id) {
  for (size_t i = smooth_.size(); i <= id; ++i) {
    const Node& n = ir_.node(static_cast<NodeId>(i));
    bool smooth = n.op == Op::X || n.op == Op::Y || n.op == Op::Z;
    if (!smooth && n.op != Op::Floor && n.op != Op::Sign && n.op != Op::Step && n.op != Op::RepeatCell) {
      const NodeId ops[3] = {n.a, n.b, n.c};
      for (int k = 0; k < op_info(n.op).arity; ++k) smooth = smooth || smooth_[ops[k]] != 0;
    }
    smooth_.push_back(smooth ? 1 : 0);
  }
  return smooth_[id] != 0;
}

}  // namespace sdf::check_detail
