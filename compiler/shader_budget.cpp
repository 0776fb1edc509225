#include "shader_budget.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <string_view>
#include <vector>

namespace sdf {
namespace {

// The sdf_ helpers a piece of GLSL calls, once per call.
std::vector<std::string> helper_calls(std::string_view text) {
  std::vector<std::string> calls;
  for (size_t at = text.find("sdf_"); at != std::string_view::npos; at = text.find("sdf_", at + 1)) {
    if (at > 0 && (std::isalnum(static_cast<unsigned char>(text[at - 1])) || text[at - 1] == '_')) continue;
    size_t end = at;
    while (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) || text[end] == '_')) ++end;
    if (end < text.size() && text[end] == '(') calls.emplace_back(text.substr(at, end - at));
  }
  return calls;
}

// Each helper function's body, from the column-0 line "TYPE sdf_NAME(" to
// its closing "}" (or the end of a one-line definition).
std::map<std::string, std::string> helper_bodies(const std::string& src) {
  std::map<std::string, std::string> bodies;
  for (size_t at = 0; at < src.size();) {
    size_t eol = std::min(src.find('\n', at), src.size());
    std::string_view line(src.data() + at, eol - at);
    size_t name = line.find(" sdf_");
    size_t paren = line.find('(');
    if (name != std::string_view::npos && paren != std::string_view::npos && name < paren && line[0] != ' ' &&
        line.find('{') != std::string_view::npos) {
      size_t end = line.back() == '}' ? eol : src.find("\n}", eol);
      end = end == std::string::npos ? src.size() : end;
      bodies[std::string(line.substr(name + 1, paren - name - 1))] = src.substr(at + paren, end - at - paren);
      at = end;
    }
    at = std::min(src.find('\n', at), src.size()) + 1;
  }
  return bodies;
}

// Statements of a helper once inlined: its own, plus its calls' inlined.
size_t inlined_cost(const std::string& name, const std::map<std::string, std::string>& bodies,
                    std::map<std::string, size_t>& memo, int depth = 0) {
  auto known = memo.find(name);
  if (known != memo.end()) return known->second;
  auto body = bodies.find(name);
  if (body == bodies.end() || depth > 16) return 1;
  size_t cost = static_cast<size_t>(std::count(body->second.begin(), body->second.end(), ';'));
  for (const std::string& callee : helper_calls(body->second))
    if (callee != name) cost += inlined_cost(callee, bodies, memo, depth + 1);
  return memo[name] = cost;
}

}  // namespace

ShaderSize measure_shader(const Scene& scene, const GlslShader& shader) {
  ShaderSize s{.nodes = scene.ir.size(), .bytes = shader.source.size()};
  s.lines = static_cast<size_t>(std::count(shader.source.begin(), shader.source.end(), '\n'));
  s.map_calls = shader.map_calls;
  auto bodies = helper_bodies(shader.source);
  std::map<std::string, size_t> memo;
  size_t at = 0;
  for (int node : shader.line_node) {
    size_t eol = std::min(shader.source.find('\n', at), shader.source.size());
    if (node >= 0) {
      ++s.map_lines;
      ++s.inlined_lines;
      for (const std::string& callee : helper_calls(std::string_view(shader.source).substr(at, eol - at)))
        s.inlined_lines += inlined_cost(callee, bodies, memo);
    }
    at = eol + 1;
  }
  return s;
}

double estimated_compile_seconds(const ShaderSize& size) {
  return kBaseSeconds + kCoefficient * static_cast<double>(std::max<size_t>(1, size.map_calls)) *
                            std::pow(static_cast<double>(size.inlined_lines), kExponent);
}

double render_seconds_at(size_t inlined_lines) {
  return estimated_compile_seconds({.inlined_lines = inlined_lines, .map_calls = kRenderMapCalls});
}

BudgetCheck check_shader_budget(const ShaderSize& size, size_t hard_limit) {
  BudgetCheck c{.size = size, .estimate_s = estimated_compile_seconds(size), .hard_limit = hard_limit};
  if (hard_limit != 0 && c.estimate_s > render_seconds_at(hard_limit)) c.verdict = BudgetVerdict::OverHard;
  else if (c.estimate_s > render_seconds_at(kSoftInlinedLines)) c.verdict = BudgetVerdict::OverSoft;
  return c;
}

std::string describe_seconds(double s) {
  char buf[64];
  if (s < 90) std::snprintf(buf, sizeof buf, "%.2g s", s);
  else if (s < 90 * 60) std::snprintf(buf, sizeof buf, "%.2g minutes", s / 60);
  else std::snprintf(buf, sizeof buf, "%.2g hours", s / 3600);
  return buf;
}

std::string budget_warning(const BudgetCheck& c) {
  return "this shader has " + std::to_string(c.size.inlined_lines) + " lines (map() with its helpers inlined); llvmpipe takes about " +
         describe_seconds(c.estimate_s) + " to compile it";
}

std::string budget_error(const BudgetCheck& c) {
  return "the scene's shader is too large to compile in reasonable time: " + std::to_string(c.size.inlined_lines) +
         " lines (map() with its helpers inlined), estimated " + describe_seconds(c.estimate_s) + " on llvmpipe; the budget is " +
         std::to_string(c.hard_limit) + " lines, about " + describe_seconds(render_seconds_at(c.hard_limit)) +
         " in a render (--shader-budget to raise it, 0 for no limit)";
}

std::string compile_progress(const BudgetCheck& c) {
  return "compiling the shader: " + std::to_string(c.size.inlined_lines) + " lines, about " +
         describe_seconds(c.estimate_s) + " on llvmpipe ...";
}

}  // namespace sdf
