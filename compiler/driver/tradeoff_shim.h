// SHIM, to be deleted: stand-ins for runtime/render/knobs.h (the knob table
// and the presets, being written on the knobs branch) and for the ray view
// (the dbl branch), with their names and signatures, so that tradeoff_cmd.cpp
// changes only its includes and kRayReadoutView / fill_rays when they land.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "compare.h"
#include "image.h"
#include "scene_settings.h"
#include "settings.h"

namespace sdf::render {

enum class Quality : uint8_t { Draft, Default, High, Reference };

inline const char* quality_name(Quality q) {
  switch (q) {
    case Quality::Draft: return "draft";
    case Quality::Default: return "default";
    case Quality::High: return "high";
    case Quality::Reference: return "reference";
  }
  return "?";
}

inline void apply_quality(RenderSettings& s, Quality q) {
  switch (q) {
    case Quality::Draft:
      s.march.max_steps = 96, s.march.hit_eps = 1.6e-3, s.lighting.ao_samples = 3, s.lighting.shadow_steps = 16;
      s.lighting.normal_taps = 4;
      return;
    case Quality::Default: return;
    case Quality::High:
      s.march.max_steps = 384, s.march.hit_eps = 1e-4, s.lighting.ao_samples = 8, s.lighting.shadow_steps = 64;
      return;
    case Quality::Reference:
      s.march.max_steps = 1024, s.march.hit_eps = 1e-5, s.lighting.ao_samples = 16, s.lighting.shadow_steps = 256;
      s.precision = Precision::Double;
      return;
  }
}

struct Knob {
  const char* name = "";
  void (*set)(RenderSettings&, double) = nullptr;
};

inline const Knob* find_knob(std::string_view name) {
  static const Knob table[] = {
      {"steps", [](RenderSettings& s, double v) { s.march.max_steps = int(v); }},
      {"hit", [](RenderSettings& s, double v) { s.march.hit_eps = v; }},
      {"relax", [](RenderSettings& s, double v) { s.march.relax = v; }},
      {"ao_samples", [](RenderSettings& s, double v) { s.lighting.ao_samples = int(v); }},
      {"shadow_steps", [](RenderSettings& s, double v) { s.lighting.shadow_steps = int(v); }},
      {"aa", [](RenderSettings& s, double v) { s.aa = int(v); }},
  };
  for (const Knob& k : table)
    if (name == k.name) return &k;
  return nullptr;
}

inline bool set_knob(RenderSettings& s, std::string_view name, double v, std::string& error) {
  const Knob* k = find_knob(name);
  if (!k) return error = "no knob 'render." + std::string(name) + "'", false;
  k->set(s, v);
  error = check_settings(s);
  return error.empty();
}

struct KnobChoice {
  std::optional<Quality> quality;
  std::vector<std::pair<const Knob*, double>> sets;
};

inline RenderSettings knob_settings(const Scene& scene, const FrameInputs& frame, const KnobChoice& choice) {
  RenderSettings s;
  bool reference = choice.quality == Quality::Reference;
  if (choice.quality && !reference) apply_quality(s, *choice.quality);
  apply_scene_blocks(scene, frame, s);
  if (reference) apply_quality(s, Quality::Reference);
  for (auto [k, v] : choice.sets) k->set(s, v);
  return s;
}

// SHIM for the ray view: t from the 8-bit depth view (1 - t / far), coarse
// (far / 255); with the ray view, View::Ray and rays_of (settings.h).
inline constexpr View kRayReadoutView = View::Depth;
inline void fill_rays(const Image& img, double far, RayReadout& rays) {
  for (size_t i = 0; i < rays.t.size() && i * 4 < img.rgba.size(); ++i) rays.t[i] = (1.0 - img.rgba[i * 4] / 255.0) * far;
}

}  // namespace sdf::render
