#include "reroll.h"

#include <algorithm>
#include <bit>
#include <map>
#include <unordered_map>

namespace sdf {
namespace {

const NodeId* operands(const Node& n, NodeId (&out)[3]) {
  out[0] = n.a, out[1] = n.b, out[2] = n.c;
  return out;
}

// The users of each node among the per-point code (live, not hoisted).
std::vector<std::vector<NodeId>> users_of(const Ir& ir, const std::vector<char>& live, const std::vector<char>& hoisted) {
  std::vector<std::vector<NodeId>> users(ir.size());
  for (size_t i = 0; i < ir.size(); ++i) {
    if (!live[i] || hoisted[i]) continue;
    const Node& n = ir.node(static_cast<NodeId>(i));
    NodeId ops[3];
    operands(n, ops);
    for (int k = 0; k < op_info(n.op).arity; ++k) users[ops[k]].push_back(static_cast<NodeId>(i));
  }
  return users;
}

// One trip matched against the run's first: the pairs (first trip's node ->
// this trip's) and the constants met, as (body node, operand) -> value.
struct TripMatch {
  std::unordered_map<NodeId, NodeId> fwd, back;
  std::vector<std::pair<NodeId, NodeId>> log;  // insertion order, for undo
  std::vector<std::pair<std::pair<NodeId, int>, double>> constants;
  size_t visited = 0;
};

class MarkMatcher {
 public:
  MarkMatcher(const Ir& ir, const Ir::LoopMark& m, const std::vector<char>& hoisted) : ir_(ir), m_(m), hoisted_(hoisted) {
    size_t cols = m.boundary.empty() ? 0 : m.boundary[0].size();
    for (size_t j = 0; j < cols; ++j)
      for (size_t k = 0; k + 1 < m.boundary.size(); ++k)
        if (m.boundary[k][j] != m.boundary[k + 1][j]) {
          cols_.push_back(j);
          break;
        }
    dep_.assign(ir.size(), -1);
    for (size_t k = 0; k < m.boundary.size(); ++k)
      for (size_t j : cols_) dep_[m.boundary[k][j]] = std::max(dep_[m.boundary[k][j]], static_cast<int>(k));
    for (size_t i = 0; i < ir.size(); ++i) {
      const Node& n = ir.node(static_cast<NodeId>(i));
      NodeId ops[3];
      operands(n, ops);
      for (int k = 0; k < op_info(n.op).arity; ++k) dep_[i] = std::max(dep_[i], dep_[ops[k]]);
    }
  }

  const std::vector<size_t>& cols() const { return cols_; }
  size_t trips() const { return m_.boundary.size() - 1; }

  // Trip k against trip s (s < k): whether they are the same code.
  bool match(size_t s, size_t k, TripMatch& out) {
    s_ = s, k_ = k, t_ = &out;
    if (!column_of(s, state_t_) || !column_of(k, state_u_)) return false;
    for (size_t j : cols_)
      if (!pair(m_.boundary[s + 1][j], m_.boundary[k + 1][j], 0)) return false;
    return true;
  }

 private:
  // The changing columns' nodes entering trip k, each a distinct node.
  bool column_of(size_t k, std::unordered_map<NodeId, size_t>& out) const {
    out.clear();
    for (size_t j : cols_)
      if (!out.emplace(m_.boundary[k][j], j).second) return false;
    return true;
  }
  void insert(NodeId t, NodeId u) {
    t_->fwd.emplace(t, u);
    t_->back.emplace(u, t);
    t_->log.push_back({t, u});
  }
  void undo(size_t log, size_t constants) {
    while (t_->log.size() > log) {
      t_->fwd.erase(t_->log.back().first);
      t_->back.erase(t_->log.back().second);
      t_->log.pop_back();
    }
    t_->constants.resize(constants);
  }
  bool is_state(NodeId n, bool first) const { return (first ? state_t_ : state_u_).count(n) != 0; }

  bool pair(NodeId t, NodeId u, int depth) {
    if (auto it = t_->fwd.find(t); it != t_->fwd.end()) return it->second == u;
    if (t_->back.count(u)) return false;
    auto jt = state_t_.find(t), ju = state_u_.find(u);
    if (jt != state_t_.end() || ju != state_u_.end()) {
      bool same = jt != state_t_.end() && ju != state_u_.end() && jt->second == ju->second;
      if (same) insert(t, u);
      return same;
    }
    if (t == u) {  // an invariant: computed before the loop
      if (dep_[t] >= static_cast<int>(s_)) return false;
      insert(t, u);
      return true;
    }
    const Node& a = ir_.node(t);
    const Node& b = ir_.node(u);
    if (a.op != b.op || op_info(a.op).leaf || hoisted_[t] || hoisted_[u]) return false;
    if (++t_->visited > kMaxBody || depth > 256) return false;
    size_t log = t_->log.size(), constants = t_->constants.size();
    if (operands_match(t, a, b, false, depth)) return insert(t, u), true;
    undo(log, constants);
    if (op_info(a.op).commutative && operands_match(t, a, b, true, depth)) return insert(t, u), true;
    undo(log, constants);
    return false;
  }

  bool operands_match(NodeId t, const Node& a, const Node& b, bool swap, int depth) {
    NodeId ta[3], ub[3];
    operands(a, ta);
    operands(b, ub);
    if (swap) std::swap(ub[0], ub[1]);
    for (int i = 0; i < op_info(a.op).arity; ++i) {
      bool state = is_state(ta[i], true) || is_state(ub[i], false);
      if (!state && (ir_.is_const(ta[i]) || ir_.is_const(ub[i]))) {
        if (!ir_.is_const(ta[i]) || !ir_.is_const(ub[i])) return false;
        t_->constants.push_back({{t, i}, ir_.const_value(ub[i])});
        continue;
      }
      if (!pair(ta[i], ub[i], depth + 1)) return false;
    }
    return true;
  }

  const Ir& ir_;
  const Ir::LoopMark& m_;
  const std::vector<char>& hoisted_;
  std::vector<size_t> cols_;
  std::vector<int> dep_;  // the last boundary a node depends on, -1 for none
  size_t s_ = 0, k_ = 0;
  TripMatch* t_ = nullptr;
  std::unordered_map<NodeId, size_t> state_t_, state_u_;
};

// The first trip's region in a match: what it paired beyond state and invariants.
std::vector<NodeId> template_region(const TripMatch& m, const std::vector<NodeId>& state) {
  std::vector<NodeId> r;
  for (auto [t, u] : m.log)
    if (t != u && std::find(state.begin(), state.end(), t) == state.end()) r.push_back(t);
  std::sort(r.begin(), r.end());
  return r;
}

struct Run {
  size_t first = 0;
  std::vector<TripMatch> matches;  // trips first + 1, first + 2, ...
};

Run longest_run(MarkMatcher& mm) {
  Run run;
  for (size_t k = 1; k < mm.trips(); ++k) {
    TripMatch tm;
    if (mm.match(run.first, k, tm)) {
      run.matches.push_back(std::move(tm));
      continue;
    }
    if (!run.matches.empty()) break;
    run.first = k;  // this trip starts the next try (a first trip that folded differently)
  }
  return run;
}

// Whether the run's regions are disjoint and read only within their trip
// (outputs: by the next trip, or for the last by anything after the loop).
bool contained(const Ir& ir, const Ir::LoopMark& mark, const std::vector<size_t>& cols, RolledLoop& loop,
               const std::vector<std::vector<NodeId>>& trip_regions, const std::vector<NodeId>& roots,
               const std::vector<char>& live, const std::vector<std::vector<NodeId>>& users) {
  std::unordered_map<NodeId, size_t> owner;
  for (size_t i = 0; i < trip_regions.size(); ++i)
    for (NodeId n : trip_regions[i])
      if (!live[n] || !owner.emplace(n, i).second) return false;
  size_t last = trip_regions.size() - 1;
  auto output = [&](NodeId n, size_t i) {
    for (size_t j : cols)
      if (mark.boundary[loop.first + i + 1][j] == n) return true;
    return false;
  };
  for (size_t i = 0; i < trip_regions.size(); ++i)
    for (NodeId n : trip_regions[i]) {
      bool out = output(n, i);
      if (std::find(roots.begin(), roots.end(), n) != roots.end() && !(out && i == last)) return false;
      for (NodeId w : users[n]) {
        auto o = owner.find(w);
        if (o != owner.end() && (o->second == i || (out && o->second == i + 1))) continue;
        if (!(out && i == last && o == owner.end() && w > loop.after)) return false;
      }
    }
  for (const auto& r : trip_regions) loop.region.insert(loop.region.end(), r.begin(), r.end());
  std::sort(loop.region.begin(), loop.region.end());
  (void)ir;
  return true;
}

// The last node the loop reads (its state entering, its invariants).
NodeId last_input(const Ir& ir, const std::vector<NodeId>& body) {
  NodeId after = 0;
  for (NodeId b : body) {
    const Node& n = ir.node(b);
    NodeId ops[3];
    operands(n, ops);
    for (int i = 0; i < op_info(n.op).arity; ++i)
      if (!std::binary_search(body.begin(), body.end(), ops[i])) after = std::max(after, ops[i]);
  }
  return after;
}

// The per-trip constants: (body node, operand) keys whose values differ.
void collect_constants(const Ir& ir, const Run& run, RolledLoop& loop) {
  std::map<std::pair<NodeId, int>, std::vector<double>> values;
  for (NodeId t : loop.body) {
    const Node& n = ir.node(t);
    NodeId ops[3];
    operands(n, ops);
    for (int i = 0; i < op_info(n.op).arity; ++i)
      if (ir.is_const(ops[i]) && std::find(loop.state_in.begin(), loop.state_in.end(), ops[i]) == loop.state_in.end())
        values[{t, i}].push_back(ir.const_value(ops[i]));
  }
  for (const TripMatch& m : run.matches)
    for (const auto& [key, v] : m.constants) values[key].push_back(v);
  for (auto& [key, v] : values) {
    bool differ = false;
    for (double x : v) differ |= std::bit_cast<uint64_t>(x) != std::bit_cast<uint64_t>(v[0]);
    if (differ) loop.constants.push_back({.node = key.first, .operand = key.second, .values = std::move(v)});
  }
}

bool rolled(const Ir& ir, size_t index, const std::vector<NodeId>& roots, const std::vector<char>& live,
            const std::vector<char>& hoisted, const std::vector<std::vector<NodeId>>& users, RolledLoop& loop) {
  const Ir::LoopMark& mark = ir.loop_marks()[index];
  if (mark.boundary.size() < 3) return false;
  for (const auto& b : mark.boundary)
    if (b.size() != mark.boundary[0].size()) return false;
  MarkMatcher mm(ir, mark, hoisted);
  if (mm.cols().empty()) return false;
  Run run = longest_run(mm);
  if (run.matches.empty()) return false;
  loop.mark = index, loop.first = run.first, loop.trips = run.matches.size() + 1;
  for (size_t j : mm.cols()) {
    loop.state_in.push_back(mark.boundary[loop.first][j]);
    loop.state_out.push_back(mark.boundary[loop.first + loop.trips][j]);
    loop.next.push_back(mark.boundary[loop.first + 1][j]);
  }
  loop.body = template_region(run.matches[0], loop.state_in);
  std::vector<std::vector<NodeId>> regions{loop.body};
  for (const TripMatch& m : run.matches) {
    if (template_region(m, loop.state_in) != loop.body) return false;
    std::vector<NodeId> r;
    for (auto [t, u] : m.log) {
      bool body = std::binary_search(loop.body.begin(), loop.body.end(), t);
      if (!body && t != u && std::find(loop.state_in.begin(), loop.state_in.end(), t) == loop.state_in.end()) return false;
      if (!body && t == u && std::binary_search(loop.body.begin(), loop.body.end(), u)) return false;
      if (body) r.push_back(u);
    }
    regions.push_back(std::move(r));
  }
  for (const TripMatch& m : run.matches)  // an invariant of one trip is no node of the first's region
    for (auto [t, u] : m.log)
      if (t == u && std::binary_search(loop.body.begin(), loop.body.end(), t)) return false;
  loop.after = last_input(ir, loop.body);
  if (!contained(ir, mark, mm.cols(), loop, regions, roots, live, users)) return false;
  collect_constants(ir, run, loop);
  return true;
}

}  // namespace

std::vector<RolledLoop> match_loops(const Ir& ir, const std::vector<NodeId>& roots, const std::vector<char>& live,
                                    const std::vector<char>& hoisted) {
  std::vector<RolledLoop> out;
  if (ir.loop_marks().empty()) return out;
  auto users = users_of(ir, live, hoisted);
  std::vector<char> taken(ir.size(), 0);
  for (size_t i = 0; i < ir.loop_marks().size(); ++i) {
    RolledLoop loop;
    if (!rolled(ir, i, roots, live, hoisted, users, loop)) continue;
    bool overlaps = false;
    for (NodeId n : loop.region) overlaps |= taken[n] != 0;
    if (overlaps) continue;
    for (NodeId n : loop.region) taken[n] = 1;
    out.push_back(std::move(loop));
  }
  return out;
}

}  // namespace sdf
