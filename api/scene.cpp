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

namespace {

// A Compiled holding one error of the call itself (no id, no place).
Compiled call_error(const std::string& file, const std::string& message) {
  Compiled out;
  out.diagnostics.push_back({.severity = Severity::Error, .id = "", .message = message, .file = file, .line = 0,
                             .column = 0, .rendered = file + ": error: " + message + "\n"});
  return out;
}

// The import rules of options for a main text found in folder (none: the
// text is no file's).
sdf::ImportOptions import_options(const CompileOptions& options, const std::optional<std::string>& folder) {
  sdf::ImportOptions o{.search_dirs = options.import_dirs, .reader = {}, .main_identity = {},
                       .main_has_folder = folder.has_value()};
  std::vector<std::string> roots = options.import_dirs;
  if (folder) roots.push_back(folder->empty() ? "." : *folder);
  switch (options.imports) {
    case Imports::Confined: o.reader = sdf::confined_import_reader(roots); break;
    case Imports::None: break;
    case Imports::Anywhere: o.reader = sdf::read_import; break;
  }
  return o;
}

Compiled compile_in(std::string_view text, const CompileOptions& options, const std::optional<std::string>& folder) {
  for (const std::string& dir : options.import_dirs)
    if (dir.find('\0') != std::string::npos) return call_error(options.name, "an import folder holds a NUL byte");
  sdf::CompileOptions o;
  o.imports = import_options(options, folder);
  if (folder) o.imports.main_identity = sdf::file_identity(options.name);
  return compiled_of(sdf::compile(options.name, std::string(text), o), options.name);
}

// The folder of a file's path as given ("" for the working directory's).
std::string folder_of(const std::string& path) {
  size_t slash = path.rfind('/');
  return slash == std::string::npos ? "" : slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

Compiled compile(std::string_view text, const CompileOptions& options) { return compile_in(text, options, std::nullopt); }

Compiled compile_file(const std::string& path, const std::vector<std::string>& import_dirs, Imports imports) {
  if (size_t nul = path.find('\0'); nul != std::string::npos)  // the system would open the path before the NUL
    return call_error(path.substr(0, nul) + "\\0...", "the path holds a NUL byte, so it names no file");
  std::string text, why;
  if (!sdf::read_input(path, sdf::CompileOptions{}.max_source_bytes, text, why))
    return call_error(path, "cannot read '" + path + "': " + why);
  return compile_in(text, {.name = path, .import_dirs = import_dirs, .imports = imports}, folder_of(path));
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
  // What `sdfc glsl` writes: the target drawn as sdfc render draws (1280x720).
  return sdf::render::emit_render_target(s, internal_target(target), {.scene_name = name});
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
