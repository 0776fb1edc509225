#include "audit_cmd.h"

#include <cstdio>

#include "audit.h"
#include "commands.h"
#include "framing.h"
#include "render_cmd.h"
#include "driver.h"
#include "instancing.h"
#include "ir_dump.h"
#include "output.h"
#include "shader.h"
#include "step_bounds.h"

namespace sdf::driver {
namespace {

FrameInputs inputs(const Scene& s, double time, const std::vector<std::string>& sets) {
  return FrameInputs{.time = time, .params = param_values(s, sets)};
}

// E0560 at the scene's render.lipschitz entry: the hunted pair, and the
// smallest setting it leaves sound.
void report_setting(const Compilation& c, const render::Audit& a) {
  const Root* entry = c.scene->find_root("render.lipschitz");
  std::string bound = number_text(a.setting);
  if (a.step_scale != 1) bound += " (with step_scale " + number_text(a.step_scale) + ": d / " + number_text(a.setting_bound()) + ")";
  Diagnostic d{.id = DiagId::E0560,
               .span = entry ? entry->span : Span{},
               .message = "render.lipschitz = " + bound + " is below a difference quotient of the distance, " +
                          render::measured_text(a.hunted.value) + ", at " + render::format_vec(a.hunted.at()) +
                          ": steps d / L can pass through the surface there"};
  double least = std::ceil(a.hunted.value * a.step_scale * 1000) / 1000;
  d.help = "set it to at least " + number_text(least) +
           " (the audit finds a lower bound of the field's constant, so leave a margin), or remove it to step by the "
           "derived bounds";
  std::fputs(render_diagnostic(*c.source, d, colour_stderr()).c_str(), stderr);
}

}  // namespace

int cmd_audit(const AuditArgs& args) {
  check_time(args.time);
  if (args.samples < 1 || args.samples > 10000000) throw UsageError{"--samples must be from 1 to 10000000"};
  if (args.half > 1e30) throw UsageError{"--half must be above 0 and at most 1e30"};
  auto c = load(args.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  render::Audit a = render::audit_scene(s, inputs(s, args.time, args.sets), args.samples, args.half);
  if (!write_output("-", render::audit_text(a))) return kInputError;
  if (a.setting_too_low()) report_setting(*c, a);
  if (a.exceeded()) return kInternal;
  return a.setting_too_low() ? kInputError : kOk;
}

int cmd_dump_lipschitz(const std::string& path, double half) {
  auto c = load(path);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  FrameInputs in = inputs(s, 0, {});
  render::AuditBounds box = render::audit_bounds(s, in, half);
  Lipschitz l = lipschitz(s.ir, box.box().with_params(in.params));
  std::string out = "# bounds over " + render::format_vec(box.lo) + " .. " + render::format_vec(box.hi) + "\n";
  out += dump_lipschitz(s.ir, l, s.param_names());
  for (const Root& r : s.roots) {
    if (!s.is_field(r)) continue;
    NodeId n = r.nodes[0];
    out += "root " + r.name + " %" + std::to_string(n) + " L <= " + number_text(l.bound(n)) + " " +
           exactness_name(l.cls[n]) + "\n";
  }
  // As a render bounds the parts, with the box's half-diagonal as its reach.
  double reach = 0;
  for (size_t i = 0; i < 3; ++i) reach = std::max({reach, std::fabs(box.lo[i]), std::fabs(box.hi[i])});
  render::StepReport report;
  render::bounded_scene(s, render::RenderSettings{}, in, reach, &report);
  for (const std::string& line : render::step_report_lines(report)) out += "# " + line + "\n";
  return write_output("-", located(*c, out)) ? kOk : kInputError;
}

// The instanced groups of the distance's union as `sdfc glsl` writes them
// (the render's default loop budget): templates, member boxes, grids.
int cmd_dump_bounds(const std::string& path) {
  auto c = load(path);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  render::RenderSettings settings;
  InstancePlan plan = plan_instancing(s, {.list_budget = render::instance_list_budget(settings, &s)});
  return write_output("-", dump_instancing(s, plan)) ? kOk : kInputError;
}

Command add_audit_command(CLI::App& app) {
  auto a = std::make_shared<AuditArgs>();
  auto* aud = app.add_subcommand("audit", "Sample and hunt the distance's gradient over the scene's bounds against its derived Lipschitz bound and the scene's render.lipschitz");
  aud->add_option("SCENE", a->scene, "the .sdf file ('-' for standard input)")->required();
  aud->add_option("--time", a->time, "the time t")->transform(number_flag())->capture_default_str();
  aud->add_option("--set", a->sets, "set a param: NAME=VALUE (repeatable)");
  aud->add_option("--samples", a->samples, "how many points to sample")->transform(count_flag())->capture_default_str();
  aud->add_option("--half", a->half, "sample the cube [-H, H]^3 (default: the scene's finite part, widened by a quarter)")
      ->transform(number_flag(true));
  add_import_flag(aud);
  return {aud, [a] { return cmd_audit(*a); }};
}

}  // namespace sdf::driver
