// Instancing: a scene's distance -> the groups of its large union whose
// members are one shape with other constants, each with a template, a table
// of its members' constants and a grid (grid.h) of where each can be near.
//
// Takes a Scene; find_groups() walks the min-spine of the distance root (the
// nested Min nodes from the root), collects the spine's operands and groups
// those that are structurally identical except for their Const values: each
// operand's DAG is walked depth first and its nodes keyed by (op, local
// operand indices); every use of a Const is a slot; a node that reads no x,
// y, z and is not a Const (a param, the time, a hoisted node) is shared and
// must be the same node in every member. A group needs kMinGroupMembers
// members and a template of at most kMaxTemplateNodes nodes.
//
// plan_instancing() then gives each group its member boxes and grid over a
// reach, at a threshold m of half the median size of 64 of its members: the GLSL
// emitter (glsl.h, GlslOptions::instancing) writes the group as one
// function that looks up p's cell and loops over its list, evaluating the
// template with the member's constants fetched from one RGBA32F texture (the
// cells, the lists, the members' slots: instance_table()). A group whose
// grid cannot keep every list within its share of the loop budget (
// render/shader.h) stays straight-line code, and its note says why.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grid.h"
#include "scene.h"

namespace sdf {

// Fewer: straight-line code as before. Measured on llvmpipe (sdfc_scale_bench,
// BENCHMARKS.md): groups of about 33 members drew a 320x180 frame 1.9x slower
// than their straight-line code, a group of 100 1.5x faster.
inline constexpr size_t kMinGroupMembers = 64;
inline constexpr size_t kMaxTemplateNodes = 256; // a larger template: straight-line code

// One node of a template: an op over earlier template nodes (local indices),
// a leaf (X, Y, Z), a slot (a Const, its value per member) or a shared node
// of the scene (a param, the time, a hoisted node: the same in every member).
struct TemplateNode {
  Op op = Op::Const;
  int a = -1, b = -1, c = -1;    // local indices of the operands
  int slot = -1;                 // Const: the slot
  NodeId shared = Ir::kNoNode;   // a shared node
};

struct InstanceGroup {
  std::vector<NodeId> members = {};     // the spine's operands, in spine order
  std::vector<TemplateNode> nodes = {};  // the template, operands before users; the last is the value
  size_t slots = 0;
  std::vector<double> values = {};      // members.size() * slots, member-major
  // Slots whose value is the same for every member: written as constants.
  std::vector<char> uniform_slot = {};
  double value(size_t member, size_t slot) const { return values[member * slots + slot]; }
};

struct SpineSplit {
  std::vector<InstanceGroup> groups;
  std::vector<NodeId> rest;  // the spine's other operands
};

// The groups of the distance root's min-spine (none when it has fewer than
// kMinGroupMembers operands of one shape).
SpineSplit find_groups(const Scene& scene);

struct PlannedGroup {
  InstanceGroup group;
  Grid grid;
  std::vector<MemberBox> boxes;
  size_t texels_per_member = 0;  // non-uniform slots / 4, rounded up
};

struct InstancePlan {
  std::vector<PlannedGroup> groups = {};  // the instanced ones
  std::vector<NodeId> rest = {};          // spine operands left as straight-line code (also the members of fallen-back groups)
  std::vector<std::string> notes = {};    // one line per group found: instanced, or why not
  bool active() const { return !groups.empty(); }
};

struct InstanceOptions {
  double reach = 1e5;  // the member boxes are found within [-reach, reach]^3; a member near its faces is not instanced
  // The list loops' iterations per map() call, all groups together (the
  // loop budget: render/shader.h instance_list_budget); each group's lists
  // hold at most min(kMaxList, list_budget / groups) members, and below
  // kMinList no group is instanced.
  uint32_t list_budget = 1u << 20;
};
inline constexpr uint32_t kMaxList = 32;
inline constexpr uint32_t kMinList = 4;

InstancePlan plan_instancing(const Scene& scene, const InstanceOptions& options = {});

// The texture of group k: RGBA32F, kTableWidth texels wide; the cells
// (start, count, floor, 0) first, then the lists (4 member indices per
// texel), then each member's non-uniform slots.
inline constexpr int kTableWidth = 4096;
struct TableLayout {
  size_t cells = 0, list = 0, members = 0, texels = 0;  // offsets in texels; texels in all
};
TableLayout table_layout(const PlannedGroup& g);
std::vector<float> instance_table(const PlannedGroup& g);

// "group K: N members of a M-node template, grid AxBxC, lists <= L (mean l),
// a map() call evaluates ~x% of the union's members".
std::string group_summary(size_t k, const PlannedGroup& g);
// For `sdfc dump --stage bounds`: the groups, their templates, the first
// member boxes and the grids.
std::string dump_instancing(const Scene& scene, const InstancePlan& plan);

}  // namespace sdf
