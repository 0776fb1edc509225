#include "instancing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>

namespace sdf {
namespace {

// The operands of the min-spine from the root, left to right.
std::vector<NodeId> spine_operands(const Ir& ir, NodeId root) {
  std::vector<NodeId> out, stack = {root};
  while (!stack.empty()) {
    NodeId n = stack.back();
    stack.pop_back();
    const Node& d = ir.node(n);
    if (d.op == Op::Min && ir.varies(n)) {
      stack.push_back(d.b);
      stack.push_back(d.a);
    } else {
      out.push_back(n);
    }
  }
  return out;
}

// One operand as a template: its nodes depth first, every use of a Const a
// slot, and a key that is equal for operands of one shape.
struct Canonical {
  std::vector<TemplateNode> nodes;
  std::vector<double> values;  // by slot
  std::string key;
};

class Canonicalizer {
 public:
  explicit Canonicalizer(const Ir& ir) : ir_(ir) {}
  std::optional<Canonical> run(NodeId root) {
    out_ = {};
    memo_.clear();
    if (visit(root) < 0) return std::nullopt;
    for (const TemplateNode& t : out_.nodes) {
      out_.key += std::to_string(static_cast<int>(t.op)) + "," + std::to_string(t.a) + "," + std::to_string(t.b) + "," +
                  std::to_string(t.c) + "," + std::to_string(t.slot >= 0 ? -2 : static_cast<long>(t.shared)) + ";";
    }
    return std::move(out_);
  }

 private:
  int add(TemplateNode t) {
    out_.nodes.push_back(t);
    return static_cast<int>(out_.nodes.size()) - 1;
  }
  // The local index of node id, -1 when the template grows too large.
  int visit(NodeId id) {
    const Node& n = ir_.node(id);
    if (n.op == Op::Const) {
      out_.values.push_back(n.value);
      return add({.op = Op::Const, .slot = static_cast<int>(out_.values.size()) - 1});
    }
    auto it = memo_.find(id);
    if (it != memo_.end()) return it->second;
    if (out_.nodes.size() >= kMaxTemplateNodes) return -1;
    TemplateNode t{.op = n.op};
    if (!ir_.varies(id)) {
      t.shared = id;
    } else if (!op_info(n.op).leaf) {
      int arity = op_info(n.op).arity;
      NodeId ops[3] = {n.a, n.b, n.c};
      // The IR sorts commutative operands by a hash of their values too:
      // here by their shape alone, so members of one shape walk alike.
      if (op_info(n.op).commutative && shape(ops[1]) < shape(ops[0])) std::swap(ops[0], ops[1]);
      int* local[3] = {&t.a, &t.b, &t.c};
      for (int k = 0; k < arity; ++k)
        if ((*local[k] = visit(ops[k])) < 0) return -1;
    }
    return memo_[id] = add(t);
  }
  // A hash of the node's DAG without its Const values.
  uint64_t shape(NodeId id) {
    auto it = shapes_.find(id);
    if (it != shapes_.end()) return it->second;
    const Node& n = ir_.node(id);
    uint64_t h = 0x9E3779B97F4A7C15ull * (static_cast<uint64_t>(n.op) + 1);
    if (n.op != Op::Const && (!ir_.varies(id) || op_info(n.op).leaf)) {
      h ^= (static_cast<uint64_t>(id) + 0x51ED27) * 0xC2B2AE3D27D4EB4Full;
    } else if (n.op != Op::Const) {
      int arity = op_info(n.op).arity;
      uint64_t k[3] = {arity > 0 ? shape(n.a) : 0, arity > 1 ? shape(n.b) : 0, arity > 2 ? shape(n.c) : 0};
      if (op_info(n.op).commutative && k[1] < k[0]) std::swap(k[0], k[1]);
      for (uint64_t v : k) h = (h ^ v) * 0x100000001B3ull + (h >> 29);
    }
    return shapes_[id] = h;
  }
  const Ir& ir_;
  Canonical out_;
  std::unordered_map<NodeId, int> memo_;
  std::unordered_map<NodeId, uint64_t> shapes_;
};

InstanceGroup make_group(std::vector<NodeId> members, std::vector<Canonical>& shapes) {
  InstanceGroup g{.members = std::move(members), .nodes = shapes[0].nodes, .slots = shapes[0].values.size()};
  for (const Canonical& c : shapes) g.values.insert(g.values.end(), c.values.begin(), c.values.end());
  g.uniform_slot.assign(g.slots, 1);
  for (size_t s = 0; s < g.slots; ++s)
    for (size_t m = 1; m < g.members.size(); ++m)
      if (g.value(m, s) != g.value(0, s)) g.uniform_slot[s] = 0;
  return g;
}

double median_extent(const std::vector<MemberBox>& boxes) {
  std::vector<float> e;
  for (const MemberBox& b : boxes)
    if (b.lo[0] <= b.hi[0] && b.lo[1] <= b.hi[1] && b.lo[2] <= b.hi[2])
      e.push_back(std::max({b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]}));
  if (e.empty()) return 0;
  std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
  return e[e.size() / 2];
}

// 64 of the members, evenly spaced.
std::vector<NodeId> sample_of(const std::vector<NodeId>& members) {
  std::vector<NodeId> out;
  for (size_t i = 0; i < members.size(); i += std::max<size_t>(1, members.size() / 64)) out.push_back(members[i]);
  return out;
}

// The hull of the non-empty boxes, widened by 1% of its size.
Box hull(const std::vector<MemberBox>& boxes) {
  std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const MemberBox& b : boxes)
    for (int a = 0; a < 3 && b.lo[0] <= b.hi[0] && b.lo[1] <= b.hi[1] && b.lo[2] <= b.hi[2]; ++a)
      lo[a] = std::min<double>(lo[a], b.lo[a]), hi[a] = std::max<double>(hi[a], b.hi[a]);
  Box out;
  Interval* axes[3] = {&out.x, &out.y, &out.z};
  for (int a = 0; a < 3; ++a) {
    if (lo[a] > hi[a]) lo[a] = hi[a] = 0;
    double w = 0.01 * (hi[a] - lo[a]) + 1e-3 * (1 + std::max(std::fabs(lo[a]), std::fabs(hi[a])));
    *axes[a] = {lo[a] - w, hi[a] + w, false};
  }
  return out;
}

// The box reaches a face of the cube [-reach, reach]^3: the member may be
// below m beyond it, where no box was looked for.
bool touches(const MemberBox& b, double reach) {
  for (int a = 0; a < 3; ++a)
    if (b.lo[a] <= b.hi[a] && (b.lo[a] <= -0.999 * reach || b.hi[a] >= 0.999 * reach)) return true;
  return false;
}

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 1 ? "%.2g" : "%.3g", v);
  return buf;
}

}  // namespace

SpineSplit find_groups(const Scene& scene) {
  SpineSplit out;
  std::vector<NodeId> ops = spine_operands(scene.ir, scene.distance());
  if (ops.size() < kMinGroupMembers) {
    out.rest = ops;
    return out;
  }
  Canonicalizer canon(scene.ir);
  std::map<std::string, std::vector<size_t>> by_key;
  std::vector<std::optional<Canonical>> shapes;
  for (size_t i = 0; i < ops.size(); ++i) {
    shapes.push_back(scene.ir.varies(ops[i]) ? canon.run(ops[i]) : std::nullopt);
    if (shapes.back()) by_key[shapes.back()->key].push_back(i);
  }
  std::vector<char> grouped(ops.size(), 0);
  std::vector<std::pair<size_t, InstanceGroup>> groups;  // by first member's position
  for (auto& [key, idx] : by_key) {
    if (idx.size() < kMinGroupMembers) continue;
    std::vector<NodeId> members;
    std::vector<Canonical> cs;
    for (size_t i : idx) {
      members.push_back(ops[i]);
      cs.push_back(std::move(*shapes[i]));
      grouped[i] = 1;
    }
    groups.emplace_back(idx[0], make_group(std::move(members), cs));
  }
  std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [pos, g] : groups) out.groups.push_back(std::move(g));
  for (size_t i = 0; i < ops.size(); ++i)
    if (!grouped[i]) out.rest.push_back(ops[i]);
  return out;
}

InstancePlan plan_instancing(const Scene& scene, const InstanceOptions& o) {
  SpineSplit split = find_groups(scene);
  InstancePlan plan{.rest = split.rest};
  Box reach = Box::cube(o.reach);
  uint32_t max_list = split.groups.empty() ? kMaxList
                      : std::min<uint32_t>(kMaxList, o.list_budget / static_cast<uint32_t>(split.groups.size()));
  for (size_t k = 0; k < split.groups.size(); ++k) {
    InstanceGroup& g = split.groups[k];
    std::string head = std::to_string(g.members.size()) + " members of a " + std::to_string(g.nodes.size()) + "-node template";
    auto fall_back = [&](const std::string& why) {
      plan.rest.insert(plan.rest.end(), g.members.begin(), g.members.end());
      plan.notes.push_back(head + ": left as straight-line code (" + why + ")");
    };
    if (max_list < kMinList) {
      fall_back("the loop budget leaves lists of " + std::to_string(max_list) + " members");
      continue;
    }
    GridLimits limits{.max_list = max_list};
    // m from a sample of the members' sizes, over the reach and then over
    // the hull of their boxes at the first m there: within that hull the
    // bisection resolves them finely, and outside it every member is at
    // least the first m, which is at least the second (coarser boxes are larger).
    double m1 = 0.5 * median_extent(member_boxes(scene.ir, sample_of(g.members), reach, 0, limits));
    std::vector<MemberBox> boxes = member_boxes(scene.ir, g.members, reach, m1, limits);
    if (std::any_of(boxes.begin(), boxes.end(), [&](const MemberBox& b) { return touches(b, o.reach); })) {
      fall_back("a member may be near beyond the reach of " + number_text(o.reach));
      continue;
    }
    Box inner = hull(boxes);
    double m = std::min(m1, 0.5 * median_extent(member_boxes(scene.ir, sample_of(g.members), inner, 0, limits)));
    boxes = member_boxes(scene.ir, g.members, inner, m, limits);
    std::optional<Grid> grid = m > 0 ? build_grid(boxes, m, limits) : std::nullopt;
    if (!grid) {
      fall_back("no grid keeps its lists within " + std::to_string(max_list) + " members");
      continue;
    }
    PlannedGroup p{.group = std::move(g), .grid = std::move(*grid), .boxes = std::move(boxes)};
    size_t varying = 0;
    for (char u : p.group.uniform_slot) varying += !u;
    p.texels_per_member = (varying + 3) / 4;
    plan.notes.push_back(group_summary(plan.groups.size(), p));
    plan.groups.push_back(std::move(p));
  }
  return plan;
}

TableLayout table_layout(const PlannedGroup& g) {
  TableLayout t{.cells = 0, .list = g.grid.cells()};
  t.members = t.list + (g.grid.list.size() + 3) / 4;
  t.texels = t.members + g.group.members.size() * g.texels_per_member;
  return t;
}

std::vector<float> instance_table(const PlannedGroup& g) {
  TableLayout t = table_layout(g);
  size_t rows = (t.texels + kTableWidth - 1) / kTableWidth;
  std::vector<float> data(std::max<size_t>(rows, 1) * kTableWidth * 4, 0.0f);
  for (size_t c = 0; c < g.grid.cells(); ++c) {
    data[c * 4 + 0] = static_cast<float>(g.grid.start[c]);
    data[c * 4 + 1] = static_cast<float>(g.grid.start[c + 1] - g.grid.start[c]);
    data[c * 4 + 2] = g.grid.floor[c];
  }
  for (size_t i = 0; i < g.grid.list.size(); ++i) data[t.list * 4 + i] = static_cast<float>(g.grid.list[i]);
  for (size_t m = 0; m < g.group.members.size(); ++m) {
    size_t at = (t.members + m * g.texels_per_member) * 4;
    for (size_t s = 0; s < g.group.slots; ++s)
      if (!g.group.uniform_slot[s]) data[at++] = static_cast<float>(g.group.value(m, s));
  }
  return data;
}

std::string group_summary(size_t k, const PlannedGroup& g) {
  const Grid& grid = g.grid;
  size_t nonempty = 0;
  for (size_t c = 0; c < grid.cells(); ++c) nonempty += grid.start[c + 1] > grid.start[c];
  double mean = nonempty ? static_cast<double>(grid.list.size()) / static_cast<double>(nonempty) : 0;
  size_t n = g.group.members.size();
  return "group " + std::to_string(k) + ": " + std::to_string(n) + " members of a " + std::to_string(g.group.nodes.size()) +
         "-node template, grid " + std::to_string(grid.dims[0]) + "x" + std::to_string(grid.dims[1]) + "x" +
         std::to_string(grid.dims[2]) + ", lists <= " + std::to_string(grid.max_list) + " (mean " + percent(mean) +
         "), a map() call evaluates ~" + percent(100.0 * mean / static_cast<double>(n)) + "% of the union's members";
}

static std::string template_text(const InstanceGroup& g) {
  std::string out;
  auto ref = [&](int i) {
    const TemplateNode& t = g.nodes[static_cast<size_t>(i)];
    if (t.slot >= 0)
      return g.uniform_slot[static_cast<size_t>(t.slot)] ? number_text(g.value(0, static_cast<size_t>(t.slot)))
                                                         : "s" + std::to_string(t.slot);
    return "t" + std::to_string(i);
  };
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const TemplateNode& t = g.nodes[i];
    if (t.slot >= 0) continue;
    out += "  t" + std::to_string(i) + " = " + op_info(t.op).name;
    if (t.shared != Ir::kNoNode) out += " %" + std::to_string(t.shared);
    for (int k : {t.a, t.b, t.c})
      if (k >= 0) out += " " + ref(k);
    out += "\n";
  }
  return out;
}

std::string dump_instancing(const Scene& scene, const InstancePlan& plan) {
  std::string out = "# the distance's min-spine: " + std::to_string(plan.rest.size()) + " operands as straight-line code, " +
                    std::to_string(plan.groups.size()) + " instanced groups\n";
  (void)scene;
  for (const std::string& n : plan.notes) out += "# " + n + "\n";
  for (size_t k = 0; k < plan.groups.size(); ++k) {
    const PlannedGroup& g = plan.groups[k];
    out += "group " + std::to_string(k) + " template (s: slots from the table, threshold m = " +
           number_text(g.grid.threshold) + "):\n" + template_text(g.group);
    for (size_t i = 0; i < std::min<size_t>(4, g.boxes.size()); ++i) {
      const MemberBox& b = g.boxes[i];
      out += "  member " + std::to_string(i) + " %" + std::to_string(g.group.members[i]) + " box (" + number_text(b.lo[0]) +
             ", " + number_text(b.lo[1]) + ", " + number_text(b.lo[2]) + ") .. (" + number_text(b.hi[0]) + ", " +
             number_text(b.hi[1]) + ", " + number_text(b.hi[2]) + ")\n";
    }
    out += "  " + dump_grid(g.grid, g.group.members.size());
  }
  return out;
}

}  // namespace sdf
