// sdfc trace: one pixel's march replayed on the CPU (render/cpu.h
// trace_pixel) as `sdfc render` plans it (render/frame.h), each step, the
// AO samples and shadow marches at its hit, then the lighting terms, with the scene's spans spelled FILE:LINE:COL.
#include <cstdio>
#include <string>

#include "commands.h"
#include "cpu.h"
#include "frame.h"
#include "render_cmd.h"

namespace sdf::driver {
namespace {

struct TraceArgs {
  std::string scene, pixel, size = "1280x720", quality;
  double time = 0;
  std::vector<std::string> sets;
  CameraArgs camera;
};

// --pixel X,Y: two plain decimal numbers (plain_count), inside the image.
std::pair<int, int> parse_pixel(const std::string& text, int w, int h) {
  std::string usage = "--pixel expects X,Y, two whole numbers (x from the left, y from the top, from 0), got '" + text + "'";
  size_t comma = text.find(',');
  if (comma == std::string::npos) throw UsageError{usage};
  auto number = [&](std::string_view part) {
    std::string why;
    std::optional<long> v = plain_count<long>(part, &why);
    if (!v) throw UsageError{usage + ": " + why};
    return *v;
  };
  long x = number(std::string_view(text).substr(0, comma)), y = number(std::string_view(text).substr(comma + 1));
  if (x >= w || y >= h)
    throw UsageError{"--pixel " + text + " is outside the " + std::to_string(w) + "x" + std::to_string(h) +
                     " image: x from 0 to " + std::to_string(w - 1) + ", y from 0 to " + std::to_string(h - 1)};
  return {static_cast<int>(x), static_cast<int>(y)};
}

}  // namespace


// trace_pixel names scene spans as "at bytes A..B"; the user reads them as
// FILE:LINE:COL and the expression's text.
std::string located(const Compilation& c, const std::string& trace) {
  std::string out;
  const std::string key = "at bytes ";
  size_t at = 0;
  for (size_t k; (k = trace.find(key, at)) != std::string::npos;) {
    out.append(trace, at, k - at);
    size_t a = k + key.size();
    char* end = nullptr;
    unsigned long begin = std::strtoul(trace.c_str() + a, &end, 10);
    unsigned long stop = (end[0] == '.' && end[1] == '.') ? std::strtoul(end + 2, &end, 10) : begin;
    // the span may lie in an imported file: its text, from its base
    size_t file = begin <= UINT32_MAX ? c.source->file_index(static_cast<uint32_t>(begin)) : 0;
    std::string_view text = c.source->file(file).text();
    size_t base = c.source->base(file);
    if (begin > stop || stop - base > text.size()) {
      out += key;
      at = a;
      continue;
    }
    std::string_view expr = text.substr(begin - base, std::min<size_t>(stop - begin, 40));
    out += "at " + terminal_text(c.source->location(static_cast<uint32_t>(begin))) + " '" +
           terminal_text(expr.substr(0, expr.find('\n'))) + "'";
    at = static_cast<size_t>(end - trace.c_str());
  }
  return out + trace.substr(at);
}

namespace {

int cmd_trace(const TraceArgs& a) {
  auto [w, h] = parse_size(a.size);
  auto [x, y] = parse_pixel(a.pixel, w, h);
  check_time(a.time);
  render::CameraChoice camera = parse_camera_flags(a.camera);
  std::vector<std::string> param_sets;
  render::KnobChoice knobs = parse_knob_args(a.quality, a.sets, param_sets);
  auto c = load(a.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  render::FrameRequest request{.width = w, .height = h, .time = a.time, .params = param_values(s, param_sets),
                               .knobs = knobs, .camera = camera, .aa = 1, .view = render::View::Shaded};
  check_camera(render::requested_settings(s, request, {.time = a.time, .params = request.params}).camera);
  // As render draws it: about the render's origin (relative.h), so
  // positions print relative to it.
  render::FramePlan plan = render::plan_frame(s, request);
  if (plan.framing) std::fprintf(stderr, "sdfc: %s\n", plan.framing->how.c_str());
  std::string trace = render::trace_pixel(plan.drawn, plan.drawn_settings(plan.first), plan.inputs(a.time), w, h, x, y);
  if (plan.origin != render::Vec3{0, 0, 0})
    trace = "positions relative to the render's origin " + render::format_vec(plan.origin) + " (near the eye)\n" + trace;
  return write_output("-", located(*c, trace)) ? kOk : kInputError;
}


}  // namespace

Command add_trace_command(CLI::App& app) {
  auto a = std::make_shared<TraceArgs>();
  TraceArgs& ta = *a;
  auto* trace = app.add_subcommand("trace", "Replay one pixel's march on the CPU: each step, its AO samples and shadow rays, then the lighting terms");
  trace->add_option("SCENE", ta.scene, "the .sdf file ('-' for standard input)")->required();
  trace->add_option("--pixel", ta.pixel, "X,Y: the pixel, x from the left and y from the top, from 0")->required();
  trace->add_option("--size", ta.size, "WIDTHxHEIGHT of the image the pixel belongs to")->capture_default_str();
  trace->add_option("--time", ta.time, "the time t")->transform(number_flag())->capture_default_str();
  trace->add_option("--set", ta.sets, kSetHelp);
  trace->add_option("--quality", ta.quality, kQualityHelp);
  add_camera_flags(trace, ta.camera);
  add_import_flag(trace);
  return {trace, [a] { return cmd_trace(*a); }};
}

}  // namespace sdf::driver
