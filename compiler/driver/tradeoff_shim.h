// SHIM, to be deleted: stand-ins for runtime/render/knobs.h (the knob table
// and the quality presets) and the exact ray readout of the double CPU
// renderer, which are being written in parallel. Same names as theirs, so
// tradeoff_cmd.cpp changes only its includes when they land.
#pragma once
#include <string>
#include <string_view>

#include "compare.h"
#include "image.h"
#include "settings.h"

namespace sdf::render {

enum class Quality { Draft, Default, High, Reference };

inline const char* quality_name(Quality q) {
  switch (q) {
    case Quality::Draft: return "draft";
    case Quality::Default: return "default";
    case Quality::High: return "high";
    case Quality::Reference: return "reference";
  }
  return "?";
}

inline bool parse_quality(std::string_view name, Quality& out) {
  for (Quality q : {Quality::Draft, Quality::Default, Quality::High, Quality::Reference})
    if (name == quality_name(q)) return out = q, true;
  return false;
}

inline void apply_quality(RenderSettings& s, Quality q) {
  switch (q) {
    case Quality::Draft:
      s.march.max_steps = 64, s.march.hit_eps = 2e-3, s.lighting.ao_samples = 2, s.lighting.shadow_steps = 12;
      s.lighting.normal_taps = 4;
      return;
    case Quality::Default: return;
    case Quality::High:
      s.march.max_steps = 320, s.march.hit_eps = 2e-4, s.lighting.shadow_steps = 48;
      return;
    case Quality::Reference:
      s.march.max_steps = 1024, s.march.hit_eps = 2e-5, s.lighting.shadow_steps = 96, s.precision = Precision::Double;
      return;
  }
}

inline bool set_knob(RenderSettings& s, std::string_view name, std::string_view value, std::string& error) {
  double v = 0;
  try {
    v = std::stod(std::string(value));
  } catch (...) {
    error = "'" + std::string(value) + "' is not a number";
    return false;
  }
  if (name == "steps") s.march.max_steps = int(v);
  else if (name == "hit_eps") s.march.hit_eps = v;
  else if (name == "relax") s.march.relax = v;
  else if (name == "step_scale") s.march.step_scale = v;
  else if (name == "ao_samples") s.lighting.ao_samples = int(v);
  else if (name == "shadow_steps") s.lighting.shadow_steps = int(v);
  else if (name == "aa") s.aa = int(v);
  else return error = "no knob '" + std::string(name) + "'", false;
  error = check_settings(s);
  return error.empty();
}

// SHIM: t from the 8-bit depth view (1 - t / far), coarse: far / 255.
inline void shim_depth_into(const Image& depth, double far, RayReadout& rays) {
  for (size_t i = 0; i < rays.t.size() && i * 4 < depth.rgba.size(); ++i)
    rays.t[i] = (1.0 - depth.rgba[i * 4] / 255.0) * far;
}

}  // namespace sdf::render
