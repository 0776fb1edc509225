// sdfc_mesh_bench: mesh export time and size (compiler/mesh.h).
//
// For a sphere, a box and a torus, and every example whose surface is finite
// (the framing search finds it and no infinite part, as `sdfc mesh` needs),
// at each resolution (cells along the longest side of the scene's bounds;
// default 64 and 128): the triangles, the vertices, whether the mesh is
// closed and manifold (check_mesh), the median wall time and CPU time (all
// threads) of mesh_scene over --runs, with the box found as `sdfc mesh` finds
// it (framing, padded by two cells); the framing search is timed apart.
//
//   build/tests/sdfc_mesh_bench [--runs R] [--resolution N]... [--threads T] [EXAMPLE...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "compile.h"
#include "framing.h"
#include "mesh.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Case {
  std::string name, text;
};

std::vector<Case> cases(const std::vector<std::string>& only) {
  std::vector<Case> out = {{"sphere", "scene = sphere(1.0)\n"},
                           {"box", "scene = box(vec3(0.8, 0.5, 0.3))\n"},
                           {"torus", "scene = torus(1.0, 0.3)\n"}};
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SDFC_SOURCE_DIR) + "/examples"))
    if (e.path().extension() == ".sdf") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    out.push_back({p.stem().string(), ss.str()});
  }
  if (only.empty()) return out;
  std::vector<Case> kept;
  for (const Case& c : out)
    if (std::find(only.begin(), only.end(), c.name) != only.end()) kept.push_back(c);
  return kept;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  unsigned threads = 0;
  std::vector<int> resolutions;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--resolution") && i + 1 < argc) resolutions.push_back(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = static_cast<unsigned>(std::atoi(argv[++i]));
    else only.push_back(argv[i]);
  }
  if (resolutions.empty()) resolutions = {64, 128};
  std::printf("| scene | cells | triangles | vertices | closed, manifold | median wall s | median CPU s | framing s |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases(only)) {
    sdf::Compilation comp = sdf::compile(c.name + ".sdf", c.text);
    if (comp.diags.has_errors() || !comp.scene) continue;
    const sdf::Scene& s = *comp.scene;
    auto t0 = Clock::now();
    sdf::render::Framing f = sdf::render::frame_scene(s, {}, 1.0);
    double framing = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!f.found || f.infinite) continue;  // sdfc mesh asks for --bounds
    for (int n : resolutions) {
      sdf::MeshOptions o{.threads = threads};
      double longest = std::max({f.hi[0] - f.lo[0], f.hi[1] - f.lo[1], f.hi[2] - f.lo[2]});
      o.cell = longest / n;
      for (int a = 0; a < 3; ++a) o.lo[a] = f.lo[a] - 2 * o.cell, o.hi[a] = f.hi[a] + 2 * o.cell;
      std::vector<double> wall, cpu;
      sdf::MeshResult r;
      for (int k = 0; k < runs; ++k) {
        std::clock_t c0 = std::clock();
        auto w0 = Clock::now();
        r = sdf::mesh_scene(s, o);
        wall.push_back(std::chrono::duration<double>(Clock::now() - w0).count());
        cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      }
      sdf::MeshCheck check = sdf::check_mesh(r.mesh);
      std::printf("| %s | %dx%dx%d | %zu | %zu | %s | %.3f | %.3f | %.3f |\n", c.name.c_str(), r.cells[0], r.cells[1],
                  r.cells[2], r.mesh.triangles.size(), r.mesh.vertices.size(), check.manifold() ? "yes" : "NO",
                  median(wall), median(cpu), framing);
      std::fflush(stdout);
    }
  }
  return 0;
}
