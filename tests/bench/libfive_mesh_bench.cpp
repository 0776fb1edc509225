// sdfc_libfive_bench: libfive's mesher (libfive::Mesh::render, dual
// contouring on its octree) against sdfc's (compiler/mesh.h) on the same
// shapes, boxes and cell sizes, in one run. Built only with
// -DSDFC_LIBFIVE_DIR=<libfive source> (see BENCHMARKS.md, "Mesh export").
//
// Shapes: a sphere of radius 1, a box of half-extents (0.8, 0.5, 0.3) and a
// torus (1, 0.3), written as libfive trees and as sdfc scenes. Box: the
// shape's bounds padded by two cells; cell: the longest side over N (64 and
// 128). libfive: min_feature = the cell, max_err 1e-8 (its default: only
// flat regions merge), the same thread count. For both: triangles, closed
// and manifold (sdfc's check_mesh), volume against the analytic value, the
// median wall time of --runs.
//
//   build/tests/sdfc_libfive_bench [--runs R] [--threads T]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <thread>
#include <vector>

#include "compile.h"
#include "libfive/render/brep/mesh.hpp"
#include "libfive/render/brep/region.hpp"
#include "libfive/render/brep/settings.hpp"
#include "libfive/tree/tree.hpp"
#include "mesh.h"

namespace {

using Clock = std::chrono::steady_clock;
using libfive::Tree;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Shape {
  const char* name;
  const char* scene;
  Tree tree;
  std::array<double, 3> half;  // the bounds' half-extents
  double volume;
};

std::vector<Shape> shapes() {
  Tree x = Tree::X(), y = Tree::Y(), z = Tree::Z();
  constexpr double pi = std::numbers::pi;
  Tree box = max(max(abs(x) - 0.8, abs(y) - 0.5), abs(z) - 0.3);
  Tree ring = sqrt(x * x + z * z) - 1.0;
  return {
      {"sphere", "scene = sphere(1.0)\n", sqrt(x * x + y * y + z * z) - 1.0, {1, 1, 1}, 4.0 / 3 * pi},
      {"box", "scene = box(vec3(0.8, 0.5, 0.3))\n", box, {0.8, 0.5, 0.3}, 8 * 0.8 * 0.5 * 0.3},
      {"torus", "scene = torus(1.0, 0.3)\n", sqrt(ring * ring + y * y) - 0.3, {1.3, 0.3, 1.3}, 2 * pi * pi * 0.09},
  };
}

sdf::Mesh from_libfive(const libfive::Mesh& m) {
  sdf::Mesh out;  // libfive's vertex 0 is a placeholder: dropped
  for (size_t i = 1; i < m.verts.size(); ++i) out.vertices.push_back({m.verts[i].x(), m.verts[i].y(), m.verts[i].z()});
  for (const auto& t : m.branes) out.triangles.push_back({t.x() - 1, t.y() - 1, t.z() - 1});
  return out;
}

void row(const char* who, const Shape& s, int n, const sdf::Mesh& m, double seconds) {
  sdf::MeshCheck c = sdf::check_mesh(m);
  std::printf("| %s | %s | %d | %zu | %s | %+.3f%% | %.3f |\n", s.name, who, n, m.triangles.size(),
              c.manifold() ? "yes" : (c.closed() ? "closed, not manifold" : "NO"), 100 * (c.volume / s.volume - 1), seconds);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = static_cast<unsigned>(std::atoi(argv[++i]));
  }
  std::printf("| shape | mesher | cells on the longest side | triangles | closed, manifold | volume error | median wall s |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const Shape& s : shapes()) {
    sdf::Compilation comp = sdf::compile(std::string(s.name) + ".sdf", s.scene);
    for (int n : {64, 128}) {
      double cell = 2 * std::max({s.half[0], s.half[1], s.half[2]}) / n;
      sdf::MeshOptions o{.cell = cell, .threads = threads};
      for (int a = 0; a < 3; ++a) o.lo[a] = -s.half[a] - 2 * cell, o.hi[a] = s.half[a] + 2 * cell;
      std::vector<double> ours, theirs;
      sdf::Mesh ours_mesh, theirs_mesh;
      for (int k = 0; k < runs; ++k) {
        auto t0 = Clock::now();
        ours_mesh = sdf::mesh_scene(*comp.scene, o).mesh;
        ours.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
        libfive::BRepSettings settings;
        settings.min_feature = cell;
        settings.workers = threads;
        libfive::Region<3> region({o.lo[0], o.lo[1], o.lo[2]}, {o.hi[0], o.hi[1], o.hi[2]});
        t0 = Clock::now();
        auto m = libfive::Mesh::render(s.tree, region, settings);
        theirs.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
        theirs_mesh = from_libfive(*m);
      }
      row("sdfc", s, n, ours_mesh, median(ours));
      row("libfive", s, n, theirs_mesh, median(theirs));
      std::fflush(stdout);
    }
  }
  return 0;
}
