// sdfc mesh: a triangle mesh of the scene's surface (compiler/mesh.h) to an
// STL, OBJ or PLY file (compiler/mesh_io.h), standard output or a device.
// The format: --format, else -o's extension; with neither ("-", /dev/null,
// a name without .stl, .obj or .ply), or a --format that names another
// format than the extension, a usage error.
//
// The box: --bounds, or the scene's finite part as the framing search finds
// it (render/framing.h) padded by kPadCells cells on every side; a
// scene with an infinite part (a plane) or nothing finite needs --bounds.
// The cell: --cell, or the longest side of the (unpadded) box over
// --resolution (default kDefaultResolution); either way at most
// kMaxCellsPerAxis cells along a side of the unpadded box. On stderr: a progress line for
// runs over a second (redrawn on a terminal), then the triangles, vertices,
// grid and time.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "commands.h"
#include "driver.h"
#include "framing.h"
#include "mesh.h"
#include "mesh_io.h"
#include "parallel.h"
#include "source.h"

namespace sdf::driver {

namespace {

constexpr int kDefaultResolution = 128;
constexpr int kPadCells = kMaxPadCells;

struct MeshArgs {
  std::string scene, out, format, bounds;
  std::optional<int> resolution;
  std::optional<double> cell;
  double time = 0;
  std::vector<std::string> sets;
  bool use_double = false;
  unsigned threads = 0;
};

using Vec = std::array<double, 3>;

// --bounds X0,Y0,Z0:X1,Y1,Z1: finite, lo < hi on every axis.
void parse_bounds(const std::string& text, Vec& lo, Vec& hi) {
  size_t colon = text.find(':');
  std::string why;
  auto fail = [&](const std::string& what) {
    throw UsageError{"--bounds expects X0,Y0,Z0:X1,Y1,Z1 (the box's lowest and highest corners), got '" + text + "': " + what};
  };
  if (colon == std::string::npos) fail("no ':' between the two corners");
  if (!parse_point(std::string_view(text).substr(0, colon), lo[0], lo[1], lo[2], &why)) fail("the first corner: " + why);
  if (!parse_point(std::string_view(text).substr(colon + 1), hi[0], hi[1], hi[2], &why)) fail("the second corner: " + why);
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]) || std::fabs(lo[a]) > 1e30 || std::fabs(hi[a]) > 1e30)
      fail("the coordinates must be finite, at most 1e30 in size");
    if (!(lo[a] < hi[a])) fail(std::string("the first corner must be below the second on every axis (not on ") + "xyz"[a] + ")");
  }
}

// The file's format from --format and -o's extension (see the header).
MeshFormat output_format(const MeshArgs& a) {
  std::optional<MeshFormat> named = mesh_format_named(a.format), by_ext = mesh_format_for(a.out);
  if (named && by_ext && *named != *by_ext)
    throw UsageError{"--format " + a.format + " disagrees with -o " + shown(a.out) + ", whose extension names " +
                     mesh_format_name(*by_ext) + ": give one format (or a name without .stl, .obj or .ply)"};
  if (named) return *named;
  if (by_ext) return *by_ext;
  if (a.out == "-") throw UsageError{"-o -: standard output has no extension to name the format: add --format stl, obj or ply"};
  throw UsageError{"-o " + shown(a.out) + ": no .stl, .obj or .ply extension names the format: add --format stl, obj or ply"};
}

void check_args(const MeshArgs& a) {
  output_format(a);
  refuse_input_as_output(a.scene, a.out);
  if (a.resolution && a.cell) throw UsageError{"give --resolution or --cell, not both"};
  if (a.resolution && (*a.resolution < 1 || *a.resolution > kMaxCellsPerAxis))
    throw UsageError{"--resolution must be from 1 to " + std::to_string(kMaxCellsPerAxis) + " cells"};
  if (a.cell && !(*a.cell > 0)) throw UsageError{"--cell must be positive, got " + number_text(*a.cell)};
  if (a.cell && *a.cell > 1e30) throw UsageError{"--cell " + number_text(*a.cell) + " is too large: at most 1e30, as --bounds"};
  check_time(a.time);
}

// --cell's grid over the box (before any padding) within kMaxCellsPerAxis
// cells a side, as --resolution's is by its range; else a usage error.
void check_cell_count(const Vec& lo, const Vec& hi, double cell) {
  std::array<int, 3> n = mesh_cells(lo, hi, cell);
  for (int k = 0; k < 3; ++k) {
    if (n[k] <= kMaxCellsPerAxis) continue;
    char side[48];
    std::snprintf(side, sizeof side, "%.6g", hi[k] - lo[k]);
    throw UsageError{"--cell " + number_text(cell) + " gives more than " + std::to_string(kMaxCellsPerAxis) +
                     " cells along the box's " + "xyz"[k] + " side (" + side + " long): give a larger cell or a smaller box"};
  }
}

// The scene's finite part, or a usage error saying to pass --bounds.
void scene_bounds(const Scene& s, const FrameInputs& in, Vec& lo, Vec& hi) {
  render::Framing f = render::frame_scene(s, in, 1.0);
  if (!f.found)
    throw UsageError{"the framing search found no finite part to mesh (the scene is empty, or all infinite, such as rays "
                     "from the origin): pass --bounds X0,Y0,Z0:X1,Y1,Z1"};
  if (f.infinite)
    throw UsageError{"the scene is infinite (a surface such as a plane reaches the framing search's edge): pass "
                     "--bounds X0,Y0,Z0:X1,Y1,Z1 for the box to mesh (its cut is closed by flat caps)"};
  lo = f.lo, hi = f.hi;
}

// Progress on stderr once a run passes a second: redrawn on a terminal,
// plain lines (at most one per second) otherwise.
class Progress {
 public:
  void operator()(double done) {
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (s < 1 || s - last_ < 1 || done >= 1) return;
    last_ = s;
    double left = done > 0 ? s * (1 - done) / done : 0;
    if (tty_) std::fprintf(stderr, "\rsdfc: meshing %.0f%%, about %.0f s left\033[K", 100 * done, left), shown_ = true;
    else std::fprintf(stderr, "sdfc: meshing %.0f%%, about %.0f s left\n", 100 * done, left);
  }
  void clear() {
    if (shown_) std::fputs("\r\033[K", stderr);
    shown_ = false;
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = 0;
  bool tty_ = escapes_on_stderr(), shown_ = false;
};

MeshOptions mesh_options(const MeshArgs& a, const Scene& s, const std::vector<double>& params) {
  MeshOptions o{.time = a.time, .params = params, .use_double = a.use_double, .threads = a.threads};
  bool given = !a.bounds.empty();
  if (given) parse_bounds(a.bounds, o.lo, o.hi);
  else scene_bounds(s, FrameInputs{.time = a.time, .params = params}, o.lo, o.hi);
  double longest = std::max({o.hi[0] - o.lo[0], o.hi[1] - o.lo[1], o.hi[2] - o.lo[2]});
  o.cell = a.cell ? *a.cell : longest / a.resolution.value_or(kDefaultResolution);
  if (a.cell) check_cell_count(o.lo, o.hi, o.cell);
  if (!given)
    for (int k = 0; k < 3; ++k) o.lo[k] -= kPadCells * o.cell, o.hi[k] += kPadCells * o.cell;
  return o;
}

int cmd_mesh(const MeshArgs& a) {
  check_args(a);
  auto c = load(a.scene);
  if (!c) return kInputError;
  const Scene& s = *c->scene;
  MeshOptions o = mesh_options(a, s, param_values(s, a.sets));
  auto out = open_or_say(a.out);
  if (!out) return kInputError;
  Progress progress;
  o.progress = [&](double done) { progress(done); };
  MeshResult r = mesh_scene(s, o);
  progress.clear();
  if (!r.error.empty()) {
    std::fprintf(stderr, "sdfc: error: %s\n", r.error.c_str());
    return kInputError;
  }
  MeshFormat format = output_format(a);
  bool ok = write_mesh(r.mesh, format, [&](std::string_view b) { return out->write(b); }) && out->commit();
  if (!ok) {
    std::fprintf(stderr, "sdfc: error: cannot write %s: %s\n", shown(a.out).c_str(), out->why().c_str());
    return kInputError;
  }
  std::fprintf(stderr, "sdfc: %s: %zu triangles, %zu vertices; grid %dx%dx%d cells of %.6g from (%.6g, %.6g, %.6g); %zu evaluations in %s; %.2f s\n",
               a.out == "-" ? "standard output" : terminal_text(a.out).c_str(), r.mesh.triangles.size(), r.mesh.vertices.size(), r.cells[0], r.cells[1], r.cells[2], o.cell,
               r.origin[0], r.origin[1], r.origin[2], r.evaluations, a.use_double ? "double" : "float", progress.seconds());
  return kOk;
}

}  // namespace

Command add_mesh_command(CLI::App& app) {
  auto a = std::make_shared<MeshArgs>();
  auto* mesh = app.add_subcommand("mesh", "Write a triangle mesh of the scene's surface (STL, OBJ or PLY: dual contouring)");
  mesh->add_option("SCENE", a->scene, "the .sdf file ('-' for standard input)")->required();
  mesh->add_option("-o,--output", a->out,
                   "the mesh file: .stl (binary), .obj or .ply (binary little-endian); '-' for standard output, or a device, with --format")
      ->required();
  mesh->add_option("--format", a->format, "stl, obj or ply: the file's format (default: -o's extension, which must agree)")
      ->check(CLI::IsMember({"stl", "obj", "ply"}, CLI::ignore_case));
  mesh->add_option("--bounds", a->bounds,
                   "X0,Y0,Z0:X1,Y1,Z1: the box to mesh (default: the scene's finite part, padded by two cells; needed for an infinite scene)");
  mesh->add_option("--resolution", a->resolution,
                   "cells along the box's longest side (1 to " + std::to_string(kMaxCellsPerAxis) + ", default " + std::to_string(kDefaultResolution) + ")")
      ->transform(count_flag());
  mesh->add_option("--cell", a->cell, "the cells' edge length, instead of --resolution")->transform(number_flag());
  mesh->add_option("--time", a->time, "the time t")->transform(number_flag())->capture_default_str();
  mesh->add_option("--set", a->sets, "set a param: NAME=VALUE (repeatable)");
  mesh->add_flag("--double", a->use_double, "sample the field in double precision (default float, as the shader)");
  mesh->add_option("--threads", a->threads, "threads sampling the field and making the cells (default: every core)")
      ->transform(count_flag())
      ->check(CLI::Range(1u, kMaxWorkers));
  add_import_flag(mesh);
  return {mesh, [a] { return cmd_mesh(*a); }};
}

}  // namespace sdf::driver
