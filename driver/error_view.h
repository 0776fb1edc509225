// sdfc render --view error: per pixel, how far the distance the render
// computes in float (the GPU shader on GL, the float interpreter with
// --backend cpu) is from the double interpreter's at the pixel's hit point,
// as a heat map with its legend, and a one-line summary.
//
// The hit points are the CPU renderer's in double: each pixel's ray (one
// sample at the pixel's centre) marched in double, and the point eye + dir * t
// where its march stopped on the surface, in the drawn scene's frame (frame.h:
// about the render origin, with the image's fbm octaves), so the field
// compared is the one the render evaluates. The comparison is sdfc
// crosscheck's (crosscheck.h) over those points: each rounded to float, the
// double interpreter the reference.
//
// The scale: a hit pixel's value is e = log10(|a - d| / u), a the float or
// GPU distance, d the double one and u one float ULP of the point's scale
// (crosscheck.h point_scale: the largest of |d|, |x|, |y|, |z|, the point
// in the coordinates the render evaluates, about its origin), clamped to
// [0, kErrorDecades]: 0 is an error of at most one rounding of the point's
// coordinates, kErrorDecades (10^7 ULPs, about 2^23) every digit float has.
// It is drawn through the steps view's heat map (dark blue, cyan, yellow,
// red as e goes from 0 to kErrorDecades), with its legend strip along the
// bottom (1/16 of the height) labelled 0 and 7. crosscheck's tolerance, 64
// ULPs, is e = 1.8 (its absolute floor, 4e-6, lies higher where the scale is
// below 0.5). Misses are black; a pixel where one value is NaN and the other
// is not is the NaN colour (settings.h kNanColor, magenta).
#pragma once
#include <string>
#include <vector>

#include "crosscheck.h"
#include "frame.h"
#include "image.h"

namespace sdf::driver {

inline constexpr int kErrorDecades = 7;
// --view's spelling and its line in --help (beside views.def's: this view is
// the host's, drawn from the ray view's hits, not a branch of march.glsl).
inline constexpr const char* kErrorView = "error";
inline constexpr const char* kErrorViewHelp =
    "per hit, the distance's float error against double: log10 of float ULPs at the point, 0 to 7, a legend along "
    "the bottom; the GPU's on GL";

// The surface under each pixel of the plan's first frame, in the drawn
// scene's coordinates: the points and, beside each, its pixel (row by row
// from the top). Empty when no pixel's ray meets the surface; nullopt when
// the render was cancelled.
struct HitPoints {
  std::vector<Point> points;
  std::vector<size_t> pixel;
};
std::optional<HitPoints> hit_points(const render::FramePlan& plan, const FrameInputs& frame, Cancel* cancel);

// The pair the view draws: gpu - double with a GPU, else float - double.
const PairWorst& drawn_pair(const CrossReport& r);
// Point i's difference of the drawn pair, and its e of the scale above
// (unclamped: -inf for no difference, inf for a NaN against a number).
double pixel_difference(const CrossReport& r, size_t i);
double error_decades(const CrossReport& r, size_t i);

// The heat map of a report over hit points (crosscheck() of hits.points).
Image error_image(const CrossReport& r, const HitPoints& hits, int width, int height);

// "error view: gpu - double at N hit pixels (P% of WxH): median M ULPs,
// worst D (U ULPs, e = E) at pixel (X, Y), point (...): double ..., gpu ...,
// float ..., float's forward error bound B; colour: ...": the worst is
// crosscheck's (against its tolerance), the pixel x from the left and y from
// the top, the point in world coordinates (the origin added), the bound
// tests/oracle/error_bound.h's ("none" where it has none).
std::string error_summary(const CrossReport& r, const HitPoints& hits, int width, int height,
                          const render::Vec3& origin);

}  // namespace sdf::driver
