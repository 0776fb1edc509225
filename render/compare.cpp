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

namespace {

// The luma of the pixels a and b share, row by row, w x h of them.
std::vector<double> luma(const Image& img, int w, int h) {
  std::vector<double> out(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = &img.rgba[(size_t(y) * size_t(img.width) + size_t(x)) * 4];
      out[size_t(y) * size_t(w) + size_t(x)] = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    }
  return out;
}

// SSIM of one window: ww x wh pixels from (x0, y0).
double window_ssim(const std::vector<double>& a, const std::vector<double>& b, int w, int x0, int y0, int ww, int wh) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, n = double(ww) * double(wh);
  for (int y = y0; y < y0 + wh; ++y)
    for (int x = x0; x < x0 + ww; ++x) {
      double u = a[size_t(y) * size_t(w) + size_t(x)], v = b[size_t(y) * size_t(w) + size_t(x)];
      sa += u, sb += v, saa += u * u, sbb += v * v, sab += u * v;
    }
  double ma = sa / n, mb = sb / n, va = saa / n - ma * ma, vb = sbb / n - mb * mb, cov = sab / n - ma * mb;
  const double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  return (2 * ma * mb + c1) * (2 * cov + c2) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
}

}  // namespace

double ssim(const Image& a, const Image& b) {
  int w = std::min(a.width, b.width), h = std::min(a.height, b.height);
  if (w <= 0 || h <= 0) return 1;
  std::vector<double> la = luma(a, w, h), lb = luma(b, w, h);
  int ww = std::min(w, kSsimWindow), wh = std::min(h, kSsimWindow), step = kSsimWindow / 2;
  double sum = 0;
  size_t count = 0;
  for (int y = 0; y + wh <= h; y += step)
    for (int x = 0; x + ww <= w; x += step) sum += window_ssim(la, lb, w, x, y, ww, wh), ++count;
  return sum / double(count);
}

Image difference_image(const Image& a, const Image& b) {
  int w = std::min(a.width, b.width), h = std::min(a.height, b.height);
  Image out{std::max(w, 0), std::max(h, 0), std::vector<uint8_t>(size_t(std::max(w, 0)) * size_t(std::max(h, 0)) * 4, 255)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t *p = &a.rgba[(size_t(y) * size_t(a.width) + size_t(x)) * 4], *q = &b.rgba[(size_t(y) * size_t(b.width) + size_t(x)) * 4];
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(p[c]) - int(q[c])));
      uint8_t* o = &out.rgba[(size_t(y) * size_t(w) + size_t(x)) * 4];
      o[0] = o[1] = o[2] = uint8_t(std::min(255, 4 * d));
    }
  return out;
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
  size_t n = std::min(rays.cls.size(), ref.cls.size()), differ = 0, over = 0, out = 0, wrong = 0;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    bool hit = rays.cls[i] & kPixelHit, ref_hit = ref.cls[i] & kPixelHit;
    differ += hit != ref_hit;
    over += (rays.cls[i] & kPixelOvershoot) != 0;
    out += (rays.cls[i] & kPixelOutOfSteps) != 0;
    if (!hit || !ref_hit || !(ref.t[i] > 0)) continue;
    double e = std::fabs(rays.t[i] - ref.t[i]) / ref.t[i];
    sum += e;
    wrong += e > kWrongSurfaceDepth;
    m.depth_max = std::max(m.depth_max, e);
    ++m.both_hit;
  }
  m.mismatch = n ? double(differ) / double(n) : 0;
  m.overshoot = n ? double(over) / double(n) : 0;
  m.out_of_steps = n ? double(out) / double(n) : 0;
  m.wrong_surface = n ? double(wrong) / double(n) : 0;
  m.depth_mean = m.both_hit ? sum / double(m.both_hit) : 0;
}

}  // namespace

Metrics compare(const Image& shaded, const RayReadout& rays, const Image& ref_shaded, const RayReadout& ref_rays,
                const Image& ref_aa_shaded) {
  Metrics m;
  m.psnr = psnr(shaded, ref_shaded);
  m.psnr_ref_aa = psnr(shaded, ref_aa_shaded);
  m.ssim = ssim(shaded, ref_shaded);
  compare_rays(rays, ref_rays, m);
  double total = 0;
  for (uint32_t s : rays.steps) total += s;
  m.steps_mean = rays.steps.empty() ? 0 : total / double(rays.steps.size());
  m.steps_p99 = percentile(rays.steps, 0.99);
  return m;
}

}  // namespace sdf::render
