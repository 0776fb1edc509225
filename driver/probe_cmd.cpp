// sdfc probe: the scene's distance at points computed by the GPU shader
// (runtime/gl_draw.h probe), printed as `sdfc eval` prints the
// interpreter's.
#include <cstdio>
#include <string>

#include "commands.h"
#include "gl_draw.h"
#include "host_uniforms.h"
#include "render_cmd.h"
#include "shader.h"

namespace sdf::driver {
namespace {

struct ProbeArgs {
  EvalArgs points;
  bool gradient = false, verbose = false;
  std::string backend = "auto";
  size_t shader_budget = kHardInlinedLines;
};

// The host's uniform values for one frame (host_uniforms.h); settings are
// the renderer's.
std::vector<UniformValue> uniforms(const Scene& scene, const GlslShader& frag, const std::vector<double>& values,
                                   double time, const render::RenderSettings* settings = nullptr) {
  FrameInputs in{.time = time, .params = values};
  if (settings) in.setting = [settings](const UniformDecl& d) { return render::setting_value(*settings, d); };
  return host_uniforms(frag.interface, scene, in);
}

int cmd_probe(const ProbeArgs& a) {
  check_point_source(a.points);
  check_time(a.points.time);
  gl::Backend backend = parse_backend(a.backend);
  auto c = load(a.points.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  std::vector<double> values = param_values(s, a.points.sets);
  auto pts = gather_points<float>(a.points);
  if (!pts) return kInputError;
  GlslShader frag = emit_fragment(s, gl::probe_main(a.gradient), {.scene_name = base_name(a.points.scene)});
  if (!within_budget(s, frag, a.shader_budget, ShaderUse::Compiled)) return kInputError;
  std::string vert = emit_vertex();
  if (!validated(frag.source, ShaderStage::Fragment) || !validated(vert, ShaderStage::Vertex)) return kInternal;
  auto ctx = open_gl(backend, a.verbose);
  if (!ctx) return kNoGl;
  std::vector<float> xyz;
  xyz.reserve(pts->size() * 3);
  for (size_t i = 0; i < pts->size(); ++i) xyz.insert(xyz.end(), {pts->x[i], pts->y[i], pts->z[i]});
  std::string log;
  int channels = a.gradient ? 4 : 1;
  std::vector<UniformValue> host = uniforms(s, frag, values, a.points.time);
  auto d = gl::probe(*ctx, vert, {frag.source, frag.interface, host}, xyz, channels, log);
  if (!d) {
    report_driver_log(*c, s, frag, log);
    return kInternal;
  }
  std::string out;
  out.reserve(d->size() * 16);
  for (size_t i = 0; i < d->size(); i += static_cast<size_t>(channels)) {
    for (int k = 0; k < channels; ++k) {
      format_distance((*d)[i + static_cast<size_t>(k)], out);
      if (k + 1 < channels) out.back() = ' ';
    }
  }
  return write_output("-", out) ? kOk : kInputError;
}


}  // namespace

Command add_probe_command(CLI::App& app) {
  auto a = std::make_shared<ProbeArgs>();
  ProbeArgs& pa = *a;
  auto* prob = app.add_subcommand("probe", "Evaluate the scene's distance at points with the GPU shader");
  prob->add_option("SCENE", pa.points.scene, "the .sdf file ('-' for standard input)")->required();
  prob->add_option("--time", pa.points.time, "the time t")->transform(number_flag())->capture_default_str();
  prob->add_option("--set", pa.points.sets, "set a param: NAME=VALUE (repeatable)");
  prob->add_option("--at", pa.points.at, "points X,Y,Z (one or more)")->expected(1, -1);
  prob->add_option("--points", pa.points.points, "a file of points, three numbers per line ('-' for standard input)");
  prob->add_flag("--gradient", pa.gradient, "also print the central-difference gradient: D GX GY GZ per line");
  prob->add_option("--backend", pa.backend, "auto, egl-device, egl-surfaceless or osmesa")->capture_default_str();
  prob->add_flag("-v,--verbose", pa.verbose, "say which GL backend and renderer were used");
  add_shader_budget(prob, pa.shader_budget);
  add_import_flag(prob);
  return {prob, [a] { return cmd_probe(*a); }};
}

}  // namespace sdf::driver
