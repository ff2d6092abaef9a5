#pragma once
// The thin Bullet adapter of the narrow phase: GJK distance and EPA penetration between two
// cores, and Bullet's clipping manifold for its contact-point method. Bullet stays the
// detector of record for every new contact and every failed kept-axis check; what the narrow
// phase does with its answers (checks, searches, contact points) is Bullet-free.
#include <memory>
#include <vector>

#include "cdem/collision/pose.h"
#include "cdem/common.h"
#include "cdem/contact/contact.h"
#include "cdem/geometry/shape.h"

namespace cdem::collision {

/// What Bullet says of a pair of cores.
enum class CoreAnswer {
  Apart,          ///< separated; the distance, normal and witnesses hold
  Overlapping,    ///< in contact; the normal holds (it may still be degenerate: check it)
  Indeterminate,  ///< no usable answer: GJK found the cores overlapping, or EPA failed
};

struct CoreQuery {
  CoreAnswer answer = CoreAnswer::Indeterminate;
  double distance = 0.0;        ///< Apart: between the bare cores (m)
  Vec3 normal = Vec3::Zero();   ///< unit, A -> B, world frame
  Vec3 pointA = Vec3::Zero();   ///< Apart: closest point of A's core (world, m)
  Vec3 pointB = Vec3::Zero();   ///< Apart: closest point of B's core (world, m)
};

class BulletCores;

/// One Bullet core per shape (makeBulletCore), scaled by 1/lengthScale. Thread-safe.
class CoreDetector {
 public:
  /// `withManifolds`: also keep Bullet's polyhedral features for manifoldPoint.
  CoreDetector(const std::vector<geometry::Shape>& shapes, double lengthScale, bool withManifolds);
  ~CoreDetector();
  CoreDetector(const CoreDetector&) = delete;
  CoreDetector& operator=(const CoreDetector&) = delete;

  /// GJK between the bare cores, started along `search` (world, from B towards A, nonzero):
  /// Apart with the distance, or Indeterminate.
  CoreQuery distance(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const Vec3& search) const;
  /// EPA on the rounded bodies (the rounding as Bullet's margin), started along `search`:
  /// Overlapping with EPA's normal, Apart when its own GJK finds the rounded bodies apart
  /// (no distance then), else Indeterminate.
  CoreQuery penetration(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                        const Vec3& search) const;
  /// Bullet's clipping of two polytope cores along out.normal, reduced to a 4-point manifold
  /// as its rigid solver sees it: sets out.overlap and out.point. Leaves `out` alone for
  /// other pairs or when nothing is clipped inside.
  void manifoldPoint(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, ContactGeometry& out) const;

 private:
  std::unique_ptr<BulletCores> cores_;
  double lengthScale_;
};

}  // namespace cdem::collision
