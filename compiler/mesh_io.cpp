#include "mesh_io.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>

namespace sdf {
namespace {

static_assert(std::endian::native == std::endian::little, "the binary writers copy little-endian bytes as they are");

constexpr size_t kPiece = size_t{1} << 20;

// Collects bytes and hands them to the sink a piece at a time.
class Writer {
 public:
  explicit Writer(const std::function<bool(std::string_view)>& sink) : sink_(sink) {}
  template <class T>
  void put(const T& value) {
    char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    buf_.append(b, sizeof(T));
  }
  void text(std::string_view s) { buf_ += s; }
  void number(float f) {
    char b[32];
    auto r = std::to_chars(b, b + sizeof b, f);
    buf_.append(b, r.ptr);
  }
  void number(uint64_t n) {
    char b[24];
    auto r = std::to_chars(b, b + sizeof b, n);
    buf_.append(b, r.ptr);
  }
  bool flush(bool all = false) {
    if (!ok_ || (!all && buf_.size() < kPiece)) return ok_;
    ok_ = buf_.empty() || sink_(buf_);
    buf_.clear();
    return ok_;
  }

 private:
  const std::function<bool(std::string_view)>& sink_;
  std::string buf_;
  bool ok_ = true;
};

std::array<float, 3> unit_normal(const Mesh& m, const std::array<uint32_t, 3>& t) {
  const auto &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
  double u[3], v[3];
  for (int k = 0; k < 3; ++k) u[k] = double(b[k]) - a[k], v[k] = double(c[k]) - a[k];
  double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(len > 0)) return {0, 0, 0};
  return {float(n[0] / len), float(n[1] / len), float(n[2] / len)};
}

bool write_stl(const Mesh& m, Writer& w) {
  std::string header = "binary STL written by sdfc mesh";
  header.resize(80, ' ');
  w.text(header);
  w.put(static_cast<uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    for (float f : unit_normal(m, t)) w.put(f);
    for (uint32_t v : t)
      for (float f : m.vertices[v]) w.put(f);
    w.put(uint16_t{0});
    if (!w.flush()) return false;
  }
  return w.flush(true);
}

bool write_obj(const Mesh& m, Writer& w) {
  w.text("# written by sdfc mesh: " + std::to_string(m.vertices.size()) + " vertices, " +
         std::to_string(m.triangles.size()) + " triangles\n");
  for (const auto& v : m.vertices) {
    w.text("v");
    for (float f : v) w.text(" "), w.number(f);
    w.text("\n");
    if (!w.flush()) return false;
  }
  for (const auto& t : m.triangles) {
    w.text("f");
    for (uint32_t v : t) w.text(" "), w.number(uint64_t{v} + 1);
    w.text("\n");
    if (!w.flush()) return false;
  }
  return w.flush(true);
}

bool write_ply(const Mesh& m, Writer& w) {
  w.text("ply\nformat binary_little_endian 1.0\ncomment written by sdfc mesh\nelement vertex " +
         std::to_string(m.vertices.size()) + "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(m.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n");
  for (const auto& v : m.vertices) {
    for (float f : v) w.put(f);
    if (!w.flush()) return false;
  }
  for (const auto& t : m.triangles) {
    w.put(uint8_t{3});
    for (uint32_t v : t) w.put(static_cast<int32_t>(v));
    if (!w.flush()) return false;
  }
  return w.flush(true);
}

}  // namespace

std::optional<MeshFormat> mesh_format_named(std::string_view name) {
  std::string low(name);
  for (char& ch : low) ch = static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
  if (low == "stl") return MeshFormat::Stl;
  if (low == "obj") return MeshFormat::Obj;
  if (low == "ply") return MeshFormat::Ply;
  return std::nullopt;
}

std::optional<MeshFormat> mesh_format_for(std::string_view path) {
  size_t dot = path.find_last_of('.');
  if (dot == std::string_view::npos || path.find('/', dot) != std::string_view::npos) return std::nullopt;
  return mesh_format_named(path.substr(dot + 1));
}

const char* mesh_format_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::Stl: return "STL";
    case MeshFormat::Obj: return "OBJ";
    case MeshFormat::Ply: return "PLY";
  }
  return "?";
}

bool write_mesh(const Mesh& mesh, MeshFormat format, const std::function<bool(std::string_view)>& sink) {
  Writer w(sink);
  switch (format) {
    case MeshFormat::Stl: return write_stl(mesh, w);
    case MeshFormat::Obj: return write_obj(mesh, w);
    case MeshFormat::Ply: return write_ply(mesh, w);
  }
  return false;
}

}  // namespace sdf
