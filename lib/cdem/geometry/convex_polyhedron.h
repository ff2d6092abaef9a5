#pragma once
// A convex polyhedron as vertices and merged planar faces. Pure geometry: no Bullet here.
#include <array>
#include <vector>

#include "cdem/common.h"

namespace cdem::geometry {

/// One planar face: vertex indices counter-clockwise seen from outside,
/// outward unit normal, and plane offset (normal . x = offset for points on it).
struct Face {
  std::vector<int> vertices;
  Vec3 normal = Vec3::Zero();
  double offset = 0.0;
};

class ConvexPolyhedron {
 public:
  ConvexPolyhedron() = default;

  /// Convex hull of the points (incremental hull). Duplicate points are welded and
  /// coplanar triangles are merged into one face; vertices that are not extreme are
  /// dropped. `relTol` scales with the extent of the point set.
  /// Throws cdem::Error for fewer than 4 non-coplanar points, NaN or Inf.
  ///
  /// The tolerance is eps = relTol * (diagonal of the bounding box), in metres: points closer
  /// than eps are welded, triangles within eps of a common plane form one face, and points
  /// within eps of the hull of the others (on an edge, inside a face, nearly collinear
  /// corners) are dropped, so every face polygon is strictly convex. Visibility during
  /// construction uses exact orientation signs, so the topology is always valid. Vertices
  /// keep their input order; the result is deterministic. relTol must lie in (0, 0.01).
  static ConvexPolyhedron fromPoints(const std::vector<Vec3>& points, double relTol = 1e-9);

  /// The polyhedron with every face plane moved inward by `distance` (m), computed as a
  /// half-space intersection (so faces may vanish and vertices with >3 faces are handled).
  /// Throws cdem::Error if the result is empty or degenerate, or if `distance` is negative
  /// or not finite.
  ConvexPolyhedron shrunk(double distance) const;

  /// x -> rotation * x + translation, applied to every vertex and face. `rotation` must be
  /// orthogonal; a mirror (det = -1) is allowed and keeps faces counter-clockwise.
  ConvexPolyhedron transformed(const Mat3& rotation, const Vec3& translation) const;

  const std::vector<Vec3>& vertices() const { return vertices_; }
  const std::vector<Face>& faces() const { return faces_; }
  /// Each undirected edge once, as (lower index, higher index), with the two faces that share it:
  /// `faceLeft` runs a -> b in its counter-clockwise loop (it lies to the left walking from a
  /// to b, seen from outside), `faceRight` runs b -> a.
  struct Edge {
    int a, b;
    int faceLeft, faceRight;
  };
  const std::vector<Edge>& edges() const { return edges_; }

  /// Faces that contain vertex `vertex`, in counter-clockwise order seen from outside.
  std::vector<int> facesAround(int vertex) const;

  /// The edges at a vertex, as indices into edges(), in increasing order.
  struct EdgeIds {
    const int* first;
    const int* last;
    const int* begin() const { return first; }
    const int* end() const { return last; }
  };
  EdgeIds edgesAt(int vertex) const {
    const auto v = static_cast<std::size_t>(vertex);
    return {vertexEdges_.data() + vertexEdgeStart_[v], vertexEdges_.data() + vertexEdgeStart_[v + 1]};
  }

  /// Vertex with the largest projection on `direction` (ties: lowest index). Up to
  /// kScannedVertices vertices a linear scan (faster than a climb from an arbitrary vertex
  /// for the 76 of a sand grain); beyond, a climb over the edges from vertex 0, which on a
  /// convex polytope ends at the top (a vertex no neighbour of which is higher).
  int supportIndex(const Vec3& direction) const;
  static constexpr std::size_t kScannedVertices = 128;
  /// The same by a climb from vertex `start` (a kept feature's vertex): a few dot products
  /// when it is at or next to the top. Up to kScannedFromVertices vertices (cubes,
  /// tetrahedra) the scan is cheaper still.
  int supportIndexFrom(const Vec3& direction, int start) const {
    return vertices_.size() > kScannedFromVertices ? climb(direction, start) : scan(direction);
  }
  static constexpr std::size_t kScannedFromVertices = 16;
  /// The vertices v with direction . v >= floor, found by a walk over the edges from `top`,
  /// which must be one of them (a support vertex along `direction`): on a convex polytope
  /// they are joined by edges among themselves. Written to `out` in increasing order;
  /// returns their count, or -1 when there are more than `capacity`.
  int verticesAbove(const Vec3& direction, int top, double floor, int* out, int capacity) const;
  /// The face whose normal is best aligned with `direction` (unit), if the cosine of the angle
  /// between them is at least `minCos`; else -1 (ties: the last such face).
  int alignedFace(const Vec3& direction, double minCos) const;
  /// The same answer, from the faces that can lie within kNearFaceAngle of a direction
  /// whose support vertex is `top` (supportIndex's answer): those whose normal lies within
  /// that angle of `top`'s cone of normals. A full scan when the angle of `minCos` is wider.
  int alignedFaceAt(const Vec3& direction, double minCos, int top) const;
  static constexpr double kNearFaceAngle = 0.05;  // rad
  Vec3 support(const Vec3& direction) const { return vertices_[supportIndex(direction)]; }

  /// Largest distance (m) of a vertex from `centre`.
  double boundingRadius(const Vec3& centre = Vec3::Zero()) const;
  /// Total face area (m^2).
  double surfaceArea() const;
  /// Integral of mean curvature (m): sum over edges of length * exterior dihedral angle / 2.
  double meanCurvatureIntegral() const;

 private:
  void buildEdges();
  void buildAdjacency();
  void buildNearFaces();
  int climb(const Vec3& direction, int start) const;
  int scan(const Vec3& direction) const;
  std::vector<Vec3> vertices_;
  std::vector<Face> faces_;
  std::vector<Edge> edges_;
  /// Per vertex its edges: vertexEdges_[vertexEdgeStart_[v] .. vertexEdgeStart_[v + 1]).
  std::vector<int> vertexEdgeStart_;
  std::vector<int> vertexEdges_;
  /// Per vertex the faces alignedFaceAt searches, in increasing order:
  /// nearFaces_[nearFaceStart_[v] .. nearFaceStart_[v + 1]).
  std::vector<int> nearFaceStart_;
  std::vector<int> nearFaces_;
};

}  // namespace cdem::geometry
