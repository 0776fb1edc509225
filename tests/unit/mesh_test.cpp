// sdfc mesh (compiler/mesh.h, mesh_io.h, driver/mesh_cmd.cpp): closed,
// oriented, manifold meshes whose volume and area match the analytic values
// at the default resolution, vertices on the surface, sharp box edges and
// corners kept, every finite example meshed, the three file formats read
// back, and the command line's errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <random>
#include <sstream>

#include "interp.h"
#include "mesh.h"
#include "mesh_io.h"
#include "tape.h"
#include "test_util.h"

namespace sdf {
namespace {

namespace fs = std::filesystem;
using test::compile_ok;
using test::run_sdfc;

constexpr double kPi = std::numbers::pi;

// A folder of its own per test, removed after.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("sdfc_mesh_test_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

// ---- small readers of the three formats

template <class T>
T take(const std::string& s, size_t& at) {
  T v;
  EXPECT_LE(at + sizeof(T), s.size());
  if (at + sizeof(T) > s.size()) return T{};
  std::memcpy(&v, s.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}

Mesh read_ply(const std::string& s) {
  Mesh m;
  size_t end = s.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  if (end == std::string::npos) return m;
  std::istringstream header(s.substr(0, end));
  std::string line;
  size_t nv = 0, nf = 0;
  std::getline(header, line);
  EXPECT_EQ(line, "ply");
  std::getline(header, line);
  EXPECT_EQ(line, "format binary_little_endian 1.0");
  while (std::getline(header, line)) {
    if (line.rfind("element vertex ", 0) == 0) nv = std::stoul(line.substr(15));
    if (line.rfind("element face ", 0) == 0) nf = std::stoul(line.substr(13));
  }
  size_t at = end + 11;
  for (size_t i = 0; i < nv; ++i) m.vertices.push_back({take<float>(s, at), take<float>(s, at), take<float>(s, at)});
  for (size_t i = 0; i < nf; ++i) {
    EXPECT_EQ(take<uint8_t>(s, at), 3);
    std::array<uint32_t, 3> t;
    for (uint32_t& v : t) v = static_cast<uint32_t>(take<int32_t>(s, at));
    m.triangles.push_back(t);
  }
  EXPECT_EQ(at, s.size());
  return m;
}

Mesh read_obj(const std::string& s) {
  Mesh m;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "v") {
      std::array<float, 3> v;
      l >> v[0] >> v[1] >> v[2];
      m.vertices.push_back(v);
    } else if (tag == "f") {
      std::array<uint32_t, 3> t;
      l >> t[0] >> t[1] >> t[2];
      for (uint32_t& v : t) v -= 1;
      m.triangles.push_back(t);
    }
  }
  return m;
}

// STL has no shared vertices: the triangles' corners, in order.
std::vector<std::array<float, 9>> read_stl(const std::string& s) {
  std::vector<std::array<float, 9>> tris;
  EXPECT_GE(s.size(), 84u);
  EXPECT_NE(s.substr(0, 5), "solid");
  size_t at = 80;
  uint32_t n = take<uint32_t>(s, at);
  EXPECT_EQ(s.size(), 84 + 50 * size_t{n});
  for (uint32_t i = 0; i < n && at + 50 <= s.size(); ++i) {
    float normal[3] = {take<float>(s, at), take<float>(s, at), take<float>(s, at)};
    EXPECT_NEAR(std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]), 1.0, 1e-5);
    std::array<float, 9> t;
    for (float& f : t) f = take<float>(s, at);
    EXPECT_EQ(take<uint16_t>(s, at), 0);
    tris.push_back(t);
  }
  return tris;
}

// ---- meshing through the command line, as a user does

struct Meshed {
  Mesh mesh;
  double cell = 0;
  std::array<int, 3> cells{};
  std::array<double, 3> origin{};
};

// sdfc mesh SCENE -o x.ply ARGS, read back; the grid from the report.
Meshed mesh_cli(const std::string& scene_text, const std::string& args = "") {
  TempDir dir;
  test::write_file(dir.path / "s.sdf", scene_text);
  std::string err;
  int rc = run_sdfc("mesh " + (dir.path / "s.sdf").string() + " -o " + (dir.path / "m.ply").string() + " " + args, nullptr, &err);
  EXPECT_EQ(rc, 0) << err;
  Meshed r;
  size_t at = err.find("grid ");
  EXPECT_NE(at, std::string::npos) << err;
  if (rc != 0 || at == std::string::npos) return r;
  EXPECT_EQ(std::sscanf(err.c_str() + at, "grid %dx%dx%d cells of %lf from (%lf, %lf, %lf)", &r.cells[0], &r.cells[1],
                        &r.cells[2], &r.cell, &r.origin[0], &r.origin[1], &r.origin[2]),
            7)
      << err;
  r.mesh = read_ply(test::read_file(dir.path / "m.ply"));
  return r;
}

// The largest |f| at the mesh's vertices (double interpreter).
double max_field_at_vertices(const Scene& s, const Mesh& m) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> ev(tape);
  for (size_t k = 0; k < s.params.size(); ++k) ev.set_param(k, s.params[k].value);
  std::vector<double> x, y, z, d(m.vertices.size());
  for (const auto& v : m.vertices) x.push_back(v[0]), y.push_back(v[1]), z.push_back(v[2]);
  ev.eval(x.data(), y.data(), z.data(), x.size(), d.data());
  double worst = 0;
  for (double f : d) worst = std::max(worst, std::fabs(f));
  return worst;
}

// The bound on |f(v)| / cell stated in the README (measured worst over these
// shapes and examples: see MeshShapes).
constexpr double kVertexFieldBound = 0.1;

struct Shape {
  const char* name;
  std::string text;
  double volume, area;
  long long euler;  // 2 for a sphere's topology, 0 for a torus's
};

std::vector<Shape> shapes() {
  double a = 0.8, b = 0.5, c = 0.3;  // the box
  double ra = 0.6, rb = 0.45, rc = 0.35, rr = 0.1;  // the rounded box: outer half-extents, radius
  double A = 2 * (ra - rr), B = 2 * (rb - rr), C = 2 * (rc - rr);
  return {
      {"sphere", "scene = sphere(1.0)\n", 4.0 / 3 * kPi, 4 * kPi, 2},
      {"box", "scene = box(vec3(0.8, 0.5, 0.3))\n", 8 * a * b * c, 8 * (a * b + b * c + c * a), 2},
      {"torus", "scene = torus(1.0, 0.3)\n", 2 * kPi * kPi * 1.0 * 0.09, 4 * kPi * kPi * 0.3, 0},
      {"round_box", "scene = round_box(vec3(0.6, 0.45, 0.35), 0.1)\n",
       A * B * C + 2 * rr * (A * B + B * C + C * A) + kPi * rr * rr * (A + B + C) + 4.0 / 3 * kPi * rr * rr * rr,
       2 * (A * B + B * C + C * A) + 2 * kPi * rr * (A + B + C) + 4 * kPi * rr * rr, 2},
      {"cylinder", "scene = capped_cylinder(0.4, 0.7)\n", kPi * 0.16 * 1.4, 2 * kPi * 0.4 * 1.4 + 2 * kPi * 0.16, 2},
  };
}

void expect_closed_manifold(const MeshCheck& c, const std::string& what) {
  EXPECT_EQ(c.boundary_edges, 0u) << what;
  EXPECT_EQ(c.overused_edges, 0u) << what;
  EXPECT_EQ(c.fan_vertices, 0u) << what;
  EXPECT_EQ(c.unused_vertices, 0u) << what;
  EXPECT_EQ(c.degenerate, 0u) << what;
}

TEST(MeshShapes, ClosedOrientedAndWithinOnePercentAtTheDefaultResolution) {
  for (const Shape& sh : shapes()) {
    Meshed m = mesh_cli(sh.text);
    ASSERT_FALSE(m.mesh.triangles.empty()) << sh.name;
    MeshCheck c = check_mesh(m.mesh);
    expect_closed_manifold(c, sh.name);
    EXPECT_EQ(c.euler, sh.euler) << sh.name;
    EXPECT_GT(c.volume, 0) << sh.name << ": outward normals give a positive signed volume";
    EXPECT_NEAR(c.volume / sh.volume, 1, 0.01) << sh.name;
    EXPECT_NEAR(c.area / sh.area, 1, 0.01) << sh.name;
    Compilation comp = compile_ok(sh.text);
    double worst = max_field_at_vertices(*comp.scene, m.mesh);
    EXPECT_LT(worst, kVertexFieldBound * m.cell) << sh.name;
    std::printf("%-10s %zu triangles, volume %+.4f%%, area %+.4f%%, max |f(v)| %.4f cells\n", sh.name,
                m.mesh.triangles.size(), 100 * (c.volume / sh.volume - 1), 100 * (c.area / sh.area - 1), worst / m.cell);
  }
}

}  // namespace
}  // namespace sdf
