#pragma once
// A wall made of triangles (a vessel from CAD): what a particle can touch on it. Coplanar
// neighbours form one flat patch, which a body touches as it would a plane; the edges and
// vertices where the surface bends outward, or ends, can be touched on their own. Where it
// bends inward (a vessel's floor meeting its side) a body touches the faces, never the
// crease. So a particle crossing the shared edge of two coplanar triangles feels one plane,
// and no bump. Built once; read by every thread.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cdem/common.h"

namespace cdem::collision {

/// A mesh wall's ids (vertices, triangles, edges, patches) are ints; its tables are indexed
/// by them.
inline std::size_t meshIndex(int id) { return static_cast<std::size_t>(id); }

struct MeshWall {
  enum class EdgeKind : std::uint8_t {
    Flat,      ///< inside a patch: never touched on its own
    Convex,    ///< the surface bends away from the particles' side (a ridge)
    Concave,   ///< it bends toward them (a groove): never touched on its own
    Boundary,  ///< the rim of an open surface: one triangle
  };
  enum class VertexKind : std::uint8_t {
    Flat,      ///< every edge at it flat
    Convex,    ///< convex and flat edges only
    Concave,   ///< concave and flat edges only
    Saddle,    ///< both convex and concave edges
    Boundary,  ///< on the rim
  };
  struct Edge {
    int v0 = -1, v1 = -1;      ///< v0 < v1
    int tri0 = -1, tri1 = -1;  ///< the triangles on it; tri1 = -1 on the rim
    EdgeKind kind = EdgeKind::Flat;
  };
  /// The plane n . x = offset of coplanar triangles joined through flat edges.
  struct Patch {
    Vec3 normal = Vec3::UnitZ();  ///< unit, toward the particles' side
    double offset = 0.0;          ///< m
    int first = 0, count = 0;     ///< its triangles: patchTriangles[first, first + count)
  };

  std::vector<Vec3> vertices;                     ///< m
  std::vector<std::array<int, 3>> triangles;      ///< counter-clockwise seen from the particles
  std::vector<Vec3> normals;                      ///< per triangle: unit, toward the particles
  std::vector<std::array<int, 3>> triangleEdges;  ///< per triangle: edge k joins corners k and k + 1
  std::vector<Edge> edges;                        ///< by (v0, v1)
  std::vector<int> patchOf;                       ///< per triangle: its patch
  std::vector<Patch> patches;                     ///< in the order of their first triangle
  std::vector<int> patchTriangles;                ///< each patch's triangles, ascending
  std::vector<VertexKind> vertexKinds;
  /// Each vertex's triangles, ascending: vertexTriangles[vertexFirst[v], vertexFirst[v + 1]).
  std::vector<int> vertexFirst, vertexTriangles;
  double size = 0.0;  ///< m: the bounding box's diagonal

  /// Features by one number, patches first, then edges, then vertices: the key a contact
  /// with the wall is kept under.
  int patchFeature(int p) const { return p; }
  int edgeFeature(int e) const { return static_cast<int>(patches.size()) + e; }
  int vertexFeature(int v) const { return static_cast<int>(patches.size() + edges.size()) + v; }
  int featureCount() const { return static_cast<int>(patches.size() + edges.size() + vertices.size()); }
};

/// How far two triangles may be from one plane and still be one patch: the sine of the
/// angle between their normals, and the distance of every patch vertex from the patch's
/// plane over the mesh's size. Mesh files mostly hold single-precision coordinates (about
/// 6e-8 relative), so a CAD model's flat floor is not flat to better than that.
struct FlatTolerance {
  double sine = 1e-6;
  double distance = 1e-6;
};

/// The features of a triangle mesh: edges by kind, flat patches, vertices by kind. The
/// mesh must be oriented consistently (neighbours agree on which side faces the particles)
/// and no edge may have more than two triangles: io's wall reader refuses such files,
/// naming the triangles. A patch's triangles lie within `tolerance` of its plane; a floor
/// in z = 0 has the normal (0, 0, 1) and offset 0 exactly, the plane z = 0 itself.
MeshWall buildMeshWall(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                       const FlatTolerance& tolerance = {});

}  // namespace cdem::collision
