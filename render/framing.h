// Automatic framing: a camera that fills the frame with the scene's finite
// part, and the render report that says where the camera is and what it saw.
//
// How the bounds are found: by sampling, not by interval arithmetic. The
// distance field is evaluated by the interpreter (Evaluator<double>, at the
// frame's time and params) at the centres of the cells of an octree over the
// search box [-kSearchRadius, kSearchRadius]^3. A cell is kept when
// |d(centre)| <= kCellSlack * (its half diagonal): for a field whose Lipschitz
// constant is at most kCellSlack no cell that holds a piece of the surface is
// dropped. Kept cells are split in eight, level after level (cells nearest
// the origin first when a level would keep more than kMaxSearchCells; once a
// finite part is found, only cells within its size of it), until the finite
// part's bounds are kMinCellsAcross cells across, kMaxEvaluations are spent,
// or a level holding a finite part would keep more than kMaxCells.
//
// Infinite parts: at each level a kept cell belongs to an infinite part when,
// along some axis, the run of kept cells through it reaches the search box's
// edge or a region the search did not refine (a ground plane, an infinite
// cylinder, the outer copies of a repetition). The finite part is what
// remains; when that still reaches within two cells of the search box's
// faces (an infinite part not along an axis, such as a tilted plane or rays
// from the origin), the scene counts as all infinite. A finite object that stays inside an infinite part's layer of
// cells until the search has spent kMaxEvaluations (a small object lying on
// a plane far from the origin: the plane's cells are refined nearest the
// origin first), or that is farther from the first finite part found than
// that part's size while still hidden in such a layer, is not found.
//
// At any scale: where this search finds nothing finite and |d(0)| exceeds
// a hundredth of kSearchRadius (the origin deep inside a large solid, or far
// from a lone object), a second search covers 16 |d(0)| around the origin;
// where the deepest level still sees the finite part fewer than
// kMinCellsAcross cells across, the search is run again inside its bounds
// (at most 8 times). A level that keeps no cell means no surface. lo..hi
// are the octree's whole cells; view_lo..view_hi, what the camera frames,
// the same with each face refined further, so that a scaled copy of a
// scene is framed as the scene scaled.
//
// Grounds, for the camera only: a layer of kept cells that reaches the
// search box's four corner columns across the up axis and neither its top
// nor its bottom (a plane, a displaced terrain; not rods through the
// origin nor the walls of a room) is a ground. Its height is read from the
// lowest cells of the columns far from the search's centre; a finite cell
// stands on it where its column holds a cell of its part clearly above
// that height (more than the relief seen there). Where every finite part
// stands (objects on a plane, columns on a floor) the camera frames the
// finite part as above; else (a terrain's hills) a second search absorbs
// the parts that do not stand and the camera frames what remains, or, with
// nothing left, looks across the ground from a bit above. A field that
// keeps no cell of the large box and reaches no edge (a fractal's distance
// estimate far out) is searched in smaller boxes for the camera. None of
// this changes found, lo..hi or infinite, which sdfc mesh, sdfc audit and
// the step bounds read: they are the run test's alone.
//
// The camera looks from the default camera's direction (eye - target of
// `defaults`) at the centre of the view bounds, from the nearest distance at which
// all eight corners of the bounds lie inside both fields of view; up and fov
// are the defaults'. With nothing finite found (an empty field, one that is
// NaN at every sample, or only infinite parts such as a single plane) the
// camera is `defaults` and `how` says why.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "host_uniforms.h"
#include "scene.h"
#include "settings.h"

namespace sdf::render {

inline constexpr double kSearchRadius = 1e4;
inline constexpr double kCellSlack = 2.0;
inline constexpr size_t kMaxSearchCells = 4000;  // cells kept a level while nothing finite is found
inline constexpr size_t kMaxCells = 30000;        // cells kept a level around a finite part
inline constexpr double kMinCellsAcross = 32;
inline constexpr size_t kMaxEvaluations = 500000;  // the search stops after the level that passes this
inline constexpr double kRowRatio = 3;  // bounds this many times longer one way than the others are a row

struct Framing {
  Camera camera;
  bool found = false;             // false: nothing finite was found (lo..hi are not set)
  bool framed = false;            // the camera was placed (found, or a ground or a row alone); else it is the default
  bool ground = false;            // the camera's search found a ground: a layer spanning the search's sides
  bool infinite = false;          // some surface reaches the search's edge (a plane): left out of lo..hi
  Vec3 lo{}, hi{};                // the bounds found: whole cells of the octree
  Vec3 view_lo{}, view_hi{};      // the bounds the camera frames (framed): its finite part with each face refined
  std::string how;                // one line for --verbose: where the camera is and why
  // For the march: the ray length that reaches past the bounds seen from the
  // eye (0 when not found), and the eye's distance over the default camera's
  // (1 when not found), by which a renderer may scale fog.
  double far = 0, scale = 1;
  size_t evaluations = 0;         // field evaluations the search took
};

Framing frame_scene(const Scene& scene, const FrameInputs& frame, double aspect, const Camera& defaults = {});

// Fits the settings to a framing that found something (else leaves them):
// its camera; for a scene of another size than the default camera's
// (scale != 1), the far distance times the scale (at least the framing's,
// which scales a fog the scene does not set: RenderSettings::fog), the AO's and shadows' lengths and the
// smallest step times the scale and the AO's strength over it, so the framed
// scene is drawn as a default-sized one, and, below scale 1, the hit and
// normal epsilons times the scale (they are absolute for t < 1).
void fit_settings(const Framing& framing, RenderSettings& settings);

// The render report (sdfc render --verbose, and warnings without it).
struct ReportInputs {
  const Camera& camera;
  bool camera_given = false;       // by the scene or the command line
  const Framing* framing = nullptr;  // when the camera was framed automatically
  double field_at_eye = 0;         // the distance at the eye (interpreter, double)
  const RenderStats* stats = nullptr;  // from the stats view; null when the renderer has none
  size_t magenta = 0, pixels = 0;  // non-finite pixels counted in the image itself
  double far = 0;                  // the march's far distance
};
struct Report {
  std::vector<std::string> info;      // for --verbose
  std::vector<std::string> warnings;  // printed always, "sdfc: warning: " before each
};
Report render_report(const ReportInputs& in);

// "(1.5, -2, 3)": a vector as the report and the command line write it.
std::string format_vec(const Vec3& v);

}  // namespace sdf::render
