#pragma once
// Exact overlap of two rounded convex bodies: analytic where possible, otherwise GJK on the
// cores with EPA as a checked fallback.
#include <memory>
#include <vector>

#include "cdem/common.h"
#include "cdem/contact/contact.h"
#include "cdem/geometry/shape.h"
#include "cdem/world/profile.h"

namespace cdem::collision {

/// A body placed in the world: its shape, centre of mass and orientation (body -> world).
struct Pose {
  const geometry::Shape* shape;
  Vec3 position;
  Quat orientation;
};

class BulletShapes;

class NarrowPhase {
 public:
  /// Builds one Bullet core per shape, in units of `lengthScale` (m).
  NarrowPhase(const std::vector<geometry::Shape>& shapes, double lengthScale);
  ~NarrowPhase();
  NarrowPhase(const NarrowPhase&) = delete;
  NarrowPhase& operator=(const NarrowPhase&) = delete;

  /// Overlap of the rounded bodies A and B. Returns false when they are farther apart than
  /// `reach` (m); a returned overlap may be negative down to -reach (a gap), so that the
  /// force stage sees pairs about to touch. `guess` is last step's normal A->B (or zero):
  /// it is tried first as a separating axis, then warm-starts GJK. When the pair is apart
  /// and a separating direction is known, out.normal holds it (for the next step's guess).
  /// Thread-safe: the counters go to the caller's `stats`.
  bool collide(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const Vec3& guess,
               double reach, ContactGeometry& out, NarrowPhaseStats& stats) const;

 private:
  bool collideCores(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                    const Vec3& guess, double reach, ContactGeometry& out,
                    NarrowPhaseStats& stats) const;
  std::unique_ptr<BulletShapes> bullet_;
  double lengthScale_;
};

/// Depth of the rounded bodies' overlap along unit axis n (A->B): h_A(n) + h_B(-n) - n.(xB-xA),
/// from two support queries. Negative means a separating gap along n.
double overlapAlongAxis(const Pose& a, const Pose& b, const Vec3& n);

/// Support point of a placed rounded body in world direction `direction` (unit).
Vec3 supportWorld(const Pose& p, const Vec3& direction);

/// Sphere-sphere, exact; false beyond a gap of `reach` (m).
bool collideSpheres(const Vec3& xa, double ra, const Vec3& xb, double rb, double reach,
                    ContactGeometry& out);

}  // namespace cdem::collision
