#include "cells.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sdf::render {
namespace {

constexpr uint64_t kOutside = UINT64_MAX;
constexpr double kCells = double(uint64_t{1} << kMaxCellDepth);  // cells along an edge at the deepest level

size_t tape_bytes(const Tape& t) {
  return t.code.size() * sizeof(Instr) + (t.constants.size() + t.params.size() + t.hoisted.size()) * 16 +
         t.results.size() * 4;
}

}  // namespace

struct Cells::Cell {
  std::shared_ptr<const Tape> tape;  // the parent's when pruning took nothing
  double lo[3];  // the cell's corner; its edge is side
  double side;
  int depth;
  bool leaf;
  std::atomic<uint64_t> points{0};  // evaluated with this tape so far
  std::atomic<Cell*> kids[8] = {};
  ~Cell() {
    for (auto& k : kids) delete k.load();
  }
};

Cells::Cells(const Tape& full, const TapeUniforms& u, double half, size_t budget)
    : full_(full), u_(u), budget_(budget) {
  half_ = std::exp2(std::ceil(std::log2(std::max(half, 1.0))));
  root_ = std::make_unique<Cell>();
  Box cube{{-half_, half_, false}, {-half_, half_, false}, {-half_, half_, false}};
  root_->tape = std::make_shared<const Tape>(prune_tape(full, cube, u));
  root_->lo[0] = root_->lo[1] = root_->lo[2] = -half_;
  root_->side = 2 * half_;
  root_->depth = 0;
  root_->leaf = root_->tape->code.size() <= kShortTape || !has_choices(*root_->tape);
  bytes_ = tape_bytes(*root_->tape) + sizeof(Cell);
  cells_ = 1;
}

Cells::~Cells() = default;

// Each coordinate's cell index at the deepest level, interleaved, the
// octant of level 1 in the top three bits.
template <class T>
uint64_t Cells::key_of(T x, T y, T z) const {
  const double p[3] = {double(x), double(y), double(z)};
  uint64_t index[3];
  for (int k = 0; k < 3; ++k) {
    if (!(p[k] >= -half_ && p[k] <= half_)) return kOutside;
    double i = std::floor((p[k] + half_) * (kCells / (2 * half_)));
    index[k] = static_cast<uint64_t>(std::min(i, kCells - 1));
  }
  uint64_t key = 0;
  for (int b = kMaxCellDepth - 1; b >= 0; --b)
    key = (key << 3) | ((index[0] >> b) & 1) | (((index[1] >> b) & 1) << 1) | (((index[2] >> b) & 1) << 2);
  return key;
}

// The child's box is padded by 2^-20 of its edge: a point's index comes from
// a rounded sum, so a point on a face may land in either cell.
Cells::Cell* Cells::child(Cell& parent, int octant) const {
  if (Cell* c = parent.kids[octant].load(std::memory_order_acquire)) return c;
  if (refused_.load()) return nullptr;
  auto c = std::make_unique<Cell>();
  c->side = parent.side / 2, c->depth = parent.depth + 1;
  for (int k = 0; k < 3; ++k) c->lo[k] = parent.lo[k] + ((octant >> k) & 1) * c->side;
  double pad = c->side * 0x1p-20;
  auto span = [&](int k) { return Interval{c->lo[k] - pad, c->lo[k] + c->side + pad, false}; };
  Tape t = prune_tape(*parent.tape, {span(0), span(1), span(2)}, u_);
  bool same = t.code.size() == parent.tape->code.size();
  c->tape = same ? parent.tape : std::make_shared<const Tape>(std::move(t));
  c->leaf = c->depth == kMaxCellDepth || c->tape->code.size() <= kShortTape || !has_choices(*c->tape);
  size_t size = (same ? 0 : tape_bytes(*c->tape)) + sizeof(Cell);
  if (bytes_.load() + size > budget_) {
    refused_ = true;  // full: no further cell is tried
    return nullptr;
  }
  Cell* expected = nullptr;
  if (!parent.kids[octant].compare_exchange_strong(expected, c.get(), std::memory_order_acq_rel)) return expected;
  bytes_ += size;
  cells_ += 1;
  return c.release();
}

// The run of sorted keys from i that share the prefix of a cell at depth d.
static size_t run_end(const uint64_t* keys, size_t i, size_t n, int depth) {
  int shift = 3 * (kMaxCellDepth - depth);
  uint64_t last = (((keys[i] >> shift) + 1) << shift) - 1;
  return static_cast<size_t>(std::upper_bound(keys + i, keys + n, last) - keys);
}

// A cell with no child there yet splits when the points evaluated with it,
// these included, reach kSplitPoints.
Cells::Cell& Cells::find(const uint64_t* keys, size_t i, size_t n, size_t& end) const {
  Cell* c = root_.get();
  end = run_end(keys, i, n, 0);
  for (int d = 1; d <= kMaxCellDepth && !c->leaf; ++d) {
    auto octant = static_cast<int>((keys[i] >> (3 * (kMaxCellDepth - d))) & 7);
    Cell* next = c->kids[octant].load(std::memory_order_acquire);
    if (!next && c->points.load() + (end - i) >= kSplitPoints) next = child(*c, octant);
    if (!next) break;
    c = next;
    end = run_end(keys, i, n, d);
  }
  return *c;
}

void Cells::used(size_t length) const {
  size_t s = shortest_.load();
  while (length < s && !shortest_.compare_exchange_weak(s, length)) {}
  size_t l = longest_.load();
  while (length > l && !longest_.compare_exchange_weak(l, length)) {}
}

// Points sorted by key: each run of points in one cell is one batch.
template <class T>
void Cells::eval(Evaluator<T>& ev, Scratch<T>& s, const T* x, const T* y, const T* z, size_t n, T* out,
                 CellCounts& counts) const {
  s.key.resize(n), s.order.resize(n), s.x.resize(n), s.y.resize(n), s.z.resize(n), s.out.resize(n);
  for (size_t i = 0; i < n; ++i) s.key[i] = key_of(x[i], y[i], z[i]);
  std::iota(s.order.begin(), s.order.end(), 0u);
  std::sort(s.order.begin(), s.order.end(), [&](uint32_t a, uint32_t b) { return s.key[a] < s.key[b]; });
  s.sorted.resize(n);
  for (size_t i = 0; i < n; ++i) {
    s.x[i] = x[s.order[i]], s.y[i] = y[s.order[i]], s.z[i] = z[s.order[i]];
    s.sorted[i] = s.key[s.order[i]];
  }
  for (size_t i = 0, j; i < n; i = j) {
    const Tape* tape = &full_;
    j = n;
    if (s.sorted[i] != kOutside) {
      Cell& c = find(s.sorted.data(), i, n, j);
      c.points += j - i;
      tape = c.tape.get();
    }
    if (tape == &full_) ev.eval(&s.x[i], &s.y[i], &s.z[i], j - i, &s.out[i]);
    else ev.eval_derived(*tape, &s.x[i], &s.y[i], &s.z[i], j - i, &s.out[i]);
    counts.executed += tape->code.size() * (j - i);
    counts.full += full_.code.size() * (j - i);
    if (tape != &full_) used(tape->code.size());
  }
  for (size_t i = 0; i < n; ++i) out[s.order[i]] = s.out[i];
}

template void Cells::eval<float>(Evaluator<float>&, Scratch<float>&, const float*, const float*, const float*, size_t,
                                 float*, CellCounts&) const;
template void Cells::eval<double>(Evaluator<double>&, Scratch<double>&, const double*, const double*, const double*,
                                  size_t, double*, CellCounts&) const;

}  // namespace sdf::render
