#include "shader.h"

#include <cmath>

#include "render_templates.h"  // generated from runtime/render/*.glsl at configure time

namespace sdf::render {
namespace {

UniformDecl setting(const char* name, const char* type, const char* comment) {
  return {.name = name, .type = type, .source = UniformSource::Setting, .comment = comment};
}

UniformValue vec3_value(const std::string& name, const std::array<double, 3>& v) {
  return {.name = name,
          .size = 3,
          .v = {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])}};
}

std::string glsl_vec3(const std::array<uint8_t, 3>& c) {
  return "vec3(" + glsl_float(c[0] / 255.0) + ", " + glsl_float(c[1] / 255.0) + ", " + glsl_float(c[2] / 255.0) + ")";
}

}  // namespace

ShaderMain march_main(const RenderSettings& s) {
  return {.name = "render",
          .defines = {"SDF_MAX_STEPS " + std::to_string(s.march.max_steps), "SDF_NAN_COLOR " + glsl_vec3(kNanColor)},
          .uniforms = {setting("uEye", "vec3", "camera position"), setting("uTarget", "vec3", "camera target"),
                       setting("uUp", "vec3", "camera up"), setting("uFocal", "float", "focal length: 1 / tan(fov / 2)"),
                       setting("uFar", "float", "ray length at which a ray is sky"),
                       setting("uHitEps", "float", "hit when d < uHitEps * max(t, 1)"),
                       setting("uNormalEps", "float", "central-difference step of the normal")},
          .text = render_templates::kMarch,
          .map_calls = kMarchMapCalls};
}

std::optional<UniformValue> setting_value(const RenderSettings& s, const UniformDecl& d) {
  auto f = [&](double v) { return UniformValue{.name = d.name, .v = {static_cast<float>(v)}}; };
  if (d.name == "uEye") return vec3_value(d.name, s.camera.eye);
  if (d.name == "uTarget") return vec3_value(d.name, s.camera.target);
  if (d.name == "uUp") return vec3_value(d.name, s.camera.up);
  if (d.name == "uFocal") return f(1.0 / std::tan(s.camera.fov * M_PI / 360.0));
  if (d.name == "uFar") return f(s.march.far);
  if (d.name == "uHitEps") return f(s.march.hit_eps);
  if (d.name == "uNormalEps") return f(s.lighting.normal_eps);
  return std::nullopt;
}

}  // namespace sdf::render
