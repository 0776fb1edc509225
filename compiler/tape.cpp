#include "tape.h"

#include <charconv>

namespace sdf {

Tape make_tape(const Ir& ir, NodeId root) {
  Tape tape;
  const auto& nodes = ir.nodes();
  std::vector<uint32_t> reg(nodes.size(), 0);
  std::vector<size_t> last_use(nodes.size(), 0);
  for (size_t i = 0; i < nodes.size(); ++i) {
    int arity = op_info(nodes[i].op).arity;
    const NodeId ops[3] = {nodes[i].a, nodes[i].b, nodes[i].c};
    for (int k = 0; k < arity; ++k) last_use[ops[k]] = i;
  }
  last_use[root] = nodes.size();  // the result lives to the end

  // Leaves get fixed registers, filled once per evaluation.
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    if (!op_info(n.op).leaf) continue;
    uint32_t r = tape.num_regs++;
    reg[i] = r;
    switch (n.op) {
      case Op::X: tape.reg_x = r; break;
      case Op::Y: tape.reg_y = r; break;
      case Op::Z: tape.reg_z = r; break;
      case Op::Time: tape.reg_t = r; break;
      case Op::Param: tape.params.push_back({r, static_cast<uint32_t>(n.value)}); break;
      default: tape.constants.push_back({r, n.value}); break;
    }
  }
  // Temporaries: linear scan in topological order.
  std::vector<uint32_t> free_regs;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    const OpInfo& info = op_info(n.op);
    if (info.leaf) continue;
    const NodeId ops[3] = {n.a, n.b, n.c};
    uint32_t in[3] = {0, 0, 0};
    for (int k = 0; k < info.arity; ++k) in[k] = reg[ops[k]];
    for (int k = 0; k < info.arity; ++k) {
      bool dup = false;
      for (int j = 0; j < k; ++j) dup |= ops[j] == ops[k];
      if (!dup && last_use[ops[k]] == i && !op_info(nodes[ops[k]].op).leaf) free_regs.push_back(reg[ops[k]]);
    }
    uint32_t out;
    if (!free_regs.empty()) {
      out = free_regs.back();
      free_regs.pop_back();
    } else {
      out = tape.num_regs++;
    }
    reg[i] = out;
    tape.code.push_back({n.op, out, in[0], in[1], in[2]});
  }
  tape.result = reg[root];
  return tape;
}

std::string dump_tape(const Tape& tape, const std::vector<std::string>& param_names) {
  std::string out;
  auto r = [](uint32_t i) { return "r" + std::to_string(i); };
  if (tape.reg_x) out += r(tape.reg_x) + " = x\n";
  if (tape.reg_y) out += r(tape.reg_y) + " = y\n";
  if (tape.reg_z) out += r(tape.reg_z) + " = z\n";
  if (tape.reg_t) out += r(tape.reg_t) + " = t\n";
  for (auto [reg, index] : tape.params)
    out += r(reg) + " = param " + (index < param_names.size() ? param_names[index] : std::to_string(index)) + "\n";
  for (auto [reg, value] : tape.constants) out += r(reg) + " = const " + number_text(value) + "\n";
  for (const Instr& in : tape.code) {
    const OpInfo& info = op_info(in.op);
    out += r(in.out) + " = " + info.name;
    const uint32_t ops[3] = {in.a, in.b, in.c};
    for (int k = 0; k < info.arity; ++k) out += " " + r(ops[k]);
    out += "\n";
  }
  out += "result " + r(tape.result) + "\n";
  out += "; " + std::to_string(tape.code.size()) + " instructions, " + std::to_string(tape.num_regs) + " registers\n";
  return out;
}

}  // namespace sdf
