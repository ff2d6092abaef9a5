#pragma once
// The point of a triangle nearest a given point, and which of the triangle's features holds
// it: the contacts of a sphere with a mesh wall, and a point's distance from one.
#include "cdem/collision/mesh_wall.h"

namespace cdem::collision {

/// Where on a triangle the point nearest p lies: inside, on edge k (corners k and k + 1),
/// or at corner k.
struct TrianglePoint {
  enum Kind { Face, Edge, Corner } kind = Face;
  int k = 0;
  Vec3 point = Vec3::Zero();
};

/// By the Voronoi regions of the corners, then the edges, then the face (Ericson, Real-Time
/// Collision Detection, 5.1.5).
TrianglePoint nearestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
/// Of triangle t of `wall`.
TrianglePoint nearestOnTriangle(const MeshWall& wall, int t, const Vec3& p);

}  // namespace cdem::collision
