// `sdfc tradeoff SCENE --sweep` and `--budget MS`: which knob buys the most.
//
// Takes the arguments of `sdfc tradeoff` (tradeoff_cmd.h) with --sweep or
// --budget given. --sweep moves every preset knob (render/knobs.h: `preset`
// in the row) alone, from the default preset and the scene's blocks, to
// each value a preset gives it and to one step beyond them (half the
// smallest value, twice the largest, where that is in the knob's range; aa
// keeps the presets' values, a step beyond would need a reference at 16
// samples a pixel); each such setting is drawn as `sdfc render` draws it,
// after the reference (`--quality reference`, the CPU renderer in double, at
// each aa the settings use). Every draw is timed --runs times, the settings
// taken in turn (interleaved) after one warm-up draw each, so load that
// comes and goes falls on all of them alike. Printed on standard output, one
// Markdown table, one row per knob value, ranked against the default: first
// the values that gain dB at no cost in time (most dB first), then those that
// buy dB (most dB per ms of CPU time first), then those that save time
// (fewest dB lost per ms saved first), then those that change neither, then
// those that lose; a change under 0.05 dB, or in CPU time within the larger
// of the two settings' spread (slowest minus fastest draw), counts as none.
// Each row gives PSNR against the reference at the row's aa
// (render/compare.h), the median CPU time of a draw (the process's, every
// thread: the CPU renderer's workers and llvmpipe's) and the median
// wall-clock time with the fastest and slowest draw, field evaluations per
// pixel (counted on the CPU backend, estimated from the loops on GL, as
// tradeoff does) and the overshoot share.
//
// --budget MS runs the sweep (its table on stderr), then climbs greedily
// from the default: while the setting's time is over the budget, it takes
// the savings in their rank; then it tries each value that buys dB in its
// rank on top of what it holds, measured anew, and keeps it when the result
// is still within the budget and closer to the reference. A setting fits
// when both its median CPU time and its median wall-clock time are at most
// MS. Standard output is then a comment with the chosen setting's figures
// and the `render { ... }` block that gives it, ready to paste into the
// scene in place of its own render block (the block repeats the entries the
// scene's own block sets, at this frame's values). When no setting measured
// fits, an error names the fastest one and its time (exit 1).
//
// Both refuse --knob and -o (usage errors). Progress goes to stderr, one line
// per draw measured.
#pragma once
#include <CLI/CLI.hpp>

#include "tradeoff_cmd.h"

namespace sdf::driver {

// --sweep and --budget on tradeoff's subcommand, into args.
void add_sweep_flags(CLI::App* tradeoff, TradeoffArgs& args);

// Whether args ask for the sweep (--sweep or --budget).
bool sweep_asked(const TradeoffArgs& args);

// The sweep, or the sweep and the budget's pick: the exit status of
// main.cpp's header.
int cmd_tradeoff_sweep(const TradeoffArgs& args);

}  // namespace sdf::driver
