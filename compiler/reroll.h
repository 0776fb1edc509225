// Re-rolling: the loop marks of an IR (Ir::LoopMark) -> the runs of trips that
// are the same code, for the GLSL emitter to write as a `for` loop.
//
// The checker unrolls every loop; a mark records the state at each trip
// boundary (boundary[k] enters trip k). Trip k maps boundary[k] to
// boundary[k + 1]. A run of trips [first, first + trips) rolls when each of
// its trips matches the first one structurally: the same ops in the same
// shape (commutative operands in either order), the state entering the trip
// where the first trip reads its state, and every other operand either a
// constant (which may differ from trip to trip: a per-trip constant, emitted
// as an array indexed by the loop counter) or the very same node as in the
// first trip (a loop invariant, which must not depend on the run's state so
// that it is computed before the loop). A trip's region is the nodes its
// match visits beyond the state and the invariants; the regions of a run
// are disjoint, and no node of a region is read outside its trip except the
// trip's output state, which only the next trip (or, for the last, anything
// after the loop) reads. State columns that never change over the run are
// invariants, not state. A first trip that folded differently (a sum's first
// value, a product's multiplication by 1) does not match the second: the run
// then starts at the second. Where nothing matches, nothing rolls: the
// unrolled code is always correct.
//
// Matching is bounded (kMaxBody nodes a trip), so a pathological mark costs
// little and rolls nothing.
#pragma once
#include <cstddef>
#include <vector>

#include "ir.h"

namespace sdf {

// One trip of a run, written once: the first trip's nodes.
struct RolledLoop {
  size_t mark = 0;    // index in Ir::loop_marks()
  size_t first = 0;   // the first rolled trip
  size_t trips = 0;   // the trips in the loop, at least 2
  std::vector<NodeId> state_in;   // per state column: boundary[first]
  std::vector<NodeId> state_out;  // per state column: boundary[first + trips], the loop's results
  std::vector<NodeId> next;       // per state column: the body's node that is the state after a trip
  std::vector<NodeId> body;       // the first trip's region, in id (topological) order
  // A constant operand that differs between trips: operand `operand` of body
  // node `node`, whose value in trip first + i is values[i].
  struct Constant {
    NodeId node = 0;
    int operand = 0;
    std::vector<double> values;
  };
  std::vector<Constant> constants;
  std::vector<NodeId> region;  // every node of every rolled trip, in id order
  // The last node the loop reads (its state entering, its invariants): the
  // loop is written right after straight-line code reaches it, and every
  // node outside the regions that reads the loop's results comes later.
  NodeId after = 0;
  size_t trip_nodes() const { return body.size(); }
};

// The emitter rolls a run when its unrolled SSA lines (trips x body nodes)
// are at least this many. tests/bench/loop_bench.cpp measures where the line
// lies (BENCHMARKS.md, "Loops in the shader"): on llvmpipe, below about 150
// lines the cold compile is the same either way (so the straight-line code,
// with its constants folded and no loop to run, is kept), from about 300
// lines the rolled shader compiles 1.7x faster and the gap grows with the
// trips (10x at 2,300 lines).
// GlslOptions::roll_min_lines holds it (a test checks they agree).
inline constexpr size_t kRollMinLines = 128;

// The largest region matched for one trip.
inline constexpr size_t kMaxBody = 4096;

// The rolled runs of ir's marks within the code of `live` (live[i]: node i
// is computed per point by the function being emitted; hoisted[i]: node i is
// a uniform), at most one run a mark, in mark order. `roots` are the
// function's results (a region node other than a run's last output must not
// be one). Runs overlap no other run.
std::vector<RolledLoop> match_loops(const Ir& ir, const std::vector<NodeId>& roots, const std::vector<char>& live,
                                    const std::vector<char>& hoisted);

}  // namespace sdf
