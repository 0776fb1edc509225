#include "mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

#include "interp.h"
#include "parallel.h"
#include "tape.h"

namespace sdf {
namespace {

using Vec = std::array<double, 3>;

// ---- sampling: the field max(f, box) at many points, shared by the threads

class Sampler {
 public:
  virtual ~Sampler() = default;
  // out[i] = the meshed field at (x[i], y[i], z[i]).
  virtual void eval(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                    std::vector<double>& out) = 0;
  size_t evaluations = 0;
  size_t nan = 0, inside = 0;  // evaluations where the scene's field was NaN, and negative (before the box)
};

template <class T>
class TypedSampler final : public Sampler {
 public:
  TypedSampler(const Scene& scene, const MeshOptions& o, unsigned threads, const Vec& box_lo, const Vec& box_hi)
      : tape_(make_tape(scene.ir, scene.distance())), bufs_(threads), box_lo_(box_lo), box_hi_(box_hi) {
    for (unsigned i = 0; i < threads; ++i) {
      evs_.push_back(std::make_unique<Evaluator<T>>(tape_));
      evs_.back()->set_time(o.time);
      for (size_t k = 0; k < scene.params.size(); ++k)
        evs_.back()->set_param(k, k < o.params.size() ? o.params[k] : scene.params[k].value);
    }
  }

  void eval(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
            std::vector<double>& out) override {
    size_t n = x.size(), parts = worker_count(n / 4096, static_cast<unsigned>(evs_.size()));
    out.resize(n);
    evaluations += n;
    std::vector<size_t> nans(parts), insides(parts);
    run_parallel(parts, [&](size_t t) {
      size_t a = n * t / parts, b = n * (t + 1) / parts;
      Buffers& u = bufs_[t];  // kept between calls: no fresh pages each slab
      u.x.assign(x.begin() + static_cast<std::ptrdiff_t>(a), x.begin() + static_cast<std::ptrdiff_t>(b));
      u.y.assign(y.begin() + static_cast<std::ptrdiff_t>(a), y.begin() + static_cast<std::ptrdiff_t>(b));
      u.z.assign(z.begin() + static_cast<std::ptrdiff_t>(a), z.begin() + static_cast<std::ptrdiff_t>(b));
      u.d.resize(b - a);
      evs_[t]->eval(u.x.data(), u.y.data(), u.z.data(), b - a, u.d.data());
      for (size_t i = a; i < b; ++i) {
        double f = static_cast<double>(u.d[i - a]);
        nans[t] += std::isnan(f), insides[t] += f < 0;
        out[i] = clip(f, {x[i], y[i], z[i]});
      }
    });
    for (size_t t = 0; t < parts; ++t) nan += nans[t], inside += insides[t];
  }

 private:
  // max(f, distance to the inset box); NaN is outside.
  double clip(double f, const Vec& p) const {
    double out = 0, in = -INFINITY;
    for (int a = 0; a < 3; ++a) {
      double d = std::max(box_lo_[a] - p[a], p[a] - box_hi_[a]);
      in = std::max(in, d);
      out += std::max(d, 0.0) * std::max(d, 0.0);
    }
    double box = out > 0 ? std::sqrt(out) : in;
    return std::isnan(f) ? std::max(box, 1.0) : std::max(f, box);
  }

  struct Buffers {
    std::vector<T> x, y, z, d;
  };
  Tape tape_;
  std::vector<std::unique_ptr<Evaluator<T>>> evs_;
  std::vector<Buffers> bufs_;
  Vec box_lo_, box_hi_;
};

// ---- the cube: corners c = x + 2y + 4z; edge 4a + ub + 2uc along axis a,
// with b = (a + 1) % 3, c = (a + 2) % 3 and ub, uc its corner bits on b, c.

int edge_id(int a, int ub, int uc) { return 4 * a + ub + 2 * uc; }
int edge_corner(int e) {  // the edge's lower corner
  int a = e / 4, b = (a + 1) % 3, c = (a + 2) % 3;
  return ((e & 1) << b) | (((e >> 1) & 1) << c);
}

// The asymptotic decider: on a face whose corners 00 and 11 share a sign
// (and 10, 01 the other), whether 00 and 11 are joined through the face's
// saddle. A function of the four values alone, in the face's own order, so
// both cells that share the face decide alike.
bool diagonal_joined(double v00, double v10, double v01, double v11) {
  double saddle = (v00 * v11 - v10 * v01) / (v00 + v11 - v10 - v01);
  return (saddle < 0) == (v00 < 0);
}

struct UnionFind {
  std::array<int, 12> up;
  UnionFind() {
    for (int i = 0; i < 12; ++i) up[i] = i;
  }
  int find(int i) { return up[i] == i ? i : up[i] = find(up[i]); }
  void join(int i, int j) { up[find(i)] = find(j); }
};

// The patches of a cell: patch[e] for each crossing edge (-1 elsewhere),
// numbered from 0; returns their count. An ambiguous face (a, s) whose bit
// 2a + s is set in flips is paired against the asymptotic decider.
int cell_patches(const std::array<double, 8>& v, std::array<int, 12>& patch, int flips) {
  auto inside = [&](int corner) { return v[corner] < 0; };
  auto crosses = [&](int e) { return inside(edge_corner(e)) != inside(edge_corner(e) | (1 << (e / 4))); };
  UnionFind uf;
  for (int a = 0; a < 3; ++a) {
    int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int s = 0; s < 2; ++s) {
      // The face's corners (u along b, w along c) and edges.
      auto at = [&](int u, int w) { return v[(s << a) | (u << b) | (w << c)]; };
      int eb0 = edge_id(b, 0, s), eb1 = edge_id(b, 1, s);  // along b at w = 0, 1 (b's other axes are c, a)
      int ec0 = edge_id(c, s, 0), ec1 = edge_id(c, s, 1);  // along c at u = 0, 1 (c's other axes are a, b)
      bool x0 = crosses(eb0), x1 = crosses(eb1), y0 = crosses(ec0), y1 = crosses(ec1);
      int n = x0 + x1 + y0 + y1;
      if (n == 2) {
        int pair[2], k = 0;
        for (auto [e, on] : {std::pair{eb0, x0}, {eb1, x1}, {ec0, y0}, {ec1, y1}})
          if (on) pair[k++] = e;
        uf.join(pair[0], pair[1]);
      } else if (n == 4) {
        if (diagonal_joined(at(0, 0), at(1, 0), at(0, 1), at(1, 1)) != (((flips >> (2 * a + s)) & 1) != 0)) {
          uf.join(eb0, ec1);  // around corner 10
          uf.join(eb1, ec0);  // around corner 01
        } else {
          uf.join(eb0, ec0);  // around corner 00
          uf.join(eb1, ec1);  // around corner 11
        }
      }
    }
  }
  std::array<int, 12> id;
  id.fill(-1);
  int count = 0;
  for (int e = 0; e < 12; ++e) {
    patch[e] = -1;
    if (!crosses(e)) continue;
    int r = uf.find(e);
    if (id[r] < 0) id[r] = count++;
    patch[e] = id[r];
  }
  return count;
}

// ---- the QEF: a patch's vertex from its crossings and normals

// Eigen-decomposition of a symmetric 3x3 matrix by Jacobi rotations:
// m = V diag(w) V^T, V's columns the eigenvectors.
void jacobi3(std::array<std::array<double, 3>, 3> m, Vec& w, std::array<std::array<double, 3>, 3>& vecs) {
  vecs = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  for (int sweep = 0; sweep < 12; ++sweep) {
    double off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (std::fabs(m[p][q]) < 1e-300) continue;
        double theta = (m[q][q] - m[p][p]) / (2 * m[p][q]);
        double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // m = J^T m J
          double mkp = m[k][p], mkq = m[k][q];
          m[k][p] = c * mkp - s * mkq;
          m[k][q] = s * mkp + c * mkq;
        }
        for (int k = 0; k < 3; ++k) {
          double mpk = m[p][k], mqk = m[q][k];
          m[p][k] = c * mpk - s * mqk;
          m[q][k] = s * mpk + c * mqk;
        }
        for (int k = 0; k < 3; ++k) {
          double vkp = vecs[k][p], vkq = vecs[k][q];
          vecs[k][p] = c * vkp - s * vkq;
          vecs[k][q] = s * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < 3; ++i) w[i] = m[i][i];
}

struct Crossing {
  Vec p{}, n{};  // the point and the unit normal (zero where the gradient was not finite)
};

// The minimiser of sum (n_i . (x - p_i))^2 about the mass point, small
// eigenvalues truncated; clamped into [lo, hi].
Vec qef_vertex(const std::vector<const Crossing*>& xs, const Vec& lo, const Vec& hi) {
  Vec mass{};
  for (const Crossing* x : xs)
    for (int a = 0; a < 3; ++a) mass[a] += x->p[a] / static_cast<double>(xs.size());
  std::array<std::array<double, 3>, 3> ata{};
  Vec atb{};
  for (const Crossing* x : xs) {
    double d = 0;
    for (int a = 0; a < 3; ++a) d += x->n[a] * (x->p[a] - mass[a]);
    for (int r = 0; r < 3; ++r) {
      atb[r] += x->n[r] * d;
      for (int c = 0; c < 3; ++c) ata[r][c] += x->n[r] * x->n[c];
    }
  }
  Vec w;
  std::array<std::array<double, 3>, 3> v;
  jacobi3(ata, w, v);
  double top = std::max({std::fabs(w[0]), std::fabs(w[1]), std::fabs(w[2])});
  Vec out = mass;
  for (int k = 0; k < 3; ++k) {
    if (top <= 0 || std::fabs(w[k]) < kQefTruncation * top) continue;
    double proj = v[0][k] * atb[0] + v[1][k] * atb[1] + v[2][k] * atb[2];
    for (int a = 0; a < 3; ++a) out[a] += v[a][k] * proj / w[k];
  }
  for (int a = 0; a < 3; ++a) out[a] = std::clamp(out[a], lo[a], hi[a]);
  return out;
}

// ---- the mesher: slabs of cell layers, bottom to top

// The cells of one layer that have crossings: for each, the vertex of the
// patch each crossing edge belongs to.
struct CellLayer {
  std::vector<int32_t> slot;  // per cell (i + nx * j); -1: no crossing
  std::vector<std::array<uint32_t, 12>> verts;
  std::vector<std::array<float, 3>> points;  // the layer's vertices until numbered in the mesh
};

struct EdgeCrossing {
  int i, j, kk, axis;  // the edge's lower corner in the slab, its axis
  Crossing x;
};

double cross_norm(const Vec& a, const Vec& b, const Vec& c) {
  Vec u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  Vec w{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
}

// 1 for an equilateral triangle, 0 for a degenerate one.
double quality(const Vec& a, const Vec& b, const Vec& c) {
  auto d2 = [](const Vec& p, const Vec& q) {
    return (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
  };
  double s = d2(a, b) + d2(b, c) + d2(c, a);
  return s > 0 ? 2 * std::sqrt(3.0) * cross_norm(a, b, c) / s : 0;
}

class Mesher {
 public:
  Mesher(Sampler& sampler, const MeshOptions& o, unsigned threads, const std::array<int, 3>& n, const Vec& origin,
         MeshResult& out)
      : sampler_(sampler), o_(o), threads_(threads), n_(n), origin_(origin), out_(out) {}

  bool run() {
    size_t layer = static_cast<size_t>(n_[0] + 1) * static_cast<size_t>(n_[1] + 1);
    int slab = static_cast<int>(std::clamp<size_t>(o_.slab_points / layer, 1, static_cast<size_t>(n_[2])));
    for (int k0 = 0; k0 < n_[2]; k0 += slab) {
      int k1 = std::min(n_[2], k0 + slab);
      sample(k0, k1);
      find_crossings(k1 - k0);
      decide_flips(k1 - k0);
      make_cells(k1 - k0);
      if (!make_quads(k1 - k0)) return false;
      prev_ = std::move(cells_.back());
      if (o_.progress) o_.progress(static_cast<double>(k1) / n_[2]);
    }
    return true;
  }

 private:
  size_t cx() const { return static_cast<size_t>(n_[0] + 1); }
  size_t cy() const { return static_cast<size_t>(n_[1] + 1); }
  size_t corner(int i, int j, int kk) const {
    return static_cast<size_t>(i) + cx() * (static_cast<size_t>(j) + cy() * static_cast<size_t>(kk));
  }
  Vec point(int i, int j, int k) const {
    return {origin_[0] + i * o_.cell, origin_[1] + j * o_.cell, origin_[2] + k * o_.cell};
  }

  // The value at corner (i, j, k), k global, of the layers held.
  double val(int i, int j, int k) const {
    return vals_[static_cast<size_t>(i) + cx() * (static_cast<size_t>(j) + cy() * static_cast<size_t>(k - kb_))];
  }

  // The corner values of layers k0 - 1 .. k1 + 1 (within the grid) into
  // vals_: the slab's cells and the layer of cells above, whose patches
  // decide the faces they share with the slab (decide_flips). Layers the
  // slab below held are carried over.
  void sample(int k0, int k1) {
    size_t layer = cx() * cy();
    int kb = std::max(0, k0 - 1), ke = std::min(n_[2], k1 + 1);
    std::vector<double>& held = spare_;
    held.resize(layer * static_cast<size_t>(ke - kb + 1));
    std::vector<double>&x = px_, &y = py_, &z = pz_, &v = pf_;
    x.clear(), y.clear(), z.clear();
    std::vector<int> fresh;
    for (int k = kb; k <= ke; ++k) {
      if (!vals_.empty() && k >= kb_ && k <= ke_) {
        auto from = vals_.begin() + static_cast<std::ptrdiff_t>(layer * static_cast<size_t>(k - kb_));
        std::copy(from, from + static_cast<std::ptrdiff_t>(layer), held.begin() + static_cast<std::ptrdiff_t>(layer * static_cast<size_t>(k - kb)));
        continue;
      }
      fresh.push_back(k);
      for (int j = 0; j <= n_[1]; ++j)
        for (int i = 0; i <= n_[0]; ++i) {
          Vec p = point(i, j, k);
          x.push_back(p[0]), y.push_back(p[1]), z.push_back(p[2]);
        }
    }
    sampler_.eval(x, y, z, v);
    for (size_t f = 0; f < fresh.size(); ++f)
      std::copy(v.begin() + static_cast<std::ptrdiff_t>(layer * f), v.begin() + static_cast<std::ptrdiff_t>(layer * (f + 1)),
                held.begin() + static_cast<std::ptrdiff_t>(layer * static_cast<size_t>(fresh[f] - kb)));
    std::swap(vals_, spare_);
    kb_ = kb, ke_ = ke, k0_ = k0;
  }

  // Every edge of the slab where the sign changes: its crossing, refined,
  // and the normal there.
  void find_crossings(int layers) {
    xs_.clear();
    slot_.assign(3 * cx() * cy() * static_cast<size_t>(layers + 1), -1);
    for (int kk = 0; kk <= layers; ++kk)
      for (int j = 0; j <= n_[1]; ++j)
        for (int i = 0; i <= n_[0]; ++i) {
          std::array<int, 3> lim = {n_[0], n_[1], layers}, at = {i, j, kk};
          for (int a = 0; a < 3; ++a) {
            if (at[a] >= lim[a]) continue;
            std::array<int, 3> up = at;
            ++up[a];
            double va = val(i, j, k0_ + kk), vb = val(up[0], up[1], k0_ + up[2]);
            if ((va < 0) == (vb < 0)) continue;
            slot_[3 * corner(i, j, kk) + static_cast<size_t>(a)] = static_cast<int32_t>(xs_.size());
            xs_.push_back({.i = i, .j = j, .kk = kk, .axis = a, .x = {}});
          }
        }
    refine();
    normals();
  }

  Vec edge_point(const EdgeCrossing& e, double t) const {
    Vec p = point(e.i, e.j, k0_ + e.kk);
    p[static_cast<size_t>(e.axis)] += t * o_.cell;
    return p;
  }

  void refine() {
    size_t n = xs_.size();
    std::vector<double> tl(n, 0), th(n, 1), fl(n), fh(n);
    std::vector<double>&x = px_, &y = py_, &z = pz_, &f = pf_;
    x.resize(n), y.resize(n), z.resize(n);
    auto interp = [&](size_t i) {
      double t = tl[i] + (th[i] - tl[i]) * fl[i] / (fl[i] - fh[i]);
      return std::isfinite(t) ? std::clamp(t, tl[i], th[i]) : (tl[i] + th[i]) / 2;
    };
    for (size_t i = 0; i < n; ++i) {
      const EdgeCrossing& e = xs_[i];
      fl[i] = val(e.i, e.j, k0_ + e.kk);
      fh[i] = val(e.i + (e.axis == 0), e.j + (e.axis == 1), k0_ + e.kk + (e.axis == 2));
    }
    for (int step = 0; step < kRefineSteps; ++step) {
      for (size_t i = 0; i < n; ++i) {
        Vec p = edge_point(xs_[i], interp(i));
        x[i] = p[0], y[i] = p[1], z[i] = p[2];
      }
      sampler_.eval(x, y, z, f);
      for (size_t i = 0; i < n; ++i) {
        double t = interp(i);
        if ((f[i] < 0) == (fl[i] < 0)) tl[i] = t, fl[i] = f[i];
        else th[i] = t, fh[i] = f[i];
      }
    }
    for (size_t i = 0; i < n; ++i) xs_[i].x.p = edge_point(xs_[i], interp(i));
  }

  // Central differences at each crossing: six taps.
  void normals() {
    size_t n = xs_.size();
    double h = kNormalStep * o_.cell;
    std::vector<double>&x = px_, &y = py_, &z = pz_, &f = pf_;
    x.resize(6 * n), y.resize(6 * n), z.resize(6 * n);
    for (size_t i = 0; i < n; ++i)
      for (int t = 0; t < 6; ++t) {
        Vec p = xs_[i].x.p;
        p[static_cast<size_t>(t / 2)] += t % 2 ? h : -h;
        x[6 * i + static_cast<size_t>(t)] = p[0], y[6 * i + static_cast<size_t>(t)] = p[1], z[6 * i + static_cast<size_t>(t)] = p[2];
      }
    sampler_.eval(x, y, z, f);
    for (size_t i = 0; i < n; ++i) {
      Vec g;
      double len = 0;
      for (int a = 0; a < 3; ++a) {
        g[static_cast<size_t>(a)] = f[6 * i + 2 * static_cast<size_t>(a) + 1] - f[6 * i + 2 * static_cast<size_t>(a)];
        len += g[static_cast<size_t>(a)] * g[static_cast<size_t>(a)];
      }
      len = std::sqrt(len);
      for (int a = 0; a < 3; ++a) xs_[i].x.n[static_cast<size_t>(a)] = len > 0 && std::isfinite(len) ? g[static_cast<size_t>(a)] / len : 0;
    }
  }

  // Each cell of the slab with crossings: its patches and their vertices.
  // The layers in parallel (threads_ at a time), each numbering its
  // vertices from 0; then numbered on in layer order, so the mesh is the
  // same whatever the thread count.
  void make_cells(int layers) {
    cells_.assign(static_cast<size_t>(layers), {});
    size_t per = static_cast<size_t>(n_[0]) * static_cast<size_t>(n_[1]);
    size_t parts = worker_count(static_cast<size_t>(layers), threads_);
    run_parallel(parts, [&](size_t t) {
      for (size_t kk = t; kk < static_cast<size_t>(layers); kk += parts) {
        CellLayer& L = cells_[kk];
        L.slot.assign(per, -1);
        for (int j = 0; j < n_[1]; ++j)
          for (int i = 0; i < n_[0]; ++i) make_cell(L, i, j, static_cast<int>(kk));
      }
    });
    for (CellLayer& L : cells_) {
      uint32_t base = static_cast<uint32_t>(out_.mesh.vertices.size());
      out_.mesh.vertices.insert(out_.mesh.vertices.end(), L.points.begin(), L.points.end());
      for (auto& verts : L.verts)
        for (uint32_t& v : verts) v = v == ~0u ? v : v + base;
      L.points = {};
    }
  }

  std::array<double, 8> cell_values(int i, int j, int k) const {
    std::array<double, 8> v;
    for (int c = 0; c < 8; ++c) v[static_cast<size_t>(c)] = val(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
    return v;
  }

  // Whether face (a, s) of the cell with these corner values has four
  // crossings.
  static bool ambiguous(const std::array<double, 8>& v, int a, int s) {
    int b = (a + 1) % 3, c = (a + 2) % 3;
    auto inside = [&](int u, int w) { return v[static_cast<size_t>((s << a) | (u << b) | (w << c))] < 0; };
    return inside(0, 0) == inside(1, 1) && inside(1, 0) == inside(0, 1) && inside(0, 0) != inside(1, 0);
  }

  // The flips of cell (i, j, k) (bit 2a + s: face (a, s) paired against the
  // decider); layers k0_ .. k0_ + layers, the top one only within the grid.
  int& mask(int i, int j, int k) {
    return masks_[static_cast<size_t>(i) + static_cast<size_t>(n_[0]) * (static_cast<size_t>(j) + static_cast<size_t>(n_[1]) * static_cast<size_t>(k - k0_))];
  }

  // Whether one patch of cell (i, j, k) holds both pairs of its face (a, s),
  // with the cell's flips as they stand.
  bool joins_both(int i, int j, int k, int a, int s) {
    std::array<int, 12> patch;
    cell_patches(cell_values(i, j, k), patch, mask(i, j, k));
    int b = (a + 1) % 3;
    return patch[static_cast<size_t>(edge_id(b, 0, s))] == patch[static_cast<size_t>(edge_id(b, 1, s))];
  }

  // The face flips of the slab's cells. A face is flipped where one patch
  // holds both of its pairs in the cell on each side: dual contouring would
  // join those two vertices by an edge of four triangles. The pairs of a
  // face are oriented alike around the patch's cycle, so pairing them the
  // other way always cuts that cycle in two on both sides: flips only split
  // patches, never join them. Repeated until no face needs one, which ends
  // (at most four patches a cell); a face decided here stays right when the
  // slab above splits its cells further, and the faces shared with the
  // layer below were decided by the slab below. The masks of the layer above
  // the slab (its bottom faces' flips) carry over to the next slab.
  void decide_flips(int layers) {
    size_t per = static_cast<size_t>(n_[0]) * static_cast<size_t>(n_[1]);
    int top = std::min(layers, n_[2] - k0_ - 1);  // the highest layer held, relative
    std::vector<int> carried = std::move(next_masks_);
    masks_.assign(per * static_cast<size_t>(top + 1), 0);
    if (!carried.empty()) std::copy(carried.begin(), carried.end(), masks_.begin());
    struct Face {
      int i, j, k, a;  // the face (a, 1) of cell (i, j, k), shared with the next cell along a
    };
    std::vector<Face> faces;
    for (int kk = 0; kk <= top; ++kk)
      for (int j = 0; j < n_[1]; ++j)
        for (int i = 0; i < n_[0]; ++i) {
          std::array<double, 8> v = cell_values(i, j, k0_ + kk);
          std::array<int, 3> at = {i, j, kk}, lim = {n_[0], n_[1], top + 1};
          for (int a = 0; a < 3; ++a)
            if (at[static_cast<size_t>(a)] + 1 < lim[static_cast<size_t>(a)] && (a < 2 ? kk < layers : true) && ambiguous(v, a, 1))
              faces.push_back({i, j, k0_ + kk, a});
        }
    for (bool changed = true; changed;) {
      changed = false;
      for (const Face& f : faces) {
        std::array<int, 3> n = {f.i, f.j, f.k};
        ++n[static_cast<size_t>(f.a)];
        if (!joins_both(f.i, f.j, f.k, f.a, 1) || !joins_both(n[0], n[1], n[2], f.a, 0)) continue;
        mask(f.i, f.j, f.k) ^= 1 << (2 * f.a + 1);
        mask(n[0], n[1], n[2]) ^= 1 << (2 * f.a);
        changed = true;
      }
    }
    if (top == layers)
      next_masks_.assign(masks_.begin() + static_cast<std::ptrdiff_t>(per * static_cast<size_t>(layers)), masks_.end());
  }

  void make_cell(CellLayer& L, int i, int j, int kk) {
    std::array<double, 8> v = cell_values(i, j, k0_ + kk);
    int neg = 0;
    for (double x : v) neg += x < 0;
    if (neg == 0 || neg == 8) return;
    std::array<int, 12> patch;
    int count = cell_patches(v, patch, mask(i, j, k0_ + kk));
    Vec lo = point(i, j, k0_ + kk), hi = point(i + 1, j + 1, k0_ + kk + 1);
    for (int a = 0; a < 3; ++a) lo[static_cast<size_t>(a)] += kCellInset * o_.cell, hi[static_cast<size_t>(a)] -= kCellInset * o_.cell;
    std::array<uint32_t, 12> verts;
    verts.fill(~0u);
    for (int p = 0; p < count; ++p) {
      std::vector<const Crossing*> xs;
      for (int e = 0; e < 12; ++e) {
        if (patch[static_cast<size_t>(e)] != p) continue;
        int c = edge_corner(e);
        int32_t s = slot_[3 * corner(i + (c & 1), j + ((c >> 1) & 1), kk + (c >> 2)) + static_cast<size_t>(e / 4)];
        xs.push_back(&xs_[static_cast<size_t>(s)].x);
      }
      Vec q = qef_vertex(xs, lo, hi);
      uint32_t id = static_cast<uint32_t>(L.points.size());
      L.points.push_back({static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2])});
      for (int e = 0; e < 12; ++e)
        if (patch[static_cast<size_t>(e)] == p) verts[static_cast<size_t>(e)] = id;
    }
    L.slot[static_cast<size_t>(i) + static_cast<size_t>(n_[0]) * static_cast<size_t>(j)] = static_cast<int32_t>(L.verts.size());
    L.verts.push_back(verts);
  }

  // The vertex of the patch of cell (i, j, kk) (kk = -1: the layer below the
  // slab) that holds local edge e.
  uint32_t vertex(int i, int j, int kk, int e) const {
    const CellLayer& L = kk < 0 ? prev_ : cells_[static_cast<size_t>(kk)];
    int32_t s = L.slot[static_cast<size_t>(i) + static_cast<size_t>(n_[0]) * static_cast<size_t>(j)];
    return L.verts[static_cast<size_t>(s)][static_cast<size_t>(e)];
  }

  // A quad around each crossing edge whose four cells are in this slab or
  // the layer below (x and y edges of the top corner layer wait for the
  // next slab).
  bool make_quads(int layers) {
    for (const EdgeCrossing& x : xs_) {
      if (x.axis < 2 && x.kk == layers) continue;
      int a = x.axis, b = (a + 1) % 3, c = (a + 2) % 3;
      std::array<uint32_t, 4> q;
      constexpr int kRing[4][2] = {{-1, -1}, {0, -1}, {0, 0}, {-1, 0}};  // counter-clockwise seen from +a
      for (int r = 0; r < 4; ++r) {
        std::array<int, 3> at = {x.i, x.j, x.kk};
        at[static_cast<size_t>(b)] += kRing[r][0];
        at[static_cast<size_t>(c)] += kRing[r][1];
        q[static_cast<size_t>(r)] = vertex(at[0], at[1], at[2], edge_id(a, -kRing[r][0], -kRing[r][1]));
      }
      if (!(val(x.i, x.j, k0_ + x.kk) < 0)) std::swap(q[1], q[3]);  // inside above: the normal points to -a
      if (!add_quad(q)) return false;
    }
    return true;
  }

  Vec vec(uint32_t v) const {
    const auto& p = out_.mesh.vertices[v];
    return {p[0], p[1], p[2]};
  }

  bool add_quad(const std::array<uint32_t, 4>& q) {
    auto& tris = out_.mesh.triangles;
    if (tris.size() + 2 > o_.max_triangles) {
      out_.error = "the mesh would have more than " + std::to_string(o_.max_triangles) +
                   " triangles: lower the resolution (or raise the cell size) or mesh a smaller box";
      return false;
    }
    Vec p0 = vec(q[0]), p1 = vec(q[1]), p2 = vec(q[2]), p3 = vec(q[3]);
    double split02 = std::min(quality(p0, p1, p2), quality(p0, p2, p3));
    double split13 = std::min(quality(p0, p1, p3), quality(p1, p2, p3));
    if (split02 >= split13) {
      tris.push_back({q[0], q[1], q[2]});
      tris.push_back({q[0], q[2], q[3]});
    } else {
      tris.push_back({q[0], q[1], q[3]});
      tris.push_back({q[1], q[2], q[3]});
    }
    return true;
  }

  Sampler& sampler_;
  const MeshOptions& o_;
  unsigned threads_;
  std::array<int, 3> n_;
  Vec origin_;
  MeshResult& out_;
  int k0_ = 0, kb_ = 0, ke_ = -1;  // the slab's first cell layer; the corner layers held
  std::vector<double> vals_;  // corner layers kb_..ke_
  std::vector<int> masks_, next_masks_;  // face flips of the slab's cells (and the layer above); the layer above's, carried
  std::vector<double> spare_, px_, py_, pz_, pf_;  // buffers kept between slabs
  std::vector<int32_t> slot_;  // per slab corner and axis: the index in xs_, -1 for no crossing
  std::vector<EdgeCrossing> xs_;
  std::vector<CellLayer> cells_;
  CellLayer prev_;
};

// Why a mesh made without error is no mesh: empty (what the field did at the
// grid's corners, all of them sampled when no edge crossed), or with a vertex
// that is not finite; empty when it is a mesh.
std::string why_unusable(const MeshResult& r, const Sampler& s, double cell) {
  char grid[96];
  std::snprintf(grid, sizeof grid, "%dx%dx%d grid of cells of %.6g", r.cells[0], r.cells[1], r.cells[2], cell);
  std::string corners = std::to_string(s.evaluations) + " corners of the " + grid;
  if (r.mesh.triangles.empty() && s.nan == s.evaluations)
    return "no surface to mesh: the field is NaN at every one of the " + corners;
  if (r.mesh.triangles.empty() && s.inside == 0)
    return "no surface to mesh: the field is not negative at any of the " + corners +
           (s.nan ? " (NaN at " + std::to_string(s.nan) + ")" : std::string()) +
           ": nothing inside lies in the box, or it is thinner than a cell (a finer grid would find it)";
  if (r.mesh.triangles.empty())
    return "no surface to mesh: the field is negative only at corners on the faces of the " + std::string(grid) +
           ", which the box's cap keeps outside: the grid is too coarse for the shape (a finer grid would mesh it)";
  for (const auto& v : r.mesh.vertices)
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
      return "a vertex of the mesh is not finite (the box's coordinates do not fit a float)";
  return {};
}

}  // namespace

std::array<int, 3> mesh_cells(const std::array<double, 3>& lo, const std::array<double, 3>& hi, double cell) {
  std::array<int, 3> n{};
  for (size_t a = 0; a < 3; ++a) {
    double c = std::ceil((hi[a] - lo[a]) / cell - 1e-9);
    n[a] = !(c <= kMaxGridCellsPerAxis) ? kMaxGridCellsPerAxis + 1 : std::max(1, static_cast<int>(c));
  }
  return n;
}

MeshResult mesh_scene(const Scene& scene, const MeshOptions& o) {
  MeshResult r;
  r.cells = mesh_cells(o.lo, o.hi, o.cell);
  for (size_t a = 0; a < 3; ++a)
    if (r.cells[a] > kMaxGridCellsPerAxis) {
      r.error = "the grid would have more than " + std::to_string(kMaxGridCellsPerAxis) + " cells along an axis";
      return r;
    }
  Vec box_lo, box_hi;
  for (size_t a = 0; a < 3; ++a) {
    double centre = (o.lo[a] + o.hi[a]) / 2, half = r.cells[a] * o.cell / 2;
    r.origin[a] = centre - half;
    box_lo[a] = r.origin[a] + o.cell / 2;
    box_hi[a] = centre + half - o.cell / 2;
  }
  // A slab's layers and points are shared by the workers: at most a worker a layer.
  auto threads = static_cast<unsigned>(worker_count(static_cast<size_t>(r.cells[2]) + 1, o.threads));
  std::unique_ptr<Sampler> sampler;
  if (o.use_double) sampler = std::make_unique<TypedSampler<double>>(scene, o, threads, box_lo, box_hi);
  else sampler = std::make_unique<TypedSampler<float>>(scene, o, threads, box_lo, box_hi);
  Mesher m(*sampler, o, threads, r.cells, r.origin, r);
  if (!m.run()) r.mesh = {};
  r.evaluations = sampler->evaluations;
  if (r.error.empty()) r.error = why_unusable(r, *sampler, o.cell);
  if (!r.error.empty()) r.mesh = {};
  return r;
}

namespace {

// Each directed edge once, and its reverse once: boundary and overused
// edges; returns the undirected edge count.
size_t count_edges(const Mesh& mesh, MeshCheck& c) {
  std::vector<uint64_t> edges;
  for (const auto& t : mesh.triangles)
    for (size_t k = 0; k < 3; ++k) edges.push_back(uint64_t{t[k]} << 32 | t[(k + 1) % 3]);
  std::sort(edges.begin(), edges.end());
  size_t undirected = 0;
  for (size_t i = 0; i < edges.size(); ++i) {
    uint64_t e = edges[i], rev = (e << 32) | (e >> 32);
    if (i + 1 < edges.size() && edges[i + 1] == e) ++c.overused_edges;
    if (!std::binary_search(edges.begin(), edges.end(), rev)) ++c.boundary_edges, ++undirected;
    else if ((e >> 32) < (e & 0xffffffffu)) ++undirected;
  }
  return undirected;
}

// Around each vertex its wedges (from -> to, one per triangle corner) must
// form one cycle: fan_vertices counts those that do not; returns the used
// vertex count.
size_t count_fans(const Mesh& mesh, MeshCheck& c) {
  std::vector<std::array<uint32_t, 3>> wedges;  // (vertex, from, to)
  for (const auto& t : mesh.triangles)
    for (size_t k = 0; k < 3; ++k) wedges.push_back({t[k], t[(k + 1) % 3], t[(k + 2) % 3]});
  std::sort(wedges.begin(), wedges.end());
  size_t used = 0;
  for (size_t i = 0; i < wedges.size();) {
    size_t j = i;
    while (j < wedges.size() && wedges[j][0] == wedges[i][0]) ++j;
    ++used;
    auto first = wedges.begin() + static_cast<std::ptrdiff_t>(i), last = wedges.begin() + static_cast<std::ptrdiff_t>(j);
    size_t seen = 1;
    uint32_t start = wedges[i][1], at = wedges[i][2];
    while (at != start && seen <= j - i) {
      auto it = std::lower_bound(first, last, std::array<uint32_t, 3>{wedges[i][0], at, 0});
      if (it == last || (*it)[1] != at) break;
      at = (*it)[2];
      ++seen;
    }
    if (seen != j - i) ++c.fan_vertices;
    i = j;
  }
  return used;
}

}  // namespace

MeshCheck check_mesh(const Mesh& mesh) {
  MeshCheck c;
  size_t edges = count_edges(mesh, c), used = count_fans(mesh, c);
  c.unused_vertices = mesh.vertices.size() - used;
  c.euler = static_cast<long long>(used) - static_cast<long long>(edges) + static_cast<long long>(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    auto v = [&](size_t k) {
      const auto& p = mesh.vertices[t[k]];
      return Vec{p[0], p[1], p[2]};
    };
    Vec a = v(0), b = v(1), d = v(2);
    double area = cross_norm(a, b, d) / 2;
    c.area += area;
    c.degenerate += area == 0;
    c.volume += (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) + a[2] * (b[0] * d[1] - b[1] * d[0])) / 6;
  }
  return c;
}

}  // namespace sdf
