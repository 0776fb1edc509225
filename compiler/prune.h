// Pruning: a tape and a box of the point -> a shorter tape that gives the
// same bits everywhere inside the box.
//
// Takes a Tape (tape.h), a box of x, y, z intervals and the frame's values of
// the tape's uniform registers (params, time, the hoisted values of its frame
// program) and evaluates the tape once over intervals (op_range, ir.h: the
// rules of ops.def widened by a float rounding, so they hold for the float
// interpreter as for the double one). Where a min's operand a cannot be NaN
// and a.hi < b.lo, the min is a everywhere in the box (and symmetrically; max
// likewise): the min goes, its readers read a, and whatever only b read goes
// too. Ties and -0 against +0 stay (the comparison is strict). A select whose
// condition's interval excludes 0 (a NaN condition picks a too) is its a, and
// one whose condition is exactly 0 over the box is its b. The result is a
// valid Tape over the same params, time and frame program (kept shared), its
// registers renumbered and reused, its unused constants dropped; since the
// instructions that remain are the same ops on the same values, it gives the
// same bits as the full tape at every point inside the box, in float and in
// double. As libfive, Fidget and Keeter 2020 ("Massively Parallel Rendering
// of Complex Closed-Form Implicit Surfaces") do; cells.h applies it per cell
// of space.
#pragma once
#include <vector>

#include "interp.h"
#include "interval.h"
#include "lipschitz.h"
#include "tape.h"

namespace sdf {

// The values that fill a tape's uniform registers in one frame, as an
// Evaluator holds them: params by index (missing ones are 0), the time, the
// frame program's results.
struct TapeUniforms {
  std::vector<double> params;
  double time = 0;
  std::vector<double> frame;
};

template <class T>
TapeUniforms uniforms_of(Evaluator<T>& ev) {
  return {.params = ev.params(), .time = ev.time(), .frame = ev.frame_values()};
}

// The box of the point is lipschitz.h's Box; only its x, y and z are read
// (the uniforms' values come from TapeUniforms).

// The interval of each result of `tape` over the box.
std::vector<Interval> tape_ranges(const Tape& tape, const Box& box, const TapeUniforms& u);

// The tape with the min and max branches that cannot win inside `box`, and
// the sides of a select its condition does not pick there, taken out (see
// above). The tape itself, copied, when none can be.
Tape prune_tape(const Tape& tape, const Box& box, const TapeUniforms& u);

// Whether the tape has a min or a max left (something prune_tape could take).
bool has_choices(const Tape& tape);

}  // namespace sdf
