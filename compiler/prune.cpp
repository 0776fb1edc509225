#include "prune.h"

#include <cfloat>

namespace sdf {
namespace {

// A uniform as either interpreter holds it: the double, the float it rounds
// to, and 0 where the float interpreter's DAZ reads that float as 0.
Interval uniform(double v) {
  if (std::isnan(v)) return Interval::point(v);
  auto f = static_cast<double>(static_cast<float>(v));
  Interval r = iv::hull(Interval::point(v), Interval::point(f));
  if (std::fabs(f) < FLT_MIN) r = iv::hull(r, Interval::point(0));
  return r;
}

// A coordinate of the box, widened to 0 where a float point inside it may be
// a denormal (read as 0).
Interval coordinate(Interval a) {
  if (a.lo > 0 && a.lo < FLT_MIN) a.lo = 0;
  if (a.hi < 0 && a.hi > -FLT_MIN) a.hi = 0;
  return a;
}

// The tape in values: value v < num_regs is the leaf register v's, value
// num_regs + i is instruction i's. After prune's forward pass an instruction
// whose min or max is decided, or a select whose condition is, reads as the
// operand it keeps (alias).
struct Values {
  std::vector<Interval> range;       // of each value
  std::vector<uint32_t> operand[3];  // per instruction, the values it reads
  std::vector<uint32_t> alias;       // per instruction: its own value, or the one it keeps
  std::vector<uint32_t> results;     // the value of each result
};

// Buffers kept per thread between prunes (a cell's prune follows another's):
// fresh vectors of a long tape's size cost more in page faults than the
// interval pass itself.
struct Buffers {
  Values v;
  std::vector<uint32_t> cur, reg, free_regs;
  std::vector<char> live;
  std::vector<size_t> last;
};
thread_local Buffers buffers;

void forward(const Tape& tape, const Box& box, const TapeUniforms& u, Values& v) {
  v.range.assign(tape.num_regs, Interval::point(0));
  v.results.clear();
  auto set = [&](uint32_t reg, Interval r) { v.range[reg] = r; };
  if (tape.reg_x) set(tape.reg_x, coordinate(box.x));
  if (tape.reg_y) set(tape.reg_y, coordinate(box.y));
  if (tape.reg_z) set(tape.reg_z, coordinate(box.z));
  if (tape.reg_t) set(tape.reg_t, uniform(u.time));
  for (auto [reg, value] : tape.constants) set(reg, uniform(value));
  for (auto [reg, index] : tape.params) set(reg, uniform(index < u.params.size() ? u.params[index] : 0.0));
  for (auto [reg, k] : tape.hoisted) set(reg, k < u.frame.size() ? uniform(u.frame[k]) : Interval{-INFINITY, INFINITY, true});
  std::vector<uint32_t>& cur = buffers.cur;
  cur.resize(tape.num_regs);
  for (uint32_t r = 0; r < tape.num_regs; ++r) cur[r] = r;
  for (auto& o : v.operand) o.resize(tape.code.size());
  v.alias.resize(tape.code.size());
  for (size_t i = 0; i < tape.code.size(); ++i) {
    const Instr& in = tape.code[i];
    uint32_t a = cur[in.a], b = cur[in.b], c = cur[in.c];
    v.operand[0][i] = a, v.operand[1][i] = b, v.operand[2][i] = c;
    const Interval &A = v.range[a], &B = v.range[b];
    auto self = static_cast<uint32_t>(v.range.size());
    uint32_t keep = self;
    if (in.op == Op::Min) keep = !A.nan && A.hi < B.lo ? a : !B.nan && B.hi < A.lo ? b : self;
    if (in.op == Op::Max) keep = !A.nan && A.lo > B.hi ? a : !B.nan && B.lo > A.hi ? b : self;
    if (in.op == Op::Select) keep = iv::never_zero(A) ? b : iv::always_zero(A) ? c : self;  // the condition decides
    v.range.push_back(keep == self ? op_range(in.op, A, B, v.range[c]) : v.range[keep]);
    v.alias[i] = keep;
    cur[in.out] = keep;
  }
  for (uint32_t r : tape.results) v.results.push_back(cur[r]);
}

// The values the results need, through the kept operands only.
const std::vector<char>& live_values(const Tape& tape, const Values& v) {
  std::vector<char>& live = buffers.live;
  live.assign(v.range.size(), 0);
  for (uint32_t r : v.results) live[r] = 1;
  for (size_t i = tape.code.size(); i-- > 0;) {
    auto self = static_cast<uint32_t>(tape.num_regs + i);
    if (!live[self] || v.alias[i] != self) continue;
    for (int k = 0; k < op_info(tape.code[i].op).arity; ++k) live[v.operand[k][i]] = 1;
  }
  return live;
}

// The leaves that are live get registers 1.. in the full tape's order of
// kinds; reg[] maps each value to its new register.
void place_leaves(const Tape& tape, const std::vector<char>& live, Tape& out, std::vector<uint32_t>& reg) {
  auto take = [&](uint32_t r) -> uint32_t { return r && live[r] ? (reg[r] = out.num_regs++) : 0; };
  out.reg_x = take(tape.reg_x), out.reg_y = take(tape.reg_y), out.reg_z = take(tape.reg_z);
  out.reg_t = take(tape.reg_t);
  for (auto [r, index] : tape.params)
    if (take(r)) out.params.push_back({reg[r], index});
  for (auto [r, value] : tape.constants)
    if (take(r)) out.constants.push_back({reg[r], value});
  for (auto [r, k] : tape.hoisted)
    if (take(r)) out.hoisted.push_back({reg[r], k});
}

// The kept instructions over new registers: a linear scan in the tape's
// order, a temporary freed at its last read (an instruction may write over
// its own operand, as in tape.h).
void place_code(const Tape& tape, const Values& v, const std::vector<char>& live, Tape& out,
                std::vector<uint32_t>& reg) {
  auto kept = [&](size_t i) { return live[tape.num_regs + i] && v.alias[i] == tape.num_regs + i; };
  std::vector<size_t>& last = buffers.last;
  last.assign(v.range.size(), 0);
  for (size_t i = 0; i < tape.code.size(); ++i)
    if (kept(i))
      for (int k = 0; k < op_info(tape.code[i].op).arity; ++k) last[v.operand[k][i]] = i;
  for (uint32_t r : v.results) last[r] = tape.code.size();
  std::vector<uint32_t>& free_regs = buffers.free_regs;
  free_regs.clear();
  for (size_t i = 0; i < tape.code.size(); ++i) {
    if (!kept(i)) continue;
    const Instr& in = tape.code[i];
    int arity = op_info(in.op).arity;
    uint32_t ops[3] = {0, 0, 0};
    for (int k = 0; k < arity; ++k) {
      uint32_t val = v.operand[k][i];
      ops[k] = reg[val];
      bool dup = false;
      for (int j = 0; j < k; ++j) dup |= v.operand[j][i] == val;
      if (!dup && last[val] == i && val >= tape.num_regs) free_regs.push_back(reg[val]);
    }
    uint32_t r = free_regs.empty() ? out.num_regs++ : free_regs.back();
    if (!free_regs.empty()) free_regs.pop_back();
    reg[tape.num_regs + i] = r;
    out.code.push_back({in.op, r, ops[0], ops[1], ops[2]});
  }
}

}  // namespace

std::vector<Interval> tape_ranges(const Tape& tape, const Box& box, const TapeUniforms& u) {
  Values& v = buffers.v;
  forward(tape, box, u, v);
  std::vector<Interval> out;
  for (uint32_t r : v.results) out.push_back(v.range[r]);
  return out;
}

Tape prune_tape(const Tape& tape, const Box& box, const TapeUniforms& u) {
  Values& v = buffers.v;
  forward(tape, box, u, v);
  bool any = false;
  for (size_t i = 0; i < tape.code.size() && !any; ++i) any = v.alias[i] != tape.num_regs + i;
  if (!any) return tape;
  const std::vector<char>& live = live_values(tape, v);
  Tape out;
  out.frame = tape.frame;
  std::vector<uint32_t>& reg = buffers.reg;
  reg.assign(v.range.size(), 0);
  place_leaves(tape, live, out, reg);
  place_code(tape, v, live, out, reg);
  for (uint32_t r : v.results) out.results.push_back(reg[r]);
  return out;
}

bool has_choices(const Tape& tape) {
  for (const Instr& in : tape.code)
    if (in.op == Op::Min || in.op == Op::Max || in.op == Op::Select) return true;
  return false;
}

}  // namespace sdf
