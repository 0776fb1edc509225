#include "settings.h"

#include <cstdio>
#include <utility>

#include "knobs.h"

namespace sdf::render {

// kViews and the enum are expanded from the same rows, so row i is View(i).
const ViewInfo& view_info(View v) { return kViews[static_cast<size_t>(v)]; }

const char* view_name(View v) { return view_info(v).name; }

bool parse_view(const std::string& name, View& out) {
  for (const ViewInfo& row : kViews)
    if (name == row.name) {
      out = row.view;
      return true;
    }
  return false;
}

std::string view_names() {
  std::string s;
  for (const ViewInfo& row : kViews) s += (s.empty() ? "" : ", ") + std::string(row.name);
  return s;
}

std::vector<Light> default_lights() {
  return {{.kind = Light::Kind::Directional, .direction = {0.6, 0.8, 0.4}, .color = {1.0, 0.95, 0.85},
           .intensity = 0.65, .softness = 8.0, .shadows = true},
          {.kind = Light::Kind::Sky, .direction = {0.0, 1.0, 0.0}, .color = {0.35, 0.50, 0.80},
           .intensity = 0.3, .softness = 8.0, .shadows = false}};
}

std::vector<Light> RenderSettings::effective_lights() const {
  std::vector<Light> out = lights.empty() ? default_lights() : lights;
  if (lighting.shadow_softness > 0)
    for (Light& l : out) l.softness = lighting.shadow_softness;
  return out;
}

double RenderSettings::fog() const {
  double d = background.fog_density;
  if (background.fog_density_set || !(march.far > 0)) return d;
  double k = March{}.far / march.far;
  return d * k * k;
}

namespace {

std::string range_error(const char* name, double v, double lo, double hi) {
  if (v >= lo && v <= hi) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s must be from %g to %g, got %g", name, lo, hi, v);
  return buf;
}

}  // namespace

// The render knobs' ranges are the render block's (knobs.h); the rest are
// checked here.
std::string check_settings(const RenderSettings& s) {
  if (std::string e = check_knobs(s); !e.empty()) return e;
  if (std::string e = range_error("camera.fov", s.camera.fov, 1e-3, 179); !e.empty()) return e;
  if (std::string e = range_error("background.fog_density", s.background.fog_density, 0, 1e30); !e.empty()) return e;
  if (s.lights.size() > kMaxLights)
    return "at most " + std::to_string(kMaxLights) + " lights are used, got " + std::to_string(s.lights.size());
  return "";
}

RenderStats stats_of(const std::vector<uint8_t>& rgba) {
  RenderStats s;
  for (size_t i = 0; i + 3 < rgba.size(); i += 4) {
    int steps = rgba[i] | (rgba[i + 1] << 8);
    uint8_t c = rgba[i + 2];
    ++s.pixels;
    s.hit += (c & kPixelHit) != 0;
    s.out_of_steps += (c & kPixelOutOfSteps) != 0;
    s.overshoot += (c & kPixelOvershoot) != 0;
    s.non_finite += (c & kPixelNonFinite) != 0;
    s.inside += (c & kPixelInside) != 0;
    s.total_steps += static_cast<uint64_t>(steps);
    if (steps > s.max_steps) s.max_steps = steps;
  }
  return s;
}

std::vector<RayPixel> rays_of(const std::vector<uint8_t>& rgba, int w, int h, double far) {
  if (w < 0 || h < 0 || rgba.size() != static_cast<size_t>(w) * static_cast<size_t>(h) * 4) return {};
  std::vector<RayPixel> out(rgba.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) {
    const uint8_t* px = &rgba[i * 4];
    uint32_t q = (uint32_t{px[0]} << 16) | (uint32_t{px[1]} << 8) | px[2];
    out[i] = {.t = static_cast<double>(q) / kRayUnit * far, .cls = px[3]};
  }
  return out;
}

}  // namespace sdf::render
