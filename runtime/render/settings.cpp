#include "settings.h"

namespace sdf::render {

namespace {
constexpr const char* kViewNames[] = {"shaded", "steps", "normals", "depth", "ao", "shadow", "material", "stats"};
}

const char* view_name(View v) { return kViewNames[static_cast<int>(v)]; }

bool parse_view(const std::string& name, View& out) {
  for (int i = 0; i < static_cast<int>(std::size(kViewNames)); ++i)
    if (name == kViewNames[i]) {
      out = static_cast<View>(i);
      return true;
    }
  return false;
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

}  // namespace sdf::render
