#include "shader.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <map>
#include <string_view>
#include <cmath>

#include "render_templates.h"  // generated from render/*.glsl at configure time
#include "step_bounds.h"

namespace sdf::render {
namespace {

UniformDecl setting(std::string name, const char* type, const char* comment) {
  return {.name = std::move(name), .type = type, .source = UniformSource::Setting, .comment = comment};
}

template <class T>
Vec3Of<T> vec_as(const Vec3& v) { return {static_cast<T>(v[0]), static_cast<T>(v[1]), static_cast<T>(v[2])}; }

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 scale(const Vec3& a, double k) { return {a[0] * k, a[1] * k, a[2] * k}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalized(const Vec3& a) {
  double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  return len > 0 ? scale(a, 1.0 / len) : Vec3{0.0, 0.0, 0.0};
}

std::string glsl_vec3(const std::array<uint8_t, 3>& c) {
  return "vec3(" + glsl_float(c[0] / 255.0) + ", " + glsl_float(c[1] / 255.0) + ", " + glsl_float(c[2] / 255.0) + ")";
}

// The call of a material root at p: its function for a field, its uniform
// for a per-frame value, else the default material's uniform.
std::string material_call(const Scene* scene, int root, const char* fallback, bool self_contained) {
  if (!scene || root < 0) return fallback;
  const Root& r = scene->roots[static_cast<size_t>(root)];
  return scene->is_field(r) || self_contained ? root_function_name(r.name) + "(p)" : root_uniform_name(r.name);
}

std::vector<std::string> defines(const RenderSettings& s, const Scene* scene, bool self_contained = false) {
  LoopBounds b = loop_bounds(s, scene);
  MaterialRoots m = scene ? material_roots(*scene) : MaterialRoots{};
  std::vector<std::string> d = {"SDF_MAX_STEPS " + std::to_string(std::max(1, s.march.max_steps)),
                                "SDF_NAN_COLOR " + glsl_vec3(kNanColor)};
  for (const ViewInfo& v : kViews) d.push_back(std::string(v.define) + " " + std::to_string(static_cast<int>(v.view)));
  d.push_back("SDF_VIEW " + std::to_string(static_cast<int>(s.view)));
  if (s.march.method == MarchMethod::Accelerated) d.push_back("SDF_MARCH_ACCELERATED 1");
  d.push_back("SDF_AA " + std::to_string(std::max(1, s.aa)));
  d.push_back("SDF_SAMPLES " + std::to_string(b.samples));
  d.push_back("SDF_NORMAL_TAPS " + std::to_string(b.normal_taps));
  d.push_back("SDF_AO_SAMPLES " + std::to_string(b.ao_samples));
  d.push_back("SDF_SHADOW_STEPS " + std::to_string(b.shadow_steps));
  d.push_back("SDF_NUM_LIGHTS " + std::to_string(b.lights));
  d.push_back("SDF_SECONDARY " + std::to_string(b.secondary()));
  if (s.lighting.specular) d.push_back("SDF_SPECULAR_ON 1");
  if (s.lighting.fog) d.push_back("SDF_FOG_ON 1");
  d.push_back("SDF_ALBEDO(p) " + material_call(scene, m.color, "uMatColor", self_contained));
  if (s.lighting.specular) {
    d.push_back("SDF_SPECULAR(p) " + material_call(scene, m.specular, "uMatSpecular", self_contained));
    d.push_back("SDF_ROUGHNESS(p) " + material_call(scene, m.roughness, "uMatRoughness", self_contained));
  }
  if (b.bump) d.push_back("SDF_BUMP(p) " + material_call(scene, m.bump, "0.0", self_contained));
  if (scene && march_root(*scene)) d.push_back("SDF_STEPPED 1");
  return d;
}

// The main's uniforms: those of the terms these settings switch on only.
std::vector<UniformDecl> uniforms(const RenderSettings& s, const Scene* scene) {
  LoopBounds b = loop_bounds(s, scene);
  MaterialRoots m = scene ? material_roots(*scene) : MaterialRoots{};
  std::vector<UniformDecl> u = {
      setting("uEye", "vec3", "camera position"),
      setting("uCamRight", "vec3", "camera basis: right"),
      setting("uCamUp", "vec3", "camera basis: up"),
      setting("uCamForward", "vec3", "camera basis: forward times the focal length 1 / tan(fov / 2)"),
      setting("uFar", "float", "ray length at which a ray is sky"),
      setting("uHitEps", "float", "hit when d < uHitEps * max(t, uHitFloor)"),
      setting("uHitFloor", "float", "the smallest t of the hit threshold"),
      setting("uMinStep", "float", "the smallest step"),
      setting("uRelax", "float", "over-relaxation factor"),
      setting("uStepScale", "float", "every step is d * uStepScale"),
      setting("uNormalEps", "float", "central-difference step of the normal at t <= 1"),
      setting("uOriginScale", "float", "the largest coordinate of the world position positions are relative to"),
      setting("uSky", "vec3", "sky colour straight up"),
      setting("uHorizon", "vec3", "sky colour at the horizon and below"),
      setting("uFadeStart", "float", "hits fade into the sky from this ray length"),
      setting("uFadeScale", "float", "sky fade = smoothstep of (t - uFadeStart) * uFadeScale"),
      setting("uInvGamma", "float", "1 / gamma")};
  auto add = [&](bool on, std::initializer_list<UniformDecl> more) {
    if (on) u.insert(u.end(), more);
  };
  add(b.ao_samples > 0, {setting("uAoDelta", "float", "AO sample spacing"),
                         setting("uAoStrength", "float", "AO = clamp(1 - strength * occlusion, 0, 1)")});
  add(b.shadow_steps > 0, {setting("uShadowStart", "float", "shadow rays start this far out"),
                           setting("uShadowMinStep", "float", "shadow steps are clamp(d, min, max)"),
                           setting("uShadowMaxStep", "float", "shadow steps are clamp(d, min, max)")});
  add(s.lighting.fog, {setting("uFogColor", "vec3", "fog colour"),
                       setting("uFogDensity", "float", "fog = 1 - exp(-density * t^2)")});
  add(m.color < 0, {setting("uMatColor", "vec3", "default material: colour")});
  add(s.lighting.specular && m.specular < 0, {setting("uMatSpecular", "float", "default material: specular")});
  add(s.lighting.specular && m.roughness < 0, {setting("uMatRoughness", "float", "default material: roughness")});
  for (size_t i = 0; i < std::min(kMaxLights, s.effective_lights().size()); ++i) {
    std::string n = std::to_string(i);
    u.push_back(setting("uLightVec" + n, "vec3", "light: direction towards it, or its position"));
    u.push_back(setting("uLightColor" + n, "vec3", "light: colour times intensity"));
    u.push_back(setting("uLightInfo" + n, "vec3", "light: kind (0 directional, 1 point, 2 sky), softness, shadows"));
  }
  return u;
}

// sdf_light(i, ...) of march.glsl over the per-light uniforms.
std::string light_selector(size_t lights) {
  std::string t = "\nvoid sdf_light(int i, out vec3 v, out vec3 c, out vec3 k) {\n";
  for (size_t i = 0; i < lights; ++i) {
    std::string n = std::to_string(i);
    t += std::string(i == 0 ? "  if" : "  else if") + " (i == " + n + ") {\n    v = uLightVec" + n + ";\n    c = uLightColor" +
         n + ";\n    k = uLightInfo" + n + ";\n  }\n";
  }
  return t + "}\n";
}

// ---- resolve_conditionals ----

using Defines = std::map<std::string, std::string, std::less<>>;

std::string trim(std::string_view v) {
  size_t b = v.find_first_not_of(" \t"), e = v.find_last_not_of(" \t");
  return b == std::string_view::npos ? std::string() : std::string(v.substr(b, e - b + 1));
}

// An integer literal or a define whose value is one.
std::optional<long> integer(const std::string& token, const Defines& d) {
  auto it = d.find(token);
  std::string v = it == d.end() ? token : trim(it->second);
  char* end = nullptr;
  long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0') return std::nullopt;
  return n;
}

// "A OP B" or "A": true, false, or nullopt when not of that form.
std::optional<bool> comparison(const std::string& term, const Defines& d) {
  static const char* const kOps[] = {"==", "!=", "<=", ">=", "<", ">"};
  for (const char* op : kOps) {
    size_t at = term.find(op);
    if (at == std::string::npos) continue;
    auto a = integer(trim(std::string_view(term).substr(0, at)), d);
    auto b = integer(trim(std::string_view(term).substr(at + std::strlen(op))), d);
    if (!a || !b) return std::nullopt;
    std::string o = op;
    return o == "==" ? *a == *b : o == "!=" ? *a != *b : o == "<=" ? *a <= *b : o == ">=" ? *a >= *b : o == "<" ? *a < *b : *a > *b;
  }
  auto v = integer(term, d);
  return v ? std::optional<bool>(*v != 0) : std::nullopt;
}

// The value of the condition of a #if, #elif, #ifdef or #ifndef line.
std::optional<bool> condition(const std::string& directive, const std::string& rest, const Defines& d) {
  if (directive == "ifdef") return d.count(rest) > 0;
  if (directive == "ifndef") return d.count(rest) == 0;
  bool any = false;
  for (size_t from = 0;;) {
    size_t bar = rest.find("||", from);
    auto c = comparison(trim(std::string_view(rest).substr(from, bar == std::string::npos ? std::string::npos : bar - from)), d);
    if (!c) return std::nullopt;
    any = any || *c;
    if (bar == std::string::npos) return any;
    from = bar + 2;
  }
}

// One open conditional: decided (its directives go) or kept verbatim.
struct Open {
  bool decided = false;
  bool active = true;  // this branch's lines are kept
  bool taken = false;  // some branch was active already
  bool outer = true;   // the lines around it are kept
};

}  // namespace

std::string resolve_conditionals(const std::string& text, const std::vector<std::string>& defines) {
  Defines d;
  for (const std::string& line : defines) {
    size_t name = line.find_first_of(" ("), sp = line.find(' ');  // "NAME VALUE" or "NAME(ARGS) BODY"
    d[line.substr(0, name)] = sp == std::string::npos ? "" : line.substr(sp + 1);
  }
  std::vector<Open> stack;
  std::string out;
  auto keeping = [&] { return stack.empty() || (stack.back().outer && stack.back().active); };
  for (size_t pos = 0; pos < text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos), t = trim(line);
    pos = end + 1;
    std::string directive, rest;
    if (!t.empty() && t[0] == '#') {
      std::string body = trim(std::string_view(t).substr(1));
      size_t sp = body.find_first_of(" \t");
      directive = body.substr(0, sp);
      rest = sp == std::string::npos ? "" : trim(std::string_view(body).substr(sp));
    }
    if (directive == "if" || directive == "ifdef" || directive == "ifndef") {
      Open o{.outer = keeping()};
      auto c = condition(directive, rest, d);
      o.decided = c.has_value();
      o.active = o.taken = c.value_or(true);
      stack.push_back(o);
      if (o.decided) continue;
    } else if (!stack.empty() && (directive == "elif" || directive == "else")) {
      Open& o = stack.back();
      if (o.decided) {
        if (o.taken) {
          o.active = false;
          continue;
        }
        auto c = directive == "else" ? std::optional<bool>(true) : condition("if", rest, d);
        o.active = o.taken = c.value_or(true);
        if (c) continue;
        o.decided = false;  // undecidable: from here on as written
        if (o.outer) out += "#if " + rest + "\n";
        continue;
      }
    } else if (!stack.empty() && directive == "endif") {
      Open o = stack.back();
      stack.pop_back();
      if (o.decided) continue;
      if (!o.outer) continue;
      out += line + "\n";
      continue;
    }
    if (keeping()) out += line + "\n";
  }
  return out;
}


namespace {

template <class T>
MarchValuesOf<T> values_of(const RenderSettings& s) {
  Vec3 ww = normalized(sub(s.camera.target, s.camera.eye));
  Vec3 uu = normalized(cross(ww, s.camera.up));
  Vec3 vv = cross(uu, ww);
  double focal = 1.0 / std::tan(s.camera.fov * M_PI / 360.0);
  auto f = [](double v) { return static_cast<T>(v); };
  auto to_float = [](const Vec3& v) { return vec_as<T>(v); };
  MarchValuesOf<T> m{.eye = to_float(s.camera.eye), .right = to_float(uu), .up = to_float(vv), .forward = to_float(scale(ww, focal)),
                .far = f(s.march.far), .hit_eps = f(s.march.hit_eps), .hit_floor = f(s.march.hit_floor),
                .min_step = f(s.march.min_step), .relax = f(s.march.relax), .step_scale = f(s.march.step_scale),
                .method = static_cast<int>(s.march.method),
                .normal_eps = f(s.lighting.normal_eps), .ao_delta = f(s.lighting.ao_delta),
                .ao_strength = f(s.lighting.ao_strength),
                .origin_scale = f(s.world_scale),
                .shadow_start = f(s.lighting.shadow_start),
                .shadow_min_step = f(s.lighting.shadow_min_step), .shadow_max_step = f(s.lighting.shadow_max_step),
                .sky = to_float(s.background.sky), .horizon = to_float(s.background.horizon),
                .fog_color = to_float(s.background.fog_color), .fog_density = f(s.fog()),
                .fade_start = f(s.march.far * (1.0 - s.background.sky_fade)),
                .fade_scale = f(s.background.sky_fade > 0 ? 1.0 / (s.march.far * s.background.sky_fade) : 0.0),
                .inv_gamma = f(1.0 / s.lighting.gamma), .mat_color = to_float(s.material.color),
                .mat_specular = f(s.material.specular), .mat_roughness = f(s.material.roughness), .lights = {}};
  std::vector<Light> lights = s.effective_lights();
  if (lights.size() > kMaxLights) lights.resize(kMaxLights);
  for (const Light& l : lights) {
    bool point = l.kind == Light::Kind::Point;
    double kind = point ? 1.0 : l.kind == Light::Kind::Sky ? 2.0 : 0.0;
    bool shadows = l.shadows && l.kind != Light::Kind::Sky;
    m.lights.push_back({.v = to_float(point ? l.position : normalized(l.direction)),
                        .color = to_float(scale(l.color, l.intensity)),
                        .info = to_float({kind, l.softness, shadows ? 1.0 : 0.0})});
  }
  return m;
}

}  // namespace

MarchValues march_values(const RenderSettings& s) { return values_of<float>(s); }
MarchValuesOf<double> march_values_double(const RenderSettings& s) { return values_of<double>(s); }

MaterialRoots material_roots(const Scene& scene) {
  MaterialRoots m;
  for (size_t i = 1; i < scene.roots.size(); ++i) {
    const std::string& n = scene.roots[i].name;
    int k = static_cast<int>(i);
    Type t = scene.roots[i].type;
    if (n == "material.color" && t == Type::Vec3) m.color = k;
    if (n == "material.specular" && t == Type::Float) m.specular = k;
    if (n == "material.roughness" && t == Type::Float) m.roughness = k;
    if (n == "material.bump" && t == Type::Float && scene.is_field(scene.roots[i])) m.bump = k;
  }
  return m;
}

namespace {

// Whether light i's shadows entry is a function of t or a param: it may cast
// a shadow in some frame though not in this one, so its shadow code stays
// and its uniform (uLightInfo.z) switches it: one program for every frame
// of an animation, and for every value of the params.
bool shadows_vary(const Scene* scene, size_t light) {
  if (!scene) return false;
  std::string name = "light." + std::to_string(light) + ".shadows";
  for (const Root& r : scene->roots)
    if (r.name == name) return !scene->ir.is_const(r.nodes[0]);
  return false;
}

}  // namespace

LoopBounds loop_bounds(const RenderSettings& s, const Scene* scene) {
  LoopBounds b;
  int aa = std::max(1, s.aa);
  b.samples = view_info(s.view).readout ? 1 : aa * aa;
  b.surface = view_info(s.view).surface;
  b.normal_taps = s.lighting.normal_taps == 4 ? 4 : 6;
  b.ao_samples = s.lighting.ao ? std::max(0, s.lighting.ao_samples) : 0;
  b.shadow_steps = s.lighting.shadows ? std::max(0, s.lighting.shadow_steps) : 0;
  for (const ShaderLight& l : march_values(s).lights) {
    b.shadow_lights += l.info[2] > 0 || shadows_vary(scene, static_cast<size_t>(b.lights));
    ++b.lights;
  }
  if (b.shadow_lights == 0) b.shadow_steps = 0;  // no light casts one: no shadow code
  b.bump = s.lighting.bump && scene && material_roots(*scene).bump >= 0;
  return b;
}

namespace {

// Per sample: the march, the secondary loop and the bump's taps; with
// `light_loops`, also the light loops (the shadows' initialisation, the
// search for the next shadow, the shading).
uint64_t iterations(const LoopBounds& b, const RenderSettings& s, bool light_loops) {
  uint64_t per_sample = static_cast<uint64_t>(std::max(1, s.march.max_steps));
  if (b.surface) per_sample += static_cast<uint64_t>(b.secondary() + (b.bump ? 6 : 0) + (light_loops ? 3 * b.lights : 0));
  return static_cast<uint64_t>(b.samples) * per_sample;
}

}  // namespace

uint64_t loop_iterations(const RenderSettings& s, const Scene* scene) {
  return iterations(loop_bounds(s, scene), s, true);
}

uint64_t map_evaluations(const RenderSettings& s, const Scene* scene) {
  return iterations(loop_bounds(s, scene), s, false);
}

uint32_t instance_list_budget(const RenderSettings& s, const Scene* scene) {
  LoopBounds b = loop_bounds(s, scene);
  uint64_t used = iterations(b, s, true);
  if (used >= kLlvmpipeLoopLimit) return 0;
  return static_cast<uint32_t>(std::min<uint64_t>((kLlvmpipeLoopLimit - used) / iterations(b, s, false), 1u << 20));
}

std::string main_text(const RenderSettings& s);

namespace {

void replace_all(std::string& text, std::string_view from, std::string_view to) {
  for (size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size()) text.replace(at, from.size(), to);
}

// march.glsl's main() as the entry asks (MarchEntry).
std::string entered(std::string text, MarchEntry entry) {
  if (entry == MarchEntry::Main) return text;
  replace_all(text, "void main() {", "void mainImage(out vec4 fragColor, in vec2 fragCoord) {");
  replace_all(text, "gl_FragCoord", "fragCoord");
  if (entry == MarchEntry::MainImageFlipped)
    text += "\n// Vulkan counts rows from the top: y flipped, so the image is upright.\n"
            "void main() { mainImage(fragColor, vec2(gl_FragCoord.x, iResolution.y - gl_FragCoord.y)); }\n";
  return text;
}

}  // namespace

ShaderMain march_main(const RenderSettings& s, const Scene& scene, const MarchOptions& options) {
  ShaderMain m = march_main(s);
  m.defines = defines(s, &scene, options.self_contained);
  m.text = entered(resolve_conditionals(main_text(s), m.defines), options.entry);
  m.uniforms = uniforms(s, &scene);
  MaterialRoots r = material_roots(scene);
  // Only the roots the switched-on terms read: roughness shapes the specular.
  bool spec = s.lighting.specular;
  for (int k : {r.color, spec ? r.specular : -1, spec ? r.roughness : -1, loop_bounds(s, &scene).bump ? r.bump : -1})
    if (k >= 0) m.roots.push_back(scene.roots[static_cast<size_t>(k)].name);
  // A stepped scene marches and shades by map_march() alone (march.glsl).
  if (march_root(scene)) {
    m.roots.push_back(kMarchRoot);
    m.reads_distance = false;
  }
  return m;
}

// march.glsl and the light selector, before the defines resolve them.
std::string main_text(const RenderSettings& s) {
  return std::string(render_templates::kMarch) + light_selector(std::min(kMaxLights, s.effective_lights().size()));
}

ShaderMain march_main(const RenderSettings& s) {
  std::vector<std::string> d = defines(s, nullptr);
  std::string text = resolve_conditionals(main_text(s), d);
  return {.name = "render", .defines = std::move(d), .uniforms = uniforms(s, nullptr), .text = std::move(text),
          .map_calls = kMarchMapCalls};
}

std::optional<UniformValue> setting_value(const RenderSettings& s, const UniformDecl& d) {
  MarchValues m = march_values(s);
  auto f = [&](float v) { return UniformValue{.name = d.name, .v = {v}}; };
  auto v3 = [&](const Vec3f& v) { return UniformValue{.name = d.name, .size = 3, .v = {v[0], v[1], v[2]}}; };
  const std::pair<const char*, const Vec3f*> vecs[] = {
      {"uEye", &m.eye}, {"uCamRight", &m.right}, {"uCamUp", &m.up}, {"uCamForward", &m.forward},
      {"uSky", &m.sky}, {"uHorizon", &m.horizon}, {"uFogColor", &m.fog_color}, {"uMatColor", &m.mat_color}};
  for (auto [name, v] : vecs)
    if (d.name == name) return v3(*v);
  const std::pair<const char*, float> floats[] = {
      {"uFar", m.far}, {"uHitEps", m.hit_eps}, {"uHitFloor", m.hit_floor}, {"uMinStep", m.min_step},
      {"uRelax", m.relax}, {"uStepScale", m.step_scale}, {"uNormalEps", m.normal_eps},
      {"uOriginScale", m.origin_scale}, {"uAoDelta", m.ao_delta},
      {"uAoStrength", m.ao_strength}, {"uShadowStart", m.shadow_start}, {"uShadowMinStep", m.shadow_min_step},
      {"uShadowMaxStep", m.shadow_max_step}, {"uFogDensity", m.fog_density}, {"uInvGamma", m.inv_gamma},
      {"uFadeStart", m.fade_start}, {"uFadeScale", m.fade_scale},
      {"uMatSpecular", m.mat_specular}, {"uMatRoughness", m.mat_roughness}};
  for (auto [name, v] : floats)
    if (d.name == name) return f(v);
  for (size_t i = 0; i < m.lights.size(); ++i) {
    std::string n = std::to_string(i);
    if (d.name == "uLightVec" + n) return v3(m.lights[i].v);
    if (d.name == "uLightColor" + n) return v3(m.lights[i].color);
    if (d.name == "uLightInfo" + n) return v3(m.lights[i].info);
  }
  return std::nullopt;
}

}  // namespace sdf::render
