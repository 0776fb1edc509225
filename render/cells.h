// Cells: a distance tape and a cube of space -> an octree of cells, each with
// the tape pruned over its box (prune.h), and the evaluation of a batch of
// points with the tape of each point's cell.
//
// Takes the full tape, the frame's uniform values (TapeUniforms) and a cube
// [-half, half]^3 (the CPU renderer passes the render's reach about its
// origin, relative.h render_reach; half is rounded up to a power of two so
// every cell's bounds are exact). A cell's tape is pruned from its parent's,
// so after the first levels every prune runs over a short tape. Cells are
// made lazily, once kSplitPoints points were evaluated in the parent and a
// point falls in them, and are shared by threads
// (a child is published with one compare-and-swap; a thread that loses the
// race drops its copy). A cell is a leaf, and has no children, once its tape
// is at most kShortTape instructions or has no min or max left, or at depth
// kMaxCellDepth. The tapes held are bounded by a budget of bytes (default
// kCellCacheBytes): past it no cell is made, and a point is evaluated with
// its deepest cell already made. Points outside the cube (or not finite) are
// evaluated with the full tape. Since a pruned tape gives the full tape's
// bits inside its box, eval() gives the full tape's bits at every point.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "interp.h"
#include "prune.h"

namespace sdf::render {

// A cell gets children once this many points were evaluated with its tape:
// the interval pass of a prune costs as much as evaluating the parent's
// tape at several hundred points (the batch interpreter runs an instruction
// in a few hundredths of a nanosecond per point), so a cell that few points
// reach is not worth splitting. Chosen by measurement (BENCHMARKS).
inline constexpr uint64_t kSplitPoints = 256;
// At or below this many instructions a cell's tape is not split further.
inline constexpr size_t kShortTape = 96;
// The CPU renderer prunes a distance of at least this many instructions:
// sorting the points into cells costs about what a tape of a few thousand
// instructions costs per point, so a shorter tape is evaluated whole.
inline constexpr size_t kPruneFromTape = 2000;
// The deepest level of the octree (the cube is level 0).
inline constexpr int kMaxCellDepth = 14;
// The bytes of tape the cells may hold, summed over the cells.
inline constexpr size_t kCellCacheBytes = size_t{256} << 20;

// What the cells did, summed over eval() calls.
struct CellCounts {
  uint64_t executed = 0;  // instructions run, times the points they ran on
  uint64_t full = 0;      // what the full tape would have run
};

class Cells {
 public:
  Cells(const Tape& full, const TapeUniforms& u, double half, size_t budget = kCellCacheBytes);
  ~Cells();
  Cells(const Cells&) = delete;
  Cells& operator=(const Cells&) = delete;

  // The distance at n points into out, by ev (made from the full tape and
  // holding the same uniforms); safe to call from several threads, each
  // with its own Evaluator and Scratch.
  template <class T>
  struct Scratch {
    std::vector<uint64_t> key, sorted;
    std::vector<uint32_t> order;
    std::vector<T> x, y, z, out;
  };
  template <class T>
  void eval(Evaluator<T>& ev, Scratch<T>& s, const T* x, const T* y, const T* z, size_t n, T* out,
            CellCounts& counts) const;

  // The cells made, the bytes of their tapes, the shortest and longest tape
  // of a leaf used so far.
  size_t cells() const { return cells_.load(); }
  size_t bytes() const { return bytes_.load(); }
  size_t shortest() const { return shortest_.load(); }
  size_t longest() const { return longest_.load(); }
  size_t full_length() const { return full_.code.size(); }

 private:
  struct Cell;
  // The deepest cell (made now if due) holding the point of sorted key
  // keys[i], and in end the end of the run of keys[i, n) inside it.
  Cell& find(const uint64_t* keys, size_t i, size_t n, size_t& end) const;
  Cell* child(Cell& parent, int octant) const;
  template <class T>
  uint64_t key_of(T x, T y, T z) const;
  void used(size_t length) const;

  const Tape& full_;
  TapeUniforms u_;
  double half_;
  size_t budget_;
  std::unique_ptr<Cell> root_;
  mutable std::atomic<bool> refused_{false};
  mutable std::atomic<size_t> cells_{0}, bytes_{0}, shortest_{SIZE_MAX}, longest_{0};
};

}  // namespace sdf::render
