#pragma once
// Bullet's own collision pipeline for one pair, as a reference for the narrow phase:
// btCollisionWorld with btDefaultCollisionConfiguration, its convex-convex algorithm and
// persistent manifold, polyhedral features enabled for hulls. Never used in a run.
#include <memory>
#include <vector>

#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"

namespace cdem::collision {

struct ReferenceContact {
  bool available = true;  ///< false: Bullet has no shape for this kind here
  bool touching = false;
  double overlap = 0.0;   ///< deepest manifold point's penetration (m)
  Vec3 normal = Vec3::Zero();  ///< A -> B
  Vec3 point = Vec3::Zero();   ///< midpoint of the deepest point's two witnesses (m)
  int points = 0;              ///< manifold points
};

class BulletReference {
 public:
  /// Same cores and margins as the narrow phase, in the same scaled units.
  BulletReference(const std::vector<geometry::Shape>& shapes, double lengthScale);
  ~BulletReference();
  BulletReference(const BulletReference&) = delete;
  BulletReference& operator=(const BulletReference&) = delete;

  ReferenceContact pair(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b) const;
  /// Against btStaticPlaneShape.
  ReferenceContact plane(ShapeId shapeA, const Pose& a, const PlaneWall& wall) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cdem::collision
