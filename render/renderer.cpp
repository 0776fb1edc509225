#include "renderer.h"

#include <chrono>
#include <cstdio>

#include "glsl_validate.h"

namespace sdf::render {

void Renderer::fail(FrameFailure::Kind kind, std::string message) {
  failure_ = {.kind = kind, .message = std::move(message)};
}

std::optional<Image> Renderer::draw_view(const RenderSettings& world, View view, const FrameInputs& in) {
  RenderSettings v = world;
  v.view = view;
  v.aa = 1;
  return draw(v, in);
}

std::optional<RenderStats> Renderer::stats(const RenderSettings& world, const FrameInputs& in) {
  std::optional<Image> img = draw_view(world, View::Stats, in);
  if (!img) return std::nullopt;
  return stats_of(img->rgba);
}

// ---- GL

GlRenderer::GlRenderer(const FramePlan& plan, RendererOptions options)
    : plan_(plan), o_(std::move(options)), vertex_(emit_vertex()) {}

void GlRenderer::say(const std::string& line) const {
  if (o_.say) o_.say(line);
}

bool GlRenderer::prepare(const RenderSettings& world) {
  Program& p = program(plan_.drawn_settings(world), o_.shader_budget);
  failure_ = p.failure;
  return p.failure.kind == FrameFailure::Kind::None;
}

// Programs by their compile-time settings: the main's text and defines.
// The budget is checked for the prepared program only (the stats view's
// is the same map()).
GlRenderer::Program& GlRenderer::program(const RenderSettings& drawn, size_t budget) {
  ShaderMain main = march_main(drawn, plan_.drawn);
  std::string key = shader_key(main);
  auto it = programs_.find(key);
  if (it != programs_.end()) return it->second;
  Program& p = programs_[key];
  p.view = view_name(drawn.view);
  p.shader = frame_shader(plan_, drawn, o_.scene_name, &instancing(instance_list_budget(drawn, &plan_.drawn)));
  check(p, budget);
  return p;
}

// The instancing of the drawn scene's large unions within a loop budget
// (shader.h), made once per budget.
const InstancePlan& GlRenderer::instancing(uint32_t budget) {
  auto it = instancing_.find(budget);
  if (it != instancing_.end()) return it->second;
  InstancePlan& p = instancing_[budget] = drawn_instancing(plan_.drawn, {.list_budget = budget});
  if (o_.verbose)
    for (const std::string& n : p.notes) say(n);
  return p;
}

// The shader budget (over the hard limit a refusal), then glslang.
void GlRenderer::check(Program& p, size_t budget) const {
  const GlslShader& frag = p.shader.frag;
  if (budget) {
    BudgetCheck b = check_shader_budget(measure_shader(plan_.drawn, frag), budget);
    if (b.verdict == BudgetVerdict::OverHard) {
      p.failure = {.kind = FrameFailure::Kind::OverBudget, .message = "error: " + budget_error(b)};
      return;
    }
    if (b.verdict == BudgetVerdict::OverSoft) say("warning: " + budget_warning(b));
    if (b.estimate_s > kProgressSeconds) say(compile_progress(b));
  }
  for (auto [text, stage] : {std::pair{&frag.source, ShaderStage::Fragment}, std::pair{&vertex_, ShaderStage::Vertex}}) {
    GlslCheck c = validate_glsl(*text, stage);
    if (c.ok) continue;
    p.failure = {.kind = FrameFailure::Kind::Rejected,
                 .message = "internal compiler error: glslang rejected the generated shader:\n" + c.log};
    return;
  }
}

void GlRenderer::link(Program& p) {
  std::string log;
  auto t0 = std::chrono::steady_clock::now();
  p.drawer = std::make_unique<gl::Drawer>(*ctx_, vertex_, p.shader.frag.source, log);
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (p.drawer->ok()) {
    if (!o_.verbose) return;
    char buf[160];
    std::snprintf(buf, sizeof buf, "GL program %zu compiled and linked (%s view, %zu bytes) in %.1f ms", ++linked_,
                  p.view.c_str(), p.shader.frag.source.size(), ms);
    say(buf);
    return;
  }
  p.failure = {.kind = FrameFailure::Kind::Rejected,
               .message = "internal compiler error: the GL driver rejected the generated shader:\n" + log,
               .driver_log = log, .shader = &p.shader.frag};
}

std::optional<Image> GlRenderer::draw(const RenderSettings& world, const FrameInputs& in) {
  RenderSettings s = plan_.drawn_settings(world);
  Program& p = program(s, 0);
  if (p.failure.kind == FrameFailure::Kind::None && !p.drawer) link(p);
  failure_ = p.failure;
  if (failure_.kind != FrameFailure::Kind::None) return std::nullopt;
  FrameInputs f = in;
  f.setting = [&s](const UniformDecl& d) { return setting_value(s, d); };
  std::vector<UniformValue> values = host_uniforms(p.shader.frag.interface, plan_.drawn, f);
  std::string log;
  auto img = p.drawer->render(p.shader.frag.interface, values,
                              {.width = plan_.request.width, .height = plan_.request.height, .tile = o_.tile, .cancel = o_.cancel},
                              log);
  if (img) return img;
  if (o_.cancel && o_.cancel->requested.load()) fail(FrameFailure::Kind::Cancelled);
  else
    failure_ = {.kind = FrameFailure::Kind::Rejected,
                .message = "internal compiler error: the GL driver rejected the generated shader:\n" + log,
                .driver_log = log, .shader = &p.shader.frag};
  return std::nullopt;
}

// ---- CPU

std::optional<Image> CpuRenderer::draw(const RenderSettings& world, const FrameInputs& in) {
  CpuCounters mine;
  CpuOptions co{.width = plan_.request.width, .height = plan_.request.height, .threads = o_.threads, .cancel = o_.cancel,
                .counters = o_.counters ? o_.counters : &mine, .prune = o_.prune, .prune_from = o_.prune_from, .rays = o_.rays};
  auto img = render_cpu(plan_.drawn, plan_.drawn_settings(world), in, co);
  if (!img) {
    fail(FrameFailure::Kind::Cancelled);  // nullopt only when cancelled
    return img;
  }
  failure_ = {};
  if (o_.verbose && o_.say) o_.say(pruning_line(*co.counters));
  return img;
}

std::string CpuRenderer::pruning_line(const CpuCounters& k) {
  auto n = [](uint64_t v) {
    std::string s = std::to_string(v);
    for (size_t i = s.size(); i > 3; i -= 3) s.insert(i - 3, ",");
    return s;
  };
  if (k.cells == 0) return "cpu: no pruning: the distance's " + n(k.full_tape) + " instructions run at every point";
  double skipped = k.full_instructions ? 100.0 * (1.0 - double(k.instructions) / double(k.full_instructions)) : 0;
  char pct[32];
  std::snprintf(pct, sizeof pct, "%.1f", skipped);
  return "cpu: pruning skipped " + std::string(pct) + "% of the distance's instructions (" + n(k.cells) + " cells, tapes of " +
         n(k.shortest_tape) + "-" + n(k.longest_tape) + " of " + n(k.full_tape) + " instructions)";
}

}  // namespace sdf::render
