// Checker: iterate, a loop with state unrolled into its trips. The names of
// its state and lets, the trips with their exit test, the boundaries
// recorded for Ir::mark_loop, and the warnings about unused lets and state
// never assigned.
#include "checker_internal.h"

namespace sdf::check_detail {

// ---- iterate ----
// The trips are unrolled: trip k binds the loop variable and the state
// entering it, runs the body's lines in order (a let is lazy, as in a
// block; an assignment is evaluated at once and rebinds its state variable
// for the lines after it), and its assignments are the state entering trip
// k + 1. With an exit test, a done flag (false entering trip 0) becomes
// done or test(state, i) at the start of each trip, and the state leaving the
// trip is select(done, state entering, state assigned): once the test holds
// the state stays frozen. The trips are recorded with Ir::mark_loop.
Value Checker::eval_iterate(const Expr& e, const Env* env) {
  auto range = loop_range(*e.args[0].value, *e.args[1].value, env);
  std::vector<StateVar> state;
  bool names_ok = iterate_names(e);
  if (!init_state(e, env, state) || !range || !names_ok) return Value::error();
  NodeId done = e.op ? ir_.constant(0) : Ir::kNoNode;
  Ir::LoopMark mark{.boundary = {boundary(state, done)}};
  TripLets first;
  for (double i = range->first; i < range->second; ++i) {
    if (!trip(e, env, i, state, done, i == range->first ? &first : nullptr)) return Value::error();
    mark.boundary.push_back(boundary(state, done));
  }
  iterate_warnings(e, first);
  if (mark.boundary.size() > 1 && marked_.insert(mark.boundary).second) ir_.mark_loop(std::move(mark));
  for (const StateVar& s : state) {
    Binding b;
    b.value = s.value;
    env = bind(env, s.name, b);
  }
  return eval(*e.body, env);
}

// The names of an iterate, checked once before its trips: state variables
// and the body's lets are unique (among both, and apart from the loop
// variable), none is reserved, and every assignment is to a state variable.
bool Checker::iterate_names(const Expr& e) {
  bool ok = !reserved(e.name, e.name_span);
  std::unordered_map<std::string_view, Span> seen{{e.name, e.name_span}};
  auto fresh = [&](const ast::Let& l, const char* what) {
    if (reserved(l.name, l.name_span)) return false;
    auto [it, added] = seen.try_emplace(l.name, l.name_span);
    if (added) return true;
    Diagnostic* d = sink_.report(DiagId::E0303, l.name_span, "'" + l.name + "' is already defined in this iterate");
    if (d) d->notes.push_back({it->second, std::string("the first definition is here; a ") + what + " needs a name of its own"});
    return false;
  };
  for (const ast::Let& l : e.lets) ok &= fresh(l, "state variable");
  std::unordered_set<std::string_view> states;
  for (const ast::Let& l : e.lets) states.insert(l.name);
  for (const ast::Let& l : e.steps) {
    if (!l.assign) {
      ok &= fresh(l, "let");
      continue;
    }
    if (states.count(l.name)) continue;
    std::string msg = "'" + l.name + "' is not a state variable of this iterate; only its state variables (";
    for (size_t k = 0; k < e.lets.size(); ++k) msg += (k ? ", " : "") + e.lets[k].name;
    error(DiagId::E0530, l.name_span, msg + ") can be assigned; to name a value, write 'let " + l.name + " = ...'");
    ok = false;
  }
  return ok;
}

// The initial values, each a float, vec2 or vec3: that type is the state
// variable's for every trip.
bool Checker::init_state(const Expr& e, const Env* env, std::vector<StateVar>& state) {
  bool ok = true;
  for (const ast::Let& l : e.lets) {
    Value v = eval(*l.value, env);
    if (v.type == Type::Bool) {
      error(DiagId::E0531, l.value->span, "state variable '" + l.name + "' must start as a float, vec2 or vec3, got a " +
                                              "condition; to carry a condition, carry select(c, 1, 0)");
      v = Value::error();
    }
    ok &= v.ok();
    state.push_back({l.name, v});
  }
  return ok;
}

// One trip: the loop variable and the state bound, the exit test, the
// body's lines in order. first (trip 0's) collects the body's lets.
bool Checker::trip(const Expr& e, const Env* env, double i, std::vector<StateVar>& state, NodeId& done,
                   TripLets* first) {
  Binding ib;
  ib.value = lm::num(ir_, i);
  env = bind(env, e.name, ib);
  for (const StateVar& s : state) {
    Binding b;
    b.value = s.value;
    env = bind(env, s.name, b);
  }
  if (e.op) {
    Value test = exit_test(e, env);
    if (!test.ok()) return false;
    // also in trip 0 (done is false there): every trip makes the same nodes
    done = lm::either(ir_, {Type::Bool, {done}}, test)[0];
  }
  std::vector<Value> next;
  for (const StateVar& s : state) next.push_back(s.value);
  for (const ast::Let& l : e.steps) {
    Binding b;
    if (!l.assign) {
      b.kind = Binding::Kind::Lazy;
      b.thunk = thunk_for(l.value.get(), env);
      b.def = step_defs_.try_emplace(&l, nullptr).first->second;
      if (!b.def) b.def = step_defs_[&l] = define(l.name, l.name_span, "let");
      if (first) first->lets.push_back({b.def, b.thunk});
      env = bind(env, l.name, b);
      continue;
    }
    size_t k = 0;
    while (state[k].name != l.name) ++k;  // iterate_names checked it is there
    Value v = eval(*l.value, env);
    if (!v.ok()) return false;
    if (v.type != state[k].value.type) {
      Diagnostic* d = sink_.report(DiagId::E0531, l.value->span,
                                   "'" + l.name + "' is a " + type_name(state[k].value.type) + " (its initial value's type), " +
                                       "but this gives it a " + type_name(v.type) + "; a state variable keeps one type");
      if (d) d->notes.push_back({e.lets[k].value->span, "its initial value is here"});
      return false;
    }
    next[k] = v;
    b.value = v;
    env = bind(env, l.name, b);
  }
  for (size_t k = 0; k < state.size(); ++k)
    state[k].value = e.op ? lm::choose(ir_, mats_, {Type::Bool, {done}}, state[k].value, next[k]) : next[k];
  return true;
}

// until TEST: done once TEST holds; while TEST: done once it fails.
Value Checker::exit_test(const Expr& e, const Env* env) {
  const Expr& test = *e.args[2].value;
  Value v = eval(test, env);
  if (!v.ok()) return v;
  if (v.type != Type::Bool) {
    error(DiagId::E0532, test.span, std::string("the test after '") + (e.op == 'u' ? "until" : "while") +
                                        "' must be a condition, such as 'length(z) > 2', got " + type_name(v.type));
    return Value::error();
  }
  return e.op == 'u' ? v : lm::negate(ir_, v);
}

// The state as scalar nodes, then the done flag when there is an exit test.
std::vector<NodeId> Checker::boundary(const std::vector<StateVar>& state, NodeId done) const {
  std::vector<NodeId> out;
  for (const StateVar& s : state)
    for (int k = 0; k < s.value.size(); ++k) out.push_back(s.value[k]);
  if (done != Ir::kNoNode) out.push_back(done);
  return out;
}

// Once per iterate: a let of the body that no trip used (still checked, in
// the first trip), a state variable that no line assigns.
void Checker::iterate_warnings(const Expr& e, const TripLets& first) {
  for (const auto& [def, th] : first.lets)
    if (!def->used) force(th);
  if (sink_.has_errors()) return;
  for (const auto& [def, th] : first.lets)
    if (!def->used && step_warned_.insert(def).second)
      sink_.report(DiagId::W0002, def->span, "let '" + std::string(def->name) + "' is never used");
  for (const ast::Let& s : e.lets) {
    bool set = false;
    for (const ast::Let& l : e.steps) set |= l.assign && l.name == s.name;
    if (!set && step_warned_.insert(&s).second)
      sink_.report(DiagId::W0030, s.name_span,
                   "state variable '" + s.name + "' is never assigned in the body, so it keeps its initial value: " +
                       "make it a let before the iterate, or assign it");
  }
}

}  // namespace sdf::check_detail
