#include "checker.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <set>
#include <utility>
#include <unordered_map>
#include <unordered_set>

#include "blocks.h"
#include "builtins.h"
#include "foreign_names.h"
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

// A value per thunk, point and cell (the copy a repeat or polar evaluates).
struct MemoKey {
  const Thunk* thunk;
  NodeId x, y, z;
  Type cell_type;
  NodeId cx, cy, cz;
  bool operator==(const MemoKey&) const = default;
};
struct MemoHash {
  size_t operator()(const MemoKey& k) const {
    size_t h = std::hash<const void*>()(k.thunk);
    for (NodeId v : {k.x, k.y, k.z, k.cx, k.cy, k.cz}) h = h * 1000003u ^ v;
    return h * 31u + static_cast<size_t>(k.cell_type);
  }
};

// The arguments of one call after binding: per parameter, the thunks given
// (several for a variadic parameter), or none (use the default).
struct Slot {
  std::vector<Thunk*> values;
  Span span;
};

constexpr std::string_view kInputs[] = {"p", "t", "PI", "TAU", "cell"};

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
  Value force_at(Thunk* t, const Value& p) { return force_at(t, p, cell_); }
  // The same in a cell: `cell` is then the given index (repeat, polar).
  Value force_at(Thunk* t, const Value& p, const Value& cell) {
    Value saved = p_, saved_cell = cell_;
    p_ = p;
    cell_ = cell;
    Value v = force(t);
    p_ = saved;
    cell_ = saved_cell;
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
  // An error with a help line (Diagnostic::help).
  void error_help(DiagId id, Span span, std::string msg, const std::string& help) {
    if (Diagnostic* d = sink_.report(id, span, std::move(msg))) d->help = help;
  }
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
    auto [it, fresh] = value_thunks_.try_emplace({static_cast<int>(v.type) + 8 * static_cast<int64_t>(v.mat), v.c}, nullptr);
    if (fresh) it->second = value_thunk(v);
    return it->second;
  }

 private:
  Value eval(const Expr& e, const Env* env);
  Value eval_node(const Expr& e, const Env* env);
  Value eval_name(const Expr& e, const Env* env);
  Value eval_cell(const Expr& e);
  Value eval_binary(const Expr& e, const Env* env);
  Value eval_swizzle(const Expr& e, const Env* env);
  // ---- conditions ----
  Value eval_unary(const Expr& e, const Env* env);
  Value eval_if(const Expr& e, const Env* env);
  Value eval_logic(const Expr& e, const Value& a, const Value& b);
  Value eval_comparison(const Expr& e, const Value& a, const Value& b);
  bool is_number(const Value& v, Span span, const std::string& what, const std::string& help);
  bool is_condition(const Value& v, Span span, const std::string& what);
  std::string text_at(Span span, const char* fallback) const;
  Value eval_block(const Expr& e, const Env* env);
  // ---- iterate ----
  struct StateVar {
    std::string_view name;
    Value value;
  };
  struct TripLets {
    std::vector<std::pair<Def*, Thunk*>> lets;  // the body's lets in the first trip
  };
  Value eval_iterate(const Expr& e, const Env* env);
  bool iterate_names(const Expr& e);
  bool init_state(const Expr& e, const Env* env, std::vector<StateVar>& state);
  bool trip(const Expr& e, const Env* env, double i, std::vector<StateVar>& state, NodeId& done, TripLets* first);
  Value exit_test(const Expr& e, const Env* env);
  std::vector<NodeId> boundary(const std::vector<StateVar>& state, NodeId done) const;
  void iterate_warnings(const Expr& e, const TripLets& first);
  std::optional<std::pair<double, double>> loop_range(const Expr& from, const Expr& to, const Env* env);
  Value eval_call(const Expr& e, const Env* env);
  Value call_user(const Expr& e, const Env* env, const Binding& fn);
  Value call_builtin(const Expr& e, const Env* env, const BuiltinDecl& d);
  bool positional_blend(const Expr& e, const BuiltinDecl& d);
  bool split_vector(const Expr& e, const Env* env, const BuiltinDecl& d);
  std::string text_of(Span span) const;
  void check_size(const ParamDecl& p, const std::string& who, NodeId n, const std::string& comp, Span span);
  bool smooth_in_p(NodeId n);
  void mark_exact(const BuiltinDecl& d, Lowering& L, const std::vector<Value>& args, const Value& r);
  bool bind_args(const Expr& call, const Env* env, const std::vector<std::string_view>& names, bool variadic,
                 const std::string& callee, std::vector<Slot>& slots);
  bool expand_for(const Expr& loop, const Env* env, std::vector<Thunk*>& out);

  const Binding* lookup(const Env* env, std::string_view name) const;
  std::vector<std::string_view> visible_names(const Env* env, bool fns) const;
  void unknown(const Expr& e, const Env* env, bool call);
  bool foreign(const Expr& e, bool call);
  bool reserved(std::string_view name, Span span);
  // Frames and thunks are interned: evaluating the same call or block again
  // (at another point) reuses them, so the per-point memo and the type cache
  // see the same thunk, and nested domain operations stay linear.
  const Env* bind(const Env* parent, std::string_view name, Binding b) {
    // every component and the type of a value: iterate binds vectors
    EnvKey key{parent, name.data(), b.thunk, b.fn, b.value.c, static_cast<int>(b.kind) * 8 + static_cast<int>(b.value.type)};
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
  // One Def per definition in the source: a block evaluated again (in a
  // frame interned before, or at another point) shares its lets' Defs, so a
  // let used in any evaluation is used.
  Def* define(std::string_view name, Span span, const char* kind, bool in_block = false) {
    auto [it, fresh] = def_at_.try_emplace(span.begin, nullptr);
    if (fresh) {
      defs_.push_back({name, span, kind, false});
      it->second = &defs_.back();
      if (in_block) block_defs_.push_back(it->second);
    }
    return it->second;
  }
  Thunk* arg_thunk(const Expr* e, const Env* env);
  const Expr* canon(const Expr* e);
  void too_deep(const Expr& e);
  std::optional<double> const_number(const Expr& e, const Env* env, const char* what);
  Def* add_param(const ast::Stmt& s, const Env*& env);
  Def* poison_param(const ast::Stmt& s, const Env*& env);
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
  Value cell_;  // the index of the copy being evaluated; an error value outside repeat and polar
  int depth_ = 0;
  bool uses_p_ = false;  // the evaluation in progress has read the point
  long long total_trips_ = 0;  // loop trips unrolled so far, every loop at every point
  long long steps_ = 0;        // expressions evaluated (memo hits aside)
  std::vector<const Def*> chain_;  // the definitions being evaluated, outermost first
  std::deque<Thunk> thunks_;
  std::deque<Env> envs_;
  std::deque<FrameIndex> scope_indexes_;  // the top level's, then each block evaluation's
  std::deque<Def> defs_;
  std::unordered_map<uint32_t, Def*> def_at_;  // by the definition's name span
  std::vector<Def*> block_defs_;               // the lets of blocks, for "unused" at the end
  std::vector<uint8_t> smooth_;                // smooth_in_p of each node so far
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
    std::array<NodeId, 3> value;
    int kind;
    bool operator==(const EnvKey&) const = default;
  };
  struct EnvKeyHash {
    size_t operator()(const EnvKey& k) const {
      size_t h = std::hash<const void*>()(k.parent);
      for (const void* q : {static_cast<const void*>(k.name), static_cast<const void*>(k.thunk), static_cast<const void*>(k.fn)})
        h = h * 1000003u ^ std::hash<const void*>()(q);
      for (NodeId v : k.value) h = h * 1000003u ^ v;
      return h * 31u + static_cast<size_t>(k.kind);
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
  std::unordered_map<const ast::Let*, Def*> step_defs_;  // an iterate body's lets, one Def for every trip
  std::set<const void*> step_warned_;                   // the Defs of lets and the state variables warned about
  std::set<std::vector<std::vector<NodeId>>> marked_;   // loop marks made (an iterate may be evaluated twice)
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
  Value arg_at(size_t i, const Value& p, const Value& cell) override {
    return note(c_.convert(d_, i, c_.force_at(thunk(i), p, cell), slots_[i].span));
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
  MemoKey key{t, p_[0], p_[1], p_[2], cell_.type, cell_[0], cell_[1], cell_[2]};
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

// A name from iq, hg_sdf or Shadertoy: what sdfc calls it (with the name
// replaced, and a first argument p dropped, as fix-its), or why a field
// cannot read it. False for a name the table does not know.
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
  d->fixes.push_back({span, f->sdfc});
  if (call && b && !e.args.empty() && e.args[0].name.empty() && e.args[0].value->kind == ExprKind::Name &&
      e.args[0].value->name == "p") {
    uint32_t end = e.args.size() > 1 ? e.args[1].value->span.begin : e.args[0].value->span.end;
    if (e.args.size() > 1 && !e.args[1].name.empty()) end = e.args[1].name_span.begin;
    d->fixes.push_back({{e.args[0].value->span.begin, end}, ""});
  }
  return true;
}

void Checker::unknown(const Expr& e, const Env* env, bool call) {
  if (foreign(e, call)) return;
  Span span = call ? e.name_span : e.span;
  std::string msg = std::string(call ? "unknown function '" : "unknown name '") + e.name + "'";
  std::string_view guess = closest_name(e.name, visible_names(env, call));
  if (!guess.empty()) msg += " (did you mean '" + std::string(guess) + "'?)";
  Diagnostic* d = sink_.report(call ? DiagId::E0302 : DiagId::E0301, span, msg);
  auto later = top_level_.find(e.name);
  if (d && later != top_level_.end() && src_.before(span.begin, later->second.begin))
    d->notes.push_back({later->second, "'" + e.name + "' is defined later, here; a definition must come before its use"});
}

Value Checker::eval_name(const Expr& e, const Env* env) {
  if (e.name == "p") return point();
  if (e.name == "t") return Value::scalar(ir_.input(Op::Time));
  if (e.name == "PI") return lm::num(ir_, 3.141592653589793);
  if (e.name == "TAU") return lm::num(ir_, 6.283185307179586);
  if (e.name == "cell") return eval_cell(e);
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

// `cell` depends on the domain as p does (a value that reads it is memoised
// per point and cell, never kept for every point).
Value Checker::eval_cell(const Expr& e) {
  uses_p_ = true;
  if (cell_.ok()) return cell_;
  error(DiagId::E0320, e.span,
        "'cell' exists only inside the shape argument of repeat (the vec3 index of the copy) or polar (the sector "
        "index), as in repeat(box(vec3(0.4, 1 + hash(cell), 0.4)), vec3(2, 0, 2))");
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
  if (!d.variadic || d.params.size() < 2 || e.args.empty()) return false;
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
  if (d.variadic) return false;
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

Value Checker::call_builtin(const Expr& e, const Env* env, const BuiltinDecl& d) {
  if (positional_blend(e, d) || split_vector(e, env, d)) return Value::error();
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
  if (p.type == PType::Bool) return is_condition(v, span, who) ? v : Value::error();
  std::string cond = d.variadic && i == 0 ? "c" : text_at(span, "c");  // a variadic slot spans all its values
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
      default: break;
    }
  }
  return r;
}

// W0004: a radius or size (Check::Positive or NonNeg) that is not a
// constant or a param (those are E0501) but an expression that can be
// negative by the range analysis, or that varies smoothly with p: the shape
// is then no longer a distance. A size that depends on p only through
// floor, sign or step (a per-cell value) is constant within each cell.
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

// The node reads x, y or z other than only through floor, sign or step.
// Operands come before their nodes, so the arena is walked once, in order.
bool Checker::smooth_in_p(NodeId id) {
  for (size_t i = smooth_.size(); i <= id; ++i) {
    const Node& n = ir_.node(static_cast<NodeId>(i));
    bool smooth = n.op == Op::X || n.op == Op::Y || n.op == Op::Z;
    if (!smooth && n.op != Op::Floor && n.op != Op::Sign && n.op != Op::Step) {
      const NodeId ops[3] = {n.a, n.b, n.c};
      for (int k = 0; k < op_info(n.op).arity; ++k) smooth = smooth || smooth_[ops[k]] != 0;
    }
    smooth_.push_back(smooth ? 1 : 0);
  }
  return smooth_[id] != 0;
}

std::optional<double> Checker::const_number(const Expr& e, const Env* env, const char* what) {
  Value v = eval(e, env);
  if (!v.ok()) return std::nullopt;
  if (!is_number(v, e.span, what, "write the number itself, or select(" + text_at(e.span, "c") + ", 1, 0)"))
    return std::nullopt;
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

// A param whose default or range is in error is still defined, poisoned:
// its uses are quiet, so the one error is not echoed as "unknown name".
Def* Checker::poison_param(const ast::Stmt& s, const Env*& env) {
  Binding b;
  b.kind = Binding::Kind::Val;
  b.value = Value::error();
  b.def = define(s.name, s.name_span, "param");
  b.def->used = true;
  env = bind_top(env, s.name, b);
  return nullptr;
}

Def* Checker::add_param(const ast::Stmt& s, const Env*& env) {
  auto value = const_number(*s.value, env, "a param's default");
  auto lo = const_number(*s.lo, env, "a param's lower bound");
  auto hi = const_number(*s.hi, env, "a param's upper bound");
  if (!value || !lo || !hi) return poison_param(s, env);
  if (*lo > *hi) {
    error(DiagId::E0505, Span::cover(s.lo->span, s.hi->span),
          "the range of param '" + s.name + "' is empty: " + number_text(*lo) + " > " + number_text(*hi));
    return poison_param(s, env);
  }
  if (*value < *lo || *value > *hi) {
    error(DiagId::E0505, s.value->span,
          "the default of param '" + s.name + "', " + number_text(*value) + ", is outside its range [" + number_text(*lo) +
              ", " + number_text(*hi) + "]");
    return poison_param(s, env);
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
      if (s.kind == ast::StmtKind::Import) continue;  // resolved before checking (import.h)
      if (reserved(s.name, s.name_span)) continue;
      if (auto it = seen.find(s.name); it != seen.end()) {
        Diagnostic* d = sink_.report(DiagId::E0303, s.name_span, "'" + s.name + "' is already defined");
        if (d) d->notes.push_back({it->second, "the first definition is here"});
        if (size_t file = src_.file_index(it->second.begin); d && file != 0)
          d->notes.push_back({src_.imported_at(file), "it comes from " + src_.file(file).name() + ", imported here"});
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
        if (s.fixed) b.thunk = interned_value_thunk(force(b.thunk));  // at the scene's point
        b.def = define(s.name, s.name_span, s.fixed ? "fix" : "let");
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
    if (root.ok() && !is_number(root, scene->value->span, "the scene",
                                "a scene is a distance: pick one with select(c, a, b) or if c then a else b"))
      root = Value::error();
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
  if (!is_number(v, span, who, "pick a value with select(" + text_at(span, "c") + ", a, b)")) return Value::error();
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
  if (it == material_defs_.end() || src_.before(name.span.begin, it->second.stmt->span.begin)) {
    std::vector<std::string_view> visible;
    for (const auto& [n, def] : material_defs_)
      if (src_.before(def.stmt->span.begin, name.span.begin)) visible.push_back(n);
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
  for (Def* d : block_defs_)
    if (!d->used) unused.push_back(d);
  std::stable_sort(unused.begin(), unused.end(), [](const Def* a, const Def* b) { return a->span.begin < b->span.begin; });
  for (Def* d : unused)
    if (src_.file_index(d->span.begin) == 0)  // an imported library defines more than one scene uses
      sink_.report(DiagId::W0002, d->span, std::string(d->kind) + " '" + std::string(d->name) + "' is never used");
}

}  // namespace

std::optional<Scene> check(const ast::Program& prog, const Source& src, DiagSink& sink, CheckLimits limits,
                           IrLimits ir_limits) {
  Checker c(src, sink, limits, ir_limits);
  return c.run(prog);
}

std::vector<std::string_view> input_names() { return {std::begin(kInputs), std::end(kInputs)}; }

}  // namespace sdf
