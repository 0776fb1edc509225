// Mesh files: a Mesh (mesh.h) -> the bytes of an STL, OBJ or PLY file.
//
// - STL: binary; an 80-byte header (it never starts with "solid", which
//   readers take for ASCII STL), the triangle count (uint32), then per
//   triangle its unit normal, its three vertices (12 little-endian floats)
//   and a zero uint16 attribute: 50 bytes. STL has no shared vertices.
// - OBJ: text; "v X Y Z" per vertex (shortest float text that reads back to
//   the same float), then "f A B C" per triangle, 1-based.
// - PLY: binary_little_endian 1.0; element vertex (float x, y, z) and
//   element face (list uchar int vertex_indices), 0-based.
// The triangles keep the mesh's order and winding (counter-clockwise seen
// from outside).
#pragma once
#include <functional>
#include <optional>
#include <string_view>

#include "mesh.h"

namespace sdf {

enum class MeshFormat { Stl, Obj, Ply };

// The format a name names ("stl", "obj", "ply", any case); nullopt for any
// other.
std::optional<MeshFormat> mesh_format_named(std::string_view name);
// The format a path's extension names (.stl, .obj, .ply, any case); nullopt
// for any other, and for a path without an extension ("-", "/dev/null").
std::optional<MeshFormat> mesh_format_for(std::string_view path);
const char* mesh_format_name(MeshFormat f);  // "STL", "OBJ", "PLY"

// Writes the file in pieces of about 1 MiB to sink; false as soon as the
// sink returns false.
bool write_mesh(const Mesh& mesh, MeshFormat format, const std::function<bool(std::string_view)>& sink);

}  // namespace sdf
