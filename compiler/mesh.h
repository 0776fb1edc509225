// Mesher: a scene's distance field and a box -> a triangle mesh of its
// surface (sdfc mesh).
//
// Method: manifold dual contouring on a uniform grid. The field is sampled
// by the batch interpreter (float, or double with use_double) at the grid's
// corners, a slab of corner layers at a time shared by the threads, so
// memory stays a few slabs whatever the resolution. Inside is f < 0; NaN
// counts as outside. The field meshed is max(f, box), box the distance to
// the bounds inset by half a cell: every corner on the grid's faces is then
// outside, and a surface the bounds cut is closed by a flat cap there.
//
// On each edge where the sign changes, the crossing is found by linear
// interpolation refined by kRefineSteps steps of regula falsi, and its normal
// by central differences of the field (step kNormalStep cells). In each cell
// the crossing edges form the marching-cubes polygons of the cell's sign
// configuration: on every face two crossing edges pair up, and a face with
// four (an ambiguous face) pairs them by the asymptotic decider computed from
// that face's four corner values alone, so both cells that share the face
// pair its edges the same way. Each polygon (a patch) gets its own vertex:
// the minimiser of its crossings' QEF (sum of squared distances to the
// tangent planes), solved about their mass point with eigenvalues below
// kQefTruncation of the largest dropped (the mass point where the QEF is
// singular), then clamped into the cell inset by kCellInset cells. Every
// crossing edge then gives a quad of the four vertices around it, oriented
// so the normal points from inside to outside, split into the two triangles
// of better shape (the larger smallest quality).
//
// A face where one patch holds both of the face's pairs in the cell on each
// side (a saddle finer than a cell) is paired the other way instead (a face
// flip): the dual mesh would otherwise join those two vertices by an edge
// of four triangles. The two pairs are oriented alike around the patch's
// cycle, so the other pairing always cuts it in two, on both sides: flips
// only split patches. They are repeated until no face needs one (this ends:
// at most four patches a cell), per slab, with the layer of cells above the
// slab; the faces a slab shares with the one below were decided there and
// stay right as cells split further. Both cells of a face read one flip bit.
//
// Guarantees, for any field: every crossing edge lies inside the grid and has
// its four cells, so it gives its quad, and every mesh edge is used as often
// in one direction as in the other (closed, consistently oriented, outward
// normals). With one vertex per patch and no face left to flip, each dual
// edge joins two patches through one pair of one face: exactly two
// triangles an edge, once each way, and one fan of triangles around each
// vertex (check_mesh counts any exception; the tests find none). Vertices of
// different cells are distinct points (each lies strictly inside its cell).
// The mesh is the same whatever the thread count.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scene.h"

namespace sdf {

inline constexpr int kRefineSteps = 2;
inline constexpr double kNormalStep = 0.01;      // cells
inline constexpr double kQefTruncation = 0.05;   // of the largest eigenvalue
inline constexpr double kCellInset = 1e-3;       // cells
inline constexpr int kMaxCellsPerAxis = 2048;  // along an axis of the box a caller asks for
inline constexpr int kMaxPadCells = 2;         // the cells a caller may pad that box with on each side
inline constexpr int kMaxGridCellsPerAxis = kMaxCellsPerAxis + 2 * kMaxPadCells;  // the grid meshed
inline constexpr size_t kMaxTriangles = size_t{1} << 25;  // 33.5 M: about 1.6 GB of STL
inline constexpr size_t kSlabPoints = size_t{1} << 20;   // corner values sampled at a time

struct Mesh {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

struct MeshOptions {
  std::array<double, 3> lo{}, hi{};  // the box meshed
  double cell = 0;                   // the grid's cell edge: cells = ceil((hi - lo) / cell) per axis, centred on the box
  double time = 0;
  std::vector<double> params = {};   // one per scene param; empty: the defaults
  bool use_double = false;
  unsigned threads = 0;              // 0: every core (parallel.h worker_count)
  size_t max_triangles = kMaxTriangles;
  size_t slab_points = kSlabPoints;  // corner values sampled at a time (at least a layer)
  // Called after each slab with the share of the grid done (0..1].
  std::function<void(double)> progress = {};
};

struct MeshResult {
  Mesh mesh;
  std::array<int, 3> cells{};     // the grid
  std::array<double, 3> origin{}; // its lowest corner
  size_t evaluations = 0;         // field evaluations
  std::string error;              // not empty: no mesh (over max_triangles, a grid over kMaxGridCellsPerAxis, no surface)
};

// The grid cells along each axis for a box and cell size (at least 1); an
// axis over kMaxGridCellsPerAxis gives that limit + 1.
std::array<int, 3> mesh_cells(const std::array<double, 3>& lo, const std::array<double, 3>& hi, double cell);

MeshResult mesh_scene(const Scene& scene, const MeshOptions& options);

// Topology and measures of a mesh, for tests and the report.
struct MeshCheck {
  size_t boundary_edges = 0;     // an edge used in one direction only
  size_t overused_edges = 0;     // an edge used more than once in one direction (non-manifold or misoriented)
  size_t fan_vertices = 0;       // vertices whose triangles form more than one fan (non-manifold vertices)
  size_t unused_vertices = 0;
  size_t degenerate = 0;         // triangles of zero area (in double)
  long long euler = 0;           // V - E + F over the used vertices
  double volume = 0, area = 0;   // enclosed (signed: positive for outward normals) and surface
  bool closed() const { return boundary_edges == 0 && overused_edges == 0; }
  bool manifold() const { return closed() && fan_vertices == 0; }
};
MeshCheck check_mesh(const Mesh& mesh);

}  // namespace sdf
