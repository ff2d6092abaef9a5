#include "cdem/collision/mesh_distance.h"

#include <cmath>
#include <limits>

namespace cdem::collision {

MeshDistance::MeshDistance(const MeshWall& wall, const TriangleTree& tree)
    : wall_(wall), tree_(tree), vertexNormals_(wall.vertices.size(), Vec3::Zero()) {
  for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
    const auto& c = wall.triangles[t];
    for (std::size_t k = 0; k < 3; ++k) {
      const Vec3& v = wall.vertices[meshIndex(c[k])];
      const Vec3 e1 = wall.vertices[meshIndex(c[(k + 1) % 3])] - v, e2 = wall.vertices[meshIndex(c[(k + 2) % 3])] - v;
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      vertexNormals_[meshIndex(c[k])] += angle * wall.normals[t];
    }
  }
}

Vec3 MeshDistance::pseudonormal(int t, const TrianglePoint& p) const {
  const std::size_t ti = meshIndex(t);
  switch (p.kind) {
    case TrianglePoint::Face: return wall_.normals[ti];
    case TrianglePoint::Edge: {
      const MeshWall::Edge& e = wall_.edges[meshIndex(wall_.triangleEdges[ti][static_cast<std::size_t>(p.k)])];
      return e.tri1 < 0 ? wall_.normals[ti] : Vec3(wall_.normals[meshIndex(e.tri0)] + wall_.normals[meshIndex(e.tri1)]);
    }
    case TrianglePoint::Corner: break;
  }
  return vertexNormals_[meshIndex(wall_.triangles[ti][static_cast<std::size_t>(p.k)])];
}

MeshDistance::Near MeshDistance::nearest(const Vec3& x) const {
  Near best;
  best.triangle = tree_.nearest(x, [&](int t) { return (x - nearestOnTriangle(wall_, t, x).point).squaredNorm(); }).first;
  if (best.triangle < 0) return best;
  const TrianglePoint held = nearestOnTriangle(wall_, best.triangle, x);
  best.point = held.point;
  const Vec3 away = x - held.point;
  const Vec3 side = pseudonormal(best.triangle, held);
  const double sign = away.dot(side) >= 0 ? 1.0 : -1.0;
  best.distance = sign * away.norm();
  if (held.kind == TrianglePoint::Face) best.normal = wall_.normals[meshIndex(best.triangle)];
  else if (away.norm() > 0) best.normal = sign * away / away.norm();
  else best.normal = side.normalized();
  return best;
}

double MeshDistance::nearestWhere(const Vec3& x, const std::function<bool(const Vec3&)>& keep,
                                  double within) const {
  const auto [t, squared] = tree_.nearest(
      x,
      [&](int k) {
        return keep(wall_.normals[meshIndex(k)]) ? (x - nearestOnTriangle(wall_, k, x).point).squaredNorm()
                                                  : std::numeric_limits<double>::infinity();
      },
      within);
  return t < 0 ? std::numeric_limits<double>::infinity() : std::sqrt(squared);
}

}  // namespace cdem::collision
