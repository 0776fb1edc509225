#include "glsl.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <cmath>
#include <map>
#include <string_view>

#include "escape.h"
#include "hoist.h"
#include "instancing.h"
#include "reroll.h"
#include "glsl_templates.h"  // generated from compiler/glsl/*.glsl and *.vert at configure time

namespace sdf {
namespace {

// The deepest an emitted expression nests one op in another (instanced_map's
// min of the spine's operands; an SSA line nests none).
constexpr size_t kMaxNesting = 64;

// The most texels one array of an embedded table holds (self-contained
// shaders): 64 KB, the largest private variable WebGL's translator (ANGLE)
// accepts.
constexpr size_t kEmbeddedChunk = 4096;
// Texels per source line of an embedded table.
constexpr size_t kTexelsPerLine = 4;

// The text between "//@helper NAME" and the next marker in helpers.glsl.
std::string helper(std::string_view name) {
  std::string_view all = glsl_templates::kHelpers;
  std::string marker = "//@helper " + std::string(name) + "\n";
  size_t begin = all.find(marker);
  if (begin == std::string_view::npos) return {};
  begin += marker.size();
  size_t end = all.find("//@", begin);
  return std::string(all.substr(begin, end - begin));
}

std::string glsl_type(Type t) {
  switch (t) {
    case Type::Float: return "float";
    case Type::Vec2: return "vec2";
    case Type::Vec3: return "vec3";
    case Type::Error: case Type::Bool: break;  // no root is a condition (the checker makes none)
  }
  return "float";
}

std::string dotted_to_ident(std::string s) {
  for (char& c : s)
    if (c == '.') c = '_';
  return s;
}

class Emitter {
 public:
  Emitter(const Scene& s, const ShaderMain& m, const GlslOptions& o) : s_(s), m_(m), o_(o) {}

  GlslShader run() {
    out_.map_calls = m_.map_calls;
    hoist();
    plan_loops();
    header();
    helpers();
    for (size_t i = 0; i < s_.roots.size(); ++i) {
      const Root& r = s_.roots[i];
      out_.interface.root_functions.push_back(emitted(i) ? root_function_name(r.name) : "");
      if (!emitted(i)) continue;
      if (i == 0 && instanced()) instanced_map(r);
      else function(r);
    }
    main_part();
    return std::move(out_);
  }

 private:
  bool read(const Root& r) const { return std::find(m_.roots.begin(), m_.roots.end(), r.name) != m_.roots.end(); }
  // Root i gets a function: the distance, and the field roots the main reads
  // (self-contained: every root it reads).
  bool emitted(size_t i) const {
    if (i == 0) return m_.reads_distance;
    return read(s_.roots[i]) && (s_.is_field(s_.roots[i]) || o_.self_contained);
  }

  // The hoisted nodes of the functions this shader holds (hoist.h).
  void hoist() {
    std::vector<NodeId> fields;
    for (size_t i = 0; i < s_.roots.size(); ++i) {
      const Root& r = s_.roots[i];
      if (emitted(i)) fields.insert(fields.end(), r.nodes.begin(), r.nodes.begin() + r.size());
    }
    if (!o_.self_contained) hoisted_ = hoisted_nodes(s_.ir, fields);
    is_hoisted_.assign(s_.ir.size(), 0);
    hoisted_ordinal_.assign(s_.ir.size(), 0);
    for (size_t k = 0; k < hoisted_.size(); ++k) {
      is_hoisted_[hoisted_[k]] = 1;
      hoisted_ordinal_[hoisted_[k]] = static_cast<uint32_t>(k);
    }
    live_ = per_point_nodes(s_.ir, fields, hoisted_);
    mark_chains();
  }

  // The family of an op that drivers reassociate: products, or sums.
  static int chain_family(Op op) { return op == Op::Mul ? 1 : (op == Op::Add || op == Op::Sub) ? 2 : 0; }

  // precise_[i]: node i is a link of a chain of products or of sums (an
  // operand or a user of the same family), which GLSL lets a driver regroup
  // and Mesa does ((a*b)*c as a*(b*c)); `precise` holds it to the order the
  // interpreter computes in.
  void mark_chains() {
    precise_.assign(s_.ir.size(), 0);
    if (!o_.precise) return;
    for (size_t i = 0; i < s_.ir.size(); ++i) {
      const Node& n = s_.ir.node(static_cast<NodeId>(i));
      int f = chain_family(n.op);
      if (f == 0) continue;
      for (NodeId o : {n.a, n.b})
        if (chain_family(s_.ir.node(o).op) == f && live_[o] && !is_hoisted_[o]) precise_[i] = precise_[o] = 1;
    }
  }
  // "float " or "precise float " for the line that defines node id.
  std::string float_of(NodeId id) const { return precise_[id] ? "precise float " : "float "; }

  // Whether the emitted functions read param i (live_ marks the leaves
  // that per-point code reads): a uniform only for those.
  bool param_read(size_t i) const {
    for (size_t k = 0; k < live_.size(); ++k) {
      const Node& n = s_.ir.node(static_cast<NodeId>(k));
      if (live_[k] && !is_hoisted_[k] && n.op == Op::Param && static_cast<size_t>(n.value) == i) return true;
    }
    return false;
  }

  void line(const std::string& text, int node = -1) {
    out_.source += text;
    out_.source += '\n';
    out_.line_node.push_back(node);
  }
  void lines(std::string_view text) {
    size_t pos = 0;
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      line(std::string(text.substr(pos, end - pos)));
      pos = end + 1;
    }
  }
  void uniform(UniformDecl u) {
    UniformSpelling how = o_.spell_uniform ? o_.spell_uniform(u) : UniformSpelling{};
    std::string comment = u.comment.empty() ? "" : "  // " + u.comment;
    switch (how.form) {
      case UniformForm::Loose: line("uniform " + u.type + " " + u.name + ";" + comment); break;
      case UniformForm::Block: block_.push_back("  " + u.type + " " + u.name + ";" + comment); break;
      case UniformForm::Const: line("const " + u.type + " " + u.name + " = " + how.value + ";" + comment); break;
      case UniformForm::Omitted: break;
    }
    out_.interface.uniforms.push_back(std::move(u));
  }

  // The Block uniforms so far as one block (GlslOptions::block).
  void flush_block() {
    if (block_.empty()) return;
    line(o_.block + " {");
    for (const std::string& m : block_) line(m);
    line("};");
    block_.clear();
  }

  // Whether an emitted function reads t per point.
  bool reads_time() const {
    for (size_t k = 0; k < live_.size(); ++k)
      if (live_[k] && !is_hoisted_[k] && s_.ir.node(static_cast<NodeId>(k)).op == Op::Time) return true;
    return false;
  }

  void header() {
    if (!o_.version.empty()) line(o_.version);
    for (const std::string& p : o_.preamble) line(p);
    line("// Generated by sdfc " SDFC_VERSION " from " + glsl_comment_text(o_.scene_name) + ". Do not edit.");
    if (o_.declare_unused_inputs || o_.main_part)
      uniform({.name = "iResolution", .type = "vec3", .source = UniformSource::Resolution});
    if (o_.declare_unused_inputs || o_.main_part || reads_time())
      uniform({.name = "iTime", .type = "float", .source = UniformSource::Time});
    for (size_t i = 0; i < s_.params.size(); ++i) {
      const ParamInfo& p = s_.params[i];
      if (!param_read(i)) continue;
      uniform({.name = param_uniform_name(p.name),
               .type = "float",
               .source = UniformSource::Param,
               .index = static_cast<uint32_t>(i),
               .comment = "param " + p.name + " = " + number_text(p.value) + " in [" + number_text(p.lo) + ", " +
                          number_text(p.hi) + "]"});
    }
    for (size_t i = 1; i < s_.roots.size(); ++i) {
      const Root& r = s_.roots[i];
      if (!read(r) || s_.is_field(r) || o_.self_contained) continue;
      uniform({.name = root_uniform_name(r.name),
               .type = glsl_type(r.type),
               .source = UniformSource::Root,
               .index = static_cast<uint32_t>(i),
               .comment = r.name + ", computed once per frame"});
    }
    for (NodeId h : hoisted_)
      uniform({.name = hoisted_uniform_name(hoisted_ordinal_[h]),
               .type = "float",
               .source = UniformSource::Hoisted,
               .index = h,
               .comment = std::string(op_info(s_.ir.node(h).op).name) + " of t and params, once per frame in double"});
    if (instanced() && !o_.self_contained)
      for (size_t k = 0; k < o_.instancing->groups.size(); ++k) table(k);
    loop_table();
    if (!block_.empty() && o_.main_part) {
      for (const UniformDecl& u : m_.uniforms) uniform(u);
      main_uniforms_written_ = true;
    }
    flush_block();
    if (!o_.output.empty()) line(o_.output);
  }

  bool instanced() const { return o_.instancing && o_.instancing->active(); }

  // The texture of group k (instancing.h instance_table) and its uniform.
  void table(size_t k) {
    std::vector<float> data = instance_table(o_.instancing->groups[k]);
    int rows = static_cast<int>(data.size() / 4 / kTableWidth);
    out_.interface.tables.push_back({.width = kTableWidth, .height = rows, .rgba = std::move(data)});
    uniform({.name = "sdf_data_" + std::to_string(k),
             .type = "sampler2D",
             .source = UniformSource::Table,
             .index = static_cast<uint32_t>(k),
             .comment = "group " + std::to_string(k) + ": cells, lists, members' constants"});
  }

  // The main's part, after a marker line: its defines, its uniforms, its text.
  void main_part() {
    if (!o_.main_part) return;
    line("");
    line(main_marker(m_.name));
    for (const std::string& d : m_.defines) line("#define " + d);
    if (!main_uniforms_written_)
      for (const UniformDecl& u : m_.uniforms) uniform(u);
    flush_block();
    lines(m_.text);
  }

  // Only the helpers of the ops the emitted functions compute per point.
  void helpers() {
    bool used[kOpCount] = {};
    for (size_t k = 0; k < live_.size(); ++k)
      if (live_[k] && !is_hoisted_[k]) used[static_cast<int>(s_.ir.node(static_cast<NodeId>(k)).op)] = true;
    if (used[static_cast<int>(Op::Corner)]) used[static_cast<int>(Op::Noise)] = true;  // sdf_noise_corner calls its sdf_corner
    for (int i = 0; i < kOpCount; ++i) {
      const char* g = kOpInfo[i].glsl;
      if (!used[i] || !g) continue;
      std::string_view spelling = g;
      if (spelling.rfind("sdf_", 0) != 0) continue;
      std::string name(spelling.substr(0, spelling.find('(')));
      line("");
      lines(helper(name));
    }
  }

  std::string operand(NodeId id) const {
    if (is_hoisted_[id]) return hoisted_uniform_name(hoisted_ordinal_[id]);
    const Node& n = s_.ir.node(id);
    switch (n.op) {
      case Op::Const: return glsl_float(n.value);
      case Op::X: return "p.x";
      case Op::Y: return "p.y";
      case Op::Z: return "p.z";
      case Op::Time: return "iTime";
      case Op::Param: return param_uniform_name(s_.params[static_cast<size_t>(n.value)].name);
#define LEAF(name, str)
#define OP(name, str, arity, comm, glsl, expr, acc, ulps, abs_tol, domain, range, lip) case Op::name:
#include "ops.def"
#undef LEAF
#undef OP
        break;
    }
    return "v" + std::to_string(local_[id]);
  }

  // The SSA names are local to the function being emitted: v0, v1, ... in
  // the order its lines define them, so a node added to one function or to
  // the IR elsewhere renames nothing in another (golden diffs stay local).
  void begin_function() {
    local_.assign(s_.ir.size(), -1);
    next_local_ = 0;
    function_loops_ = 0;
  }
  // The name of a value the next line defines.
  std::string define(NodeId id) {
    local_[id] = next_local_++;
    return "v" + std::to_string(local_[id]);
  }

  std::string spell(const Node& n) const {
    return spell(n.op, {operand(n.a), operand(n.b), operand(n.c)});
  }
  static std::string spell(Op op, const std::array<std::string, 3>& ops) {
    std::string_view g = op_info(op).glsl;
    std::string out;
    for (size_t i = 0; i < g.size(); ++i) {
      if (g[i] == '$' && i + 1 < g.size() && g[i + 1] >= '0' && g[i + 1] <= '2') {
        out += ops[static_cast<size_t>(g[i + 1] - '0')];
        ++i;
      } else {
        out += g[i];
      }
    }
    return out;
  }

  // One SSA line per node that `roots` reach below their hoisted nodes
  // (uniforms), in id (topological) order, each tagged with its node; the
  // runs of trips that roll (reroll.h, planned for the function of root
  // `root`) as loops, right after the last node they read.
  void ssa_lines(const std::vector<NodeId>& roots, size_t root) {
    const auto& nodes = s_.ir.nodes();
    std::vector<char> live = per_point_nodes(s_.ir, roots, hoisted_);
    std::vector<int> in_loop(nodes.size(), -1);
    std::multimap<NodeId, size_t> after;  // loops by the node they follow
    for (size_t k = 0; k < loops_.size(); ++k) {
      if (loops_[k].root != root) continue;
      for (NodeId n : loops_[k].loop.region) in_loop[n] = static_cast<int>(k);
      after.emplace(loops_[k].loop.after, k);
    }
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (in_loop[i] < 0 && live[i] && !is_hoisted_[i] && !op_info(nodes[i].op).leaf)
        line("  " + float_of(static_cast<NodeId>(i)) + define(static_cast<NodeId>(i)) + " = " + spell(nodes[i]) + ";",
             static_cast<int>(i));
      for (auto [it, end] = after.equal_range(static_cast<NodeId>(i)); it != end; ++it) loop_lines(it->second);
    }
  }

  // The nodes the function of root i computes from.
  std::vector<NodeId> function_roots(size_t i) const {
    if (i == 0 && instanced()) return o_.instancing->rest;
    const Root& r = s_.roots[i];
    return std::vector<NodeId>(r.nodes.begin(), r.nodes.begin() + r.size());
  }

  // The matched runs large enough to roll, in every emitted function, while
  // they fit the loop budget (shared by the instanced groups' list loops);
  // their per-trip constants in one table, each trip's in ceil(K / 4) texels.
  void plan_loops() {
    if (o_.self_contained) return;  // the constants' table is a host input
    uint64_t budget = o_.loop_budget;
    if (instanced())
      for (const PlannedGroup& g : o_.instancing->groups) budget -= std::min<uint64_t>(budget, std::max<uint32_t>(1, g.grid.max_list));
    for (size_t i = 0; i < s_.roots.size(); ++i) {
      if (!emitted(i)) continue;
      std::vector<NodeId> roots = function_roots(i);
      for (RolledLoop& l : match_loops(s_.ir, roots, per_point_nodes(s_.ir, roots, hoisted_), is_hoisted_)) {
        if (l.trips * l.trip_nodes() < o_.roll_min_lines) continue;
        if (l.trips > budget) {
          ++out_.unrolled_for_budget;
          continue;
        }
        budget -= l.trips;
        out_.rolled_iterations += l.trips;
        loops_.push_back({.root = i, .texel = loop_table_.size() / 4, .loop = std::move(l)});
        const RolledLoop& r = loops_.back().loop;
        size_t texels = (r.constants.size() + 3) / 4;
        for (size_t t = 0; t < r.trips; ++t)
          for (size_t c = 0; c < 4 * texels; ++c)
            loop_table_.push_back(c < r.constants.size() ? static_cast<float>(r.constants[c].values[t]) : 0.0f);
      }
    }
  }

  // The table of the rolled loops' constants and its uniform (after the
  // instanced groups' tables).
  void loop_table() {
    if (loop_table_.empty()) return;
    std::vector<float> data = loop_table_;
    size_t row = 4 * static_cast<size_t>(kTableWidth);
    data.resize((data.size() + row - 1) / row * row, 0.0f);
    loop_table_index_ = out_.interface.tables.size();
    out_.interface.tables.push_back({.width = kTableWidth, .height = static_cast<int>(data.size() / row), .rgba = std::move(data)});
    uniform({.name = "sdf_loops",
             .type = "sampler2D",
             .source = UniformSource::Table,
             .index = static_cast<uint32_t>(loop_table_index_),
             .comment = "the rolled loops' per-trip constants"});
  }

  // Rolled run k: its state in variables, one trip as the loop's body
  // (tagged with the first trip's nodes) reading its per-trip constants
  // from the table, the results under the names the code after it reads.
  void loop_lines(size_t k) {
    const RolledLoop& l = loops_[k].loop;
    std::string L = std::to_string(function_loops_++), n = std::to_string(l.trips);
    size_t texels = (l.constants.size() + 3) / 4;
    std::map<std::pair<NodeId, int>, std::string> slot;
    for (size_t c = 0; c < l.constants.size(); ++c)
      slot[{l.constants[c].node, l.constants[c].operand}] = "k" + L + "_" + std::to_string(c / 4) + "." + "xyzw"[c % 4];
    auto state = [&](size_t j) { return "s" + L + "_" + std::to_string(j); };
    for (size_t j = 0; j < l.state_in.size(); ++j) line("  float " + state(j) + " = " + operand(l.state_in[j]) + ";");
    auto ref = [&](NodeId user, int op, NodeId id) -> std::string {
      if (auto it = slot.find({user, op}); it != slot.end()) return it->second;
      for (size_t j = 0; j < l.state_in.size(); ++j)
        if (l.state_in[j] == id) return state(j);
      if (auto at = std::lower_bound(l.body.begin(), l.body.end(), id); at != l.body.end() && *at == id)
        return "w" + std::to_string(at - l.body.begin());
      return operand(id);
    };
    line("  for (int i = 0; i < " + n + "; i++) {");
    for (size_t t = 0; t < texels; ++t) {
      std::string at = std::to_string(loops_[k].texel) + " + i * " + std::to_string(texels) + " + " + std::to_string(t);
      line("    vec4 k" + L + "_" + std::to_string(t) + " = " + fetch_from("sdf_loops", at) + ";");
    }
    for (size_t j = 0; j < l.body.size(); ++j) {
      NodeId b = l.body[j];
      const Node& nd = s_.ir.node(b);
      std::string value = spell(nd.op, {ref(b, 0, nd.a), ref(b, 1, nd.b), ref(b, 2, nd.c)});
      line("    " + float_of(b) + "w" + std::to_string(j) + " = " + value + ";", static_cast<int>(b));
    }
    for (size_t j = 0; j < l.state_in.size(); ++j) line("    " + state(j) + " = " + ref(Ir::kNoNode, -1, l.next[j]) + ";");
    line("  }");
    for (size_t j = 0; j < l.state_out.size(); ++j)
      if (l.state_out[j] != l.state_in[j])
        line("  float " + define(l.state_out[j]) + " = " + state(j) + ";", static_cast<int>(l.state_out[j]));
  }

  // One function over the nodes the root reaches below its hoisted nodes
  // (uniforms), in id (topological) order.
  void function(const Root& r) {
    line("");
    line(glsl_type(r.type) + " " + root_function_name(r.name) + "(vec3 p) {");
    begin_function();
    ssa_lines(std::vector<NodeId>(r.nodes.begin(), r.nodes.begin() + r.size()), static_cast<size_t>(&r - s_.roots.data()));
    std::string value;
    for (int k = 0; k < r.size(); ++k) value += (k ? ", " : "") + operand(r.nodes[static_cast<size_t>(k)]);
    line("  return " + (r.size() == 1 ? value : glsl_type(r.type) + "(" + value + ")") + ";");
    line("}");
  }

  // map() with the instanced groups' members gone: the spine's other
  // operands as straight-line code, then the min of them and each group's
  // function (instancing.h).
  void instanced_map(const Root& r) {
    const InstancePlan& plan = *o_.instancing;
    for (size_t k = 0; k < plan.groups.size(); ++k) group_functions(k);
    line("");
    line(glsl_type(r.type) + " " + root_function_name(r.name) + "(vec3 p) {");
    begin_function();
    ssa_lines(plan.rest, 0);
    std::vector<std::string> terms;
    for (NodeId n : plan.rest) terms.push_back(operand(n));
    for (size_t k = 0; k < plan.groups.size(); ++k) {
      std::string g = "g" + std::to_string(k);
      // tagged with a member, so the shader budget counts the group's inlined statements
      line("  float " + g + " = sdf_group_" + std::to_string(k) + "(p);", static_cast<int>(plan.groups[k].group.members[0]));
      terms.push_back(g);
    }
    line("  return " + min_of(terms) + ";");
    line("}");
  }

  // The min of terms, left to right, as one expression nested at most
  // kMaxNesting deep: each time that depth is reached, the min so far goes
  // into a statement of its own (float m0, m1, ...) and the next one starts
  // from it. glslang's parser has a bounded stack (bison's 10,000 entries):
  // a min nested some thousands deep is "memory exhausted".
  std::string min_of(const std::vector<std::string>& terms) {
    std::string value;
    size_t depth = 0, partials = 0;
    for (const std::string& t : terms) {
      if (depth == kMaxNesting) {
        std::string m = "m" + std::to_string(partials++);
        line("  float " + m + " = " + value + ";");
        value = m;
        depth = 1;
      }
      value = value.empty() ? t : "min(" + value + ", " + t + ")";
      ++depth;
    }
    return value;
  }

  // The texel at index `at` (an int expression) of group k's table: its
  // texture, or (self-contained) its embedded arrays.
  std::string fetch(size_t k, const std::string& at) const {
    if (o_.self_contained) return embedded_name(k) + "(" + at + ")";
    return fetch_from("sdf_data_" + std::to_string(k), at);
  }
  static std::string fetch_from(const std::string& table, const std::string& at) {
    return "texelFetch(" + table + ", ivec2((" + at + ") & " + std::to_string(kTableWidth - 1) + ", (" + at + ") >> " +
           std::to_string(static_cast<int>(std::log2(kTableWidth))) + "), 0)";
  }

  void group_functions(size_t k) {
    const PlannedGroup& g = o_.instancing->groups[k];
    if (o_.self_contained) embedded_table(k, g);
    member_function(k, g);
    group_function(k, g);
  }

  static std::string embedded_name(size_t k) { return "sdf_table_" + std::to_string(k); }

  // Self-contained: group k's table (instance_table without its padding)
  // as global arrays (glsl.h: not const) of at most kEmbeddedChunk texels,
  // the very floats the host would upload, and `vec4 sdf_table_K(int at)`,
  // texel `at` of them.
  void embedded_table(size_t k, const PlannedGroup& pg) {
    std::vector<float> data = instance_table(pg);
    size_t texels = table_layout(pg).texels;
    auto chunk = [&](size_t c) {
      return embedded_name(k) + "_" + std::to_string(c) + "[at" + (c ? " - " + std::to_string(c * kEmbeddedChunk) : "") + "]";
    };
    for (size_t begin = 0; begin < texels; begin += kEmbeddedChunk) {
      size_t end = std::min(begin + kEmbeddedChunk, texels);
      std::string n = std::to_string(end - begin), text;
      line("");
      line("vec4 " + embedded_name(k) + "_" + std::to_string(begin / kEmbeddedChunk) + "[" + n + "] = vec4[" + n + "](");
      for (size_t u = begin; u < end; ++u) {
        const float* v = &data[4 * u];
        text += " vec4(" + glsl_float(v[0]) + ", " + glsl_float(v[1]) + ", " + glsl_float(v[2]) + ", " + glsl_float(v[3]) + ")" +
                (u + 1 < end ? "," : "");
        if ((u - begin) % kTexelsPerLine == kTexelsPerLine - 1 || u + 1 == end) line(" " + text), text.clear();
      }
      line(");");
    }
    line("");
    line("vec4 " + embedded_name(k) + "(int at) {");
    size_t last = (texels - 1) / kEmbeddedChunk;
    for (size_t c = 0; c < last; ++c) line("  if (at < " + std::to_string((c + 1) * kEmbeddedChunk) + ") return " + chunk(c) + ";");
    line("  return " + chunk(last) + ";");
    line("}");
  }

  // float sdf_member_K(vec3 p, int i): the template with member i's slots.
  void member_function(size_t k, const PlannedGroup& pg) {
    const InstanceGroup& g = pg.group;
    std::string K = std::to_string(k);
    TableLayout t = table_layout(pg);
    line("");
    line("float sdf_member_" + K + "(vec3 p, int i) {");
    begin_function();
    // the code of the shared nodes (t, params): none where they are hoisted
    std::vector<NodeId> shared;
    for (const TemplateNode& n : g.nodes)
      if (n.shared != Ir::kNoNode) shared.push_back(n.shared);
    ssa_lines(shared, SIZE_MAX);
    line("  int at = " + std::to_string(t.members) + " + i * " + std::to_string(pg.texels_per_member) + ";");
    for (size_t s = 0; s < pg.texels_per_member; ++s)
      line("  vec4 s" + std::to_string(s) + " = " + fetch(k, "at + " + std::to_string(s)) + ";");
    std::vector<std::string> slot(g.slots);
    for (size_t s = 0, v = 0; s < g.slots; ++s) {
      if (g.uniform_slot[s]) slot[s] = glsl_float(g.value(0, s));
      else slot[s] = "s" + std::to_string(v / 4) + "." + "xyzw"[v % 4], ++v;
    }
    auto ref = [&](int i) -> std::string {
      if (i < 0) return "";
      const TemplateNode& n = g.nodes[static_cast<size_t>(i)];
      if (n.slot >= 0) return slot[static_cast<size_t>(n.slot)];
      if (n.shared != Ir::kNoNode) return operand(n.shared);
      if (n.op == Op::X || n.op == Op::Y || n.op == Op::Z) return n.op == Op::X ? "p.x" : n.op == Op::Y ? "p.y" : "p.z";
      return "t" + std::to_string(i);
    };
    for (size_t i = 0; i < g.nodes.size(); ++i) {
      const TemplateNode& n = g.nodes[i];
      if (n.slot >= 0 || n.shared != Ir::kNoNode || op_info(n.op).leaf) continue;
      line("  float t" + std::to_string(i) + " = " + spell(n.op, {ref(n.a), ref(n.b), ref(n.c)}) + ";");
    }
    line("  return " + ref(static_cast<int>(g.nodes.size()) - 1) + ";");
    line("}");
  }

  // float sdf_group_K(vec3 p): outside the grid the distance to it (at
  // least m), inside the min of the cell's floor and its listed members.
  void group_function(size_t k, const PlannedGroup& pg) {
    const Grid& gr = pg.grid;
    std::string K = std::to_string(k);
    TableLayout t = table_layout(pg);
    auto v3 = [](float a, float b, float c) { return "vec3(" + glsl_float(a) + ", " + glsl_float(b) + ", " + glsl_float(c) + ")"; };
    auto hi = [&](int a) { return static_cast<float>(gr.lo[a] + static_cast<float>(gr.dims[a]) * gr.cell); };
    line("");
    line("float sdf_group_" + K + "(vec3 p) {");
    line("  const vec3 lo = " + v3(gr.lo[0], gr.lo[1], gr.lo[2]) + ", hi = " + v3(hi(0), hi(1), hi(2)) + ";");
    line("  const ivec3 dims = ivec3(" + std::to_string(gr.dims[0]) + ", " + std::to_string(gr.dims[1]) + ", " +
         std::to_string(gr.dims[2]) + ");");
    // as grid.h grid_value: the cell is floor((p - lo) / cell) where that is in the grid
    line("  vec3 u = floor((p - lo) / " + glsl_float(gr.cell) + ");");
    line("  if (any(lessThan(u, vec3(0.0))) || any(greaterThanEqual(u, vec3(dims))))");
    line("    return max(" + glsl_float(gr.threshold) + ", length(max(max(lo - p, p - hi), 0.0)));");
    line("  ivec3 c = ivec3(u);");
    line("  int cell = c.x + dims.x * (c.y + dims.y * c.z);");
    line("  vec4 info = " + fetch(k, "cell") + ";");
    line("  int start = int(info.x), count = int(info.y);");
    line("  float d = info.z;");
    line("  for (int k = 0; k < " + std::to_string(std::max<uint32_t>(1, gr.max_list)) + "; k++) {");
    line("    if (k >= count) break;");
    line("    int j = start + k;");
    line("    int i = int(" + fetch(k, std::to_string(t.list) + " + (j >> 2)") + "[j & 3]);");
    line("    d = min(d, sdf_member_" + K + "(p, i));");
    line("  }");
    line("  return d;");
    line("}");
  }

  const Scene& s_;
  const ShaderMain& m_;
  const GlslOptions& o_;
  GlslShader out_;
  std::vector<NodeId> hoisted_;   // of the emitted field roots
  std::vector<char> is_hoisted_;  // by node id
  std::vector<uint32_t> hoisted_ordinal_;  // by node id: its place in hoisted_, for its uniform's name
  std::vector<int> local_;        // by node id: its SSA name's number in the function being emitted, or -1
  int next_local_ = 0;
  size_t function_loops_ = 0;     // the rolled loops written so far in the function being emitted
  std::vector<char> live_;        // by node id: what the emitted functions reach per point
  std::vector<char> precise_;     // by node id: a link of a chain the driver must not regroup (mark_chains)
  struct PlannedLoop {
    size_t root = 0;   // the function's root
    size_t texel = 0;  // its constants' first texel in the loop table
    RolledLoop loop;
  };
  std::vector<PlannedLoop> loops_;
  std::vector<float> loop_table_;  // RGBA texels of every rolled loop's constants
  size_t loop_table_index_ = 0;
  std::vector<std::string> block_;  // the Block uniforms' member lines, not yet written
  bool main_uniforms_written_ = false;  // in the block, with the scene's
};

}  // namespace

std::optional<Span> span_of_driver_log(const Scene& scene, const GlslShader& shader, const std::string& log) {
  // Mesa writes "0:12(34): error: ...", NVIDIA "0(12) : error ...".
  for (size_t at = 0; (at = log.find('0', at)) != std::string::npos; ++at) {
    if (at + 2 >= log.size() || (log[at + 1] != ':' && log[at + 1] != '(')) continue;
    if (at > 0 && std::isalnum(static_cast<unsigned char>(log[at - 1]))) continue;
    size_t line = std::strtoul(log.c_str() + at + 2, nullptr, 10);
    if (line == 0 || line > shader.line_node.size()) continue;
    int node = shader.line_node[line - 1];
    if (node < 0 || static_cast<size_t>(node) >= scene.node_span.size()) return std::nullopt;
    Span s = scene.node_span[static_cast<size_t>(node)];
    if (s.end == 0) return std::nullopt;
    return s;
  }
  return std::nullopt;
}

std::string glsl_float(double v) {
  auto f = static_cast<float>(v);
  char buf[48];
  auto r = std::to_chars(buf, buf + sizeof buf, f, std::chars_format::general, 9);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s[0] == '-' ? "(" + s + ")" : s;
}

GlslShader emit_fragment(const Scene& scene, const ShaderMain& main, const GlslOptions& options) {
  return Emitter(scene, main, options).run();
}

std::string emit_vertex() { return std::string(kGlslVersion) + "\n" + glsl_templates::kFullscreenVert; }

std::string main_marker(const std::string& main_name) { return "// ---- main: " + main_name + " ----"; }

std::string root_function_name(const std::string& root) {
  return root == "distance" ? "map" : "map_" + dotted_to_ident(root);
}
std::string root_uniform_name(const std::string& root) { return "r_" + dotted_to_ident(root); }
std::string param_uniform_name(const std::string& param) { return "u_" + param; }
std::string hoisted_uniform_name(uint32_t ordinal) { return "h_" + std::to_string(ordinal); }

const UniformDecl* ShaderInterface::find(UniformSource source, uint32_t index) const {
  for (const UniformDecl& u : uniforms)
    if (u.source == source && u.index == index) return &u;
  return nullptr;
}

const UniformDecl* ShaderInterface::find(const std::string& name) const {
  for (const UniformDecl& u : uniforms)
    if (u.name == name) return &u;
  return nullptr;
}

}  // namespace sdf
