// IR: a hash-consed arena of scalar nodes over the inputs (x, y, z, t, params).
//
// Made by the checker through Ir::make, which folds constants (through
// apply_op, the interpreter's own semantics, in double), sorts the operands of
// commutative ops, applies local identities (x+0, x*1, min(a,a), --x), the
// identities GLSL drivers apply whatever the operands (x*0, x-x: see
// Ir::absorbs) and shares equal nodes. It also reassociates sums so that
// the parts that do not read the point gather in one operand ((p + a) - b
// becomes p + (a - b), computed in double once: a camera or a translation far
// from the origin keeps its digits), and reduces a repeat's offset modulo its
// period (repeat(p + a, c) becomes repeat(p + repeat(a, c), c), and
// repeat(p - a, c) repeat(p - repeat(a, c), c): a translate of a repetition
// by any offset, a param's too, on the host). Every node
// carries its value range (interval.h): the params' declared ranges and the
// ops' rules of ops.def, widened by a float rounding where the op rounds, so
// the range holds for the float interpreter as for the double one. Node ids index the arena; a node's operands always have
// smaller ids, so the arena is in topological order. compact() keeps only the
// nodes a set of roots reaches (only what the scene uses survives) and numbers
// them in a canonical order: commutative operands are sorted by a structural
// hash, not by id, and the survivors are numbered depth first from the roots,
// so dumps and shaders do not depend on the order the checker made nodes in.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "interval.h"
#include "ops.h"
#include "source.h"

namespace sdf {

using NodeId = uint32_t;

struct Node {
  Op op;
  NodeId a = 0, b = 0, c = 0;
  double value = 0;  // Const: the value; Param: the param's index
};

struct IrLimits {
  size_t max_nodes = 250000;
};

class Ir {
 public:
  explicit Ir(IrLimits limits = {}) : limits_(limits) {}

  NodeId constant(double v);
  NodeId input(Op leaf);  // X, Y, Z or Time
  NodeId param(uint32_t index);
  NodeId make(Op op, NodeId a, NodeId b = 0, NodeId c = 0);
  // The range of param `index` (its declared bounds); set it before making
  // the param's node. Unset params range over all values.
  void set_param_range(uint32_t index, double lo, double hi);
  // The range of each coordinate x, y, z: every value unless set (a
  // renderer that evaluates only within a reach of its origin sets it before
  // making the leaves). Lengths whose operands stay within 2^60 are then the
  // plain sqrt(a*a + b*b + c*c) (it cannot overflow there, and gives the
  // length op's bits wherever it does not underflow).
  void set_point_range(double reach);
  // Affine folding, off unless set (the renderer's replay about a far origin
  // sets it before making any node; the checker does not, so a scene's own
  // IR and its renders near the origin keep their roundings). With it on,
  // make() also gathers the fixed parts of affine maps of the point in one
  // operand, as it does for translations: a fixed factor or divisor whose
  // range is finite (a constant, or an expression of params and t such as a
  // turn's cos(a)) distributes over a sum with a fixed part (k (v + u) =
  // k v + k u, and k u is hoisted, so the host computes it in double),
  // a negation too, and a sum or difference of two such sums adds their
  // varying and their fixed parts apart ((v1 + u1) - (v2 + u2) =
  // (v1 - v2) + (u1 - u2)). A rotation, a scale or a general mirror's
  // reflection of x + O.x then meets a far O in one constant, computed in
  // double. And an abs, min or max whose operands' ranges decide it is the
  // operand it picks (abs(a) is a where a > 0 over its whole range): with
  // the point range set, a mirror plane or a union's part far from every
  // point the render evaluates stops reading the far coordinate.
  void set_affine_folding(bool on) { affine_ = on; }

  const Node& node(NodeId id) const { return nodes_[id]; }
  const std::vector<Node>& nodes() const { return nodes_; }
  size_t size() const { return nodes_.size(); }
  bool is_const(NodeId id) const { return nodes_[id].op == Op::Const; }
  bool is_const(NodeId id, double v) const { return is_const(id) && nodes_[id].value == v; }
  double const_value(NodeId id) const { return nodes_[id].value; }
  // Every value node id can take, at any point, time and param values.
  const Interval& range(NodeId id) const { return range_[id]; }
  // The node reads x, y or z (it differs from point to point).
  bool varies(NodeId id) const { return varies_[id] != 0; }
  // The node is a primitive's exact distance (a sphere's, a box's...) at
  // the point whose coordinates are the nodes `point` (kNoNode where the
  // primitive does not read one): the checker marks it, compact() and the
  // renderer's replays keep the mark; lipschitz.h reads it.
  void mark_exact(NodeId id, const std::array<NodeId, 3>& point) { exact_[id] = point; }
  const std::array<NodeId, 3>* exact_point(NodeId id) const {
    auto it = exact_.find(id);
    return it == exact_.end() ? nullptr : &it->second;
  }
  const std::unordered_map<NodeId, std::array<NodeId, 3>>& exact_marks() const { return exact_; }
  // A loop the checker unrolled (sum or product over a for loop, iterate):
  // the values of its state at every trip boundary. boundary[k] holds the
  // state entering trip k, so boundary[0] is the initial state and
  // boundary.back() the results. A mark is only a hint for the GLSL emitter,
  // which rolls the trips back into a loop where they are the same code
  // (compiler/reroll.h); every other consumer reads the unrolled nodes.
  // compact() and the renderer's replays keep marks as they keep exact marks.
  struct LoopMark {
    std::vector<std::vector<NodeId>> boundary;
  };
  void mark_loop(LoopMark m) { loops_.push_back(std::move(m)); }
  const std::vector<LoopMark>& loop_marks() const { return loops_; }
  // Marks carried through a map from old ids to new ones (compact's remap,
  // a replay's table): a mark with a node that maps to kNoNode is dropped.
  static std::vector<LoopMark> mapped_marks(const std::vector<LoopMark>& marks, const std::vector<NodeId>& map);
  // True once make() was refused for the node limit; ids made since are junk.
  bool overflowed() const { return overflowed_; }
  const IrLimits& limits() const { return limits_; }

  // reached[i] is 1 when some root reaches node i (operands have smaller ids
  // than their users, so one backward sweep finds them all). With stop, the
  // sweep does not go below a node i where (*stop)[i] is set (it is reached,
  // its operands only through other paths).
  std::vector<char> reached(const std::vector<NodeId>& roots, const std::vector<char>* stop = nullptr) const;

  // A new arena holding only the nodes reachable from roots, in the same
  // relative order; roots are rewritten to the new ids.
  // remap, when given, receives the new id of every old node (or kNoNode).
  Ir compact(std::vector<NodeId>& roots, std::vector<NodeId>* remap = nullptr) const;
  static constexpr NodeId kNoNode = 0xFFFFFFFFu;

 private:
  struct Key {
    Op op;
    NodeId a, b, c;
    uint64_t bits;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  NodeId intern(const Node& n);
  uint64_t structure(const Node& n) const;
  bool identity(Op op, NodeId a, NodeId b, NodeId& out) const;
  bool absorbs(Op op, NodeId a, NodeId b, NodeId& out);
  bool reassociates(Op op, NodeId a, NodeId b, NodeId& out);
  bool gathers(Op op, NodeId a, NodeId b, NodeId& out);
  bool decided(Op op, NodeId a, NodeId b, NodeId& out);
  bool mixed(NodeId n) const;
  bool plain_length(NodeId a, NodeId b, NodeId c) const;
  Interval leaf_range(const Node& n) const;

  IrLimits limits_;
  std::vector<Node> nodes_;
  std::vector<uint64_t> shape_;  // structural hash of each node, independent of ids
  std::vector<Interval> range_;
  std::vector<uint8_t> varies_;
  std::unordered_map<NodeId, std::array<NodeId, 3>> exact_;
  std::vector<LoopMark> loops_;
  std::vector<Interval> param_range_;
  Interval point_range_ = Interval::all();
  bool affine_ = false;
  std::unordered_map<Key, NodeId, KeyHash> index_;
  bool overflowed_ = false;
};

// The IR as text: one node per line, "%7 = add %3 %6", constants with the
// shortest round-trip spelling of their double value. Deterministic.
std::string dump_ir(const Ir& ir, NodeId root, const std::vector<std::string>& param_names);

// The range of an op's result from its operands' ranges: the rule of ops.def,
// then widened outward by a float rounding unless the op is Exact (a result
// beyond float's range may be an infinity in float).
Interval op_range(Op op, const Interval& a, const Interval& b, const Interval& c);

}  // namespace sdf
