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
using test::TempDir;

constexpr double kPi = std::numbers::pi;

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
  ev.set_params(s.param_defaults());
  std::vector<double> x, y, z, d(m.vertices.size());
  for (const auto& v : m.vertices) x.push_back(v[0]), y.push_back(v[1]), z.push_back(v[2]);
  ev.eval(x.data(), y.data(), z.data(), x.size(), d.data());
  double worst = 0;
  for (double f : d) worst = std::max(worst, std::fabs(f));
  return worst;
}

// How far the surface can be from the mesh's vertices, where f is no true
// distance (a warped field overstates it): the largest over the vertices of
// the smallest step d (in cells, from kSteps) at which the field changes
// sign from f(v) at v + d u, for u one of the 26 directions to a cube's
// faces, edges and corners or the field's gradient direction at v (either
// way): the surface then lies within d of v.
double max_surface_distance(const Scene& s, const Mesh& m, double cell) {
  static constexpr double kSteps[] = {0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.75, 1, 1.5, 2};
  std::vector<std::array<double, 3>> dirs;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        double l = std::sqrt(a * a + b * b + c * c);
        if (l > 0) dirs.push_back({a / l, b / l, c / l});
      }
  dirs.resize(28);  // and the gradient's two directions, per vertex
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> ev(tape);
  ev.set_params(s.param_defaults());
  std::vector<double> far(m.vertices.size(), -1), at(m.vertices.size());
  std::vector<double> x, y, z, d;
  for (const auto& v : m.vertices) x.push_back(v[0]), y.push_back(v[1]), z.push_back(v[2]);
  ev.eval(x.data(), y.data(), z.data(), x.size(), at.data());
  std::vector<std::array<double, 3>> grad(m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    constexpr double h = 1e-6;
    double l = 0;
    for (int a = 0; a < 3; ++a) {
      std::array<double, 3> p = {m.vertices[i][0], m.vertices[i][1], m.vertices[i][2]}, q = p;
      p[a] += h, q[a] -= h;
      grad[i][a] = ev.eval_one(p[0], p[1], p[2]) - ev.eval_one(q[0], q[1], q[2]);
      l += grad[i][a] * grad[i][a];
    }
    for (double& g : grad[i]) g = l > 0 ? g / std::sqrt(l) : 0;
  }
  for (double step : kSteps) {
    std::vector<size_t> open;
    x.clear(), y.clear(), z.clear();
    for (size_t i = 0; i < m.vertices.size(); ++i) {
      if (far[i] >= 0 || at[i] == 0) {
        if (at[i] == 0) far[i] = 0;
        continue;
      }
      open.push_back(i);
      dirs[26] = grad[i];
      dirs[27] = {-grad[i][0], -grad[i][1], -grad[i][2]};
      for (const auto& u : dirs) {
        x.push_back(m.vertices[i][0] + step * cell * u[0]);
        y.push_back(m.vertices[i][1] + step * cell * u[1]);
        z.push_back(m.vertices[i][2] + step * cell * u[2]);
      }
    }
    d.resize(x.size());
    ev.eval(x.data(), y.data(), z.data(), x.size(), d.data());
    for (size_t o = 0; o < open.size(); ++o)
      for (size_t k = 0; k < dirs.size(); ++k)
        if ((d[o * dirs.size() + k] < 0) != (at[open[o]] < 0)) far[open[o]] = step;
  }
  double worst = 0;
  for (double f : far) worst = std::max(worst, f < 0 ? INFINITY : f);
  return worst;
}

// The bound on |f(v)| / cell stated in docs/targets.md (measured worst over these
// shapes and examples: see MeshShapes).
constexpr double kVertexFieldBound = 0.1;
// For the examples, whose fields are not all true distances: the surface
// within this many cells of every vertex (max_surface_distance). A vertex
// lies in a cell the surface crosses, so sqrt(3) cells holds for any
// placement; the QEF does better except where a patch holds both sides of a
// wall thinner than a cell (arms_noisy's twisted arms: 0.75 cells).
constexpr double kVertexSurfaceBound = 1.0;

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

// The box's twelve edges and eight corners: the vertices in the cells an
// edge runs through lie on it (dual contouring's QEF finds the edge, where
// marching cubes would cut the corner off), and a vertex sits on each corner.
TEST(MeshShapes, BoxKeepsItsSharpEdgesAndCorners) {
  const std::array<double, 3> half = {0.8, 0.5, 0.3};
  Meshed m = mesh_cli("scene = box(vec3(0.8, 0.5, 0.3))\n");
  ASSERT_FALSE(m.mesh.vertices.empty());
  double worst_edge = 0, worst_corner = 0;
  size_t on_edges = 0;
  for (const auto& v : m.mesh.vertices) {
    std::array<int, 3> cell;
    for (int a = 0; a < 3; ++a) cell[a] = static_cast<int>(std::floor((v[a] - m.origin[a]) / m.cell));
    for (int a = 0; a < 3; ++a) {  // edges along axis a
      int b = (a + 1) % 3, c = (a + 2) % 3;
      for (double sb : {-1.0, 1.0})
        for (double sc : {-1.0, 1.0}) {
          double eb = sb * half[b], ec = sc * half[c];
          auto holds = [&](int axis, double x) {
            double lo = m.origin[axis] + cell[axis] * m.cell;
            return x >= lo && x < lo + m.cell;
          };
          if (!holds(b, eb) || !holds(c, ec) || std::fabs(v[a]) > half[a]) continue;
          ++on_edges;
          worst_edge = std::max(worst_edge, std::hypot(v[b] - eb, v[c] - ec));
        }
    }
  }
  for (int corner = 0; corner < 8; ++corner) {
    double nearest = INFINITY;
    for (const auto& v : m.mesh.vertices) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) d2 += std::pow(v[a] - ((corner >> a) & 1 ? half[a] : -half[a]), 2);
      nearest = std::min(nearest, std::sqrt(d2));
    }
    worst_corner = std::max(worst_corner, nearest);
  }
  // One vertex per edge cell: about the edges' total length in cells.
  double edge_cells = 4 * (2 * half[0] + 2 * half[1] + 2 * half[2]) / m.cell;
  EXPECT_GT(static_cast<double>(on_edges), 0.9 * edge_cells);
  EXPECT_LT(worst_edge, 0.5 * m.cell);
  EXPECT_LT(worst_corner, 0.5 * m.cell);
  std::printf("box: %zu vertices in edge cells, farthest from its edge %.2e cells; farthest corner vertex %.2e cells\n",
              on_edges, worst_edge / m.cell, worst_corner / m.cell);
}

// The volume inside f < 0 over the grid's box, by one jittered sample per
// mesh cell (double interpreter): independent of the mesher.
double sampled_volume(const Scene& s, const Meshed& m) {
  Tape tape = make_tape(s.ir, s.distance());
  Evaluator<double> ev(tape);
  ev.set_params(s.param_defaults());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  size_t inside = 0, total = 0;
  std::vector<double> x, y, z, d;
  for (int k = 0; k < m.cells[2]; ++k) {
    x.clear(), y.clear(), z.clear();
    for (int j = 0; j < m.cells[1]; ++j)
      for (int i = 0; i < m.cells[0]; ++i) {
        x.push_back(m.origin[0] + (i + u(rng)) * m.cell);
        y.push_back(m.origin[1] + (j + u(rng)) * m.cell);
        z.push_back(m.origin[2] + (k + u(rng)) * m.cell);
      }
    d.resize(x.size());
    ev.eval(x.data(), y.data(), z.data(), x.size(), d.data());
    for (double f : d) inside += f < 0;
    total += d.size();
  }
  return static_cast<double>(inside) * std::pow(m.cell, 3);
}

// Every example the command meshes without --bounds (the others are refused
// as infinite, with the advice to pass --bounds).
TEST(MeshExamples, EveryFiniteExampleIsClosedManifoldAndHoldsItsVolume) {
  size_t meshed = 0;
  for (const fs::path& p : test::files_under(fs::path(test::source_dir()) / "examples", ".sdf")) {
    TempDir dir;
    std::string err;
    int rc = run_sdfc("mesh " + p.string() + " -o " + (dir.path / "m.ply").string(), nullptr, &err);
    if (rc == 2 && err.find("pass --bounds") != std::string::npos) continue;
    ASSERT_EQ(rc, 0) << p << ": " << err;
    ++meshed;
    Meshed m;
    size_t at = err.find("grid ");
    ASSERT_NE(at, std::string::npos);
    ASSERT_EQ(std::sscanf(err.c_str() + at, "grid %dx%dx%d cells of %lf from (%lf, %lf, %lf)", &m.cells[0], &m.cells[1],
                          &m.cells[2], &m.cell, &m.origin[0], &m.origin[1], &m.origin[2]),
              7);
    m.mesh = read_ply(test::read_file(dir.path / "m.ply"));
    MeshCheck c = check_mesh(m.mesh);
    expect_closed_manifold(c, p.string());
    Compilation comp = compile_ok(test::read_file(p), p.string());
    double reference = sampled_volume(*comp.scene, m);
    EXPECT_NEAR(c.volume / reference, 1, 0.01) << p;
    double worst = max_field_at_vertices(*comp.scene, m.mesh);
    double far = max_surface_distance(*comp.scene, m.mesh, m.cell);
    EXPECT_LE(far, kVertexSurfaceBound) << p;
    std::printf("%-20s %zu triangles, volume %.5f against sampled %.5f (%+.3f%%), max |f(v)| %.4f cells, surface within %.2f cells\n",
                p.filename().c_str(), m.mesh.triangles.size(), c.volume, reference, 100 * (c.volume / reference - 1),
                worst / m.cell, far);
  }
  EXPECT_GE(meshed, 3u);  // arms_noisy, field, monster when written
}

// ---- the files

Mesh small_sphere() {
  Compilation c = compile_ok("scene = sphere(1.0)\n");
  MeshResult r = mesh_scene(*c.scene, {.lo = {-1.2, -1.2, -1.2}, .hi = {1.2, 1.2, 1.2}, .cell = 0.2});
  EXPECT_TRUE(r.error.empty()) << r.error;
  return r.mesh;
}

std::string file_of(const Mesh& m, MeshFormat f) {
  std::string out;
  size_t pieces = 0;
  EXPECT_TRUE(write_mesh(m, f, [&](std::string_view b) { return out += b, ++pieces, true; }));
  EXPECT_GE(pieces, 1u);
  return out;
}

TEST(MeshFiles, PlyObjAndStlReadBackEqualToTheMesh) {
  Mesh m = small_sphere();
  ASSERT_GT(m.triangles.size(), 100u);
  ASSERT_TRUE(check_mesh(m).manifold());
  for (MeshFormat f : {MeshFormat::Ply, MeshFormat::Obj}) {
    Mesh back = f == MeshFormat::Ply ? read_ply(file_of(m, f)) : read_obj(file_of(m, f));
    EXPECT_EQ(back.vertices, m.vertices) << mesh_format_name(f);
    EXPECT_EQ(back.triangles, m.triangles) << mesh_format_name(f);
  }
  std::vector<std::array<float, 9>> stl = read_stl(file_of(m, MeshFormat::Stl));
  ASSERT_EQ(stl.size(), m.triangles.size());
  for (size_t i = 0; i < stl.size(); ++i)
    for (int k = 0; k < 9; ++k) EXPECT_EQ(stl[i][k], m.vertices[m.triangles[i][k / 3]][k % 3]);
}

TEST(MeshFiles, TheFormatComesFromItsNameOrTheExtension) {
  EXPECT_EQ(mesh_format_named("stl"), MeshFormat::Stl);
  EXPECT_EQ(mesh_format_named("OBJ"), MeshFormat::Obj);
  EXPECT_EQ(mesh_format_named("Ply"), MeshFormat::Ply);
  EXPECT_EQ(mesh_format_named(""), std::nullopt);
  EXPECT_EQ(mesh_format_named(".stl"), std::nullopt);
  EXPECT_EQ(mesh_format_for("/dev/null"), std::nullopt);
  EXPECT_EQ(mesh_format_for("a.stl"), MeshFormat::Stl);
  EXPECT_EQ(mesh_format_for("dir.x/A.STL"), MeshFormat::Stl);
  EXPECT_EQ(mesh_format_for("a.obj"), MeshFormat::Obj);
  EXPECT_EQ(mesh_format_for("a.Ply"), MeshFormat::Ply);
  EXPECT_EQ(mesh_format_for("a.off"), std::nullopt);
  EXPECT_EQ(mesh_format_for("stl"), std::nullopt);
  EXPECT_EQ(mesh_format_for("a.stl/b"), std::nullopt);
  EXPECT_EQ(mesh_format_for("-"), std::nullopt);
}

TEST(MeshFiles, ASinkThatFailsStopsTheWrite) {
  Mesh m = small_sphere();
  for (MeshFormat f : {MeshFormat::Ply, MeshFormat::Obj, MeshFormat::Stl})
    EXPECT_FALSE(write_mesh(m, f, [](std::string_view) { return false; })) << mesh_format_name(f);
}

// check_mesh finds what the other tests rely on it to find.
TEST(MeshFiles, CheckMeshFindsHolesFlipsPinchesAndDegenerates) {
  auto tetra = [](float dx, uint32_t base, Mesh& m) {
    for (auto v : {std::array<float, 3>{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}) m.vertices.push_back({v[0] + dx, v[1], v[2]});
    for (auto t : {std::array<uint32_t, 3>{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  };
  Mesh good;
  tetra(0, 0, good);
  MeshCheck c = check_mesh(good);
  EXPECT_TRUE(c.manifold());
  EXPECT_EQ(c.euler, 2);
  EXPECT_NEAR(c.volume, 1.0 / 6, 1e-7);
  Mesh hole = good;
  hole.triangles.pop_back();
  EXPECT_EQ(check_mesh(hole).boundary_edges, 3u);
  Mesh flip = good;
  std::swap(flip.triangles[0][1], flip.triangles[0][2]);
  EXPECT_FALSE(check_mesh(flip).closed());
  Mesh twice = good;
  twice.triangles.push_back(good.triangles[0]);
  EXPECT_GT(check_mesh(twice).overused_edges, 0u);
  Mesh pinch = good;  // a second tetrahedron sharing vertex 1 only
  tetra(1, 4, pinch);
  for (auto& t : pinch.triangles)
    for (uint32_t& v : t) v = v == 4 ? 1 : v;
  MeshCheck p = check_mesh(pinch);
  EXPECT_TRUE(p.closed());
  EXPECT_EQ(p.fan_vertices, 1u);
  EXPECT_EQ(p.unused_vertices, 1u);
  Mesh flat = good;
  flat.vertices[3] = {0.5f, 0.5f, 0};
  flat.vertices[2] = {0, 1, 0};
  flat.triangles.push_back({0, 1, 1});
  EXPECT_GE(check_mesh(flat).degenerate, 1u);
}

// ---- limits and options of the mesher itself

TEST(MeshLimits, AMeshOverTheTriangleLimitIsAnErrorNotAMesh) {
  Compilation c = compile_ok("scene = sphere(1.0)\n");
  MeshResult r = mesh_scene(*c.scene, {.lo = {-1.2, -1.2, -1.2}, .hi = {1.2, 1.2, 1.2}, .cell = 0.1, .max_triangles = 500});
  EXPECT_NE(r.error.find("more than 500 triangles"), std::string::npos) << r.error;
  EXPECT_TRUE(r.mesh.triangles.empty());
  MeshResult g = mesh_scene(*c.scene, {.lo = {0, 0, 0}, .hi = {1, 1, 1}, .cell = 1e-4});
  EXPECT_NE(g.error.find("cells along an axis"), std::string::npos) << g.error;
}

// Whatever the thread count, the same mesh; whatever the slab size, the same
// triangles (numbered in another order); double too is closed.
TEST(MeshLimits, ThreadsAndPrecisionKeepTheMeshClosed) {
  Compilation c = compile_ok("scene = smooth_union(torus(0.8, 0.25), box(vec3(0.3, 0.6, 0.3)), k: 0.1)\n");
  MeshOptions o{.lo = {-1.2, -1, -1.2}, .hi = {1.2, 1, 1.2}, .cell = 0.03, .threads = 1};
  MeshResult one = mesh_scene(*c.scene, o);
  o.threads = 3;
  MeshResult three = mesh_scene(*c.scene, o);
  EXPECT_EQ(one.mesh.vertices, three.mesh.vertices);
  EXPECT_EQ(one.mesh.triangles, three.mesh.triangles);
  for (size_t slab : {size_t{1}, size_t{20000}}) {  // a layer of corners at a time, and a few layers
    MeshOptions sl = o;
    sl.slab_points = slab;
    MeshResult r = mesh_scene(*c.scene, sl);
    EXPECT_EQ(r.mesh.triangles.size(), three.mesh.triangles.size()) << slab;
    MeshCheck k = check_mesh(r.mesh);
    EXPECT_TRUE(k.manifold()) << slab;
    EXPECT_NEAR(k.volume, check_mesh(three.mesh).volume, 1e-9) << slab;
  }
  EXPECT_TRUE(check_mesh(one.mesh).manifold());
  o.use_double = true;
  MeshResult d = mesh_scene(*c.scene, o);
  MeshCheck cd = check_mesh(d.mesh), cf = check_mesh(one.mesh);
  EXPECT_TRUE(cd.manifold());
  EXPECT_NEAR(cd.volume / cf.volume, 1, 1e-4);
}

// Saddles finer than the grid: a gyroid sheet and noise at a coarse
// resolution give many ambiguous faces, where one patch can meet a face twice
// on both of its sides (the face flips of mesh.cpp); still closed and
// manifold at every resolution tried.
TEST(MeshLimits, SaddlesBelowTheCellSizeStayManifold) {
  Compilation c = compile_ok(
      "let g = sin(7 * p.x) * cos(7 * p.y) + sin(7 * p.y) * cos(7 * p.z) + sin(7 * p.z) * cos(7 * p.x)\n"
      "scene = intersect(g + 0.3 * noise(5 * p), sphere(1.0))\n");
  size_t triangles = 0;
  for (double cell : {0.3, 0.21, 0.15, 0.11, 0.08, 0.05}) {
    MeshResult r = mesh_scene(*c.scene, {.lo = {-1.1, -1.1, -1.1}, .hi = {1.1, 1.1, 1.1}, .cell = cell});
    MeshCheck k = check_mesh(r.mesh);
    EXPECT_TRUE(k.closed()) << cell;
    EXPECT_EQ(k.fan_vertices, 0u) << cell;
    EXPECT_EQ(k.degenerate, 0u) << cell;
    EXPECT_GT(k.volume, 0) << cell;
    triangles += r.mesh.triangles.size();
  }
  EXPECT_GT(triangles, 10000u);
}

// Noise fields cut by a sphere, at coarse grids: one round of face flips
// left a doubled edge in 4 of these 30 meshes (two flips in one cell joined
// what each had split); flipping until no face needs it leaves none.
TEST(MeshLimits, NoisyFieldsAtCoarseGridsStayManifold) {
  size_t meshes = 0;
  for (int f = 0; f < 6; ++f) {
    std::string text = "scene = intersect(noise(" + std::to_string(3 + 2 * f) + " * p + vec3(" + std::to_string(f) +
                       ", 0.3, 0.7)) + 0.1 * noise(17 * p) - 0." + std::to_string(f) + ", sphere(1.0))\n";
    Compilation c = compile_ok(text);
    for (double cell : {0.13, 0.09, 0.07, 0.045, 0.031}) {
      MeshResult r = mesh_scene(*c.scene, {.lo = {-1.1, -1.1, -1.1}, .hi = {1.1, 1.1, 1.1}, .cell = cell});
      MeshCheck k = check_mesh(r.mesh);
      EXPECT_TRUE(k.manifold()) << "field " << f << " cell " << cell << ": " << k.overused_edges << " overused edges, "
                                << k.fan_vertices << " vertices of several fans";
      meshes += !r.mesh.triangles.empty();
    }
  }
  EXPECT_EQ(meshes, 30u);
}

// Bounds that cut the surface: the cut is capped, the mesh stays closed.
TEST(MeshLimits, BoundsThatCutTheSurfaceCapIt) {
  Compilation c = compile_ok("scene = sphere(1.0)\n");
  MeshResult r = mesh_scene(*c.scene, {.lo = {-1.2, -1.2, -1.2}, .hi = {1.2, 1.2, 0}, .cell = 0.04});
  MeshCheck k = check_mesh(r.mesh);
  EXPECT_TRUE(k.manifold());
  EXPECT_EQ(k.euler, 2);
  // The cap lies half a cell inside the box's top: the sphere below z = -0.02.
  double h = 1 + 0.02, cap = kPi * h * h * (3 - h) / 3;
  EXPECT_NEAR(k.volume / (4.0 / 3 * kPi - cap), 1, 0.01);
}

// ---- the command line

struct Cli {
  TempDir dir;
  int rc = 0;
  std::string err;
  int run(const std::string& scene_text, const std::string& args) {
    test::write_file(dir.path / "s.sdf", scene_text);
    rc = run_sdfc("mesh " + (dir.path / "s.sdf").string() + " " + args, nullptr, &err);
    return rc;
  }
  std::string at(const std::string& name) const { return (dir.path / name).string(); }
};

TEST(MeshCli, UsageErrorsLeaveNoFile) {
  struct Case {
    std::string args, says;
  };
  const std::string sphere = "scene = sphere(1.0)\n";
  for (const Case& k : std::vector<Case>{
           {"-o OUT.xyz", "no .stl, .obj or .ply extension names the format: add --format"},
           {"-o OUT", "no .stl, .obj or .ply extension names the format: add --format"},
           {"-o OUT.stl --format obj", "--format obj disagrees with -o"},
           {"-o OUT.ply --format off", "--format"},
           {"-o OUT.stl --resolution 64 --cell 0.1", "not both"},
           {"-o OUT.stl --resolution 0", "--resolution must be"},
           {"-o OUT.stl --resolution 9000", "--resolution must be"},
           {"-o OUT.stl --resolution 2049", "--resolution must be from 1 to 2048 cells"},
           {"-o OUT.stl --cell -1", "--cell must be positive, got -1"},
           {"-o OUT.stl --cell 0", "--cell must be positive, got 0"},
           {"-o OUT.stl --cell 1e300", "--cell 1e+300 is too large: at most 1e30"},
           {"-o OUT.stl --bounds 0,0,0:1e-5,1e-5,1e-5 --cell 1e-9",
            "--cell 1e-09 gives more than 2048 cells along the box's x side (1e-05 long)"},
           {"-o OUT.stl --bounds 0,0,0:0.01,2,0.01 --cell 0.000976", "more than 2048 cells along the box's y side (2 long)"},
           {"-o OUT.stl --bounds 1,2,3", "no ':'"},
           {"-o OUT.stl --bounds 1,1,1:0,2,2", "below the second"},
           {"-o OUT.stl --bounds a,0,0:1,1,1", "the first corner"},
           {"-o OUT.stl --bounds 0,0,0:1,1,inf", "finite"},
           {"-o OUT.stl --set nothing=1", "no param"},
       }) {
    Cli c;
    std::string args = k.args;
    args.replace(args.find("OUT"), 3, c.at("out"));
    EXPECT_EQ(c.run(sphere, args), 2) << k.args << ": " << c.err;
    EXPECT_NE(c.err.find(k.says), std::string::npos) << k.args << ": " << c.err;
    EXPECT_EQ(c.dir.names(), std::vector<std::string>{"s.sdf"}) << k.args;
  }
}

// No surface in the grid is an error with what the field did, never an
// empty file: exit 1, the old file kept, no temporary file left.
TEST(MeshCli, AnEmptyMeshIsRefusedWithItsReason) {
  struct Case {
    std::string scene, args, says;
  };
  for (const Case& k : std::vector<Case>{
           {"scene = sqrt(-1 - length(p))\n", "--bounds -1,-1,-1:1,1,1", "NaN at every one of the 2146689 corners"},
           {"scene = sphere(1.0)\n", "--resolution 1", "not negative at any of the 216 corners of the 5x5x5 grid"},
           {"scene = box(vec3(100000, 0.5, 0.5))\n", "--bounds -110000,-1,-1:110000,1,1", "thinner than a cell"},
           {"scene = sphere(10.0)\n", "--bounds -1,-1,-1:1,1,1 --resolution 1", "too coarse for the shape"},
           {"scene = sphere(1.0)\n", "--bounds 2,2,2:3,3,3", "nothing inside lies in the box"},
       }) {
    Cli c;
    test::write_file(c.dir.path / "m.stl", "the old file");
    EXPECT_EQ(c.run(k.scene, "-o " + c.at("m.stl") + " " + k.args), 1) << k.args << ": " << c.err;
    EXPECT_NE(c.err.find("sdfc: error: no surface to mesh: "), std::string::npos) << k.args << ": " << c.err;
    EXPECT_NE(c.err.find(k.says), std::string::npos) << k.args << ": " << c.err;
    EXPECT_EQ(c.err.find("triangles,"), std::string::npos) << "no report of a mesh: " << c.err;
    EXPECT_EQ(test::read_file(c.dir.path / "m.stl"), "the old file") << k.args;
    EXPECT_EQ(c.dir.names(), (std::vector<std::string>{"m.stl", "s.sdf"})) << k.args;
  }
}

// The library says so too: an error and no triangles, not an empty mesh.
TEST(MeshLimits, AnEmptyGridIsAnErrorNotAnEmptyMesh) {
  Compilation c = compile_ok("scene = sphere(0.01)\n");
  MeshResult r = mesh_scene(*c.scene, {.lo = {-0.9, -0.9, -0.9}, .hi = {1.1, 1.1, 1.1}, .cell = 0.5});  // no corner at the centre
  EXPECT_NE(r.error.find("not negative at any of the 125 corners of the 4x4x4 grid of cells of 0.5"), std::string::npos)
      << r.error;
  EXPECT_TRUE(r.mesh.vertices.empty());
  MeshResult fine = mesh_scene(*c.scene, {.lo = {-0.02, -0.02, -0.02}, .hi = {0.02, 0.02, 0.02}, .cell = 0.002});
  EXPECT_TRUE(fine.error.empty()) << fine.error;
  EXPECT_TRUE(check_mesh(fine.mesh).manifold());
}

// The grid's cells from the report: grid NXxNYxNZ.
std::array<int, 3> reported_grid(const std::string& err) {
  std::array<int, 3> n{};
  size_t at = err.find("grid ");
  EXPECT_NE(at, std::string::npos) << err;
  int read = at == std::string::npos ? 0 : std::sscanf(err.c_str() + at, "grid %dx%dx%d", &n[0], &n[1], &n[2]);
  EXPECT_EQ(read, 3) << err;
  return n;
}

// The documented maximum, 2048 cells along the box's longest side, is
// accepted from --resolution and from --cell, the framed box's padding of
// two cells a side on top (one over: the usage errors above).
TEST(MeshCli, TheMaximumOf2048CellsIsAccepted) {
  Cli c;
  ASSERT_EQ(c.run("scene = box(vec3(1, 0.004, 0.004))\n", "-o " + c.at("m.ply") + " --resolution 2048"), 0) << c.err;
  EXPECT_EQ(reported_grid(c.err)[0], 2048 + 4) << c.err;
  EXPECT_TRUE(check_mesh(read_ply(test::read_file(c.at("m.ply")))).manifold());
  ASSERT_EQ(c.run("scene = box(vec3(0.0025, 1, 0.0025))\n", "-o " + c.at("m.ply") + " --bounds -0.005,-1,-0.005:0.005,1,0.005 --cell 0.0009765625"), 0) << c.err;
  EXPECT_EQ(reported_grid(c.err)[1], 2048) << c.err;
  ASSERT_EQ(c.run("scene = box(vec3(0.0025, 1, 0.0025))\n", "-o " + c.at("m.ply") + " --bounds -0.005,-1,-0.005:0.005,1,0.005 --resolution 2048"), 0) << c.err;
  EXPECT_EQ(reported_grid(c.err)[1], 2048) << c.err;
}

// -o - and devices, as every command writes them, with --format; the
// scene from standard input too.
TEST(MeshCli, WritesStandardOutputAndDevicesInTheFormatGiven) {
  Cli c;
  test::write_file(c.dir.path / "s.sdf", "scene = sphere(1.0)\n");
  std::string scene = c.at("s.sdf"), out;
  auto mesh = [&](const std::string& args) { return run_sdfc("mesh " + args + " --resolution 16", &out, &c.err); };
  ASSERT_EQ(mesh("- -o - --format obj < " + scene), 0) << c.err;
  Mesh obj = read_obj(out);
  EXPECT_TRUE(check_mesh(obj).manifold());
  EXPECT_NE(c.err.find("sdfc: standard output: " + std::to_string(obj.triangles.size()) + " triangles"), std::string::npos) << c.err;
  ASSERT_EQ(mesh(scene + " -o - --format PLY"), 0) << c.err;
  EXPECT_EQ(read_ply(out).triangles, obj.triangles);
  ASSERT_EQ(mesh(scene + " -o - --format stl"), 0) << c.err;
  EXPECT_EQ(read_stl(out).size(), obj.triangles.size());
  ASSERT_EQ(mesh(scene + " -o " + c.at("m.bin") + " --format ply"), 0) << c.err;  // a name of the user's: --format says
  EXPECT_EQ(read_ply(test::read_file(c.at("m.bin"))).triangles, obj.triangles);
  ASSERT_EQ(mesh(scene + " -o " + c.at("m.OBJ") + " --format obj"), 0) << c.err;  // agreeing
  EXPECT_EQ(read_obj(test::read_file(c.at("m.OBJ"))).triangles, obj.triangles);
  EXPECT_EQ(mesh(scene + " -o /dev/null --format stl"), 0) << c.err;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_EQ(mesh(scene + " -o /dev/full --format stl"), 1) << c.err;
  EXPECT_NE(c.err.find("cannot write '/dev/full': No space left on device"), std::string::npos) << c.err;
  EXPECT_EQ(mesh(scene + " -o - --format obj > /dev/full"), 1) << c.err;
  EXPECT_NE(c.err.find("cannot write standard output"), std::string::npos) << c.err;
}

TEST(MeshCli, StandardOutputAndDevicesNeedAFormat) {
  Cli c;
  std::string out;
  test::write_file(c.dir.path / "s.sdf", "scene = sphere(1.0)\n");
  EXPECT_EQ(run_sdfc("mesh " + c.at("s.sdf") + " -o -", &out, &c.err), 2);
  EXPECT_NE(c.err.find("standard output has no extension to name the format: add --format stl, obj or ply"), std::string::npos) << c.err;
  EXPECT_EQ(out, "");
  EXPECT_EQ(run_sdfc("mesh " + c.at("s.sdf") + " -o /dev/null", &out, &c.err), 2);
  EXPECT_NE(c.err.find("-o '/dev/null': no .stl, .obj or .ply extension names the format"), std::string::npos) << c.err;
  EXPECT_EQ(run_sdfc("mesh " + c.at("s.sdf") + " -o - --format obj --resolution 1", &out, &c.err), 1);  // no surface
  EXPECT_NE(c.err.find("no surface to mesh"), std::string::npos) << c.err;
  EXPECT_EQ(out, "");
  EXPECT_EQ(c.dir.names(), std::vector<std::string>{"s.sdf"});
}

TEST(MeshCli, AnInfiniteSceneNeedsBoundsAndIsCappedWithThem) {
  Cli c;
  EXPECT_EQ(c.run("scene = union(sphere(0.5), plane(vec3(0, 1, 0), 1))\n", "-o " + c.at("m.stl")), 2);
  EXPECT_NE(c.err.find("infinite"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("pass --bounds"), std::string::npos) << c.err;
  EXPECT_EQ(c.dir.names(), std::vector<std::string>{"s.sdf"});
  EXPECT_EQ(c.run("scene = union(sphere(0.5), plane(vec3(0, 1, 0), 1))\n", "-o " + c.at("m.obj") + " --bounds -2,-2,-2:2,1,2 --resolution 40"), 0) << c.err;
  Mesh m = read_obj(test::read_file(c.at("m.obj")));
  EXPECT_TRUE(check_mesh(m).manifold());
}

TEST(MeshCli, NeverOverTheInputAndNotIntoAMissingFolder) {
  Cli c;
  test::write_file(c.dir.path / "scene.stl", "scene = sphere(1.0)\n");
  EXPECT_EQ(run_sdfc("mesh " + c.at("scene.stl") + " -o " + c.at("scene.stl"), nullptr, &c.err), 2);
  EXPECT_NE(c.err.find("over the input"), std::string::npos) << c.err;
  EXPECT_EQ(test::read_file(c.dir.path / "scene.stl"), "scene = sphere(1.0)\n");
  EXPECT_EQ(c.run("scene = sphere(1.0)\n", "-o " + c.at("no/such/dir/m.stl")), 1) << c.err;
  EXPECT_EQ(c.run("scene = sphre(1.0)\n", "-o " + c.at("m.stl")), 1) << c.err;
  EXPECT_EQ(c.dir.names(), (std::vector<std::string>{"s.sdf", "scene.stl"}));
}

TEST(MeshCli, ReportsTrianglesVerticesAndTime) {
  Cli c;
  ASSERT_EQ(c.run("param r = 0.5 in [0.1, 2]\nscene = sphere(r)\n", "-o " + c.at("m.stl") + " --resolution 32 --set r=1.5"), 0) << c.err;
  size_t tris = 0, verts = 0;
  double seconds = -1;
  ASSERT_EQ(std::sscanf(c.err.c_str() + c.err.find("m.stl: ") + 7, "%zu triangles, %zu vertices", &tris, &verts), 2) << c.err;
  ASSERT_EQ(std::sscanf(c.err.c_str() + c.err.rfind("; ") + 2, "%lf s", &seconds), 1) << c.err;
  EXPECT_GE(seconds, 0);
  std::vector<std::array<float, 9>> stl = read_stl(test::read_file(c.at("m.stl")));
  EXPECT_EQ(stl.size(), tris);
  float far = 0;
  for (const auto& t : stl) far = std::max(far, std::fabs(t[0]));
  EXPECT_NEAR(far, 1.5, 0.05);  // --set reached the mesher
}

// A run of over two seconds says how far it is (plain lines: stderr is a
// pipe here); a shorter one may say nothing. The report's time decides which
// is asserted.
TEST(MeshCli, LongRunsReportProgress) {
  Cli c;
  ASSERT_EQ(c.run("scene = sphere(1.0)\n", "-o " + c.at("m.ply") + " --resolution 200"), 0) << c.err;
  double seconds = -1;
  ASSERT_EQ(std::sscanf(c.err.c_str() + c.err.rfind("; ") + 2, "%lf s", &seconds), 1) << c.err;
  if (seconds > 2) {
    EXPECT_NE(c.err.find("sdfc: meshing "), std::string::npos) << c.err;
  }
  EXPECT_EQ(c.err.find('\r'), std::string::npos) << "no redrawing off a terminal";
}

}  // namespace
}  // namespace sdf
