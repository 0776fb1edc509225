// An image against its reference: the error metrics of `sdfc tradeoff`.
//
// Takes two renders of the same scene, camera and size: each as its shaded
// image (RGBA8) and its ray readout (per pixel the primary ray's class bits,
// step count and hit distance t); gives the numbers a trade-off table
// reports. Every metric is defined here and nowhere else:
//
// - psnr: of the shaded images' RGB, peak 255, over every pixel; identical
//   images give kPsnrIdentical (99 dB, as the renderer's parity tests cap it),
//   and no metric is ever above it. The error of a config is its psnr
//   against the reference drawn at the config's own aa (`sdfc tradeoff`
//   draws the reference once per aa the configs use): at equal sampling it
//   measures what the march, normal, AO, shadow and fbm knobs lose. Against
//   a reference at another aa the aliasing of the edges dominates the
//   mean squared error and hides those knobs (draft scored above default on
//   columns.sdf that way). What aa itself buys is psnr_ref_aa: the same
//   psnr against the reference at the reference's aa (2).
// - mismatch: the share of pixels whose hit/miss (kPixelHit) differs.
// - depth_mean, depth_max: |t - t_ref| / t_ref over the pixels both hit,
//   relative to the reference's t (a scene's size does not change it); 0 when
//   no pixel is hit by both.
// - wrong_surface: the share of the image's pixels that both hit and
//   whose |t - t_ref| / t_ref exceeds kWrongSurfaceDepth: the ray stopped
//   on another surface than the reference's (it tunnelled through a thin
//   part, or stopped short on a bloated one or beside a silhouette). A hit
//   on the right surface within the hit threshold h of t is off by about
//   h t / sin(angle to the surface): under 5% down to 0.5 degrees at the
//   default h (4e-4), 1.8 degrees at draft's (1.6e-3). Hit/miss agreement
//   can hide what this counts (a tunnelled ray hits what lies behind).
// - overshoot: the share of the image's pixels with kPixelOvershoot;
//   out_of_steps: with kPixelOutOfSteps.
// - ssim: the structural similarity (Wang et al. 2004) of the shaded
//   images' luma (0.299 R + 0.587 G + 0.114 B of the stored 8-bit values),
//   the mean over windows of kSsimWindow x kSsimWindow pixels placed every
//   kSsimWindow / 2 pixels (one window the image's size when it is
//   smaller), each with the population means, variances and covariance and
//   C1 = (0.01 * 255)^2, C2 = (0.03 * 255)^2; 1 when identical. Against the
//   reference at the config's aa, as psnr. PSNR weighs every pixel's error
//   alike; SSIM sees lost structure (banding, a missing edge) that a few
//   dB hide.
// - steps_mean, steps_p99: primary steps per ray (the first sample's), mean
//   and 99th percentile (nearest rank).
// Field evaluations per pixel depend on the backend and are the driver's.
#pragma once
#include <cstdint>
#include <vector>

#include "image.h"
#include "settings.h"

namespace sdf::render {

inline constexpr double kPsnrIdentical = 99.0;
inline constexpr double kWrongSurfaceDepth = 0.05;  // |dt| / t above which a hit is on another surface
inline constexpr int kSsimWindow = 8;

// Per pixel, top row first: the primary ray of the pixel's first sample.
struct RayReadout {
  int width = 0, height = 0;
  std::vector<uint8_t> cls{};     // PixelClass bits
  std::vector<uint32_t> steps{};  // primary steps
  std::vector<double> t{};        // the ray's length at its end; read only where cls has kPixelHit
};

// The class bits and steps of a stats-view image (settings.h), t left 0.
RayReadout rays_of_stats(const Image& stats);

struct Metrics {
  double psnr = kPsnrIdentical;         // against the reference at the config's aa: the error
  double psnr_ref_aa = kPsnrIdentical;  // against the reference at its own aa
  double mismatch = 0;
  double depth_mean = 0, depth_max = 0;
  size_t both_hit = 0;
  double wrong_surface = 0;
  double overshoot = 0, out_of_steps = 0;
  double ssim = 1;
  double steps_mean = 0, steps_p99 = 0;
};

// shaded and rays of one config against the reference's: ref_shaded drawn
// at the config's aa, ref_aa_shaded at the reference's (the same image when
// the aa agree; the rays are the first sample's, so one readout serves).
// Images of different sizes compare over the pixels they share (the driver
// never gives such).
Metrics compare(const Image& shaded, const RayReadout& rays, const Image& ref_shaded, const RayReadout& ref_rays,
                const Image& ref_aa_shaded);

double psnr(const Image& a, const Image& b);
// SSIM as above; images of different sizes compare over the pixels they
// share.
double ssim(const Image& a, const Image& b);
// A difference image of a against b, for the eye: per pixel the largest
// absolute difference of R, G and B, times 4 and clamped to 255, in grey
// (black: identical), A 255. Over the pixels they share.
Image difference_image(const Image& a, const Image& b);
// The q-quantile (0..1) by nearest rank; 0 for no values.
double percentile(std::vector<uint32_t> values, double q);

}  // namespace sdf::render
