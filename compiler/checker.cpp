// Checker: the run over a program (checker.h). Top-level definitions in
// order, params with their ranges, the scene's root, the warnings about
// unused definitions, and the compacted Scene with its range check. The
// evaluation itself is in checker_eval.cpp and the files beside it
// (checker_internal.h lists them).
#include "checker_internal.h"

namespace sdf::check_detail {

std::array<double, Materials::kSize> material_defaults() {
  std::array<double, Materials::kSize> d{};
  size_t k = 0;
  for (const char* name : kMaterialEntries)
    for (double v : find_entry(BlockKind::Material, name)->def) d[k++] = v;
  return d;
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
    error_help(DiagId::E0407, e.span, std::string(what) + " must be known at compile time (a number or constant expression)",
               "it is fixed when the scene compiles (it sizes the shader), so it cannot read a param, t or p, which "
               "change while the scene runs: write a number or a let of numbers, as 'let n = 6'");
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
    palette_call_ = top_union(prog);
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

}  // namespace sdf::check_detail

namespace sdf {

std::optional<Scene> check(const ast::Program& prog, const Source& src, DiagSink& sink, CheckLimits limits,
                           IrLimits ir_limits) {
  check_detail::Checker c(src, sink, limits, ir_limits);
  return c.run(prog);
}

std::vector<std::string_view> input_names() {
  return {std::begin(check_detail::kInputs), std::end(check_detail::kInputs)};
}

}  // namespace sdf
