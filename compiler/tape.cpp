#include "tape.h"

#include <algorithm>
#include <charconv>

#include "hoist.h"

namespace sdf {

// The order instructions run in: a depth-first post-order from each root that
// visits the operand needing more registers first (Sethi-Ullman labels, a
// heuristic on a DAG), so each operation runs soon after its operands and few
// temporaries are live at once: a union of n shapes needs two, not n.
// Iterative: IR chains can be far deeper than the C++ stack. input[i] marks
// the nodes the tape reads rather than computes (leaves and hoisted nodes).
static std::vector<NodeId> schedule(const Ir& ir, const std::vector<NodeId>& roots, const std::vector<char>& input) {
  const auto& nodes = ir.nodes();
  std::vector<uint32_t> need(nodes.size(), 0);
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    int arity = op_info(n.op).arity;
    if (input[i]) continue;
    uint32_t hi = need[n.a], lo = arity > 1 ? need[n.b] : 0;
    if (arity > 2) hi = std::max(hi, need[n.c]);
    if (lo > hi) std::swap(lo, hi);
    need[i] = std::max<uint32_t>(1, hi == lo ? hi + 1 : hi);
  }
  std::vector<char> seen(nodes.size(), 0);
  std::vector<NodeId> order;
  std::vector<std::pair<NodeId, int>> stack;
  for (NodeId root : roots) {
    if (seen[root]) continue;
    seen[root] = 1;
    stack.push_back({root, 0});
    while (!stack.empty()) {
      auto& [id, next] = stack.back();
      const Node& n = nodes[id];
      int arity = input[id] ? 0 : op_info(n.op).arity;
      if (next < arity) {
        NodeId ops[3] = {n.a, n.b, n.c};
        if (arity == 2 && need[n.b] > need[n.a]) std::swap(ops[0], ops[1]);
        NodeId child = ops[next++];
        if (!seen[child]) {
          seen[child] = 1;
          stack.push_back({child, 0});
        }
        continue;
      }
      order.push_back(id);
      stack.pop_back();
    }
  }
  return order;
}

// The tape of results with the hoisted nodes read as inputs, value k of the
// frame program filling hoisted[k]'s register.
static Tape flat_tape(const Ir& ir, const std::vector<NodeId>& results, const std::vector<NodeId>& hoisted) {
  Tape tape;
  const auto& nodes = ir.nodes();
  std::vector<char> input(nodes.size(), 0);
  for (size_t i = 0; i < nodes.size(); ++i) input[i] = op_info(nodes[i].op).leaf;
  std::vector<uint32_t> frame_index(nodes.size(), 0);
  for (size_t k = 0; k < hoisted.size(); ++k) {
    input[hoisted[k]] = 1;
    frame_index[hoisted[k]] = static_cast<uint32_t>(k);
  }
  std::vector<NodeId> order = schedule(ir, results, input);
  std::vector<uint32_t> reg(nodes.size(), 0);
  std::vector<size_t> last_use(nodes.size(), 0);
  for (size_t step = 0; step < order.size(); ++step) {
    const Node& n = nodes[order[step]];
    const NodeId ops[3] = {n.a, n.b, n.c};
    if (input[order[step]]) continue;
    for (int k = 0; k < op_info(n.op).arity; ++k) last_use[ops[k]] = step;
  }
  for (NodeId r : results) last_use[r] = order.size();  // results live to the end

  // Leaves and hoisted nodes get fixed registers, filled once per evaluation.
  for (NodeId i : order) {
    const Node& n = nodes[i];
    if (!input[i]) continue;
    uint32_t r = tape.num_regs++;
    reg[i] = r;
    if (!op_info(n.op).leaf) {
      tape.hoisted.push_back({r, frame_index[i]});
      continue;
    }
    switch (n.op) {
      case Op::X:
        tape.reg_x = r;
        break;
      case Op::Y:
        tape.reg_y = r;
        break;
      case Op::Z:
        tape.reg_z = r;
        break;
      case Op::Time:
        tape.reg_t = r;
        break;
      case Op::Param:
        tape.params.push_back({r, static_cast<uint32_t>(n.value)});
        break;
      case Op::Const:
        tape.constants.push_back({r, n.value});
        break;
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
        break;
    }
  }
  // Temporaries: linear scan in topological order.
  std::vector<uint32_t> free_regs;
  for (size_t step = 0; step < order.size(); ++step) {
    NodeId i = order[step];
    const Node& n = nodes[i];
    const OpInfo& info = op_info(n.op);
    if (input[i]) continue;
    const NodeId ops[3] = {n.a, n.b, n.c};
    uint32_t in[3] = {0, 0, 0};
    for (int k = 0; k < info.arity; ++k) in[k] = reg[ops[k]];
    for (int k = 0; k < info.arity; ++k) {
      bool dup = false;
      for (int j = 0; j < k; ++j) dup |= ops[j] == ops[k];
      if (!dup && last_use[ops[k]] == step && !input[ops[k]]) free_regs.push_back(reg[ops[k]]);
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
  for (NodeId r : results) tape.results.push_back(reg[r]);
  return tape;
}

Tape make_tape(const Ir& ir, const std::vector<NodeId>& results) {
  std::vector<NodeId> hoisted = hoisted_nodes(ir, results);
  Tape tape = flat_tape(ir, results, hoisted);
  if (!hoisted.empty()) tape.frame = std::make_shared<const Tape>(flat_tape(ir, hoisted, {}));
  return tape;
}

// The tape's own lines, registers spelled with prefix.
static std::string dump_code(const Tape& tape, const std::vector<std::string>& param_names, const char* prefix) {
  std::string out;
  auto r = [prefix](uint32_t i) { return prefix + std::to_string(i); };
  if (tape.reg_x) out += r(tape.reg_x) + " = x\n";
  if (tape.reg_y) out += r(tape.reg_y) + " = y\n";
  if (tape.reg_z) out += r(tape.reg_z) + " = z\n";
  if (tape.reg_t) out += r(tape.reg_t) + " = t\n";
  for (auto [reg, index] : tape.params)
    out += r(reg) + " = param " + (index < param_names.size() ? param_names[index] : std::to_string(index)) + "\n";
  for (auto [reg, value] : tape.constants) out += r(reg) + " = const " + number_text(value) + "\n";
  for (auto [reg, k] : tape.hoisted) out += r(reg) + " = frame f" + std::to_string(tape.frame->results[k]) + "\n";
  for (const Instr& in : tape.code) {
    const OpInfo& info = op_info(in.op);
    out += r(in.out) + " = " + info.name;
    const uint32_t ops[3] = {in.a, in.b, in.c};
    for (int k = 0; k < info.arity; ++k) out += " " + r(ops[k]);
    out += "\n";
  }
  return out;
}

std::string dump_tape(const Tape& tape, const std::vector<std::string>& param_names) {
  std::string out;
  if (tape.frame) {
    out += "; frame: once per frame, in double\n" + dump_code(*tape.frame, param_names, "f");
    out += "; " + std::to_string(tape.frame->code.size()) + " frame instructions\n; per point\n";
  }
  out += dump_code(tape, param_names, "r");
  for (uint32_t res : tape.results) out += "result r" + std::to_string(res) + "\n";
  out += "; " + std::to_string(tape.code.size()) + " instructions, " + std::to_string(tape.num_regs) + " registers\n";
  return out;
}

}  // namespace sdf
