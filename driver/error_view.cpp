#include "error_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cpu_steps.h"
#include "renderer.h"

namespace sdf::driver {

namespace steps = render::steps;

std::optional<HitPoints> hit_points(const render::FramePlan& plan, const FrameInputs& frame, Cancel* cancel) {
  render::RenderSettings world = plan.settings(frame);
  world.view = render::View::Ray;  // one sample per pixel, no shading
  world.precision = render::Precision::Double;
  std::vector<render::RayPixel> rays;
  render::CpuRenderer cpu(plan, {.cancel = cancel, .rays = &rays});
  if (!cpu.draw(world, frame)) return std::nullopt;
  // The renderer's own arithmetic (cpu.cpp make_rays and march): the point
  // its march evaluated last.
  render::MarchValuesOf<double> m = render::march_values_double(plan.drawn_settings(world));
  int w = plan.request.width, h = plan.request.height;
  HitPoints out;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!(rays[i].cls & render::kPixelHit)) continue;
    double x = double(i % size_t(w)) + 0.5, y = double(h - 1 - int(i / size_t(w))) + 0.5;
    steps::Vec<double> p = steps::v3(m.eye) + steps::ray_direction(m, x, y, double(w), double(h)) * rays[i].t;
    out.points.push_back({p.x, p.y, p.z});
    out.pixel.push_back(i);
  }
  return out;
}

const PairWorst& drawn_pair(const CrossReport& r) { return r.pairs[r.has_gpu ? 1 : 0]; }

double pixel_difference(const CrossReport& r, size_t i) {
  const PointValues& v = r.values[i];
  return pair_difference(r.has_gpu ? v.gpu : v.flt, v.ref);
}

double error_decades(const CrossReport& r, size_t i) {
  double ref = r.values[i].ref;
  double unit = float_ulp(point_scale(std::isfinite(ref) ? ref : 0, r.points[i]));
  return std::log10(pixel_difference(r, i) / unit);
}

Image error_image(const CrossReport& r, const HitPoints& hits, int width, int height) {
  Image img{width, height, std::vector<uint8_t>(size_t(width) * size_t(height) * 4, 0)};
  for (size_t k = 3; k < img.rgba.size(); k += 4) img.rgba[k] = 255;  // misses black
  for (size_t i = 0; i < hits.pixel.size(); ++i) {
    uint8_t* px = &img.rgba[hits.pixel[i] * 4];
    double e = error_decades(r, i);
    if (std::isinf(pixel_difference(r, i))) {
      std::copy(render::kNanColor.begin(), render::kNanColor.end(), px);
      continue;
    }
    steps::V3 c = steps::heat(float(std::clamp(std::isnan(e) ? 0.0 : e, 0.0, double(kErrorDecades)) / kErrorDecades));
    px[0] = steps::unorm8(c.x), px[1] = steps::unorm8(c.y), px[2] = steps::unorm8(c.z);
  }
  // The legend strip, as the steps view draws its own (cpu.cpp write).
  float W = float(width), H = float(height), hs = std::max(2.0f, std::floor(H / 16.0f));
  for (int y = 0; y < height; ++y) {
    float fy = float(height - 1 - y) + 0.5f;
    if (fy >= hs) continue;
    for (int x = 0; x < width; ++x) {
      steps::V3 c = steps::legend(float(x) + 0.5f, fy, hs, W, kErrorDecades);
      uint8_t* px = &img.rgba[(size_t(y) * size_t(width) + size_t(x)) * 4];
      px[0] = steps::unorm8(c.x), px[1] = steps::unorm8(c.y), px[2] = steps::unorm8(c.z);
    }
  }
  return img;
}

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The median of the drawn pair's differences in ULPs of the point's scale.
double median_ulps(const CrossReport& r) {
  std::vector<double> u(r.points.size());
  for (size_t i = 0; i < u.size(); ++i) u[i] = std::pow(10.0, error_decades(r, i));
  auto mid = u.begin() + std::ptrdiff_t(u.size() / 2);
  std::nth_element(u.begin(), mid, u.end());
  return *mid;
}

}  // namespace

std::string error_summary(const CrossReport& r, const HitPoints& hits, int width, int height, const render::Vec3& origin) {
  const PairWorst& w = drawn_pair(r);
  size_t i = w.index, px = hits.pixel[i];
  const Point& p = r.points[i];
  const PointValues& v = r.values[i];
  double unit = float_ulp(point_scale(std::isfinite(v.ref) ? v.ref : 0, p)), share = 100.0 * double(hits.pixel.size()) / (double(width) * height);
  return "error view: " + std::string(w.name) + " at " + std::to_string(hits.pixel.size()) + " hit pixels (" +
         fmt("%.1f", share) + "% of " + std::to_string(width) + "x" + std::to_string(height) + "): median " +
         fmt("%.3g", median_ulps(r)) + " ULPs, worst " + fmt("%.3g", w.diff) + " (" + fmt("%.3g", w.diff / unit) +
         " ULPs, e = " + fmt("%.2f", std::log10(w.diff / unit)) + ") at pixel (" + std::to_string(px % size_t(width)) +
         ", " + std::to_string(px / size_t(width)) + "), point (" + fmt("%.9g", p[0] + origin[0]) + ", " +
         fmt("%.9g", p[1] + origin[1]) + ", " + fmt("%.9g", p[2] + origin[2]) + "): double " + fmt("%.17g", v.ref) +
         ", " + (r.has_gpu ? "gpu " + fmt("%.9g", v.gpu) + ", float " : "float ") + fmt("%.9g", v.flt) +
         ", float's forward error bound " + (std::isfinite(v.bound) ? fmt("%.3g", v.bound) : std::string("none")) +
         "; colour: e = log10 of the difference in float ULPs of the point's scale, 0 (dark blue) to " +
         std::to_string(kErrorDecades) + " (red), misses black";
}

}  // namespace sdf::driver
