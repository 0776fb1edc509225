// sdfc_lod_bench: what fbm's level of detail (render/detail.h) costs the
// image and saves the march, against the distance from the camera.
//
// Takes two fbm-displaced scenes, each drawn as `sdfc render` draws it
// (render/frame.h plan_frame) by the CPU renderer at --size (default
// 320x180) and the default settings (their aa), with LOD on and off:
//   (a) a displaced ground plane seen at a grazing angle, so one image
//       spans distances from 1 to 64: per band of the primary ray's
//       length t (the first sample's, from the LOD-off render), the pixels
//       both renders hit there, the PSNR of LOD on against off over them
//       (render/compare.h psnr), and the primary steps per ray of each;
//   (b) a displaced sphere seen from 3 to 48 units: per distance, the PSNR
//       of the whole image, the octaves the drawn scene keeps, and per
//       pixel the field evaluations and the distance's instructions run
//       (CpuCounters) of each render.
// Both renders at one sample's first ray; the figures are deterministic.
//
//   build/tests/sdfc_lod_bench [--size WxH]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "compare.h"
#include "compile.h"
#include "cpu.h"
#include "frame.h"

namespace {

using namespace sdf;
using render::RenderSettings;

constexpr const char* kDisplacement = "0.05 * fbm(4 * p, octaves: 8)";

// One render: the shaded image, its rays, and the counters.
struct Shot {
  Image shaded;
  std::vector<render::RayPixel> rays;
  render::RayReadout stats;
  render::CpuCounters counters;
  size_t noise = 0;  // noise nodes the drawn scene reaches
};

size_t noise_nodes(const Scene& s) {
  size_t n = 0;
  std::vector<char> live = s.ir.reached(s.root_nodes());
  for (size_t i = 0; i < live.size(); ++i) n += live[i] && s.ir.node(static_cast<NodeId>(i)).op == Op::Noise;
  return n;
}

Shot draw(const Scene& world, RenderSettings st, int w, int h) {
  render::FramePlan plan = render::plan_frame(world, {.width = w, .height = h, .settings = st, .frame_camera = false});
  Shot out;
  out.noise = noise_nodes(plan.drawn);
  RenderSettings drawn = plan.drawn_settings(plan.first);
  auto img = render::render_cpu(plan.drawn, drawn, plan.inputs(0),
                                {.width = w, .height = h, .counters = &out.counters, .rays = &out.rays});
  out.shaded = std::move(*img);  // nullopt only when cancelled: there is no cancel here
  drawn.view = render::View::Stats;
  out.stats = render::rays_of_stats(*render::render_cpu(plan.drawn, drawn, plan.inputs(0), {.width = w, .height = h}));
  return out;
}

// The pixels of `band` (1 where it holds) of two images, RGBA8.
Image masked(const Image& img, const std::vector<char>& band) {
  Image out = img;
  for (size_t i = 0; i < band.size(); ++i)
    if (!band[i]) out.rgba[4 * i] = out.rgba[4 * i + 1] = out.rgba[4 * i + 2] = 0;
  return out;
}

void plane_table(int w, int h) {
  Compilation c = compile("plane.sdf", std::string("scene = p.y + ") + kDisplacement);
  RenderSettings on;
  on.camera.eye = {0, 0.6, 0};
  on.camera.target = {0, 0.2, -4};
  RenderSettings off = on;
  off.detail.lod = false;
  Shot a = draw(*c.scene, on, w, h), b = draw(*c.scene, off, w, h);
  std::printf("(a) `scene = p.y + %s`, eye 0.6 above it, by the primary ray's length t:\n\n", kDisplacement);
  std::printf("| t | pixels | PSNR on vs off (dB) | steps on | steps off |\n|---|---|---|---|---|\n");
  for (double lo = 0; lo < 64; lo = lo == 0 ? 1 : 2 * lo) {
    double hi = lo == 0 ? 1 : 2 * lo;
    std::vector<char> band(b.rays.size(), 0);
    size_t n = 0;
    double steps_a = 0, steps_b = 0;
    for (size_t i = 0; i < band.size(); ++i) {
      bool hit = (a.rays[i].cls & render::kPixelHit) && (b.rays[i].cls & render::kPixelHit);
      if (!hit || b.rays[i].t < lo || b.rays[i].t >= hi) continue;
      band[i] = 1, ++n;
      steps_a += a.stats.steps[i], steps_b += b.stats.steps[i];
    }
    if (n == 0) continue;
    double p = render::psnr(masked(a.shaded, band), masked(b.shaded, band));
    // psnr averages over every pixel: over the band's alone, add back the
    // others' zero error (10 log10 of the share)
    if (p < render::kPsnrIdentical) p = std::min(render::kPsnrIdentical, p - 10 * std::log10(double(band.size()) / double(n)));
    std::printf("| %g-%g | %zu | %.1f | %.1f | %.1f |\n", lo, hi, n, p, steps_a / double(n), steps_b / double(n));
  }
  std::printf("\n");
}

void sphere_table(int w, int h) {
  Compilation c = compile("rock.sdf", std::string("scene = sphere(1) + ") + kDisplacement);
  std::printf("(b) `scene = sphere(1) + %s`, by the eye's distance from its centre:\n\n", kDisplacement);
  std::printf("| distance | PSNR on vs off (dB) | octaves on | evaluations/pixel on | off | instructions/pixel on | off |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  double px = double(w) * double(h);
  for (double dist : {3.0, 6.0, 12.0, 24.0, 48.0}) {
    RenderSettings on;
    on.camera.eye = {0, 0.4 * dist, dist};
    on.camera.target = {0, 0, 0};
    on.camera.fov = 50;
    RenderSettings off = on;
    off.detail.lod = false;
    Shot a = draw(*c.scene, on, w, h), b = draw(*c.scene, off, w, h);
    std::printf("| %g | %.1f | %zu of 8 | %.1f | %.1f | %.0f | %.0f |\n", dist, render::psnr(a.shaded, b.shaded), a.noise,
                double(a.counters.field_evals) / px, double(b.counters.field_evals) / px,
                double(a.counters.instructions) / px, double(b.counters.instructions) / px);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int w = 320, h = 180;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--size" && i + 1 < argc && std::sscanf(argv[++i], "%dx%d", &w, &h) == 2 && w > 0 && h > 0) continue;
    std::fprintf(stderr, "usage: sdfc_lod_bench [--size WxH]\n");
    return 2;
  }
  std::printf("fbm level of detail, LOD on against off: CPU renderer, %dx%d, default settings\n\n", w, h);
  plane_table(w, h);
  sphere_table(w, h);
  return 0;
}
