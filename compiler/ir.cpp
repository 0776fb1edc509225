#include "ir.h"

#include <bit>
#include <cfloat>
#include <utility>

namespace sdf {

size_t Ir::KeyHash::operator()(const Key& k) const {
  uint64_t h = static_cast<uint64_t>(k.op) * 0x9E3779B97F4A7C15ull;
  for (uint64_t v : {uint64_t(k.a), uint64_t(k.b), uint64_t(k.c), k.bits}) {
    h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  }
  return static_cast<size_t>(h);
}

uint64_t Ir::structure(const Node& n) const {
  uint64_t h = (static_cast<uint64_t>(n.op) + 1) * 0x9E3779B97F4A7C15ull ^ std::bit_cast<uint64_t>(n.value);
  int arity = op_info(n.op).arity;
  const NodeId ops[3] = {n.a, n.b, n.c};
  for (int k = 0; k < arity; ++k) {
    h ^= shape_[ops[k]] + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h *= 0xBF58476D1CE4E5B9ull;
  }
  return h ^ (h >> 31);
}

NodeId Ir::intern(const Node& n) {
  // Every NaN is one constant; -0 and +0 stay distinct (they differ in 1/x).
  Key key{n.op, n.a, n.b, n.c, n.value != n.value ? 0x7FF8000000000000ull : std::bit_cast<uint64_t>(n.value)};
  auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  if (nodes_.size() >= limits_.max_nodes) {
    overflowed_ = true;
    return nodes_.empty() ? 0 : static_cast<NodeId>(nodes_.size() - 1);
  }
  auto id = static_cast<NodeId>(nodes_.size());
  shape_.push_back(structure(n));
  const OpInfo& info = op_info(n.op);
  if (info.leaf) {
    range_.push_back(leaf_range(n));
    varies_.push_back(n.op == Op::X || n.op == Op::Y || n.op == Op::Z);
  } else {
    const NodeId ops[3] = {n.a, n.b, n.c};
    Interval in[3];
    uint8_t v = 0;
    for (int k = 0; k < info.arity; ++k) {
      in[k] = range_[ops[k]];
      v |= varies_[ops[k]];
    }
    range_.push_back(op_range(n.op, in[0], in[1], in[2]));
    varies_.push_back(v);
  }
  nodes_.push_back(n);
  index_.emplace(key, id);
  return id;
}

NodeId Ir::constant(double v) { return intern({Op::Const, 0, 0, 0, v}); }
NodeId Ir::input(Op leaf) { return intern({leaf, 0, 0, 0, 0}); }
NodeId Ir::param(uint32_t index) { return intern({Op::Param, 0, 0, 0, static_cast<double>(index)}); }

void Ir::set_param_range(uint32_t index, double lo, double hi) {
  if (param_range_.size() <= index) param_range_.resize(index + 1, Interval::all());
  param_range_[index] = {lo, hi, false};
}

// A value and what float makes of it: rounded, and flushed to 0 below FLT_MIN.
static Interval as_float(double lo, double hi) {
  auto f = [](double v) {
    if (std::fabs(v) > FLT_MAX) return std::copysign(INFINITY, v);  // float overflows
    auto r = static_cast<double>(static_cast<float>(v));
    return std::fabs(r) < FLT_MIN ? 0.0 : r;
  };
  return {std::min(lo, f(lo)), std::max(hi, f(hi)), false};
}

void Ir::set_point_range(double reach) { point_range_ = {-reach, reach, false}; }

Interval Ir::leaf_range(const Node& n) const {
  switch (n.op) {
    case Op::Const: return std::isnan(n.value) ? Interval::point(n.value) : as_float(n.value, n.value);
    case Op::X: case Op::Y: case Op::Z: return point_range_;
    case Op::Time: return Interval::all();
    case Op::Param: {
      auto i = static_cast<size_t>(n.value);
      return i < param_range_.size() ? as_float(param_range_[i].lo, param_range_[i].hi) : Interval::all();
    }
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
      break;
  }
  return Interval::all();
}

namespace {
// One float rounding outward (two ULPs, relative), an overflow to infinity,
// and a result below 2 FLT_MIN flushed towards 0 (never across it: rounding
// and flushing keep the sign).
Interval widen(Interval r) {
  auto out = [](double v, double dir) {
    if (std::isinf(v)) return v;
    if (std::fabs(v) > FLT_MAX) return dir * INFINITY;
    if (v * dir < 0 && std::fabs(v) < 2 * FLT_MIN) return 0.0;
    return v + dir * std::fabs(v) * 0x1p-22;
  };
  return {out(r.lo, -1), out(r.hi, 1), r.nan};
}
}  // namespace

Interval op_range(Op op, const Interval& A, const Interval& B, const Interval& C) {
  (void)B;
  (void)C;
  Interval r;
  switch (op) {
#define LEAF(name, str) case Op::name: return A;
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) \
  case Op::name: r = range; break;
#include "ops.def"
#undef LEAF
#undef OP
  }
  return op_info(op).accuracy == Accuracy::Exact ? r : widen(r);
}

// Identities that hold for every input, NaN and infinities included (x + 0
// keeps x = -0 as -0 where IEEE addition would give +0).
bool Ir::identity(Op op, NodeId a, NodeId b, NodeId& out) const {
  switch (op) {
    case Op::Add: if (is_const(b, 0.0)) { out = a; return true; } break;
    case Op::Sub: if (is_const(b, 0.0)) { out = a; return true; } break;
    case Op::Mul: if (is_const(b, 1.0)) { out = a; return true; } break;
    case Op::Div: if (is_const(b, 1.0)) { out = a; return true; } break;
    case Op::Min: case Op::Max: if (a == b) { out = a; return true; } break;
    case Op::Neg: if (nodes_[a].op == Op::Neg) { out = nodes_[a].a; return true; } break;
    case Op::Abs: if (nodes_[a].op == Op::Abs) { out = a; return true; } break;
    case Op::Repeat:
      if (is_const(b, 0.0)) { out = a; return true; }                           // period 0: none
      if (nodes_[a].op == Op::Repeat && nodes_[a].b == b) { out = a; return true; }  // already the nearest copy
      break;
    default: break;
  }
  return false;
}

// The identities of real arithmetic that GLSL drivers apply to every value
// not marked precise (GLSL does not require NaN or infinity to propagate), so
// that a NaN or an infinity in an operand can vanish on the GPU: Mesa folds
// x*0, 0/x (as 0 * rcp(x)), x - x, x + -x, (a + b) - a and (a - b) + b. The
// IR applies them first, so both backends compute the same thing: the driver
// finds nothing left to fold, and the interpreter sees the folded form.
// (sdfc's NaN rule, docs/internals.md: a NaN is never made by folding away; one that the
// scene computes at run time is a NaN on both sides.)
bool Ir::absorbs(Op op, NodeId a, NodeId b, NodeId& out) {
  const Node& na = nodes_[a];
  const Node& nb = nodes_[b];
  switch (op) {
    case Op::Mul:
      if (is_const(b, 0.0)) { out = constant(0.0); return true; }  // -0 too: == compares equal
      break;
    case Op::Div:
      if (is_const(a, 0.0)) { out = constant(0.0); return true; }
      break;
    case Op::Sub:
      if (a == b) { out = constant(0.0); return true; }
      if (na.op == Op::Add && na.a == b) { out = na.b; return true; }  // (b + x) - b
      if (na.op == Op::Add && na.b == b) { out = na.a; return true; }  // (x + b) - b
      break;
    case Op::Add:
      if ((na.op == Op::Neg && na.a == b) || (nb.op == Op::Neg && nb.a == a)) { out = constant(0.0); return true; }
      if (na.op == Op::Sub && na.b == b) { out = na.a; return true; }  // (x - b) + b
      if (nb.op == Op::Sub && nb.b == a) { out = nb.a; return true; }  // a + (x - a)
      break;
    default: break;
  }
  return false;
}

// A periodic op of a sum with a fixed part that may be large (t, or a param
// with no small range): sin(v + u) becomes sin(v + mod(u, 2 pi)), fract's
// period 1, so the fixed part is reduced once per frame in double (it is
// hoisted) and the per-point sum is made of small numbers. sin(k (v + u))
// with k fixed is distributed first. A part already within kPhaseRange
// is left as it is, so reduced parts are not reduced again.
static bool reduces_phase(Ir& ir, Op op, NodeId a, NodeId& out) {
  constexpr double kPhaseRange = 0x1p12;  // float's spacing there is 2^-11
  const double period = op == Op::Fract ? 1.0 : 2 * M_PI;
  auto large = [&](NodeId u) {
    const Interval& r = ir.range(u);
    bool reduced = ir.node(u).op == Op::Mod && ir.is_const(ir.node(u).b, period);  // its range may be NaN's
    return !ir.varies(u) && !reduced && !(std::max(std::fabs(r.lo), std::fabs(r.hi)) <= kPhaseRange);
  };
  auto sum_with_large = [&](NodeId s) {
    const Node& n = ir.node(s);
    return (n.op == Op::Add || n.op == Op::Sub) && ir.varies(n.a) != ir.varies(n.b) && large(ir.varies(n.a) ? n.b : n.a);
  };
  const Node n = ir.node(a);
  if (n.op == Op::Mul && ir.varies(n.a) != ir.varies(n.b)) {
    NodeId k = ir.varies(n.a) ? n.b : n.a, s = ir.varies(n.a) ? n.a : n.b;
    if (!sum_with_large(s)) return false;
    const Node sum = ir.node(s);
    out = ir.make(op, ir.make(sum.op, ir.make(Op::Mul, k, sum.a), ir.make(Op::Mul, k, sum.b)));
    return true;
  }
  if (!sum_with_large(a)) return false;
  NodeId c = ir.constant(period);
  NodeId ua = ir.varies(n.a) ? n.a : ir.make(Op::Mod, n.a, c);
  NodeId ub = ir.varies(n.b) ? n.b : ir.make(Op::Mod, n.b, c);
  out = ir.make(op, ir.make(n.op, ua, ub));
  return true;
}

// Sums over a part that reads the point (v) and parts that do not (u1, b):
// the fixed parts gather, so they are computed once, in double, by the folder
// or on the host. (v + u1) + b = v + (u1 + b), (v - u1) + b = v + (b - u1),
// (v + u1) - b = v + (u1 - b), (v - u1) - b = v - (u1 + b). And repeat is
// periodic in its point: repeat(v + u, c) = repeat(v + repeat(u, c), c) for
// a fixed period c (and repeat(v - u, c) = repeat(v - repeat(u, c), c): a
// translate's p - a), so a far offset is reduced before it meets v. Sin,
// cos and fract reduce a large fixed phase (reduces_phase).
bool Ir::reassociates(Op op, NodeId a, NodeId b, NodeId& out) {
  auto split = [&](const Node& n, NodeId& v, NodeId& u) {  // n = v + u, v varying, u fixed
    if (varies_[n.a] && !varies_[n.b]) { v = n.a, u = n.b; return true; }
    if (n.op == Op::Add && varies_[n.b] && !varies_[n.a]) { v = n.b, u = n.a; return true; }
    return false;
  };
  if (op == Op::Add && !varies_[a] && varies_[b]) std::swap(a, b);
  const Node na = nodes_[a];
  NodeId v, u;
  switch (op) {
    case Op::Add:
    case Op::Sub: {
      if (varies_[b] || (na.op != Op::Add && na.op != Op::Sub) || !split(na, v, u)) return false;
      if (na.op == Op::Add) {
        out = make(Op::Add, v, make(op, u, b));
      } else {
        out = op == Op::Add ? make(Op::Add, v, make(Op::Sub, b, u)) : make(Op::Sub, v, make(Op::Add, u, b));
      }
      return true;
    }
    case Op::Repeat: {
      if (varies_[b] || (na.op != Op::Add && na.op != Op::Sub) || !split(na, v, u)) return false;
      NodeId r = make(Op::Repeat, u, b);
      if (r == u) return false;  // already within the nearest copy
      out = make(Op::Repeat, make(na.op, v, r), b);
      return true;
    }
    case Op::Sin:
    case Op::Cos:
    case Op::Fract: return reduces_phase(*this, op, a, out);
    default: return false;
  }
}

// A sum of a part that reads the point and a fixed part, the varying part
// first where it is a difference: v + u, u + v or v - u.
bool Ir::mixed(NodeId n) const {
  const Node& m = nodes_[n];
  if (m.op == Op::Add) return varies_[m.a] != varies_[m.b];
  return m.op == Op::Sub && varies_[m.a] && !varies_[m.b];
}

// Affine folding (set_affine_folding): the distributions first, then the
// gathering of two sums. A sum n = v + s u (s = +1 or -1) splits into its
// parts; a plain varying node is v alone (u = kNoNode).
bool Ir::gathers(Op op, NodeId a, NodeId b, NodeId& out) {
  if (!affine_) return false;
  const Node na = nodes_[a];
  switch (op) {
    case Op::Mul:
    case Op::Div: {  // (v + u) * k = v * k + u * k, k fixed and finite (so no inf - inf)
      NodeId sum = a, k = b;  // k: a constant, or a param's or t's expression
      if (op == Op::Mul && !mixed(a) && mixed(b)) std::swap(sum, k);
      if (varies_[k] || range_[k].nan || !range_[k].finite() || !mixed(sum)) return false;
      const Node ns = nodes_[sum];
      out = make(ns.op, make(op, ns.a, k), make(op, ns.b, k));
      return true;
    }
    case Op::Neg:  // -(v * k) = v * -k; -(v + u) = -v - u; -(v - u) = -v + u
      if (na.op == Op::Mul && is_const(na.b) && varies_[na.a]) { out = make(Op::Mul, na.a, constant(-const_value(na.b))); return true; }
      if (!mixed(a)) return false;
      {
        bool first = varies_[na.a];
        NodeId v = first ? na.a : na.b, u = first ? na.b : na.a;
        out = make(na.op == Op::Add ? Op::Sub : Op::Add, make(Op::Neg, v), u);
      }
      return true;
    case Op::Add:
    case Op::Sub: break;
    default: return false;
  }
  if (!varies_[a] || !varies_[b] || !(mixed(a) || mixed(b))) return false;
  struct Part { NodeId v, u; int s; };
  auto part = [&](NodeId n) {
    if (!mixed(n)) return Part{n, kNoNode, 1};
    const Node& m = nodes_[n];
    if (m.op == Op::Sub) return Part{m.a, m.b, -1};
    return varies_[m.a] ? Part{m.a, m.b, 1} : Part{m.b, m.a, 1};
  };
  Part pa = part(a), pb = part(b);
  if (op == Op::Sub) pb.s = -pb.s;
  NodeId v = make(op, pa.v, pb.v), u;
  int s;
  if (pa.u == kNoNode || pb.u == kNoNode) {
    u = pa.u == kNoNode ? pb.u : pa.u;
    s = pa.u == kNoNode ? pb.s : pa.s;
  } else if (pa.s == pb.s) {
    u = make(Op::Add, pa.u, pb.u);
    s = pa.s;
  } else {
    u = pa.s > 0 ? make(Op::Sub, pa.u, pb.u) : make(Op::Sub, pb.u, pa.u);
    s = 1;
  }
  out = make(s > 0 ? Op::Add : Op::Sub, v, u);
  return true;
}

// With affine folding: abs, min and max decided by their operands' ranges
// (strictly, so abs(-0) is not taken for -0; never where a NaN may be).
bool Ir::decided(Op op, NodeId a, NodeId b, NodeId& out) {
  if (!affine_) return false;
  const Interval& A = range_[a];
  const Interval& B = range_[b];
  switch (op) {
    case Op::Abs:
      if (A.nan || !(A.lo > 0 || A.hi < 0)) return false;
      out = A.lo > 0 ? a : make(Op::Neg, a);
      return true;
    case Op::Min:
    case Op::Max:
      if (A.nan || B.nan || !(A.hi < B.lo || B.hi < A.lo)) return false;
      out = (A.hi < B.lo) == (op == Op::Min) ? a : b;
      return true;
    default: return false;
  }
}

// The plain formula of a length cannot overflow float when every operand
// stays within 2^60 (three squares below 2^122).
bool Ir::plain_length(NodeId a, NodeId b, NodeId c) const {
  for (NodeId n : {a, b, c}) {
    const Interval& r = range_[n];
    if (!(std::max(std::fabs(r.lo), std::fabs(r.hi)) <= 0x1p60)) return false;
  }
  return true;
}

NodeId Ir::make(Op op, NodeId a, NodeId b, NodeId c) {
  const OpInfo& info = op_info(op);
  if (info.arity < 2) b = 0;
  if (info.arity < 3) c = 0;
  bool all_const = is_const(a) && (info.arity < 2 || is_const(b)) && (info.arity < 3 || is_const(c));
  if (all_const) return constant(apply_op<double>(op, nodes_[a].value, nodes_[b].value, nodes_[c].value));
  // constants last; otherwise by structure, so the order does not depend on ids
  auto before = [&](NodeId x, NodeId y) { return shape_[x] < shape_[y] || (shape_[x] == shape_[y] && x < y); };
  if (info.commutative && (is_const(a) || (!is_const(b) && before(b, a)))) std::swap(a, b);
  if (op == Op::Abs && nodes_[a].op == Op::Neg) a = nodes_[a].a;
  if (op == Op::Length && plain_length(a, b, c)) {  // (a*a + b*b) + c*c, the order of the length op
    NodeId s = make(Op::Add, make(Op::Add, make(Op::Mul, a, a), make(Op::Mul, b, b)), make(Op::Mul, c, c));
    return make(Op::Sqrt, s);
  }
  if (op == Op::Select && (b == c || is_const(a))) return is_const(a) && nodes_[a].value == 0 ? c : b;  // decided
  NodeId out;
  if (identity(op, a, b, out) || absorbs(op, a, b, out) || reassociates(op, a, b, out)) return out;
  if (gathers(op, a, b, out) || decided(op, a, b, out)) return out;
  return intern({op, a, b, c, 0});
}

Ir Ir::compact(std::vector<NodeId>& roots, std::vector<NodeId>* remap_out) const {
  // Depth-first post-order from the roots, operands in order: a canonical
  // numbering, still topological. Iterative: chains can be deep.
  std::vector<NodeId> remap(nodes_.size(), kNoNode);
  Ir out(limits_);
  out.param_range_ = param_range_;
  out.point_range_ = point_range_;
  std::vector<std::pair<NodeId, int>> stack;
  for (NodeId root : roots) {
    if (remap[root] != kNoNode) continue;
    stack.push_back({root, 0});
    while (!stack.empty()) {
      auto [id, next] = stack.back();
      const Node& n = nodes_[id];
      int arity = op_info(n.op).arity;
      const NodeId ops[3] = {n.a, n.b, n.c};
      if (next < arity) {
        stack.back().second = next + 1;
        if (remap[ops[next]] == kNoNode) stack.push_back({ops[next], 0});
        continue;
      }
      stack.pop_back();
      if (remap[id] != kNoNode) continue;  // reached twice through a shared operand
      Node copy = n;
      copy.a = arity > 0 ? remap[n.a] : 0;
      copy.b = arity > 1 ? remap[n.b] : 0;
      copy.c = arity > 2 ? remap[n.c] : 0;
      remap[id] = out.intern(copy);
      if (auto* pt = exact_point(id)) {
        std::array<NodeId, 3> q;
        for (size_t k = 0; k < 3; ++k) q[k] = (*pt)[k] == kNoNode ? kNoNode : remap[(*pt)[k]];
        out.mark_exact(remap[id], q);
      }
    }
  }
  for (NodeId& r : roots) r = remap[r];
  // A mark's leaves (a state that starts as a constant) survive as leaves do
  // everywhere: made again in the new arena, after the reached nodes.
  for (const LoopMark& m : loops_)
    for (const auto& state : m.boundary)
      for (NodeId n : state)
        if (remap[n] == kNoNode && op_info(nodes_[n].op).leaf) remap[n] = out.intern(nodes_[n]);
  out.loops_ = mapped_marks(loops_, remap);
  if (remap_out) *remap_out = std::move(remap);
  return out;
}

std::vector<Ir::LoopMark> Ir::mapped_marks(const std::vector<LoopMark>& marks, const std::vector<NodeId>& map) {
  std::vector<LoopMark> out;
  for (const LoopMark& m : marks) {
    LoopMark copy = m;
    bool whole = true;
    for (auto& state : copy.boundary)
      for (NodeId& n : state) {
        n = n < map.size() ? map[n] : kNoNode;
        whole &= n != kNoNode;
      }
    if (whole) out.push_back(std::move(copy));
  }
  return out;
}

std::vector<char> Ir::reached(const std::vector<NodeId>& roots, const std::vector<char>* stop) const {
  std::vector<char> live(nodes_.size(), 0);
  for (NodeId r : roots) live[r] = 1;
  for (size_t i = nodes_.size(); i-- > 0;) {
    if (!live[i] || (stop && (*stop)[i])) continue;
    const Node& n = nodes_[i];
    int arity = op_info(n.op).arity;
    if (arity > 0) live[n.a] = 1;
    if (arity > 1) live[n.b] = 1;
    if (arity > 2) live[n.c] = 1;
  }
  return live;
}

}  // namespace sdf
