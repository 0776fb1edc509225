// Lipschitz bounds: lipschitz.h says what they are and how they are found.
#include "lipschitz.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "source.h"

namespace sdf {

// The gradient column of ops.def is written in these terms.
namespace lp {
struct Partials {
  enum class Kind : uint8_t { Chain, Select, Choose, Unit, Jumps, Steps } kind = Kind::Chain;
  Interval d[3] = {{0, 0, false}, {0, 0, false}, {0, 0, false}};
};
inline Interval k(double v) { return {v, v, false}; }
inline Interval k(double lo, double hi) { return {lo, hi, false}; }
inline Partials chain(Interval a, Interval b = k(0), Interval c = k(0)) { return {Partials::Kind::Chain, {a, b, c}}; }
inline Partials select() { return {Partials::Kind::Select, {}}; }
// select(c, a, b): a's or b's, by the condition's range C (d[0]).
inline Partials choose(Interval c) { return {Partials::Kind::Choose, {c, k(0), k(0)}}; }
inline Partials unit() { return {Partials::Kind::Unit, {k(-1, 1), k(-1, 1), k(-1, 1)}}; }
// An op that jumps at every float of an operand (hash): slope 0 where every
// operand is piecewise constant (cell ids, whole numbers: the jump rule of
// floor), no bound where one has a gradient.
inline Partials jumps() { return {Partials::Kind::Jumps, {}}; }
// A whole number that steps with a / b (repeat_cell, b's range in d[0]):
// slope 0, the steps taken to fall where the field is continuous, while
// every operand's gradient is bounded and a varying b stays away from 0 (a
// fixed period, a param's too, steps once per period); no bound where not
// (a hash steps at every float, and a / b steps ever more densely as a
// varying b nears 0).
inline Partials steps(Interval b) { return {Partials::Kind::Steps, {b, k(0), k(0)}}; }
// floor in float is the identity where |a| >= 2^23 (every float there is a
// whole number): slope 1 where A reaches that far, steps below it.
inline Partials floor_steps(const Interval& a) {
  return a.nan || std::max(std::fabs(a.lo), std::fabs(a.hi)) >= 0x1p23 ? chain(k(0, 1)) : steps(a);
}
inline Interval norm2(const Interval& a, const Interval& b) {
  Interval x = iv::abs(a), y = iv::abs(b);
  return iv::add(iv::mul(x, x), iv::mul(y, y));
}
}  // namespace lp

namespace {

lp::Partials op_partials(Op op, const Interval& A, const Interval& B, const Interval& C) {
  (void)A;
  (void)B;
  (void)C;
  switch (op) {
#define LEAF(name, str) case Op::name: return lp::chain(lp::k(0));
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) \
  case Op::name: return lip;
#include "ops.def"
#undef LEAF
#undef OP
  }
  return lp::chain(lp::k(0));
}

double mag(const Interval& i) { return i.nan ? INFINITY : std::max(std::fabs(i.lo), std::fabs(i.hi)); }
// The product's magnitude, where 0 times anything (an operand that does not
// vary) is 0.
double times(double a, double b) { return (a == 0 || b == 0) ? 0 : a * b; }

bool zero(const Gradient& g) { return g.norm == 0; }

double box_norm(const Gradient& g) { return std::hypot(mag(g.g[0]), mag(g.g[1]), mag(g.g[2])); }

// The largest singular value of a matrix of rows: sqrt of the largest
// eigenvalue of the Gram matrix A = X^T X, bounded above by the infinity
// norm of A^8 to the 1/8 (the norm of a power bounds the spectral radius),
// with the rounding's slack.
double singular_bound(const std::vector<std::array<double, 3>>& rows) {
  double a[3][3] = {};
  for (const auto& r : rows)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a[i][j] += r[static_cast<size_t>(i)] * r[static_cast<size_t>(j)];
  double s = 0;
  for (auto& row : a)
    for (double v : row) s = std::max(s, std::fabs(v));
  if (s == 0) return 0;
  if (!std::isfinite(s)) return INFINITY;
  for (auto& row : a)
    for (double& v : row) v /= s;
  for (int k = 0; k < 3; ++k) {
    double b[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int m = 0; m < 3; ++m) b[i][j] += a[i][m] * a[m][j];
    std::copy(&b[0][0], &b[0][0] + 9, &a[0][0]);
  }
  double norm = 0;
  for (auto& row : a) norm = std::max(norm, std::fabs(row[0]) + std::fabs(row[1]) + std::fabs(row[2]));
  return std::sqrt(s * std::pow(norm, 0.125)) * (1 + 1e-12);
}

// A bound on sigma_max of the matrix whose rows are the gradient boxes, the
// least of three: that of the mid-point matrix plus that of the radii
// (|J - mid| <= rad elementwise, and sigma_max is monotonic on non-negative
// matrices); that of the entries' magnitudes (|J x| <= |J| |x| elementwise);
// the root of the sum of the rows' squared lengths (the Frobenius norm).
double block_bound(const std::vector<const Gradient*>& rows) {
  std::vector<std::array<double, 3>> mid, rad, size;
  double frobenius = 0;
  bool finite = true;
  for (const Gradient* g : rows) {
    std::array<double, 3> m{}, r{}, a{};
    for (size_t j = 0; j < 3; ++j) {
      const Interval& c = g->g[j];
      finite = finite && !c.nan && c.finite();
      m[j] = 0.5 * (c.lo + c.hi);
      r[j] = 0.5 * (c.hi - c.lo);
      a[j] = mag(c);
    }
    mid.push_back(m), rad.push_back(r), size.push_back(a);
    frobenius += g->norm * g->norm;
  }
  double best = std::sqrt(frobenius);
  if (finite) best = std::min({best, singular_bound(mid) + singular_bound(rad), singular_bound(size)});
  return std::isnan(best) ? INFINITY : best;
}

// The columns (bit j: x, y, z) where a row's gradient may be non-zero.
unsigned columns(const Gradient& g) {
  unsigned m = 0;
  for (size_t j = 0; j < 3; ++j)
    if (g.g[j].nan || g.g[j].lo != 0 || g.g[j].hi != 0) m |= 1u << j;
  return m;
}

// sigma_max of the rows' matrix: rows that share no column with the others
// form a block of their own (J^T J = sum of g g^T is then block diagonal,
// its largest eigenvalue the largest of the blocks'), each bounded by
// block_bound.
double rows_bound(const std::vector<const Gradient*>& rows) {
  std::vector<unsigned> mask;
  for (const Gradient* g : rows) mask.push_back(columns(*g));
  for (size_t pass = 0; pass < 3; ++pass)  // join overlapping blocks' columns (3 columns: 3 passes suffice)
    for (unsigned& a : mask)
      for (unsigned b : mask)
        if (a & b) a |= b;
  double worst = 0;
  for (unsigned block : std::vector<unsigned>{1, 2, 3, 4, 5, 6, 7}) {
    std::vector<const Gradient*> in;
    for (size_t i = 0; i < rows.size(); ++i)
      if (mask[i] == block) in.push_back(rows[i]);
    if (!in.empty()) worst = std::max(worst, block_bound(in));
  }
  return worst;
}

// sum of d_i * G_i over the operands that vary.
Gradient chain(const lp::Partials& p, const std::vector<const Gradient*>& ops) {
  Gradient out;
  double sum = 0, dsq = 0;
  std::vector<const Gradient*> rows;
  for (size_t i = 0; i < ops.size(); ++i) {
    if (zero(*ops[i])) continue;
    for (size_t j = 0; j < 3; ++j) out.g[j] = iv::add(out.g[j], iv::mul(p.d[i], ops[i]->g[j]));
    sum += times(mag(p.d[i]), ops[i]->norm);
    dsq += mag(p.d[i]) * mag(p.d[i]);
    rows.push_back(ops[i]);
  }
  out.norm = std::min(sum, box_norm(out));
  if (rows.size() > 1) out.norm = std::min(out.norm, std::sqrt(dsq) * rows_bound(rows));
  if (std::isnan(out.norm)) out.norm = INFINITY;
  return out;
}

// x where n is x * x.
bool square_of(const Ir& ir, NodeId n, NodeId& x) {
  const Node& m = ir.node(n);
  if (m.op != Op::Mul || m.a != m.b) return false;
  x = m.a;
  return true;
}

// The x_i of sqrt(x_1 * x_1 + x_2 * x_2 + ...): a length the render's
// ranges spelled in plain ops (Ir::make). False when s is not such a sum.
bool length_terms(const Ir& ir, NodeId s, std::vector<NodeId>& terms) {
  NodeId x;
  if (square_of(ir, s, x)) {
    terms.push_back(x);
    return true;
  }
  const Node& n = ir.node(s);
  return n.op == Op::Add && length_terms(ir, n.a, terms) && length_terms(ir, n.b, terms);
}

// (trig, other) of a product trig * other with trig a sin or cos.
bool trig_product(const Ir& ir, NodeId n, NodeId& trig, NodeId& other) {
  const Node& m = ir.node(n);
  if (m.op != Op::Mul) return false;
  auto is_trig = [&](NodeId x) { return ir.node(x).op == Op::Sin || ir.node(x).op == Op::Cos; };
  if (is_trig(m.a)) return trig = m.a, other = m.b, true;
  if (is_trig(m.b)) return trig = m.b, other = m.a, true;
  return false;
}

// r1, r2 = (cos t u - sin t v, sin t u + cos t v), the turn of (u, v) by an
// angle t (lower_math.cpp, rot2), in either order: fills u, v and t.
bool rotation_pair(const Ir& ir, NodeId r1, NodeId r2, NodeId& u, NodeId& v, NodeId& t) {
  if (ir.node(r1).op == Op::Add) std::swap(r1, r2);
  const Node& sub = ir.node(r1);
  const Node& add = ir.node(r2);
  if (sub.op != Op::Sub || add.op != Op::Add) return false;
  NodeId c, s, s2, c2, u2, v2;
  if (!trig_product(ir, sub.a, c, u) || !trig_product(ir, sub.b, s, v)) return false;
  if (!trig_product(ir, add.a, s2, u2) || !trig_product(ir, add.b, c2, v2)) return false;
  if (ir.node(s2).op == Op::Cos) std::swap(s2, c2), std::swap(u2, v2);
  const Node &nc = ir.node(c), &ns = ir.node(s);
  if (nc.op != Op::Cos || ns.op != Op::Sin || nc.a != ns.a) return false;
  t = nc.a;
  return s2 == s && c2 == c && u2 == u && v2 == v;
}

// The angle's atan2(v, u) where angle is it plus flat terms (constants, a
// neighbour's piecewise constant offset), modulo a flat period (polar's
// sector), or negated: slope 1 in the atan2 wherever it is continuous.
bool angle_of(const Ir& ir, NodeId a, NodeId& u, NodeId& v, const Lipschitz& l) {
  for (;;) {
    const Node& n = ir.node(a);
    if (n.op == Op::Atan2) return v = n.a, u = n.b, true;
    bool flat_b = op_info(n.op).arity == 2 && zero(l.grad[n.b]);
    if ((n.op == Op::Add || n.op == Op::Sub || n.op == Op::Mod) && flat_b) a = n.a;
    else if (n.op == Op::Add && zero(l.grad[n.a])) a = n.b;
    else if (n.op == Op::Neg) a = n.a;
    else return false;
  }
}

// The operands of length(u, v): the length op with c = 0, or
// sqrt(u*u + v*v).
bool length_of(const Ir& ir, NodeId r, NodeId& u, NodeId& v) {
  const Node& n = ir.node(r);
  if (n.op == Op::Length && ir.is_const(n.c, 0)) return u = n.a, v = n.b, true;
  std::vector<NodeId> terms;
  if (n.op != Op::Sqrt || !length_terms(ir, n.a, terms) || terms.size() != 2) return false;
  return u = terms[0], v = terms[1], true;
}

// n = r trig(a) with r = |(u, v)| and a = atan2(v, u) (or atan2(u, v)) as
// angle_of reads it: polar's coordinate, r cos(theta + f) = u cos f - v sin f
// (and its kin) with f piecewise constant. Fills u, v and the trig node.
bool polar_row(const Ir& ir, NodeId n, NodeId& u, NodeId& v, NodeId& trig, const Lipschitz& l) {
  NodeId r, au, av;
  if (!trig_product(ir, n, trig, r) || !length_of(ir, r, u, v)) return false;
  if (!angle_of(ir, ir.node(trig).a, au, av, l)) return false;
  return (u == au && v == av) || (u == av && v == au);
}

// r1, r2 = (r cos a, r sin a), two polar rows at one angle: the point
// (u, v) turned by a piecewise constant angle (an orthogonal map). Fills u, v.
bool polar_pair(const Ir& ir, NodeId r1, NodeId r2, NodeId& u, NodeId& v, const Lipschitz& l) {
  NodeId c, s, u2, v2;
  if (!polar_row(ir, r1, u, v, c, l) || !polar_row(ir, r2, u2, v2, s, l)) return false;
  if (ir.node(c).op == Op::Sin) std::swap(c, s);
  const Node &nc = ir.node(c), &ns = ir.node(s);
  return nc.op == Op::Cos && ns.op == Op::Sin && nc.a == ns.a && u == u2 && v == v2;
}

// The row under maps of one variable with slope at most 1 in magnitude: a
// flat term added or taken away, neg, abs, min or max with a flat operand.
// The rows' Jacobian is a diagonal of those slopes times that of the rows
// under them, so its sigma_max is at most theirs.
NodeId under(const Ir& ir, NodeId r, const Lipschitz& l) {
  for (;;) {
    const Node& n = ir.node(r);
    bool two = op_info(n.op).arity == 2;
    bool flat_a = two && zero(l.grad[n.a]), flat_b = two && zero(l.grad[n.b]);
    bool passes = n.op == Op::Add || n.op == Op::Sub || n.op == Op::Min || n.op == Op::Max;
    if (n.op == Op::Neg || n.op == Op::Abs) r = n.a;
    else if (passes && flat_b && !flat_a) r = n.a;
    else if (passes && flat_a && !flat_b) r = n.b;
    else return r;
  }
}

// A turn of rows (u, v) by a varying angle t: the rows are R(t) (J + a g^T)
// with J the rows of u and v, g = grad t and a = (-v, u) (R' = R J90).
struct Turn {
  NodeId u, v, t;
};

// Adds the terms w * b of row r to `terms`: r a chain of adds and
// subtractions (at most 8 terms) of constant multiples of nodes b (b, -b,
// k * b), as builtins.cpp's axes write a turned frame's coordinates.
void linear_terms(const Ir& ir, NodeId r, double w, std::vector<std::pair<NodeId, double>>& terms, int depth = 0) {
  const Node& n = ir.node(r);
  if ((n.op == Op::Add || n.op == Op::Sub) && depth < 3) {
    linear_terms(ir, n.a, w, terms, depth + 1);
    linear_terms(ir, n.b, n.op == Op::Sub ? -w : w, terms, depth + 1);
  } else if (n.op == Op::Neg) {
    terms.push_back({n.a, -w});
  } else if (n.op == Op::Mul && (ir.is_const(n.a) || ir.is_const(n.b))) {
    bool a_const = ir.is_const(n.a);
    terms.push_back({a_const ? n.b : n.a, w * ir.const_value(a_const ? n.a : n.b)});
  } else {
    terms.push_back({r, w});
  }
}

// Rows that are a constant map C of other rows b (a frame turned to an
// axis, builtins.cpp axes: the rows M s of a twist's or a polar fold's turned
// point s) replaced by the b, where C's rows are orthonormal (to 1e-12: the
// rounding of M's entries), so that sigma_max(C J_b) = sigma_max(J_b). Only
// where some b's gradient varies over the box: the rows of a constant map of
// the point itself have constant gradients, whose matrix rows_bound bounds
// as tightly. False where the rows are not such a map.
bool unturn(const Ir& ir, std::vector<NodeId>& rows, const Lipschitz& l) {
  std::vector<NodeId> bases;
  std::vector<std::vector<double>> c(rows.size());
  bool mixed = false, varying = false;
  for (size_t i = 0; i < rows.size(); ++i) {
    std::vector<std::pair<NodeId, double>> terms;
    linear_terms(ir, rows[i], 1, terms);
    for (auto [b, w] : terms) {
      if (zero(l.grad[b])) continue;
      size_t k = std::find(bases.begin(), bases.end(), b) - bases.begin();
      if (k == bases.size()) bases.push_back(b);
      for (auto& row : c) row.resize(bases.size());
      c[i][k] += w;
    }
    mixed = mixed || terms.size() > 1 || (terms.size() == 1 && std::fabs(terms[0].second) != 1);
  }
  for (NodeId b : bases)
    for (const Interval& g : l.grad[b].g) varying = varying || g.nan || g.lo != g.hi;
  if (!mixed || !varying) return false;
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t k = i; k < rows.size(); ++k) {
      double d = 0;
      for (size_t j = 0; j < bases.size(); ++j) d += c[i][j] * c[k][j];
      if (!(std::fabs(d - (i == k ? 1.0 : 0.0)) <= 1e-12)) return false;
    }
  rows = bases;
  return true;
}

// Rows reduced to what their sigma_max depends on: each row under its
// slopes (under), then every polar pair and every turned pair replaced by
// (u, v) (an orthogonal map of those rows, times the rank-one term of a
// varying angle, recorded in turns), and rows of a turned frame by the rows
// they turn (unturn), until none is left. Ids only fall, so it ends.
void reduce(const Ir& ir, std::vector<NodeId>& rows, std::vector<Turn>& turns, const Lipschitz& l) {
  for (bool again = true; again;) {
    again = false;
    for (NodeId& r : rows) r = under(ir, r, l);
    for (size_t i = 0; i < rows.size() && !again; ++i)
      for (size_t k = 0; k < rows.size() && !again; ++k) {
        NodeId u, v, t;
        if (i == k) continue;
        if (rotation_pair(ir, rows[i], rows[k], u, v, t)) {
          if (!zero(l.grad[t])) turns.push_back({u, v, t});
        } else if (!polar_pair(ir, rows[i], rows[k], u, v, l)) {
          continue;
        }
        rows[i] = u, rows[k] = v, again = true;
      }
    if (!again) again = unturn(ir, rows, l);
  }
}

// The interval of x . y for two gradient boxes.
Interval dot(const Gradient& x, const Gradient& y) {
  Interval s{0, 0, false};
  for (size_t j = 0; j < 3; ++j) s = iv::add(s, iv::mul(x.g[j], y.g[j]));
  return s;
}

// sigma_max of M + a g^T where sigma(M) <= s, |a| |g| <= beta and
// (M^T a) . g <= gamma: for a unit x at angle phi to g, |(M + a g^T) x|^2 <=
// s^2 + P cos^2 phi + Q sin 2 phi with P = beta^2 + 2 gamma and Q^2 = s^2
// beta^2 - gamma^2, whose largest value over phi is below. With gamma = 0 (a
// twist: grad t is orthogonal to u's and v's) and s = 1 it is (beta +
// sqrt(beta^2 + 4)) / 2; it never exceeds s + beta (gamma <= s beta).
double rank_one(double s, double beta, double gamma) {
  gamma = std::clamp(gamma, 0.0, s * beta);
  double b2 = beta * beta;
  return std::sqrt(s * s + b2 / 2 + gamma + std::sqrt(b2 * b2 / 4 + b2 * (s * s + gamma)));
}

// sigma_max of the reduced rows with their turns: one turn by rank_one
// (gamma = -v grad u . g + u grad v . g over the ranges), several by the
// triangle inequality, s + the sum of their |a| |g|.
double turned(double s, const std::vector<Turn>& turns, const Lipschitz& l) {
  double sum = s;
  for (const Turn& t : turns) {
    double rho = std::hypot(mag(l.range[t.u]), mag(l.range[t.v]));
    double beta = times(rho, l.grad[t.t].norm);
    if (turns.size() == 1) {
      const Gradient& g = l.grad[t.t];
      Interval gamma = iv::add(iv::mul(iv::neg(l.range[t.v]), dot(l.grad[t.u], g)), iv::mul(l.range[t.u], dot(l.grad[t.v], g)));
      return beta == 0 ? s : rank_one(s, beta, gamma.nan ? INFINITY : gamma.hi);
    }
    sum += beta;
  }
  return sum;
}

// The gradient of a function of the rows with partials forming a unit
// vector: component j within sqrt(sum_i |G_ij|^2), the length within
// sigma_max of the rows' matrix, taken of the rows reduced (reduce).
Gradient unit(const Ir& ir, std::vector<NodeId> rows, const Lipschitz& l) {
  Gradient out;
  std::erase_if(rows, [&](NodeId r) { return zero(l.grad[r]); });
  if (rows.empty()) return out;
  double n = 0;
  for (size_t j = 0; j < 3; ++j) {
    double s = 0;
    for (NodeId r : rows) s += mag(l.grad[r].g[j]) * mag(l.grad[r].g[j]);
    out.g[j] = {-std::sqrt(s), std::sqrt(s), std::isnan(s)};
  }
  for (NodeId r : rows) n += l.grad[r].norm * l.grad[r].norm;
  std::vector<Turn> turns;
  reduce(ir, rows, turns, l);
  std::vector<const Gradient*> reduced;
  for (NodeId r : rows)
    if (!zero(l.grad[r])) reduced.push_back(&l.grad[r]);
  out.norm = std::min(std::sqrt(n), turned(rows_bound(reduced), turns, l));
  if (std::isnan(out.norm)) out.norm = INFINITY;
  return out;
}

Gradient either(const Gradient& a, const Gradient& b) {
  Gradient out;
  for (size_t j = 0; j < 3; ++j) out.g[j] = iv::hull(a.g[j], b.g[j]);
  out.norm = std::max(a.norm, b.norm);
  return out;
}

// min(a, b) (or max) over the box: the operand that always wins, else either.
Gradient pick(Op op, const Interval& ra, const Interval& rb, const Gradient& a, const Gradient& b) {
  if (!ra.nan && !rb.nan) {
    bool a_wins = op == Op::Min ? ra.hi <= rb.lo : ra.lo >= rb.hi;
    bool b_wins = op == Op::Min ? rb.hi <= ra.lo : rb.lo >= ra.hi;
    if (a_wins) return a;
    if (b_wins) return b;
  }
  return either(a, b);
}

// select(c, a, b) over the box: a's where c is never 0, b's where it is
// always 0, else either (the jump where c flips is the audit's to find).
Gradient chosen(const Interval& c, const Gradient& a, const Gradient& b) {
  if (iv::never_zero(c)) return a;
  if (iv::always_zero(c)) return b;
  return either(a, b);
}

// The factors of a product tree.
void factors(const Ir& ir, NodeId n, std::vector<NodeId>& out, bool through_neg = false, int depth = 0) {
  const Node& m = ir.node(n);
  if (depth < 32 && m.op == Op::Mul) {
    factors(ir, m.a, out, through_neg, depth + 1);
    factors(ir, m.b, out, through_neg, depth + 1);
  } else if (depth < 32 && through_neg && m.op == Op::Neg) {
    factors(ir, m.a, out, through_neg, depth + 1);
  } else {
    out.push_back(n);
  }
}

// h = max(k - |a - b|, 0) / kd, with k and kd fixed (builtins.cpp, smooth).
bool blend_weight(const Ir& ir, NodeId h, NodeId a, NodeId b) {
  const Node& div = ir.node(h);
  if (div.op != Op::Div || ir.varies(div.b)) return false;
  const Node& mx = ir.node(div.a);
  if (mx.op != Op::Max || !ir.is_const(mx.b, 0)) return false;
  const Node& sub = ir.node(mx.a);
  if (sub.op != Op::Sub || ir.varies(sub.a)) return false;
  const Node& ab = ir.node(sub.b);
  if (ab.op != Op::Abs) return false;
  const Node& diff = ir.node(ab.a);
  return diff.op == Op::Sub && ((diff.a == a && diff.b == b) || (diff.a == b && diff.b == a));
}

// iq's smooth min(a, b) - h*h*k/4 (and max + ...): the operands of the hard
// op when node n is one, with h as builtins.cpp's smooth() makes it.
bool smooth_blend(const Ir& ir, NodeId n, NodeId& a, NodeId& b, NodeId* correction = nullptr) {
  const Node& s = ir.node(n);
  Op hard = s.op == Op::Sub ? Op::Min : s.op == Op::Add ? Op::Max : Op::Const;
  if (hard == Op::Const) return false;
  NodeId m = s.a, corr = s.b;
  if (ir.node(m).op != hard) std::swap(m, corr);
  if (ir.node(m).op != hard || (s.op == Op::Sub && m != s.a)) return false;
  a = ir.node(m).a;
  b = ir.node(m).b;
  if (correction) *correction = corr;
  std::vector<NodeId> f;
  factors(ir, corr, f);
  NodeId h = Ir::kNoNode;
  int count = 0;
  for (NodeId x : f) {
    if (!ir.varies(x)) continue;
    if (h != Ir::kNoNode && x != h) return false;
    h = x;
    ++count;
  }
  return count == 2 && blend_weight(ir, h, a, b);
}

// The terms t_i of length(t_1, t_2, t_3) (the op, zero terms left out) or
// of sqrt(t_1 * t_1 + ...).
bool length_rows(const Ir& ir, NodeId n, std::vector<NodeId>& terms) {
  const Node& m = ir.node(n);
  if (m.op == Op::Sqrt) return length_terms(ir, m.a, terms);
  if (m.op != Op::Length) return false;
  for (NodeId t : {m.a, m.b, m.c})
    if (!ir.is_const(t, 0)) terms.push_back(t);
  return true;
}

// The leaves of a tree of max nodes, stopping at the nodes of `stop`.
bool max_leaves(const Ir& ir, NodeId n, const std::vector<NodeId>& stop, std::vector<NodeId>& out) {
  if (std::find(stop.begin(), stop.end(), n) != stop.end()) return out.push_back(n), true;
  const Node& m = ir.node(n);
  return m.op == Op::Max && max_leaves(ir, m.a, stop, out) && max_leaves(ir, m.b, stop, out);
}

// iq's box of q (builtins.cpp, box_q): length(max(q_i, 0)...) +
// min(max(q_1, q_2, ...), 0). Fills the length's terms and the q_i.
bool box_form(const Ir& ir, NodeId n, std::vector<NodeId>& terms, std::vector<NodeId>& q) {
  const Node& add = ir.node(n);
  if (add.op != Op::Add) return false;
  for (NodeId len : {add.a, add.b}) {
    const Node& in = ir.node(len == add.a ? add.b : add.a);
    terms.clear(), q.clear();
    if (in.op != Op::Min || !ir.is_const(in.b, 0) || !length_rows(ir, len, terms)) continue;
    bool all = true;
    for (NodeId t : terms) {
      const Node& m = ir.node(t);
      all = all && m.op == Op::Max && ir.is_const(m.b, 0);
      if (all) q.push_back(m.a);
    }
    std::vector<NodeId> leaves;
    if (!all || !max_leaves(ir, in.a, q, leaves)) continue;
    bool same = std::all_of(q.begin(), q.end(), [&](NodeId x) { return std::find(leaves.begin(), leaves.end(), x) != leaves.end(); });
    if (same) return true;
  }
  return false;
}

// a + (b - a) * w (lower_math.cpp, mix) with w flat and within [0, 1] (a
// step's or a select's weight, city.sdf's kinds of building). Fills a, b.
bool flat_mix(const Ir& ir, NodeId n, NodeId& a, NodeId& b, const Lipschitz& l) {
  const Node& add = ir.node(n);
  if (add.op != Op::Add) return false;
  for (NodeId prod : {add.a, add.b}) {
    a = prod == add.a ? add.b : add.a;
    const Node& m = ir.node(prod);
    if (m.op != Op::Mul) continue;
    for (NodeId w : {m.a, m.b}) {
      const Node& d = ir.node(w == m.a ? m.b : m.a);
      const Interval& r = l.range[w];
      if (zero(l.grad[w]) && !r.nan && r.lo >= 0 && r.hi <= 1 && d.op == Op::Sub && d.b == a) return b = d.a, true;
    }
  }
  return false;
}

Gradient leaf_gradient(Op op) {
  Gradient g;
  int axis = op == Op::X ? 0 : op == Op::Y ? 1 : op == Op::Z ? 2 : -1;
  if (axis < 0) return g;
  g.g[axis] = {1, 1, false};
  g.norm = 1;
  return g;
}

// A primitive's exact distance has a gradient of length at most 1 in its
// point q: in p, a unit vector through the point's Jacobian.
Gradient primitive_gradient(const Ir& ir, const std::array<NodeId, 3>& q, const Lipschitz& l) {
  std::vector<NodeId> rows;
  for (NodeId c : q)
    if (c != Ir::kNoNode) rows.push_back(c);
  return unit(ir, rows, l);
}

// A polar row (polar_row), u cos f - v sin f or u sin f + v cos f with f
// flat (or u and v swapped): component j within sqrt(U_j^2 + V_j^2), the
// length within sigma_max of (u, v)'s rows.
Gradient polar_gradient(const Gradient& u, const Gradient& v) {
  Gradient out;
  for (size_t j = 0; j < 3; ++j) {
    double h = std::hypot(mag(u.g[j]), mag(v.g[j]));
    out.g[j] = {-h, h, std::isnan(h)};
  }
  out.norm = rows_bound({&u, &v});
  return out;
}

// iq's box (box_form): where some q_i > 0 the max is above 0, so the min is 0
// around the point and the length's gradient is the box's; where every
// q_i < 0 the length's terms are all 0 and the max's is. Either, then.
Gradient box_gradient(const Ir& ir, const std::vector<NodeId>& terms, const std::vector<NodeId>& q, const Lipschitz& l) {
  Gradient g = unit(ir, terms, l);
  for (NodeId x : q) g = either(g, l.grad[x]);
  return g;
}

Gradient op_gradient(const Ir& ir, NodeId id, const Lipschitz& l);

// A * sin or cos(u_1(x_c1)) * ... with each u_i reading one coordinate, no
// two the same: its gradient has components A u_i' c_i prod_{j != i} s_j
// (c_i the derivative's and s_j the value's sinusoid, c_i^2 + s_i^2 = 1), so
// |grad|^2 <= A^2 max u'^2 sum_i c_i^2 prod_{j != i} s_j^2 <= A^2 max u'^2
// (the sum is at most c_1^2 + s_1^2 (the sum over the rest) <= 1, by
// induction). A bound of |A| max |u_i'|; INFINITY where n is not such a
// product of two or more.
double sinusoid_product(const Ir& ir, NodeId n, const Lipschitz& l) {
  if (ir.node(n).op != Op::Mul) return INFINITY;
  std::vector<NodeId> terms;
  factors(ir, n, terms, true);
  double amplitude = 1, slope = 0;
  int axes = 0, count = 0;
  for (NodeId f : terms) {
    if (!ir.varies(f)) {
      amplitude *= mag(l.range[f]);
      continue;
    }
    const Node& s = ir.node(f);
    if (s.op != Op::Sin && s.op != Op::Cos) return INFINITY;
    const Gradient& u = l.grad[s.a];
    int axis = -1;
    for (int k = 0; k < 3; ++k)
      if (mag(u.g[k]) > 0) axis = axis < 0 ? k : 3;
    if (axis < 0 || axis > 2 || (axes & (1 << axis))) return INFINITY;
    axes |= 1 << axis;
    slope = std::max(slope, std::min(u.norm, mag(u.g[axis])));
    ++count;
  }
  return count >= 2 && std::isfinite(amplitude) ? amplitude * slope : INFINITY;
}

Gradient node_gradient(const Ir& ir, NodeId id, const Lipschitz& l) {
  Gradient g = op_gradient(ir, id, l);
  g.norm = std::min(g.norm, sinusoid_product(ir, id, l));
  const std::array<NodeId, 3>* q = ir.exact_point(id);
  bool below = q && std::all_of(q->begin(), q->end(), [&](NodeId c) { return c == Ir::kNoNode || c < id; });
  if (below) {
    Gradient p = primitive_gradient(ir, *q, l);
    if (p.norm < g.norm) g = p;
  }
  return g;
}

Gradient op_gradient(const Ir& ir, NodeId id, const Lipschitz& l) {
  const Node& n = ir.node(id);
  const OpInfo& info = op_info(n.op);
  if (info.leaf) return leaf_gradient(n.op);
  NodeId a, b, trig;
  if (smooth_blend(ir, id, a, b)) return either(l.grad[a], l.grad[b]);
  // a flat mix: (1 - w) grad a + w grad b, a convex combination (as a smooth min's)
  if (flat_mix(ir, id, a, b, l)) return either(l.grad[a], l.grad[b]);
  std::vector<NodeId> terms, q;
  if (n.op == Op::Sqrt && length_terms(ir, n.a, terms)) return unit(ir, terms, l);
  if (polar_row(ir, id, a, b, trig, l)) return polar_gradient(l.grad[a], l.grad[b]);
  if (box_form(ir, id, terms, q)) return box_gradient(ir, terms, q, l);
  const NodeId ids[3] = {n.a, n.b, n.c};
  std::vector<const Gradient*> ops;
  for (int k = 0; k < info.arity; ++k) ops.push_back(&l.grad[ids[k]]);
  const Interval none{0, 0, false};
  const Interval& A = l.range[n.a];
  const Interval& B = info.arity > 1 ? l.range[n.b] : none;
  const Interval& C = info.arity > 2 ? l.range[n.c] : none;
  lp::Partials p = op_partials(n.op, A, B, C);
  switch (p.kind) {
    case lp::Partials::Kind::Chain: return chain(p, ops);
    case lp::Partials::Kind::Select: return pick(n.op, A, B, *ops[0], *ops[1]);
    case lp::Partials::Kind::Choose: return chosen(p.d[0], *ops[1], *ops[2]);
    case lp::Partials::Kind::Unit: return unit(ir, {n.a, n.b, n.c}, l);
    case lp::Partials::Kind::Jumps:
      for (const Gradient* g : ops)
        if (!zero(*g)) return {{Interval::all(), Interval::all(), Interval::all()}, INFINITY};
      return chain(lp::chain(lp::k(0), lp::k(0), lp::k(0)), ops);
    case lp::Partials::Kind::Steps:
      for (const Gradient* g : ops)
        if (!(g->norm < INFINITY) || (ops.size() > 1 && g == ops[1] && !zero(*g) && iv::may_not_repeat(p.d[0])))
          return {{Interval::all(), Interval::all(), Interval::all()}, INFINITY};
      return chain(lp::chain(lp::k(0), lp::k(0), lp::k(0)), ops);
  }
  return chain(p, ops);
}

Interval leaf_range_in(const Ir& ir, NodeId id, const Box& box) {
  const Node& n = ir.node(id);
  switch (n.op) {
    case Op::X: return box.x;
    case Op::Y: return box.y;
    case Op::Z: return box.z;
    case Op::Const: return Interval::point(n.value);
    case Op::Time: return box.time.finite() ? box.time : ir.range(id);
    case Op::Param: {
      auto i = static_cast<size_t>(n.value);
      return i < box.params.size() ? box.params[i] : ir.range(id);
    }
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
      break;
  }
  return ir.range(id);
}

bool unit_bound(double l) { return l <= 1 + kUnitSlack; }

// The least |grad c| over the box: c under maps of slope exactly 1 in
// magnitude (neg, abs, a flat term added or taken away), then the length of
// its gradient box's least magnitudes.
double least_slope(const Ir& ir, NodeId c, const Lipschitz& l) {
  for (;;) {
    const Node& n = ir.node(c);
    bool two = op_info(n.op).arity == 2, add = n.op == Op::Add || n.op == Op::Sub;
    if (n.op == Op::Neg || n.op == Op::Abs) c = n.a;
    else if (add && two && zero(l.grad[n.b]) && !zero(l.grad[n.a])) c = n.a;
    else if (add && two && zero(l.grad[n.a]) && !zero(l.grad[n.b])) c = n.b;
    else break;
  }
  double s = 0;
  for (const Interval& g : l.grad[c].g) {
    double least = g.nan || (g.lo <= 0 && g.hi >= 0) ? 0 : std::min(std::fabs(g.lo), std::fabs(g.hi));
    s += least * least;
  }
  return std::sqrt(s);
}

// A primitive's mark is exact only at a point moved rigidly: a coordinate of
// the point whose gradient may be shorter than 1 somewhere in the box (the
// coordinate of a non-uniform scale's p / v along a factor above the
// smallest, elongate's p - clamp(p, -h, h), a radial length beside a 3D
// shape's slice) makes it a bound even where the map's largest stretch is 1.
// Coordinates that do not vary (a profile's z = 0) are not moves.
bool rigid_point(const Ir& ir, const std::array<NodeId, 3>& q, const Lipschitz& l) {
  for (NodeId c : q)
    if (c != Ir::kNoNode && !zero(l.grad[c]) && least_slope(ir, c, l) < 1 - kUnitSlack) return false;
  return true;
}

Exactness classify(const Ir& ir, NodeId id, const Lipschitz& l) {
  double b = l.grad[id].norm;
  if (!(b < INFINITY)) return Exactness::Unbounded;
  if (!unit_bound(b)) return Exactness::Over;
  const Node& n = ir.node(id);
  const std::array<NodeId, 3>* q = ir.exact_point(id);
  bool exact = q && b >= 1 - kUnitSlack && rigid_point(ir, *q, l);
  if (n.op == Op::Min) exact = l.cls[n.a] == Exactness::Exact && l.cls[n.b] == Exactness::Exact;
  if (n.op == Op::Neg) exact = l.cls[n.a] == Exactness::Exact;
  if (n.op == Op::Sub && !ir.varies(n.b)) exact = exact || l.cls[n.a] == Exactness::Exact;
  return exact ? Exactness::Exact : Exactness::Bound;
}

}  // namespace

const char* exactness_name(Exactness e) {
  switch (e) {
    case Exactness::Exact: return "exact";
    case Exactness::Bound: return "bound";
    case Exactness::Over: return "over";
    case Exactness::Unbounded: return "unbounded";
  }
  return "?";
}

Box& Box::with_params(const std::vector<double>& values) {
  params.clear();
  for (double v : values) params.push_back(Interval::point(v));
  return *this;
}

// A square's range (x * x is never negative, which iv::mul cannot see).
static Interval op_range_in(const Node& n, const std::vector<Interval>& r) {
  const OpInfo& info = op_info(n.op);
  const Interval none{0, 0, false};
  if (n.op == Op::Mul && n.a == n.b) {
    Interval a = iv::abs(r[n.a]);
    return op_range(Op::Mul, a, a, none);
  }
  return op_range(n.op, r[n.a], info.arity > 1 ? r[n.b] : none, info.arity > 2 ? r[n.c] : none);
}

Lipschitz lipschitz(const Ir& ir, const Box& box) {
  Lipschitz l;
  l.range.resize(ir.size());
  l.grad.resize(ir.size());
  l.cls.resize(ir.size(), Exactness::Bound);
  for (NodeId id = 0; id < ir.size(); ++id) {
    const Node& n = ir.node(id);
    const OpInfo& info = op_info(n.op);
    if (info.leaf) {
      l.range[id] = leaf_range_in(ir, id, box);
    } else {
      l.range[id] = op_range_in(n, l.range);
    }
    l.grad[id] = node_gradient(ir, id, l);
    l.cls[id] = classify(ir, id, l);
  }
  return l;
}

std::vector<NodeId> over_parts(const Ir& ir, NodeId root, const Lipschitz& over) {
  std::vector<NodeId> out, stack{root};
  std::vector<char> seen(ir.size(), 0);
  while (!stack.empty()) {
    NodeId id = stack.back();
    stack.pop_back();
    if (seen[id] || unit_bound(over.bound(id))) continue;
    seen[id] = 1;
    const Node& n = ir.node(id);
    if (n.op == Op::Min || n.op == Op::Max) {
      stack.push_back(n.b);
      stack.push_back(n.a);
    } else if (n.op == Op::Neg) {
      stack.push_back(n.a);
    } else {
      out.push_back(id);
    }
  }
  return out;
}

namespace {

// The exact signed distance to the box [lo, hi] (iq's box).
NodeId box_distance(Ir& ir, const double lo[3], const double hi[3]) {
  NodeId q[3], outside[3];
  const Op axis[3] = {Op::X, Op::Y, Op::Z};
  for (int i = 0; i < 3; ++i) {
    NodeId centred = ir.make(Op::Sub, ir.input(axis[i]), ir.constant(0.5 * (lo[i] + hi[i])));
    q[i] = ir.make(Op::Sub, ir.make(Op::Abs, centred), ir.constant(0.5 * (hi[i] - lo[i])));
    outside[i] = ir.make(Op::Max, q[i], ir.constant(0));
  }
  NodeId inside = ir.make(Op::Min, ir.make(Op::Max, ir.make(Op::Max, q[0], q[1]), q[2]), ir.constant(0));
  return ir.make(Op::Add, ir.make(Op::Length, outside[0], outside[1], outside[2]), inside);
}

// Inside B1 (q <= 0): part / bound; outside: q + margin. As
// min(max(g, q * big), q + margin + max(-q, 0) * big), which is g wherever
// q < 0 by more than 1/big, q + margin wherever q > margin / big, and in
// between something no larger than either (a float at a box's face).
// 1 / cell_bound of the cell that holds p, as selects on p's coordinates
// (a balanced tree per axis; a coordinate outside the box takes the
// nearest cell).
NodeId cell_inverse(Ir& ir, const BoundedPart& p) {
  const Interval* axes[3] = {&p.box.x, &p.box.y, &p.box.z};
  const Op coords[3] = {Op::X, Op::Y, Op::Z};
  int n = p.grid;
  std::vector<NodeId> below[3];  // below[a][i]: p's coordinate a < the edge after cell i
  for (int a = 0; a < 3; ++a) {
    NodeId c = ir.input(coords[a]);
    double size = (axes[a]->hi - axes[a]->lo) / n;
    for (int i = 0; i + 1 < n; ++i) below[a].push_back(ir.make(Op::Less, c, ir.constant(axes[a]->lo + size * (i + 1))));
  }
  // cells [from, to) along axis a, each a node already
  std::function<NodeId(int, const std::vector<NodeId>&, int, int)> pick = [&](int a, const std::vector<NodeId>& v, int from, int to) {
    if (to - from == 1) return v[static_cast<size_t>(from)];
    int mid = (from + to) / 2;
    return ir.make(Op::Select, below[a][static_cast<size_t>(mid - 1)], pick(a, v, from, mid), pick(a, v, mid, to));
  };
  std::vector<NodeId> plane;
  for (int z = 0; z < n; ++z) {
    std::vector<NodeId> row;
    for (int y = 0; y < n; ++y) {
      std::vector<NodeId> cells;
      for (int x = 0; x < n; ++x) {
        double l = p.cell_bound[static_cast<size_t>(x + n * (y + n * z))];
        cells.push_back(ir.constant(l < INFINITY ? 1 / std::max(1.0, l) : 0));
      }
      row.push_back(pick(0, cells, 0, n));
    }
    plane.push_back(pick(1, row, 0, n));
  }
  return pick(2, plane, 0, n);
}

NodeId guarded(Ir& ir, const BoundedPart& p) {
  constexpr double kBig = 1e30;
  double lo[3] = {p.box.x.lo + p.margin, p.box.y.lo + p.margin, p.box.z.lo + p.margin};
  double hi[3] = {p.box.x.hi - p.margin, p.box.y.hi - p.margin, p.box.z.hi - p.margin};
  NodeId g = ir.make(Op::Mul, p.part, ir.constant(1 / p.bound));
  if (p.grid > 0)
    g = ir.make(Op::Max, g, ir.make(Op::Min, ir.make(Op::Mul, p.part, cell_inverse(ir, p)), ir.constant(p.reach)));
  if (p.core != Ir::kNoNode)
    g = ir.make(Op::Max, g, ir.make(Op::Mul, ir.make(Op::Add, p.core, ir.constant(p.offset)), ir.constant(1 / p.core_bound)));
  if (!(p.box.x.finite() && p.box.y.finite() && p.box.z.finite())) return g;
  NodeId q = box_distance(ir, lo, hi);
  NodeId big = ir.constant(kBig);
  NodeId inner = ir.make(Op::Max, g, ir.make(Op::Mul, q, big));
  NodeId away = ir.make(Op::Mul, ir.make(Op::Max, ir.make(Op::Neg, q), ir.constant(0)), big);
  NodeId outer = ir.make(Op::Add, ir.make(Op::Add, q, ir.constant(p.margin)), away);
  return ir.make(Op::Min, inner, outer);
}

}  // namespace

bool smooth_min_of(const Ir& ir, NodeId n, NodeId& a, NodeId& b, NodeId& correction) {
  return ir.node(n).op == Op::Sub && smooth_blend(ir, n, a, b, &correction);
}

// The terms of a sum (through Add, Sub and Neg), each with its sign.
void sum_terms(const Ir& ir, NodeId n, bool negative, std::vector<std::pair<NodeId, bool>>& out, int depth = 0) {
  const Node& node = ir.node(n);
  if (depth < 32 && (node.op == Op::Add || node.op == Op::Sub)) {
    sum_terms(ir, node.a, negative, out, depth + 1);
    sum_terms(ir, node.b, node.op == Op::Sub ? !negative : negative, out, depth + 1);
  } else if (depth < 32 && node.op == Op::Neg) {
    sum_terms(ir, node.a, !negative, out, depth + 1);
  } else {
    out.push_back({n, negative});
  }
}

// f = core + h (the other terms of a sum) with h >= lo: f <= 0 only where core + lo <= 0, so the
// distance from p to f's surface (where f > 0) is at least the distance to
// {core + lo <= 0}, at least (core(p) + lo) / L(core); inside (f < 0) the
// same sum is negative and no larger in size than f / L(f) would be there
// (core + lo <= f), so the larger of the two bounds is still a bound.
bool shell_of(const Ir& ir, const Lipschitz& over, BoundedPart& part) {
  std::vector<std::pair<NodeId, bool>> terms;
  sum_terms(ir, part.part, false, terms);
  if (terms.size() < 2) return false;
  bool found = false;
  for (size_t i = 0; i < terms.size(); ++i) {
    if (terms[i].second) continue;  // a core added, not subtracted
    double lo = 0;
    for (size_t j = 0; j < terms.size() && std::isfinite(lo); ++j) {
      if (j == i) continue;
      const Interval& r = over.range[terms[j].first];
      lo = r.nan || !r.finite() ? -INFINITY : lo + (terms[j].second ? -r.hi : r.lo);
    }
    double l = std::max(1.0, over.bound(terms[i].first));
    if (!std::isfinite(lo) || !(l < part.bound) || (found && !(l < part.core_bound))) continue;
    part.core = terms[i].first, part.offset = lo, part.core_bound = l;
    found = true;
  }
  return found;
}

NodeId step_field(Ir& ir, NodeId distance, const std::vector<BoundedPart>& parts) {
  if (parts.empty()) return distance;
  // Rebuild the min/max/neg spine above the parts, bottom up (ids are
  // topological), each part replaced by its guarded quotient.
  std::vector<NodeId> now(ir.size(), Ir::kNoNode);
  for (const BoundedPart& p : parts) now[p.part] = guarded(ir, p);
  std::vector<char> spine = ir.reached({distance});
  size_t original = now.size();
  for (NodeId id = 0; id < original; ++id) {
    if (!spine[id] || now[id] != Ir::kNoNode) continue;
    const Node& n = ir.node(id);
    if (n.op != Op::Min && n.op != Op::Max && n.op != Op::Neg) continue;
    NodeId a = now[n.a] != Ir::kNoNode ? now[n.a] : n.a;
    NodeId b = n.op == Op::Neg ? 0 : (now[n.b] != Ir::kNoNode ? now[n.b] : n.b);
    if (a != n.a || (n.op != Op::Neg && b != n.b)) now[id] = ir.make(n.op, a, b);
  }
  return now[distance] != Ir::kNoNode ? now[distance] : distance;
}

std::string dump_lipschitz(const Ir& ir, const Lipschitz& l, const std::vector<std::string>& param_names) {
  std::string text = dump_ir(ir, 0, param_names), out;
  size_t at = 0;
  for (NodeId id = 0; id < ir.size(); ++id) {
    size_t end = text.find('\n', at);
    std::string line = text.substr(at, end - at);
    at = end + 1;
    if (!ir.varies(id)) {
      out += line + "\n";
      continue;
    }
    line.resize(std::max<size_t>(line.size() + 1, 28), ' ');
    out += line + "L <= " + number_text(l.bound(id)) + " " + exactness_name(l.cls[id]) + "\n";
  }
  return out;
}

}  // namespace sdf
