#include "scene_settings.h"

#include "knobs.h"

#include <cmath>
#include <string_view>

namespace sdf::render {
namespace {

// The values of the per-frame roots whose name starts with prefix.
struct Blocks {
  const Scene& scene;
  const std::vector<std::vector<double>>& values;

  const std::vector<double>* get(const std::string& name) const {
    for (size_t i = 1; i < scene.roots.size(); ++i)
      if (scene.roots[i].name == name && !values[i].empty()) return &values[i];
    return nullptr;
  }
  bool has_prefix(std::string_view prefix) const {
    for (const Root& r : scene.roots)
      if (std::string_view(r.name).substr(0, prefix.size()) == prefix) return true;
    return false;
  }
  void vec(const std::string& name, Vec3& out) const {
    if (auto* v = get(name); v && v->size() == 3) out = {(*v)[0], (*v)[1], (*v)[2]};
  }
  void num(const std::string& name, double& out) const {
    if (auto* v = get(name)) out = (*v)[0];
  }
  void integer(const std::string& name, int& out) const {
    if (auto* v = get(name)) out = static_cast<int>(std::lround((*v)[0]));
  }
  void flag(const std::string& name, bool& out) const {
    if (auto* v = get(name)) out = (*v)[0] != 0;
  }
};

void apply_camera(const Blocks& b, Camera& c, bool& given) {
  if (!b.has_prefix("camera.")) return;
  given = true;
  b.vec("camera.eye", c.eye);
  b.vec("camera.target", c.target);
  b.vec("camera.up", c.up);
  b.num("camera.fov", c.fov);
}

void apply_lights(const Blocks& b, std::vector<Light>& lights) {
  for (int n = 0;; ++n) {
    std::string at = "light." + std::to_string(n) + ".";
    if (!b.has_prefix(at)) break;
    Light l;
    if (b.get(at + "position")) l.kind = Light::Kind::Point;
    b.vec(at + "direction", l.direction);
    b.vec(at + "position", l.position);
    b.vec(at + "color", l.color);
    b.num(at + "intensity", l.intensity);
    b.num(at + "softness", l.softness);
    b.flag(at + "shadows", l.shadows);
    if (n == 0) lights.clear();
    lights.push_back(l);
  }
}

void apply_background(const Blocks& b, Background& g) {
  b.vec("background.sky", g.sky);
  b.vec("background.horizon", g.horizon);
  b.vec("background.fog_color", g.fog_color);
  if (b.get("background.fog_density")) g.fog_density_set = true;
  b.num("background.fog_density", g.fog_density);
}

// Every knob (knobs.h) the render block gives; the checker has checked it.
void apply_render(const Blocks& b, RenderSettings& s) {
  for (const Knob& k : knobs())
    if (auto* v = b.get("render." + std::string(k.name))) k.set(s, (*v)[0]);
}

}  // namespace

void apply_scene_blocks(const Scene& scene, const FrameInputs& frame, RenderSettings& settings) {
  std::vector<std::vector<double>> values = frame_root_values(scene, frame);
  Blocks b{scene, values};
  apply_camera(b, settings.camera, settings.camera_given);
  apply_lights(b, settings.lights);
  apply_background(b, settings.background);
  apply_render(b, settings);
}

const std::vector<std::string>& scene_block_entries() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out = {
      "camera.eye", "camera.target", "camera.up", "camera.fov",
      "light.0.direction", "light.0.position", "light.0.color", "light.0.intensity", "light.0.softness",
      "light.0.shadows",
      "background.sky", "background.horizon", "background.fog_color", "background.fog_density"};
    for (const Knob& k : knobs()) out.push_back("render." + std::string(k.name));
    return out;
  }();
  return names;
}

}  // namespace sdf::render
