// The trade-off metrics (compare.h).
#include "compare.h"

#include <algorithm>
#include <cmath>

namespace sdf::render {

RayReadout rays_of_stats(const Image& stats) {
  RayReadout r{.width = stats.width, .height = stats.height};
  size_t n = stats.rgba.size() / 4;
  r.cls.resize(n);
  r.steps.resize(n);
  r.t.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = &stats.rgba[i * 4];
    r.steps[i] = p[0] | (uint32_t{p[1]} << 8);
    r.cls[i] = p[2];
  }
  return r;
}

double psnr(const Image& a, const Image& b) {
  double se = 0;
  size_t n = 0;
  for (size_t i = 0; i + 3 < a.rgba.size() && i + 3 < b.rgba.size(); i += 4) {
    for (size_t c = 0; c < 3; ++c) {
      double d = double(a.rgba[i + c]) - double(b.rgba[i + c]);
      se += d * d;
    }
    n += 3;
  }
  if (n == 0 || se == 0) return kPsnrIdentical;
  return std::min(kPsnrIdentical, 10.0 * std::log10(255.0 * 255.0 / (se / double(n))));
}

double percentile(std::vector<uint32_t> values, double q) {
  if (values.empty()) return 0;
  size_t rank = static_cast<size_t>(std::ceil(q * double(values.size())));
  size_t k = std::clamp<size_t>(rank, 1, values.size()) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

namespace {

// Hit/miss, depth and overshoot over the pixels both readouts have.
void compare_rays(const RayReadout& rays, const RayReadout& ref, Metrics& m) {
  size_t n = std::min(rays.cls.size(), ref.cls.size()), differ = 0, over = 0;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    bool hit = rays.cls[i] & kPixelHit, ref_hit = ref.cls[i] & kPixelHit;
    differ += hit != ref_hit;
    over += (rays.cls[i] & kPixelOvershoot) != 0;
    if (!hit || !ref_hit || !(ref.t[i] > 0)) continue;
    double e = std::fabs(rays.t[i] - ref.t[i]) / ref.t[i];
    sum += e;
    m.depth_max = std::max(m.depth_max, e);
    ++m.both_hit;
  }
  m.mismatch = n ? double(differ) / double(n) : 0;
  m.overshoot = n ? double(over) / double(n) : 0;
  m.depth_mean = m.both_hit ? sum / double(m.both_hit) : 0;
}

}  // namespace

Metrics compare(const Image& shaded, const RayReadout& rays, const Image& ref_shaded, const RayReadout& ref_rays,
                const Image& ref_aa_shaded) {
  Metrics m;
  m.psnr = psnr(shaded, ref_shaded);
  m.psnr_ref_aa = psnr(shaded, ref_aa_shaded);
  compare_rays(rays, ref_rays, m);
  double total = 0;
  for (uint32_t s : rays.steps) total += s;
  m.steps_mean = rays.steps.empty() ? 0 : total / double(rays.steps.size());
  m.steps_p99 = percentile(rays.steps, 0.99);
  return m;
}

}  // namespace sdf::render
