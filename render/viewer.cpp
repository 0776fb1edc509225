#include "viewer.h"

#include <cmath>
#include <cstdio>

#include "escape.h"
#include "frame.h"
#include "targets.h"
#include "viewer_templates.h"

namespace sdf::render {
namespace {

// The size the scene is drawn for: sdfc render's default. The framing's
// aspect and the fbm detail (detail.h) are chosen for it.
constexpr int kPageWidth = 1280, kPageHeight = 720;

// A number as JSON: enough digits to give back the same double (17) or the
// same float (9); null for a value that is not finite (JSON has none).
std::string json_number(double v, int digits = 17) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

template <class Range>
std::string json_array(const Range& values, int digits = 17) {
  std::string out = "[";
  for (const auto& v : values) out += (out.size() > 1 ? "," : "") + json_number(static_cast<double>(v), digits);
  return out + "]";
}

const char* source_name(UniformSource s) {
  switch (s) {
    case UniformSource::Resolution: return "resolution";
    case UniformSource::Time: return "time";
    case UniformSource::Param: return "param";
    case UniformSource::Root: return "root";
    case UniformSource::Hoisted: return "hoisted";
    case UniformSource::Points: return "points";
    case UniformSource::Setting: return "setting";
    case UniformSource::Table: return "table";
  }
  return "?";
}

// One uniform of a view: its declaration joined with its default value.
std::string json_uniform(const UniformDecl& d, const std::vector<UniformValue>& defaults) {
  std::string out = "{\"name\":" + json_string(d.name) + ",\"type\":" + json_string(d.type) +
                    ",\"source\":\"" + source_name(d.source) + "\",\"index\":" + std::to_string(d.index);
  for (const UniformValue& v : defaults) {
    if (v.name != d.name) continue;
    std::vector<float> comps(v.v.begin(), v.v.begin() + v.size);
    out += ",\"int\":" + std::string(v.integer ? "true" : "false") + ",\"value\":" + json_array(comps, 9);
  }
  return out + "}";
}

std::string json_view(View view, const TargetShader& t) {
  std::string out = "{\"name\":" + json_string(view_name(view)) + ",\"source\":" + json_string(t.source) +
                    ",\"uniforms\":[";
  const std::vector<UniformDecl>& us = t.shader.interface.uniforms;
  for (size_t i = 0; i < us.size(); ++i) out += (i ? "," : "") + json_uniform(us[i], t.defaults);
  return out + "]}";
}

std::string json_params(const Scene& scene) {
  std::string out = "[";
  for (size_t i = 0; i < scene.params.size(); ++i) {
    const ParamInfo& p = scene.params[i];
    out += std::string(i ? "," : "") + "{\"name\":" + json_string(p.name) + ",\"value\":" + json_number(p.value) +
           ",\"lo\":" + json_number(p.lo) + ",\"hi\":" + json_number(p.hi) + "}";
  }
  return out + "]";
}

// The world camera and the origin the shader's positions are relative to.
std::string json_camera(const Camera& c, const Vec3& origin) {
  return "{\"eye\":" + json_array(c.eye) + ",\"target\":" + json_array(c.target) + ",\"up\":" + json_array(c.up) +
         ",\"fov\":" + json_number(c.fov) + ",\"origin\":" + json_array(origin) + "}";
}

// Every key in text replaced, left to right; nothing in `with` is searched.
void replace_all(std::string& text, std::string_view key, const std::string& with) {
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + with.size()))
    text.replace(at, key.size(), with);
}

}  // namespace

std::string viewer_page(const Scene& scene, const ViewerOptions& options) {
  // As sdfc render draws it at its default size: one plan (frame.h), a
  // target per view from it (targets.h).
  FramePlan plan = target_plan(scene, Target::Webgl2, {.width = kPageWidth, .height = kPageHeight});
  std::string data = "{\"name\":" + json_string(options.scene_name) + ",\"vertex\":" + json_string(target_vertex(Target::Webgl2)) +
                     ",\"views\":[";
  bool first = true;
  for (const ViewInfo& v : kViews) {  // the views the page offers (views.def's viewer column), a program each
    if (!v.viewer) continue;
    TargetShader t = emit_planned_target(plan, Target::Webgl2, {.scene_name = options.scene_name, .view = v.view});
    if (options.accept_shader && !options.accept_shader(plan.drawn, t)) return "";
    data += (first ? "" : ",") + json_view(v.view, t);
    first = false;
  }
  data += "],\"params\":" + json_params(scene) + ",\"camera\":" + json_camera(plan.first.camera, plan.origin) +
          ",\"time\":" + (scene.uses_time() ? "true" : "false") + "}";
  std::string page = viewer_templates::kViewer;
  replace_all(page, "<!--SDF_TITLE-->", html_text(options.scene_name));
  replace_all(page, "/*SDF_DATA*/null", data);
  return page;
}

}  // namespace sdf::render
