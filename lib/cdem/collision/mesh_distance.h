#pragma once
// Distance from a point to a mesh wall, signed by the side the particles are on: the sign of
// the nearest feature's angle-weighted pseudonormal (Baerentzen and Aanaes, IEEE TVCG 11,
// 2005), which is exact for a closed, consistently oriented mesh and, for an open one (a
// cone without a lid), gives the side of the nearest triangle. The packing analysis asks
// it which sample points lie inside a vessel of triangles.
#include <functional>
#include <limits>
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
  /// The distance (m) from x to the nearest triangle whose normal `keep` accepts, when one is
  /// nearer than `within` (m); infinite otherwise.
  double nearestWhere(const Vec3& x, const std::function<bool(const Vec3&)>& keep,
                      double within = std::numeric_limits<double>::infinity()) const;

 private:
  Vec3 pseudonormal(int t, const TrianglePoint& p) const;
  const MeshWall& wall_;
  const TriangleTree& tree_;
  std::vector<Vec3> vertexNormals_;  ///< angle-weighted
};

}  // namespace cdem::collision
