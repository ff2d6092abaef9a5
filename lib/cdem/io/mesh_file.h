#pragma once
// Triangle meshes from files (OBJ, STL, PLY, OFF and the other formats assimp reads),
// turned into the vertex list of a convex particle.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cdem/common.h"

namespace cdem::io {

/// Limits past which a mesh is refused rather than read: a particle shape needs far fewer
/// triangles, and files this large are almost always scans that should be decimated first.
constexpr std::size_t kMaxMeshTriangles = 2'000'000;
constexpr std::uintmax_t kMaxMeshFileBytes = 200ull * 1024 * 1024;

/// A triangle mesh read from a file, with coincident vertices welded.
struct MeshData {
  std::string path;                           ///< as given, for messages
  std::vector<Vec3> vertices;                 ///< m (file coordinates times the scale)
  std::vector<std::array<int, 3>> triangles;  ///< indices into `vertices`
  /// Per triangle, its number in the file (from 0, polygons counted as the fans they are
  /// split into), so that a message can name the triangle the user's file holds.
  std::vector<std::size_t> fileTriangle;
  /// Welding tolerance used (m): vertices closer than this became one.
  double weldTolerance = 0.0;
  /// Triangles dropped because welding made two of their corners one (slivers).
  std::size_t collapsedTriangles = 0;
  /// Edges used by one triangle only (holes) and by more than two (non-manifold).
  std::size_t boundaryEdges = 0;
  std::size_t nonManifoldEdges = 0;
  /// The first edge (by vertex order) that more than two triangles share: its two vertices
  /// and the triangles on it, each an index into `triangles`; empty while there is none.
  std::vector<int> nonManifoldExample;
  /// Edges whose two triangles run along them the same way (inconsistent orientation).
  std::size_t misorientedEdges = 0;
  /// The two triangles (indices into `triangles`) of the first such edge, by vertex order;
  /// -1 while there is none.
  std::array<int, 2> misorientedPair = {-1, -1};
  /// Every edge is shared by exactly two triangles.
  bool closed = false;
  /// Connected pieces (triangles joined through shared edges).
  std::size_t parts = 0;
  /// Enclosed volume (m^3) by the divergence theorem, signed: negative when the triangles
  /// face inward. Meaningful only for a closed, consistently oriented mesh.
  double volume = 0.0;
  Vec3 boxMin = Vec3::Zero();  ///< axis-aligned bounding box (m)
  Vec3 boxMax = Vec3::Zero();

  std::size_t triangleCount() const { return triangles.size(); }
  /// Edge lengths of the axis-aligned bounding box (m).
  Vec3 size() const { return boxMax - boxMin; }
};

/// Reads a mesh file and reports what it is, refusing only what cannot be read as
/// triangles at all: a missing or unreadable file, an unknown format, an empty file or one
/// without triangles, NaN or infinite coordinates, more than kMaxMeshTriangles triangles or
/// kMaxMeshFileBytes bytes. `scale` (> 0) multiplies the file's coordinates to give
/// metres. Vertices closer than about 1e-6 of the bounding-box diagonal are welded, since
/// STL and many exporters repeat each corner for every triangle that uses it.
/// Throws cdem::Error whose message starts with the path.
MeshData readMesh(const std::string& path, double scale = 1.0);

/// readMesh, then also refuses what cannot be a solid particle: a mesh that is not closed
/// (naming how many edges are open or shared by more than two triangles), points that are
/// all (nearly) in one plane or on one line, a surface that cannot be oriented, or one that
/// encloses no volume. Inconsistently oriented triangles are turned so that neighbours
/// agree and the mesh faces outward (positive volume).
MeshData loadMesh(const std::string& path, double scale = 1.0);

/// The convex particle made from a mesh.
struct MeshHull {
  std::vector<Vec3> vertices;    ///< hull vertices (m), in the mesh's frame
  Vec3 centroid = Vec3::Zero();  ///< the hull's centroid (m)
  double hullVolume = 0.0;       ///< m^3
  double meshVolume = 0.0;       ///< m^3 (positive)
  /// Human-readable notes starting with the mesh's path: not convex (with the volume
  /// ratio), several separate parts, a hull with very many vertices.
  std::vector<std::string> warnings;
};

/// Convex hull of a mesh (geometry::ConvexPolyhedron::fromPoints), meant for one from
/// loadMesh; for an open mesh from readMesh it warns that convexity is unknown. A mesh
/// whose hull is larger than itself by more than a millionth of its volume is reported as
/// "not convex", e.g. "ell.obj: not convex; using its convex hull, whose volume is 1.17x
/// the mesh's". Throws cdem::Error if the hull is degenerate.
MeshHull convexHullOf(const MeshData& mesh);

/// What the points span if not a solid: "" for a solid, otherwise a phrase ("all its
/// points coincide", "... lie on one line", "it is flat: ... in one plane"). Distances
/// below `tolerance` (m) count as zero. Grows a tetrahedron greedily: the point farthest
/// from the first, then from their line, then from the plane of the three.
std::string spanDeficiency(const std::vector<Vec3>& points, double tolerance);

}  // namespace cdem::io
