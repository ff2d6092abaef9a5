#pragma once
// A body placed in the world, and its support queries.
#include "cdem/common.h"
#include "cdem/geometry/shape.h"

namespace cdem::collision {

/// A body placed in the world: its shape, centre of mass and orientation (body -> world).
struct Pose {
  const geometry::Shape* shape;
  Vec3 position;
  Quat orientation;
};

/// A point contact's geometry alone, without the rest of ContactGeometry: what the sphere
/// tests answer. The normal points from A into B; the overlap (m) is negative for a gap.
struct PointTouch {
  Vec3 normal = Vec3::Zero();
  double overlap = 0.0;
  Vec3 point = Vec3::Zero();
};

/// Support point of a placed rounded body in world direction `direction` (unit).
Vec3 supportWorld(const Pose& p, const Vec3& direction);

/// Depth of the rounded bodies' overlap along unit axis n (A->B): h_A(n) + h_B(-n) - n.(xB-xA),
/// from two support queries. Negative means a separating gap along n.
double overlapAlongAxis(const Pose& a, const Pose& b, const Vec3& n);

}  // namespace cdem::collision
