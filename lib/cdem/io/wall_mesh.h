#pragma once
// The triangles of a wall (a vessel, a hopper, a baffle from CAD), read from a mesh file.
#include <string>

#include "cdem/collision/mesh_wall.h"
#include "cdem/io/mesh_file.h"

namespace cdem::io {

/// Reads a wall's mesh (any format readMesh takes; `scale` turns the file's units into
/// metres) as the file has it: open or closed, convex or not, never turned, since the file
/// says which side faces the particles. Refuses, naming the file and the triangles by
/// their number in it (from 1; a polygon counts as the triangles it is split into):
/// - two triangles that run along their shared edge the same way, which disagree on which
///   side faces the particles;
/// - an edge shared by three triangles or more;
/// - a triangle without area (its corners on one line), which leaves a gap in the surface.
/// Throws cdem::Error whose message starts with the path.
MeshData readWallMesh(const std::string& path, double scale = 1.0);

/// The wall's features (collision::buildMeshWall) from a mesh read by readWallMesh.
collision::MeshWall meshWallOf(const MeshData& mesh);

}  // namespace cdem::io
