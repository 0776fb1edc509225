// sdfc crosscheck's analysis: a scene's distance at a set of points by the
// double interpreter (the reference), the float interpreter and, when given,
// the GPU shader, compared point by point against one tolerance; at the worst
// point the IR walked node by node in float and in double to find the op
// where the float evaluation's relative error jumps (the op that amplified
// the rounding); every op whose operands fall outside its GPU domain (the
// domain column of ops.def); and the forward error bound of the float
// evaluation (tests/oracle/error_bound.h) at every point.
//
// Every backend evaluates at the same points: each is rounded to float
// first, the point the shader sees, and the double interpreter evaluates
// there too, so a difference is the evaluation's own and not the input's.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "audit.h"
#include "driver.h"
#include "gl_context.h"
#include "host_uniforms.h"
#include "scene.h"

namespace sdf::driver {

using Point = std::array<double, 3>;

// The tolerance of every pair (GPU, float, double): |a - b| <= max(kCrossAbs,
// kCrossUlps float ULPs of the larger of |reference| and the point's largest
// coordinate): the 64 ULP and 4e-6 of tests/unit/gl_test.cpp, the ULP taken at
// the point's scale too, since a field's rounding follows its coordinates.
inline constexpr double kCrossAbs = 4e-6;
inline constexpr double kCrossUlps = 64;
double cross_tolerance(double reference, const Point& p);
// The scale a difference at p is measured against: the largest of
// |reference|, |x|, |y| and |z| (the tolerance's, and the error view's unit
// is a float ULP of it).
double point_scale(double reference, const Point& p);
// The spacing of floats at |v| (inf for a v beyond float's range).
double float_ulp(double v);
// |a - b| of two backends' values: 0 where both are NaN or both the same
// infinity, inf where only one is NaN.
double pair_difference(double a, double b);

// n points in the box pulled onto the surface by Newton steps on the double
// field (each beside the random point it started from and the same a hair,
// a thousandth of the box, either side along x): 4n points, rounded to
// float, the same on every run.
std::vector<Point> surface_points(const Scene& scene, const FrameInputs& frame, const render::AuditBounds& box,
                                  size_t n);

// The values at one point: the double reference, the float interpreter's,
// the GPU's (NaN without a GPU) and the forward error bound of the float
// evaluation (inf where it has none).
struct PointValues {
  double ref = 0, flt = 0, gpu = 0, bound = 0;
};

// One node on the path the worst point's error takes up to the distance:
// its double and float values and the float's relative error there.
struct PathStep {
  NodeId node = 0;
  double ref = 0, flt = 0, rel = 0;
};

// An op evaluated outside its GPU domain: its first node and its span (the
// nodes of one op with one span are one miss), at how many points, and the
// first of them with the op's operands there (in double).
struct DomainMiss {
  NodeId node = 0;
  Span span{};
  size_t count = 0;
  Point at{};
  std::array<double, 3> operands{};
  size_t last_point = SIZE_MAX;  // the last point counted
};

// The largest difference of one pair over the points, by its ratio to the
// tolerance.
struct PairWorst {
  const char* name = "";  // "float - double", "gpu - double", "gpu - float"
  size_t index = 0;       // the point
  double diff = 0, ulps = 0, tolerance = 0;
  size_t over = 0;        // points over the tolerance
  double ratio() const { return diff / tolerance; }
};

struct CrossReport {
  std::vector<Point> points;
  std::vector<PointValues> values;
  bool has_gpu = false;
  std::vector<PairWorst> pairs;  // float - double, then with a GPU gpu - double and gpu - float
  size_t worst_pair = 0;         // the pair with the largest ratio
  // From the bottom of the worst point's error path (where its error is
  // born) up to the distance; amplifier indexes it: the first node whose
  // relative error is kJump times its operand's (and 2^-24's), if any.
  std::vector<PathStep> path;
  std::optional<size_t> amplifier;
  double jump = 0;  // the amplifier's factor
  std::vector<DomainMiss> misses;  // in node order
  // The bound over the points where it is finite; how many have none.
  double max_bound = 0;
  size_t unbounded = 0, beyond_bound = 0;  // beyond: float - double over the bound (an oracle failure)
  const PairWorst& worst() const { return pairs[worst_pair]; }
  bool passed() const;
};

// The relative error jump that names an amplifier: ten bits lost at one op.
inline constexpr double kJump = 1024;

// gpu, when given, holds the shader's distance at each point.
CrossReport crosscheck(const Scene& scene, const FrameInputs& frame, std::vector<Point> points,
                       const std::vector<float>* gpu);

// ---- The GPU's side (crosscheck_cmd.cpp), shared with render --view error.

struct GpuProbeOptions {
  gl::Backend backend = gl::Backend::Auto;
  bool verbose = false;          // say which GL backend was used
  size_t shader_budget = 0;      // compiler/shader_budget.h
  std::string scene_name;        // for the shader's header
};

// The probe shader's distances of scene at the points, each rounded to float
// (gl_draw.h gl::probe). scene is c's or one drawn from it (a render's plan's
// drawn scene), whose line table names the expression behind a line the GL
// driver rejects. nullopt after a message on stderr, with the exit status in
// rc: kInputError over the shader budget, kNoGl without a context,
// kInternal when glslang or the driver rejects the shader.
std::optional<std::vector<float>> gpu_distances(const Compilation& c, const Scene& scene, const GpuProbeOptions& options,
                                                const FrameInputs& frame, const std::vector<Point>& pts, int& rc);

// The note (N0070) at the span of the op where the worst point's relative
// error jumps (r.amplifier, which must be set), on stderr; scene is the one
// r was computed on (c's, or one drawn from it).
void note_amplifier(const Compilation& c, const Scene& scene, const CrossReport& r);

}  // namespace sdf::driver
