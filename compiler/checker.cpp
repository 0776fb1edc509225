#include "checker.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <deque>
#include <map>
#include <utility>
#include <unordered_map>
#include <unordered_set>

#include "blocks.h"
#include "builtins.h"
#include "lower_math.h"

namespace sdf {

namespace {

using ast::Expr;
using ast::ExprKind;

struct Abort {};  // a limit was hit: stop lowering, the error is reported

// A definition the user wrote, for "unused" warnings.
struct Def {
  std::string_view name;
  Span span;
  const char* kind;  // "let", "fn", "param"
  bool used = false;
};

struct Env;

// An unevaluated expression with its environment, or a ready value.
struct Thunk {
  const Expr* expr = nullptr;
  const Env* env = nullptr;
  bool is_value = false;
  Value value;
};

struct Binding {
  enum class Kind { Lazy, Val, Fn, Param } kind = Kind::Val;
  Thunk* thunk = nullptr;
  Value value;
  const ast::Stmt* fn = nullptr;
  const Env* fn_env = nullptr;
  uint32_t param = 0;
  Def* def = nullptr;
};

// One binding per frame; frames link outwards. Definitions are visible after
// the point where they are made, so each one adds a frame. The definitions of
// one scope that may be many (the top level, a block's lets) are also in an
// index of that scope, so a name there is one look-up, not a walk.
struct Env;
using FrameIndex = std::unordered_map<std::string_view, const Env*>;

struct Env {
  const Env* parent;
  std::string_view name;
  Binding b;
  // For a definition of an indexed scope: the scope's index, this frame's
  // ordinal in it, and the frame outside the scope (null at the top level).
  const FrameIndex* scope = nullptr;
  int ordinal = -1;
  const Env* outside = nullptr;
};

struct MemoKey {
  const Thunk* thunk;
  NodeId x, y, z;
  bool operator==(const MemoKey&) const = default;
};
struct MemoHash {
  size_t operator()(const MemoKey& k) const {
    size_t h = std::hash<const void*>()(k.thunk);
    for (NodeId v : {k.x, k.y, k.z}) h = h * 1000003u ^ v;
    return h;
  }
};

// The arguments of one call after binding: per parameter, the thunks given
// (several for a variadic parameter), or none (use the default).
struct Slot {
  std::vector<Thunk*> values;
  Span span;
};

constexpr std::string_view kInputs[] = {"p", "t", "PI", "TAU"};

// A material block: its entries as thunks in the block's environment, in
// the order of Materials' components (colour, specular, roughness, bump);
// null where not given or ill-typed (the default then).
struct MaterialDef {
  const ast::Stmt* stmt = nullptr;
  std::array<Thunk*, 4> entries{};
};
constexpr const char* kMaterialEntries[] = {"color", "specular", "roughness", "bump"};

std::array<double, Materials::kSize> material_defaults() {
  std::array<double, Materials::kSize> d{};
  size_t k = 0;
  for (const char* name : kMaterialEntries)
    for (double v : find_entry(BlockKind::Material, name)->def) d[k++] = v;
  return d;
}

class Checker {
 public:
  Checker(const Source& src, DiagSink& sink, CheckLimits limits, IrLimits ir_limits)
      : src_(src), sink_(sink), limits_(limits), ir_(ir_limits), mats_(material_defaults()) {
    ir_.constant(0);  // node 0 exists, so no id is ever out of range
  }

  std::optional<Scene> run(const ast::Program& prog);

  // ---- services for CallLowering ----
  Ir& ir() { return ir_; }
  // Every read of the point goes through here or eval_name("p"), so that
  // force() can tell a value that does not depend on the point.
  Value point() {
    uses_p_ = true;
    return p_;
  }
  Value force(Thunk* t);
  Value force_at(Thunk* t, const Value& p) {
    Value saved = p_;
    p_ = p;
    Value v = force(t);
    p_ = saved;
    return v;
  }
  Value convert(const BuiltinDecl& d, size_t i, const Value& v, Span span);
  // A value of the thunk's type (at the point of its first request): types do
  // not depend on p, so asking for one never re-evaluates a whole subtree.
  Value type_of(Thunk* t) {
    if (t->is_value) return t->value;
    auto it = types_.find(t);
    if (it != types_.end()) return it->second;
    Value v = force(t);
    types_.emplace(t, v);
    return v;
  }
  void error(DiagId id, Span span, std::string msg) { sink_.report(id, span, std::move(msg)); }
  Materials& materials() { return mats_; }
  void octave(NodeId term, NodeId amplitude, int index) {
    Octave o{.term = term, .index = index};
    if (ir_.is_const(amplitude)) o.amplitude_value = ir_.const_value(amplitude);
    else o.amplitude = amplitude;
    octaves_.push_back(o);
  }
  bool material_at(const Expr& name, uint32_t& out);
  Thunk* value_thunk(const Value& v) {
    thunks_.push_back({nullptr, nullptr, true, v});
    return &thunks_.back();
  }
  // The same, one thunk per value, so that calls given equal values share
  // their memoised results.
  Thunk* interned_value_thunk(const Value& v) {
    auto [it, fresh] = value_thunks_.try_emplace({static_cast<int>(v.type) + 4 * static_cast<int64_t>(v.mat), v.c}, nullptr);
    if (fresh) it->second = value_thunk(v);
    return it->second;
  }

 private:
  Value eval(const Expr& e, const Env* env);
  Value eval_node(const Expr& e, const Env* env);
  Value eval_name(const Expr& e, const Env* env);
  Value eval_binary(const Expr& e, const Env* env);
  Value eval_swizzle(const Expr& e, const Env* env);
  Value eval_block(const Expr& e, const Env* env);
  Value eval_call(const Expr& e, const Env* env);
  Value call_user(const Expr& e, const Env* env, const Binding& fn);
  Value call_builtin(const Expr& e, const Env* env, const BuiltinDecl& d);
  void mark_exact(const BuiltinDecl& d, Lowering& L, const std::vector<Value>& args, const Value& r);
  bool bind_args(const Expr& call, const Env* env, const std::vector<std::string_view>& names, bool variadic,
                 const std::string& callee, std::vector<Slot>& slots);
  bool expand_for(const Expr& loop, const Env* env, std::vector<Thunk*>& out);

  const Binding* lookup(const Env* env, std::string_view name) const;
  std::vector<std::string_view> visible_names(const Env* env, bool fns) const;
  void unknown(const Expr& e, const Env* env, bool call);
  bool reserved(std::string_view name, Span span);
  // Frames and thunks are interned: evaluating the same call or block again
  // (at another point) reuses them, so the per-point memo and the type cache
  // see the same thunk, and nested domain operations stay linear.
  const Env* bind(const Env* parent, std::string_view name, Binding b) {
    EnvKey key{parent, name.data(), b.thunk, b.fn, b.value[0], static_cast<int>(b.kind)};
    auto it = env_index_.find(key);
    if (it != env_index_.end()) return it->second;
    envs_.push_back({parent, name, b});
    env_index_.emplace(key, &envs_.back());
    return &envs_.back();
  }
  // Binds name in the indexed scope whose frames start above outside; names
  // there are unique (the callers report a second one). A frame found again
  // (a block evaluated before in this environment) keeps the index it has,
  // as do the rest of that block's frames; index is made at the first new one.
  const Env* bind_indexed(const Env* parent, std::string_view name, Binding b, FrameIndex*& index,
                          const Env* outside) {
    auto* env = const_cast<Env*>(bind(parent, name, b));
    if (!env->scope) {
      if (!index) index = &scope_indexes_.emplace_back();
      env->scope = index;
      env->ordinal = static_cast<int>(index->size());
      env->outside = outside;
      index->emplace(name, env);
    }
    return env;
  }
  const Env* bind_top(const Env* parent, std::string_view name, Binding b) {
    return bind_indexed(parent, name, b, top_index_, nullptr);
  }
  // Two expressions written alike in one environment are one thunk (see
  // canon), so `f(x * 2) + f(x * 2)` evaluates f once per point; a name bound
  // to a thunk is that thunk, so f(x) and f(y) with `let y = x` share too.
  Thunk* thunk_for(const Expr* e, const Env* env) {
    if (e->kind == ExprKind::Name)
      if (const Binding* b = lookup(env, e->name); b && b->kind == Binding::Kind::Lazy) {
        if (b->def) b->def->used = true;
        return b->thunk;
      }
    auto [it, fresh] = thunk_index_.try_emplace({canon(e), env}, nullptr);
    if (fresh) {
      thunks_.push_back({e, env, false, {}});
      it->second = &thunks_.back();
    }
    return it->second;
  }
  Def* define(std::string_view name, Span span, const char* kind) {
    defs_.push_back({name, span, kind, false});
    return &defs_.back();
  }
  Thunk* arg_thunk(const Expr* e, const Env* env);
  const Expr* canon(const Expr* e);
  void too_deep(const Expr& e);
  std::optional<double> const_number(const Expr& e, const Env* env, const char* what);
  Def* add_param(const ast::Stmt& s, const Env*& env);
  // ---- settings blocks (after the evaluation's functions) ----
  void check_block(const ast::Stmt& s, const Env* env);
  bool block_allowed(const ast::Stmt& s, BlockKind kind);
  void check_light_kind(const ast::Stmt& s, const std::string& prefix);
  Value entry_value(const EntryDecl& d, const ast::Let& e, Thunk* th, const std::string& who);
  bool entry_in_range(const EntryDecl& d, const Value& v, Span span, const std::string& who);
  std::vector<Root> scene_roots(const ast::Stmt& scene, const Value& root);
  bool within_float(const Scene& s, Span fallback);
  void check_unused(const std::vector<Def*>& defs, const std::vector<std::pair<Def*, const Env*>>& fns,
                    const std::vector<std::pair<Def*, Thunk*>>& lets);

  const Source& src_;
  DiagSink& sink_;
  CheckLimits limits_;
  Ir ir_;
  Value p_;
  int depth_ = 0;
  bool uses_p_ = false;  // the evaluation in progress has read the point
  long long total_trips_ = 0;  // loop trips unrolled so far, every loop at every point
  long long steps_ = 0;        // expressions evaluated (memo hits aside)
  std::vector<const Def*> chain_;  // the definitions being evaluated, outermost first
  std::deque<Thunk> thunks_;
  std::deque<Env> envs_;
  std::deque<FrameIndex> scope_indexes_;  // the top level's, then each block evaluation's
  std::deque<Def> defs_;
  std::unordered_map<MemoKey, Value, MemoHash> memo_;
  std::unordered_map<const Thunk*, Value> types_;
  std::unordered_map<const Thunk*, Value> fixed_;  // values that do not depend on the point
  std::unordered_map<const Expr*, const Expr*> canon_;
  std::unordered_map<std::string, const Expr*> shapes_;  // structural key -> first expression
  std::map<std::pair<int64_t, std::array<NodeId, 3>>, Thunk*> value_thunks_;
  struct EnvKey {
    const Env* parent;
    const char* name;
    const Thunk* thunk;
    const ast::Stmt* fn;
    NodeId value;
    int kind;
    bool operator==(const EnvKey&) const = default;
  };
  struct EnvKeyHash {
    size_t operator()(const EnvKey& k) const {
      size_t h = std::hash<const void*>()(k.parent);
      for (const void* q : {static_cast<const void*>(k.name), static_cast<const void*>(k.thunk), static_cast<const void*>(k.fn)})
        h = h * 1000003u ^ std::hash<const void*>()(q);
      return (h * 1000003u ^ k.value) * 31u + static_cast<size_t>(k.kind);
    }
  };
  struct PairHash {
    size_t operator()(const std::pair<const Expr*, const Env*>& k) const {
      return std::hash<const void*>()(k.first) * 1000003u ^ std::hash<const void*>()(k.second);
    }
  };
  std::unordered_map<EnvKey, const Env*, EnvKeyHash> env_index_;
  std::unordered_map<std::pair<const Expr*, const Env*>, Thunk*, PairHash> thunk_index_;
  std::vector<ParamInfo> params_;
  std::vector<Span> node_span_;
  std::vector<Octave> octaves_;  // of every fbm lowered (Scene::octaves)
  std::vector<const ast::Stmt*> active_fns_;
  FrameIndex* top_index_ = nullptr;
  std::unordered_map<std::string_view, Span> top_level_;  // every top-level name, for "defined later"
  Materials mats_;
  std::map<std::string, MaterialDef, std::less<>> material_defs_;
  std::array<const ast::Stmt*, 5> first_block_{};  // by BlockKind: the camera, background and render block
  int lights_ = 0;                                 // light blocks seen
  std::vector<Root> block_roots_;                  // per-frame roots of the blocks, in file order
};

// ---- the Lowering a built-in sees ----
class CallLowering final : public Lowering {
 public:
  CallLowering(Checker& c, const BuiltinDecl& d, const Expr& call, std::vector<Slot>& slots)
      : c_(c), d_(d), call_(call), slots_(slots) {}

  Ir& ir() override { return c_.ir(); }
  Value point() override { return c_.point(); }
  Value arg(size_t i) override { return note(c_.convert(d_, i, c_.force(thunk(i)), slots_[i].span)); }
  Value arg_at(size_t i, const Value& p) override {
    return note(c_.convert(d_, i, c_.force_at(thunk(i), p), slots_[i].span));
  }
  Type arg_type(size_t i) override { return note(c_.type_of(thunk(i))).type; }
  size_t rest_count() override { return slots_[0].values.size(); }
  Value rest(size_t j) override { return note(c_.convert(d_, 0, c_.force(slots_[0].values[j]), slots_[0].span)); }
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
  std::vector<Slot>& slots_;
  bool poisoned_ = false;
};

// ---- evaluation ----

// Memoised per point; a value that did not read the point (directly or
// through what it forced) is kept once for every point.
Value Checker::force(Thunk* t) {
  if (t->is_value) return t->value;
  if (auto it = fixed_.find(t); it != fixed_.end()) return it->second;
  MemoKey key{t, p_[0], p_[1], p_[2]};
  if (auto it = memo_.find(key); it != memo_.end()) {
    uses_p_ = true;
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
    case ExprKind::Unary: {
      Value v = eval(*e.args[0].value, env);
      if (!v.ok() || e.op == '+') return v;
      return lm::neg(ir_, v);
    }
    case ExprKind::Binary: return eval_binary(e, env);
    case ExprKind::Swizzle: return eval_swizzle(e, env);
    case ExprKind::Block: return eval_block(e, env);
    case ExprKind::Call: return eval_call(e, env);
    case ExprKind::For:
      error(DiagId::E0203, e.span, "a for loop can only stand among the arguments of a combining call");
      return Value::error();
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

void Checker::unknown(const Expr& e, const Env* env, bool call) {
  Span span = call ? e.name_span : e.span;
  std::string msg = std::string(call ? "unknown function '" : "unknown name '") + e.name + "'";
  std::string_view guess = closest_name(e.name, visible_names(env, call));
  if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
  Diagnostic* d = sink_.report(call ? DiagId::E0302 : DiagId::E0301, span, msg);
  auto later = top_level_.find(e.name);
  if (d && later != top_level_.end() && later->second.begin > span.begin)
    d->notes.push_back({later->second, "'" + e.name + "' is defined later, here; a definition must come before its use"});
}

Value Checker::eval_name(const Expr& e, const Env* env) {
  if (e.name == "p") return point();
  if (e.name == "t") return Value::scalar(ir_.input(Op::Time));
  if (e.name == "PI") return lm::num(ir_, 3.141592653589793);
  if (e.name == "TAU") return lm::num(ir_, 6.283185307179586);
  const Binding* b = lookup(env, e.name);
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

Value Checker::eval_binary(const Expr& e, const Env* env) {
  Value a = eval(*e.args[0].value, env);
  Value b = eval(*e.args[1].value, env);
  if (!a.ok() || !b.ok()) return Value::error();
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
  if (!ok || v.type == Type::Float) {
    std::string comps = v.type == Type::Vec2 ? "x and y" : "x, y and z";
    error(DiagId::E0406, e.name_span,
          v.type == Type::Float ? "cannot swizzle a float: '." + e.name + "' needs a vector"
                                : "bad swizzle '." + e.name + "' on a " + type_name(v.type) + ": use 1 to 3 of " + comps);
    return Value::error();
  }
  return lm::swizzle(v, idx, n);
}

bool Checker::reserved(std::string_view name, Span span) {
  bool input = false;
  for (std::string_view n : kInputs) input |= n == name;
  if (!input && !find_builtin(name)) return false;
  std::string msg = "'" + std::string(name) + "' is ";
  msg += input ? "an input of every scene" : "a built-in function";
  msg += " and cannot be redefined; choose another name";
  error(DiagId::E0307, span, std::move(msg));
  return true;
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
    Def* def = define(l.name, l.name_span, "let");
    Thunk* th = thunk_for(l.value.get(), env);
    local.push_back({def, th});
    Binding b;
    b.kind = Binding::Kind::Lazy;
    b.thunk = th;
    b.def = def;
    env = bind_indexed(env, l.name, b, index, outside);
  }
  Value v = eval(*e.body, env);
  // Unused lets are still checked, at this point, and warned about.
  for (const auto& [def, th] : local)
    if (!def->used) {
      if (!sink_.has_errors()) sink_.report(DiagId::W0002, def->span, "let '" + std::string(def->name) + "' is never used");
      force(th);
    }
  return v;
}

// ---- calls ----

bool Checker::expand_for(const Expr& loop, const Env* env, std::vector<Thunk*>& out) {
  auto from = const_number(*loop.args[0].value, env, "the start of a loop");
  auto to = const_number(*loop.args[1].value, env, "the end of a loop");
  if (!from || !to) return false;
  Span range = Span::cover(loop.args[0].value->span, loop.args[1].value->span);
  if (*from != std::floor(*from) || *to != std::floor(*to)) {
    error(DiagId::E0501, range, "loop bounds must be whole numbers, got " + number_text(*from) + ".." + number_text(*to));
    return false;
  }
  double trips = *to - *from;
  if (trips > limits_.max_loop_trips) {
    error(DiagId::E0502, range,
          "this loop runs " + number_text(trips) + " times; the loop limit is " + std::to_string(limits_.max_loop_trips));
    return false;
  }
  total_trips_ += static_cast<long long>(std::max(trips, 0.0));
  if (total_trips_ > limits_.max_total_trips) {
    error(DiagId::E0507, range,
          "the loops of this scene unroll to more than " + std::to_string(limits_.max_total_trips) +
              " trips in all, here; the limit on all loop trips together is " +
              std::to_string(limits_.max_total_trips) + " (nested loops multiply: lower their counts)");
    throw Abort{};
  }
  if (reserved(loop.name, loop.name_span)) return false;
  for (double i = *from; i < *to; ++i) {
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
      if (i >= names.size()) {
        error(DiagId::E0401, a.value->span, describe() + ", but more were given");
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
      std::string msg = callee + " has no parameter '" + a.name + "'";
      std::string_view guess = closest_name(a.name, names);
      if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
      error(DiagId::E0402, a.name_span, msg);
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
  std::vector<std::string_view> names;
  for (const ParamDecl& p : d.params) names.push_back(p.name);
  std::vector<Slot> slots;
  if (!bind_args(e, env, names, d.variadic, "'" + std::string(d.name) + "'", slots)) return Value::error();
  bool ok = true;
  for (size_t i = 0; i < d.params.size(); ++i) {
    if (!slots[i].values.empty() || !d.params[i].def.empty()) continue;
    if (d.variadic && i == 0)
      error(DiagId::E0404, e.span, std::string(d.name) + " needs at least one value: " + signature(d));
    else
      error(DiagId::E0404, e.span, "missing argument '" + std::string(d.params[i].name) + "' of " + signature(d));
    ok = false;
  }
  if (!ok) return Value::error();
  CallLowering L(*this, d, e, slots);
  // Everything but lazy fixed parameters is evaluated here, at the call's
  // point, so that a bad argument stops the call before it lowers.
  std::vector<Value> vals;
  for (size_t i = 0; i < d.params.size(); ++i) {
    PType t = d.params[i].type;
    bool lazy = t == PType::Shape || t == PType::Lazy || t == PType::Material;
    if (d.variadic && i == 0) {
      for (size_t j = 0; j < L.rest_count(); ++j) vals.push_back(L.rest(j));
    } else if (!lazy) {
      vals.push_back(L.arg(i));
    }
  }
  if (L.poisoned()) return Value::error();
  if (d.componentwise) {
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
  if (!exact_distance(d) || r.type != Type::Float || !ir_.varies(r[0]) || op_info(ir_.node(r[0]).op).leaf) return;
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
    case PType::Lazy:
    case PType::Material: break;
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
    if (n.op != Op::Const) continue;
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
      default: break;
    }
  }
  return r;
}

std::optional<double> Checker::const_number(const Expr& e, const Env* env, const char* what) {
  Value v = eval(e, env);
  if (!v.ok()) return std::nullopt;
  if (v.type != Type::Float) {
    error(DiagId::E0405, e.span, std::string(what) + " must be a float, got " + type_name(v.type));
    return std::nullopt;
  }
  if (!ir_.is_const(v[0])) {
    error(DiagId::E0407, e.span, std::string(what) + " must be known at compile time (a number or constant expression)");
    return std::nullopt;
  }
  return ir_.const_value(v[0]);
}

Def* Checker::add_param(const ast::Stmt& s, const Env*& env) {
  auto value = const_number(*s.value, env, "a param's default");
  auto lo = const_number(*s.lo, env, "a param's lower bound");
  auto hi = const_number(*s.hi, env, "a param's upper bound");
  if (!value || !lo || !hi) return nullptr;
  if (*lo > *hi) {
    error(DiagId::E0505, Span::cover(s.lo->span, s.hi->span),
          "the range of param '" + s.name + "' is empty: " + number_text(*lo) + " > " + number_text(*hi));
    return nullptr;
  }
  if (*value < *lo || *value > *hi) {
    error(DiagId::E0505, s.value->span,
          "the default of param '" + s.name + "', " + number_text(*value) + ", is outside its range [" + number_text(*lo) +
              ", " + number_text(*hi) + "]");
    return nullptr;
  }
  Binding b;
  b.kind = Binding::Kind::Param;
  b.param = static_cast<uint32_t>(params_.size());
  b.def = define(s.name, s.name_span, "param");
  ir_.set_param_range(static_cast<uint32_t>(params_.size()), *lo, *hi);
  params_.push_back({s.name, *value, *lo, *hi, s.name_span});
  env = bind_top(env, s.name, b);
  return b.def;
}

std::optional<Scene> Checker::run(const ast::Program& prog) {
  try {
    for (const ast::Stmt& s : prog.stmts)
      if (s.kind != ast::StmtKind::Scene && s.kind != ast::StmtKind::Block) top_level_.emplace(s.name, s.name_span);
    const Env* env = nullptr;
    const ast::Stmt* scene = nullptr;
    const Env* scene_env = nullptr;
    std::vector<std::pair<Def*, const Env*>> fns;  // def, the env holding the fn
    std::vector<std::pair<Def*, Thunk*>> lets;
    std::unordered_map<std::string_view, Span> seen;
    std::vector<Def*> top_defs;
    NodeId x = ir_.input(Op::X), y = ir_.input(Op::Y), z = ir_.input(Op::Z);  // in this order, for stable dumps
    p_ = Value::vec3(x, y, z);
    for (const ast::Stmt& s : prog.stmts) {
      if (s.kind == ast::StmtKind::Scene) {
        if (scene) {
          Diagnostic* d = sink_.report(DiagId::E0305, s.name_span, "a second 'scene = ...'; a file has exactly one scene");
          if (d) d->notes.push_back({scene->name_span, "the first one is here"});
        } else {
          scene = &s;
          scene_env = env;
        }
        continue;
      }
      if (s.kind == ast::StmtKind::Block) {
        check_block(s, env);
        continue;
      }
      if (reserved(s.name, s.name_span)) continue;
      if (auto it = seen.find(s.name); it != seen.end()) {
        Diagnostic* d = sink_.report(DiagId::E0303, s.name_span, "'" + s.name + "' is already defined");
        if (d) d->notes.push_back({it->second, "the first definition is here"});
        continue;
      }
      seen.emplace(s.name, s.name_span);
      if (s.kind == ast::StmtKind::Param) {
        if (Def* d = add_param(s, env)) top_defs.push_back(d);
        continue;
      }
      Binding b;
      if (s.kind == ast::StmtKind::Fn) {
        if (s.params.size() > static_cast<size_t>(limits_.max_fn_params)) {
          error(DiagId::E0509, s.params[static_cast<size_t>(limits_.max_fn_params)].span,
                "function '" + s.name + "' has " + std::to_string(s.params.size()) +
                    " parameters; the limit on parameters of a function is " + std::to_string(limits_.max_fn_params));
        } else {
          std::unordered_set<std::string_view> pnames;
          for (const ast::FnParam& fp : s.params) {
            if (!pnames.insert(fp.name).second) error(DiagId::E0303, fp.span, "parameter '" + fp.name + "' is already defined");
            reserved(fp.name, fp.span);
          }
        }
        b.kind = Binding::Kind::Fn;
        b.fn = &s;
        b.fn_env = env;
        b.def = define(s.name, s.name_span, "fn");
        env = bind_top(env, s.name, b);
        fns.push_back({b.def, env});
        top_defs.push_back(b.def);
      } else {
        b.kind = Binding::Kind::Lazy;
        b.thunk = thunk_for(s.value.get(), env);
        b.def = define(s.name, s.name_span, "let");
        env = bind_top(env, s.name, b);
        lets.push_back({b.def, b.thunk});
        top_defs.push_back(b.def);
      }
    }
    if (!scene) {
      std::string_view text = src_.text();
      size_t n = text.size();
      while (n > 0 && std::isspace(static_cast<unsigned char>(text[n - 1]))) --n;
      auto end = static_cast<uint32_t>(n);
      error(DiagId::E0304, {end, end}, "no scene: add a line 'scene = ...' with the field to render");
      return std::nullopt;
    }
    Value root = eval(*scene->value, scene_env);
    if (root.ok() && root.type != Type::Float)
      error(DiagId::E0405, scene->value->span,
            std::string("the scene must be a float distance, got ") + type_name(root.type));
    check_unused(top_defs, fns, lets);
    if (sink_.has_errors() || !root.ok()) return std::nullopt;
    std::vector<Root> roots = scene_roots(*scene, root);
    std::vector<NodeId> ids, remap;
    for (const Root& r : roots)
      for (int k = 0; k < r.size(); ++k) ids.push_back(r.nodes[static_cast<size_t>(k)]);
    Scene out{.ir = ir_.compact(ids, &remap), .roots = std::move(roots), .params = params_, .node_span = {}};
    size_t next = 0;
    for (Root& r : out.roots)
      for (int k = 0; k < r.size(); ++k) r.nodes[static_cast<size_t>(k)] = ids[next++];
    out.node_span.assign(out.ir.size(), Span{0, 0});
    for (size_t old = 0; old < remap.size(); ++old)
      if (remap[old] != Ir::kNoNode && old < node_span_.size()) out.node_span[remap[old]] = node_span_[old];
    out.octaves = remap_octaves(octaves_, remap);
    if (!within_float(out, scene->value->span)) return std::nullopt;
    return out;
  } catch (Abort&) {
    return std::nullopt;
  }
}

// The range analysis (Ir::range) over the compacted scene: a node whose
// every value is beyond float's range (a constant folded past 3.4e38, exp of
// something certainly large, an fbm octave's frequency) would be an infinity
// in the shader and the float interpreter. One error per innermost such
// expression, at its span (or the scene's).
bool Checker::within_float(const Scene& s, Span fallback) {
  const auto& nodes = s.ir.nodes();
  std::vector<char> beyond(nodes.size(), 0);
  bool ok = true;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Interval& r = s.ir.range(static_cast<NodeId>(i));
    if (!r.beyond_float()) continue;
    beyond[i] = 1;
    int arity = op_info(nodes[i].op).arity;
    const NodeId ops[3] = {nodes[i].a, nodes[i].b, nodes[i].c};
    bool inner = true;
    for (int k = 0; k < arity; ++k) inner = inner && !beyond[ops[k]];
    if (!inner) continue;
    ok = false;
    Span at = s.node_span[i].end ? s.node_span[i] : fallback;
    std::string values = r.lo == r.hi ? "is " + number_text(r.lo)
                                      : "lies in [" + number_text(r.lo) + ", " + number_text(r.hi) + "]";
    error(DiagId::E0511, at, "this expression " + values + " everywhere, beyond float's range (about 3.4e38): the shader " +
                                 "and the float interpreter would compute an infinity");
  }
  return ok;
}

// ---- settings blocks ----

// Checks one block in the environment where it stands. Every entry of a
// camera, light, background or render block becomes a per-frame root; a
// material's entries are kept as thunks, evaluated wherever paint() uses them.
void Checker::check_block(const ast::Stmt& s, const Env* env) {
  BlockKind kind = BlockKind::Camera;
  block_kind(s.name, kind);  // the parser made s from one of the keywords
  if (!block_allowed(s, kind)) return;
  std::string prefix = kind == BlockKind::Light ? "light." + std::to_string(lights_++) + "." : s.name + ".";
  std::string block = kind == BlockKind::Material ? "material '" + s.label + "'" : s.name;
  std::vector<std::string_view> names = entry_names(kind);
  std::unordered_map<std::string_view, Span> seen;
  MaterialDef mat{.stmt = &s};
  for (const ast::Let& e : s.entries) {
    const EntryDecl* d = find_entry(kind, e.name);
    if (!d) {
      std::string msg = block + " has no entry '" + e.name + "'";
      std::string_view guess = closest_name(e.name, names);
      if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
      Diagnostic* diag = sink_.report(DiagId::E0310, e.name_span, msg);
      std::string all;
      for (std::string_view n : names) all += (all.empty() ? "" : ", ") + std::string(n);
      if (diag) diag->notes.push_back({{}, "the entries of " + s.name + " are " + all, false});
      eval(*e.value, env);  // still checked, and what it uses counts as used
      continue;
    }
    if (auto [it, fresh] = seen.try_emplace(e.name, e.name_span); !fresh) {
      Diagnostic* diag = sink_.report(DiagId::E0311, e.name_span, "entry '" + e.name + "' of " + block + " is given twice");
      if (diag) diag->notes.push_back({it->second, "the first one is here"});
      continue;
    }
    Thunk* th = thunk_for(e.value.get(), env);
    Value v = entry_value(*d, e, th, "entry '" + e.name + "' of " + block);
    if (!v.ok()) continue;
    if (kind == BlockKind::Material) {
      for (size_t k = 0; k < 4; ++k)
        if (e.name == kMaterialEntries[k]) mat.entries[k] = th;
    } else {
      block_roots_.push_back({.name = prefix + e.name, .type = v.type, .nodes = v.c, .span = e.name_span});
    }
  }
  if (kind == BlockKind::Light) check_light_kind(s, prefix);
  if (kind == BlockKind::Material) material_defs_.emplace(s.label, mat);
}

// One camera, background and render block, one material of each name, and
// at most kMaxLights lights.
bool Checker::block_allowed(const ast::Stmt& s, BlockKind kind) {
  if (kind == BlockKind::Light) {
    if (lights_ < kMaxLights) return true;
    error(DiagId::E0510, s.name_span,
          "a light beyond the light limit: a scene has at most " + std::to_string(kMaxLights) + " light blocks");
    return false;
  }
  if (kind == BlockKind::Material) {
    auto it = material_defs_.find(s.label);
    if (it == material_defs_.end()) return true;
    Diagnostic* d = sink_.report(DiagId::E0313, s.label_span, "material '" + s.label + "' is already defined");
    if (d) d->notes.push_back({it->second.stmt->label_span, "the first definition is here"});
    return false;
  }
  const ast::Stmt*& first = first_block_[static_cast<size_t>(kind)];
  if (!first) {
    first = &s;
    return true;
  }
  Diagnostic* d = sink_.report(DiagId::E0312, s.name_span, "a second " + s.name + " block; a scene has at most one");
  if (d) d->notes.push_back({first->name_span, "the first one is here"});
  return false;
}

// A light is directional (direction) or a point light (position), not both;
// with neither it is directional with the default direction, which is made
// a root so that the light exists for the renderer.
void Checker::check_light_kind(const ast::Stmt& s, const std::string& prefix) {
  const ast::Let *direction = nullptr, *position = nullptr;
  for (const ast::Let& e : s.entries) {
    if (e.name == "direction" && !direction) direction = &e;
    if (e.name == "position" && !position) position = &e;
  }
  if (direction && position) {
    const ast::Let* later = direction->name_span.begin > position->name_span.begin ? direction : position;
    const ast::Let* first = later == direction ? position : direction;
    Diagnostic* d = sink_.report(DiagId::E0410, later->name_span,
                                 "a light has a direction (a directional light) or a position (a point light), not both");
    if (d) d->notes.push_back({first->name_span, "'" + first->name + "' is given here"});
    return;
  }
  if (direction || position) return;
  const std::vector<double>& def = find_entry(BlockKind::Light, "direction")->def;
  Value v = lm::vec3(ir_, def[0], def[1], def[2]);
  block_roots_.push_back({.name = prefix + "direction", .type = Type::Vec3, .nodes = v.c, .span = s.name_span});
}

// An entry's value at the point p, of the entry's type (a float broadcast
// to a vec3), or an error (reported).
Value Checker::entry_value(const EntryDecl& d, const ast::Let& e, Thunk* th, const std::string& who) {
  bool outer = std::exchange(uses_p_, false);
  Value v = force(th);
  bool reads_p = uses_p_;
  uses_p_ = outer;
  if (!v.ok()) return v;
  Span span = e.value->span;
  if (reads_p && !d.reads_p) {
    error(DiagId::E0409, span, who + " is computed once per frame, so it cannot depend on the point p");
    return Value::error();
  }
  bool vec = d.type == EntryType::Vec3;
  if (vec && v.type == Type::Float) v = Value::vec3(v[0], v[0], v[0]);
  if (v.type != (vec ? Type::Vec3 : Type::Float)) {
    error(DiagId::E0405, span, who + " must be " + (vec ? "a vec3" : d.type == EntryType::Float ? "a float" : "a number") +
                                   ", got " + type_name(v.type));
    return Value::error();
  }
  v.mat = 0;
  if (d.constant && !lm::is_const(ir_, v)) {
    error(DiagId::E0407, span, who + " must be known at compile time (a number or a constant expression, not t or a param): it sizes the shader");
    return Value::error();
  }
  return entry_in_range(d, v, span, who) ? v : Value::error();
}

// Constants must lie in the entry's range; a param given as the value must
// lie there at both ends of its own range.
bool Checker::entry_in_range(const EntryDecl& d, const Value& v, Span span, const std::string& who) {
  bool whole = d.type == EntryType::Int || d.type == EntryType::Flag;
  std::string want = d.type == EntryType::Flag ? "0 or 1" : d.range.text();
  if (d.type == EntryType::Int && d.range.n_choices == 0) want = "a whole number " + want;
  for (int k = 0; k < v.size(); ++k) {
    const Node& n = ir_.node(v[k]);
    std::string comp = v.size() > 1 ? std::string(" (component ") + "xyz"[k] + ")" : "";
    if (n.op == Op::Param) {
      const ParamInfo& pi = params_[static_cast<size_t>(n.value)];
      if (d.range.contains(pi.lo) && d.range.contains(pi.hi)) continue;
      error(DiagId::E0501, span, who + " must be " + want + ", but param '" + pi.name + "' ranges over [" +
                                     number_text(pi.lo) + ", " + number_text(pi.hi) + "]" + comp);
      return false;
    }
    if (n.op != Op::Const) continue;
    if (d.range.contains(n.value) && (!whole || n.value == std::floor(n.value))) continue;
    error(DiagId::E0501, span, who + " must be " + want + ", got " + number_text(n.value) + comp);
    return false;
  }
  return true;
}

// paint(shape, NAME): the material block NAME, defined before the call,
// evaluated at the current point.
bool Checker::material_at(const Expr& name, uint32_t& out) {
  if (name.kind != ExprKind::Name) {
    error(DiagId::E0405, name.span, "paint's second argument must be the name of a material block, as in paint(shape, stone)");
    return false;
  }
  auto it = material_defs_.find(name.name);
  if (it == material_defs_.end() || it->second.stmt->span.begin > name.span.begin) {
    std::vector<std::string_view> visible;
    for (const auto& [n, def] : material_defs_)
      if (def.stmt->span.begin < name.span.begin) visible.push_back(n);
    std::string msg = "unknown material '" + name.name + "'";
    std::string_view guess = closest_name(name.name, visible);
    if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
    Diagnostic* d = sink_.report(DiagId::E0314, name.span, msg);
    if (d && it != material_defs_.end())
      d->notes.push_back({it->second.stmt->label_span,
                          "material '" + name.name + "' is defined later, here; a material must come before its use"});
    return false;
  }
  Materials::Nodes n = mats_.nodes(ir_, 0);
  size_t k = 0;
  for (size_t i = 0; i < 4; ++i) {
    Thunk* th = it->second.entries[i];
    Value v = th ? force(th) : Value::error();
    int size = i == 0 ? 3 : 1;
    for (int c = 0; c < size; ++c, ++k)
      if (v.ok()) n[k] = v.size() == 1 ? v[0] : v[c];
  }
  out = mats_.intern(n);
  return true;
}

// distance, then the material fields when the scene carries a painted
// material (bump only where some material bumps), then the blocks' roots.
std::vector<Root> Checker::scene_roots(const ast::Stmt& scene, const Value& root) {
  Span span = scene.value->span;
  std::vector<Root> roots = {{.name = "distance", .type = Type::Float, .nodes = {root[0], 0, 0}, .span = span}};
  if (root.mat != 0) {
    Materials::Nodes n = mats_.nodes(ir_, root.mat);
    roots.push_back({.name = "material.color", .type = Type::Vec3, .nodes = {n[0], n[1], n[2]}, .span = span});
    roots.push_back({.name = "material.specular", .type = Type::Float, .nodes = {n[3], 0, 0}, .span = span});
    roots.push_back({.name = "material.roughness", .type = Type::Float, .nodes = {n[4], 0, 0}, .span = span});
    if (!ir_.is_const(n[5], 0.0))
      roots.push_back({.name = "material.bump", .type = Type::Float, .nodes = {n[5], 0, 0}, .span = span});
  }
  roots.insert(roots.end(), block_roots_.begin(), block_roots_.end());
  return roots;
}

// Top-level definitions the scene never used are warned about and still
// checked: lets at the point p, fns with every parameter poisoned so that only
// errors independent of the arguments (names, arity) are reported.
void Checker::check_unused(const std::vector<Def*>& defs, const std::vector<std::pair<Def*, const Env*>>& fns,
                           const std::vector<std::pair<Def*, Thunk*>>& lets) {
  std::vector<Def*> unused;
  for (Def* d : defs)
    if (!d->used) unused.push_back(d);
  for (auto& [def, th] : lets)
    if (!def->used) force(th);
  for (auto& [def, fenv] : fns) {
    if (def->used) continue;
    const ast::Stmt& f = *fenv->b.fn;
    const Env* env = fenv->b.fn_env;
    for (const ast::FnParam& fp : f.params) {
      Binding b;
      b.kind = Binding::Kind::Val;
      b.value = Value::error();
      env = bind(env, fp.name, b);
    }
    active_fns_.push_back(&f);
    eval(*f.value, env);
    active_fns_.pop_back();
  }
  if (sink_.has_errors()) return;  // after an error, "unused" is mostly its echo
  for (Def* d : unused)
    sink_.report(DiagId::W0002, d->span, std::string(d->kind) + " '" + std::string(d->name) + "' is never used");
}

}  // namespace

std::optional<Scene> check(const ast::Program& prog, const Source& src, DiagSink& sink, CheckLimits limits,
                           IrLimits ir_limits) {
  Checker c(src, sink, limits, ir_limits);
  return c.run(prog);
}

}  // namespace sdf
