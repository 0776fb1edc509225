// Tape: IR -> a flat list of register instructions for the interpreter.
//
// Takes a compacted IR and one or more results (the nodes of a scene's roots);
// gives the instructions that reach them in topological order
// over a small register file. Registers 0..(leaves) hold the inputs, params and
// constants, filled once per evaluation; temporaries are reused after their
// last use (an instruction may write over one of its own operands, since the
// interpreter works element by element). Register 0 is a dummy operand for
// unused slots.
//
// The hoisted nodes (hoist.h) are inputs too: the tape's frame program, a
// tape of its own over those nodes, computes them in double once per frame
// (at the frame's time and params), and their values fill their registers
// like a param's. The per-point code never computes them nor what only they
// read.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ir.h"

namespace sdf {

struct Instr {
  Op op;
  uint32_t out, a, b, c;
};

struct Tape {
  std::vector<Instr> code;
  uint32_t num_regs = 1;
  uint32_t reg_x = 0, reg_y = 0, reg_z = 0, reg_t = 0;  // 0 when the scene does not read it
  std::vector<std::pair<uint32_t, double>> constants;   // register, value
  std::vector<std::pair<uint32_t, uint32_t>> params;    // register, param index
  std::vector<uint32_t> results;  // the register of each result, in the order asked
  // register, index of its value among frame->results
  std::vector<std::pair<uint32_t, uint32_t>> hoisted;
  // The hoisted nodes' program, run in double with no point; null when none.
  // It has no frame of its own.
  std::shared_ptr<const Tape> frame;
};

Tape make_tape(const Ir& ir, const std::vector<NodeId>& results);
inline Tape make_tape(const Ir& ir, NodeId result) { return make_tape(ir, std::vector<NodeId>{result}); }

// One instruction per line: "r5 = mul r3 r4"; leaves first as "r1 = x". A
// frame program comes first, its registers spelled "f1", and each hoisted
// register reads "r4 = frame f2".
std::string dump_tape(const Tape& tape, const std::vector<std::string>& param_names);

}  // namespace sdf
