// The checker's private parts, shared by its files and by nothing else:
// the environments, thunks and memo keys of the symbolic evaluation, and the
// Checker class whose members checker.cpp (the run over a program: params,
// the scene, unused definitions), checker_eval.cpp (expressions, names and
// conditions), checker_iterate.cpp, checker_calls.cpp (binding and lowering
// calls), checker_teach.cpp (arguments written as in another language) and
// checker_blocks.cpp (settings blocks and materials) define.
#pragma once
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

namespace sdf::check_detail {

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
// null where not given or ill-typed (the default then). An entry that reads
// `cell` (per_copy: its line) is checked again where paint() uses it, in the
// copy of the repeat or polar around that paint.
struct MaterialDef {
  const ast::Stmt* stmt = nullptr;
  std::array<Thunk*, 4> entries{};
  std::array<const ast::Let*, 4> per_copy{};
};
constexpr const char* kMaterialEntries[] = {"color", "specular", "roughness", "bump"};

// The defaults of a material block's entries, in Materials' order.
std::array<double, Materials::kSize> material_defaults();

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
  // An Axis argument (Lowering::axis_arg): axis_name reads a bare x, y or z
  // (nullopt where the expression is to be evaluated instead), axis_value
  // checks the evaluated v and normalises it; false: reported.
  std::optional<bool> axis_name(const Expr& e, const Env* env, std::array<double, 3>& out);
  bool axis_value(const BuiltinDecl& d, size_t i, const Expr& e, const Value& v, std::array<double, 3>& out);
  // Member j of a call of `members` members: with the palette's material (blocks.h
  // kPalette) when the call is the scene's top-level union of at most
  // kPaletteMembers members and the member is unpainted, else as it is. A
  // member keeps its colour wherever the call is evaluated.
  Value palette_member(const Expr& call, size_t j, size_t members, const Value& v);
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
  // The cell while a material's entries are checked where the block stands:
  // not an index (an entry reading it is checked at its paints), and a memo
  // key of its own, so that a value found here is never reused outside.
  static Value deferred_cell() {
    Value v;
    v.c.fill(Ir::kNoNode);
    return v;
  }
  bool cell_deferred() const { return !cell_.ok() && cell_[0] == Ir::kNoNode; }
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
  bool c_operator(const Expr& e, const Value& a, const Value& b);
  std::string unknown_arg_help(const std::string& callee, const ast::Arg& a, std::string_view guess) const;
  std::string foreign_rewrite(const Expr& e, bool call, std::string_view rule) const;
  std::string component_text(const Expr& e, char comp) const;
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
  Value material_entry(const EntryDecl& d, const ast::Let& e, Thunk* th, const std::string& who, bool& per_copy);
  Value per_copy_entry(const MaterialDef& m, size_t i, const Expr& at);
  bool entry_in_range(const EntryDecl& d, const Value& v, Span span, const std::string& who);
  const Expr* top_union(const ast::Program& prog) const;
  bool spans_horizon(NodeId d, const Value& q);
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
  bool cell_read_ = false;           // a deferred_cell() was read since the last reset
  const Expr* painted_at_ = nullptr;  // the material name of the paint whose per-copy entry is checked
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
  const Expr* palette_call_ = nullptr;     // the scene's top-level union (top_union)
  std::map<size_t, uint32_t> palette_;     // its unpainted members' materials, by member
  size_t palette_objects_ = 0;             // kPalette entries given out
  std::array<const ast::Stmt*, 5> first_block_{};  // by BlockKind: the camera, background and render block
  int lights_ = 0;                                 // light blocks seen
  std::vector<Root> block_roots_;                  // per-frame roots of the blocks, in file order
  std::unordered_map<const ast::Let*, Def*> step_defs_;  // an iterate body's lets, one Def for every trip
  std::set<const void*> step_warned_;                   // the Defs of lets and the state variables warned about
  std::set<std::vector<std::vector<NodeId>>> marked_;   // loop marks made (an iterate may be evaluated twice)
};

}  // namespace sdf::check_detail
