#pragma once
// Distance from a point to a mesh wall, signed by the side the particles are on: the sign of
// the nearest feature's angle-weighted pseudonormal (Baerentzen and Aanaes, IEEE TVCG 11,
// 2005), which is exact for a closed, consistently oriented mesh and, for an open one (a
// cone without a lid), gives the side of the nearest triangle. The packing analysis asks
// it which sample points lie inside a vessel of triangles.
#include <vector>

#include "cdem/collision/mesh_wall.h"
#include "cdem/collision/triangle_point.h"
#include "cdem/collision/triangle_tree.h"

namespace cdem::collision {

class MeshDistance {
 public:
  /// Reads `wall` and `tree`, which must outlive it.
  MeshDistance(const MeshWall& wall, const TriangleTree& tree);

  struct Near {
    double distance = 0;          ///< m: positive on the particles' side, negative behind
    Vec3 point = Vec3::Zero();    ///< the nearest point of the mesh
    Vec3 normal = Vec3::UnitZ();  ///< unit: the wall's normal there, toward the particles
    int triangle = -1;
  };
  /// The nearest point to x (triangle -1 for a mesh without triangles).
  Near nearest(const Vec3& x) const;
  /// Whether some triangle lies nearer to x than gap(its normal) (m).
  template <class Gap>
  bool anyWithin(const Vec3& x, double largestGap, Gap&& gap) const {
    thread_local std::vector<int> near;
    tree_.query({x - Vec3::Constant(largestGap), x + Vec3::Constant(largestGap)}, near);
    for (int t : near)
      if ((x - nearestOnTriangle(wall_, t, x).point).norm() < gap(wall_.normals[meshIndex(t)])) return true;
    return false;
  }

 private:
  Vec3 pseudonormal(int t, const TrianglePoint& p) const;
  const MeshWall& wall_;
  const TriangleTree& tree_;
  std::vector<Vec3> vertexNormals_;  ///< angle-weighted
};

}  // namespace cdem::collision
