#pragma once
// Our own readers for OFF and PLY, used by mesh_file.cpp in place of assimp's.
//
// Fuzzing found Debian's assimp 5.2 reading out of bounds on malformed OFF bodies and
// spinning for minutes on mutated PLY files, in ways that no check in front of it could
// rule out. Both formats are small and fully specified, so they are read here, where every
// count is checked against the bytes that are left before anything is allocated and every
// fault is an error that names the line (ASCII) or the element (binary). assimp keeps the
// other formats (STL, OBJ, glTF, ...).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cdem/common.h"

namespace cdem::io::detail {

/// Vertices and polygons as a file states them, before triangulation and welding.
struct PolygonMesh {
  std::vector<Vec3> points;
  std::vector<int> corners;             ///< every polygon's vertex indices, back to back
  std::vector<std::uint32_t> sizes;     ///< corners of each polygon (may be < 3: a point or line)
};

/// Reads an OFF file ("OFF", the counts, vertex lines, face lines; '#' starts a comment).
/// Throws cdem::Error naming the path and the line.
PolygonMesh readOff(const std::string& path);

/// Reads a PLY file (ascii, binary_little_endian or binary_big_endian): the vertex
/// element's x, y, z and the face element's vertex_indices (or vertex_index) list; other
/// elements and properties are skipped. Throws cdem::Error naming the path and the header
/// line, or the body line (ASCII) or element (binary) at fault.
PolygonMesh readPly(const std::string& path);

/// Throws cdem::Error("path: message"), the form of every mesh-file error.
[[noreturn]] void fail(const std::string& path, const std::string& message);

/// The message for a mesh with more than kMaxMeshTriangles triangles.
std::string tooManyTriangles(std::size_t n);

}  // namespace cdem::io::detail
