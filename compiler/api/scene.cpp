// libsdfc: compile, evaluate and emit (include/sdfc/compile.h, eval.h,
// emit.h) over the compiler's stages. Every entry point turns the layers'
// results into the public structs; nothing internal crosses the API.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sdfc/emit.h"
#include "sdfc/eval.h"

#include "api_internal.h"
#include "glsl_validate.h"
#include "input.h"
#include "interp.h"
#include "targets.h"

namespace sdfc {

Scene::Scene(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
const std::vector<Param>& Scene::params() const { return impl_->params; }
const std::string& Scene::name() const { return impl_->name; }

const char* version() { return SDFC_VERSION; }

namespace {

Severity severity_of(sdf::Severity s) {
  switch (s) {
    case sdf::Severity::Error: return Severity::Error;
    case sdf::Severity::Warning: return Severity::Warning;
    case sdf::Severity::Note: return Severity::Note;
  }
  return Severity::Error;
}

Diagnostic diagnostic_of(const sdf::Source& src, const sdf::Diagnostic& d) {
  sdf::LineCol lc = src.line_col(d.span.begin);
  return {.severity = severity_of(d.severity()),
          .id = sdf::diag_info(d.id).code,
          .message = d.message,
          .file = src.file(src.file_index(d.span.begin)).name(),
          .line = static_cast<int>(lc.line),
          .column = static_cast<int>(lc.col),
          .rendered = sdf::render_diagnostic(src, d, false)};
}

Compiled compiled_of(sdf::Compilation c, std::string name) {
  Compiled out;
  for (const sdf::Diagnostic& d : c.diags.all()) out.diagnostics.push_back(diagnostic_of(*c.source, d));
  if (c.diags.has_errors() || !c.scene) return out;
  auto impl = std::make_shared<Scene::Impl>();
  for (const sdf::ParamInfo& p : c.scene->params) impl->params.push_back({.name = p.name, .value = p.value, .lo = p.lo, .hi = p.hi});
  impl->tape = sdf::make_tape(c.scene->ir, c.scene->distance());
  impl->name = std::move(name);
  impl->c = std::move(c);
  out.scene.emplace(std::move(impl));
  return out;
}

}  // namespace

Compiled compile(std::string_view text, const CompileOptions& options) {
  sdf::CompileOptions o;
  o.imports = {.search_dirs = options.import_dirs, .reader = sdf::read_import, .main_identity = sdf::file_identity(options.name)};
  return compiled_of(sdf::compile(options.name, std::string(text), o), options.name);
}

Compiled compile_file(const std::string& path, const std::vector<std::string>& import_dirs) {
  std::string text, why;
  if (!sdf::read_input(path, sdf::CompileOptions{}.max_source_bytes, text, why)) {
    Compiled out;
    out.diagnostics.push_back({.severity = Severity::Error, .id = "", .message = "cannot read '" + path + "': " + why,
                               .file = path, .line = 0, .column = 0, .rendered = path + ": error: cannot read it: " + why + "\n"});
    return out;
  }
  return compile(text, {.name = path, .import_dirs = import_dirs});
}

// ---- Frames.

std::string frame_values(const Scene& scene, const Frame& frame, std::vector<double>& values) {
  if (!std::isfinite(frame.time) || std::fabs(frame.time) > std::numeric_limits<float>::max())
    return "the time must be a finite number that fits a float";
  values.clear();
  for (const Param& p : scene.params()) values.push_back(p.value);
  for (const auto& [name, v] : frame.params) {
    size_t i = 0;
    while (i < values.size() && scene.params()[i].name != name) ++i;
    if (i == values.size()) return "the scene has no param '" + name + "'";
    const Param& p = scene.params()[i];
    if (!(v >= p.lo && v <= p.hi))
      return "param '" + name + "' = " + std::to_string(v) + " is out of its range [" + std::to_string(p.lo) + ", " +
             std::to_string(p.hi) + "]";
    values[i] = v;
  }
  return {};
}

// ---- Evaluation.

namespace {

// Points in blocks de-interleaved into x, y, z arrays for the interpreter.
template <class T>
Status evaluate_as(const Scene& scene, const T* xyz, size_t n, T* out, const Frame& frame) {
  std::vector<double> values;
  if (std::string why = frame_values(scene, frame, values); !why.empty()) return {why};
  sdf::Evaluator<T> ev(scene.impl().tape);
  ev.set_time(frame.time);
  for (size_t i = 0; i < values.size(); ++i) ev.set_param(i, values[i]);
  constexpr size_t kBlock = 4096;
  std::vector<T> x(kBlock), y(kBlock), z(kBlock);
  for (size_t at = 0; at < n; at += kBlock) {
    size_t m = std::min(kBlock, n - at);
    for (size_t i = 0; i < m; ++i) {
      x[i] = xyz[3 * (at + i)];
      y[i] = xyz[3 * (at + i) + 1];
      z[i] = xyz[3 * (at + i) + 2];
    }
    ev.eval(x.data(), y.data(), z.data(), m, out + at);
  }
  return {};
}

}  // namespace

Status evaluate(const Scene& scene, const float* xyz, size_t n, float* out, const Frame& frame) {
  return evaluate_as(scene, xyz, n, out, frame);
}
Status evaluate(const Scene& scene, const double* xyz, size_t n, double* out, const Frame& frame) {
  return evaluate_as(scene, xyz, n, out, frame);
}

// ---- Shader targets.

namespace {

sdf::render::Target internal_target(Target t) {
  switch (t) {
    case Target::Gl330: return sdf::render::Target::Gl330;
    case Target::Shadertoy: return sdf::render::Target::Shadertoy;
    case Target::Webgl2: return sdf::render::Target::Webgl2;
    case Target::Vulkan: return sdf::render::Target::Vulkan;
    case Target::Library: return sdf::render::Target::Library;
  }
  return sdf::render::Target::Gl330;
}

// The file name without its folders, as `sdfc glsl` names the scene.
std::string base_name(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

sdf::render::TargetShader of_target(const sdf::Scene& s, const std::string& name, Target target) {
  return sdf::render::emit_target(s, sdf::render::scene_settings(s), internal_target(target), {.scene_name = name});
}

}  // namespace

std::optional<Target> parse_target(std::string_view name) {
  for (Target t : {Target::Gl330, Target::Shadertoy, Target::Webgl2, Target::Vulkan, Target::Library})
    if (name == target_name(t)) return t;
  return std::nullopt;
}

const char* target_name(Target target) { return sdf::render::target_name(internal_target(target)); }

// Every target is checked by glslang for its own profile (targets.h
// validate_target: Shadertoy in its harness, the library with a stub main).
Shader emit(const Scene& scene, Target target) {
  const sdf::Scene& s = *scene.impl().c.scene;
  sdf::render::TargetShader t = of_target(s, base_name(scene.name()), target);
  if (sdf::GlslCheck check = sdf::render::validate_target(t); !check.ok)
    return {.error = "internal error: glslang rejected the generated shader:\n" + check.log};
  bool vertex = t.stage == sdf::ShaderStage::Vertex;
  Shader out{.error = {}, .source = std::move(t.source), .stage = vertex ? "vertex" : "fragment", .uniforms = {}};
  for (const sdf::UniformValue& u : t.defaults)
    out.uniforms.push_back({.name = u.name, .size = u.size, .integer = u.integer, .value = {u.v[0], u.v[1], u.v[2], u.v[3]}});
  return out;
}

Shader emit(const Scene& scene, std::string_view target) {
  if (std::optional<Target> t = parse_target(target)) return emit(scene, *t);
  return {.error = "unknown target '" + std::string(target) + "': gl330, shadertoy, webgl2, vulkan or library"};
}

}  // namespace sdfc
