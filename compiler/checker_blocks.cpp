// Checker: settings blocks (camera, light, background, render, material).
// Their entries checked against the block table (blocks.h) and made
// per-frame roots, the material blocks paint() reads, and the scene's roots.
#include "checker_internal.h"
#include "interp.h"
#include "tape.h"

namespace sdf::check_detail {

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
    std::string who = "entry '" + e.name + "' of " + block;
    bool per_copy = false;
    Value v = kind == BlockKind::Material ? material_entry(*d, e, th, who, per_copy) : entry_value(*d, e, th, who);
    if (!v.ok() && !per_copy) continue;
    if (kind == BlockKind::Material) {
      for (size_t k = 0; k < 4; ++k)
        if (e.name == kMaterialEntries[k]) {
          mat.entries[k] = th;
          if (!v.ok()) mat.per_copy[k] = &e;
        }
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

// A material's entry where its block stands, with `cell` deferred: one that
// reads it and has no other error (per_copy) is checked where paint() uses
// it instead, since only there is it an index. (An error value memoised
// under the deferred cell counts as a read: were it an error reported
// before, the check at the paint finds it again, silently, as here.)
Value Checker::material_entry(const EntryDecl& d, const ast::Let& e, Thunk* th, const std::string& who, bool& per_copy) {
  Value cell = std::exchange(cell_, deferred_cell());
  bool read = std::exchange(cell_read_, false);
  int errors = sink_.error_count();
  Value v = entry_value(d, e, th, who);
  per_copy = !v.ok() && cell_read_ && sink_.error_count() == errors;
  cell_ = cell;
  cell_read_ = read;
  return v;
}

// Entry i of m, which reads `cell`, at a paint (at: the material's name
// there): at the current point, in the current copy.
Value Checker::per_copy_entry(const MaterialDef& m, size_t i, const Expr& at) {
  const ast::Let& e = *m.per_copy[i];
  const Expr* outer = std::exchange(painted_at_, &at);
  Value v = entry_value(*find_entry(BlockKind::Material, e.name), e, m.entries[i],
                        "entry '" + e.name + "' of material '" + m.stmt->label + "'");
  painted_at_ = outer;
  return v;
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
// evaluated at the current point (in the current copy of a repeat or polar:
// the innermost around the paint).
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
    Value v = !th ? Value::error() : it->second.per_copy[i] ? per_copy_entry(it->second, i, name) : force(th);
    int size = i == 0 ? 3 : 1;
    for (int c = 0; c < size; ++c, ++k)
      if (v.ok()) n[k] = v.size() == 1 ? v[0] : v[c];
  }
  out = mats_.intern(n);
  return true;
}

// ---- the default palette (blocks.h kPalette) ----

// The call of union or smooth_union that is the scene's expression, seen
// through top-level lets the scene names and instancing calls (translate,
// rotate, scale, mirror, elongate: their shape is their first argument);
// null for any other scene.
const Expr* Checker::top_union(const ast::Program& prog) const {
  const Expr* e = nullptr;
  for (const ast::Stmt& s : prog.stmts)
    if (s.kind == ast::StmtKind::Scene && !e) e = s.value.get();
  for (int depth = 0; e && depth < 16; ++depth) {
    const Expr* next = nullptr;
    if (e->kind == ExprKind::Name) {
      for (const ast::Stmt& s : prog.stmts)
        if (s.kind == ast::StmtKind::Let && s.name == e->name && s.value) next = s.value.get();
    } else if (e->kind == ExprKind::Call && !e->args.empty() && !e->args[0].is_for && e->args[0].name.empty()) {
      const BuiltinDecl* d = find_builtin(e->name);
      if (d && std::string_view(d->group) == "instance") next = e->args[0].value.get();
    }
    if (!next) break;
    e = next;
  }
  if (!e || e->kind != ExprKind::Call || (e->name != "union" && e->name != "smooth_union")) return nullptr;
  return e;
}

// Whether the shape whose distance is node d, evaluated at the point q
// (the point its union sees), spans the horizon: on each of the vertical
// lines kHorizon out along +x, -x, +z and -z of q's frame, some point lies
// within kHorizon / 2 of the surface by d. A plane, a terrain or a
// repetition along x and z does; no part smaller than kHorizon / 2 does.
// q is taken as affine in the world point (the instancing calls that
// top_union sees through are), so a moved, turned or scaled union is
// judged in its own units. Evaluated by the double interpreter at the
// params' defaults and t = 0.
bool Checker::spans_horizon(NodeId d, const Value& q) {
  constexpr double kHorizon = 1e4;
  constexpr int kSamples = 33;
  Tape tape = make_tape(ir_, std::vector<NodeId>{d, q[0], q[1], q[2]});
  Evaluator<double> ev(tape);
  for (size_t i = 0; i < params_.size(); ++i) ev.set_param(i, params_[i].value);
  double dist = 0;  // d at the last point eval() took
  auto eval = [&](const std::array<double, 3>& w) {
    std::array<double, 3> out;
    double* outs[4] = {&dist, &out[0], &out[1], &out[2]};
    ev.eval_all(&w[0], &w[1], &w[2], 1, outs);
    return out;
  };
  // q = A w + o: o and A's columns from the origin and the unit axes; the
  // world point of a point of q's frame by Cramer's rule.
  std::array<double, 3> o = eval({0, 0, 0}), col[3];
  for (int i = 0; i < 3; ++i) {
    std::array<double, 3> e{};
    e[static_cast<size_t>(i)] = 1;
    col[i] = eval(e);
    for (size_t k = 0; k < 3; ++k) col[i][k] -= o[k];
  }
  auto det = [](const std::array<double, 3>& a, const std::array<double, 3>& b, const std::array<double, 3>& c) {
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1]) + c[0] * (a[1] * b[2] - a[2] * b[1]);
  };
  double da = det(col[0], col[1], col[2]);
  if (!std::isfinite(da) || da == 0) return false;
  auto near = [&](double qx, double qy, double qz) {
    std::array<double, 3> r = {qx - o[0], qy - o[1], qz - o[2]};
    eval({det(r, col[1], col[2]) / da, det(col[0], r, col[2]) / da, det(col[0], col[1], r) / da});
    return std::fabs(dist) < kHorizon / 2;
  };
  const double dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (const auto& dir : dirs) {
    bool found = false;
    for (int k = 0; k < kSamples && !found; ++k)
      found = near(dir[0] * kHorizon, kHorizon * (2.0 * k / (kSamples - 1) - 1), dir[1] * kHorizon);
    if (!found) return false;
  }
  return true;
}

Value Checker::palette_member(const Expr& call, size_t j, size_t members, const Value& v) {
  if (&call != palette_call_ || members > kPaletteMembers || !v.ok() || v.type != Type::Float || v.mat != 0) return v;
  auto [it, fresh] = palette_.try_emplace(j, 0);
  if (fresh) {
    bool ground = spans_horizon(v[0], p_);
    size_t k = ground ? 0 : palette_objects_++;
    const PaletteMaterial& m = ground ? kGroundMaterial : kPalette[k % kPalette.size()];
    Materials::Nodes n;
    for (size_t c = 0; c < n.size(); ++c) n[c] = ir_.constant(m[c]);
    if (ground || k > 0) it->second = mats_.intern(n);  // kPalette[0] is the default: 0
  }
  Value out = v;
  out.mat = it->second;
  return out;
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

}  // namespace sdf::check_detail
