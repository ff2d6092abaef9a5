#pragma once
// Analytic walls: exact for any convex rounded body, from support queries.
#include "cdem/collision/narrow_phase.h"
#include "cdem/contact/contact.h"

namespace cdem::collision {

/// Half-space wall: free space where normal . x >= offset.
struct PlaneWall {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;
};

/// The inside of a cylinder of radius `radius` about the z axis (the vessel's side).
struct CylinderWall {
  double radius = 0.0;
};

/// The cheap test that comes first in collidePlane and collideCylinder: a body whose
/// bounding sphere (radius `rBound`, m, about `x`) is more than `reach` (m) from the wall
/// cannot touch it. The world uses it to leave a far particle's wall record untouched.
inline bool outOfReach(const Vec3& x, double rBound, const PlaneWall& wall, double reach) {
  return wall.normal.dot(x) - wall.offset >= rBound + reach;
}
inline bool outOfReach(const Vec3& x, double rBound, const CylinderWall& wall, double reach) {
  return planarLength(x.x(), x.y()) + rBound + reach <= wall.radius;
}

/// The contact with the cylinder wall of the point `core` (m) rounded by `margin` (m): the
/// normal is radial, the point midway through the overlap. False beyond a gap of `reach`.
/// collideCylinder answers with it once it has the body's core point farthest from the
/// axis; for a sphere that is the centre, so the world calls it directly (see stageWalls).
inline bool roundedPointOnCylinder(const Vec3& core, double margin, const CylinderWall& wall,
                                   double reach, PointTouch& t) {
  const double rho = planarLength(core.x(), core.y());
  t.overlap = rho + margin - wall.radius;
  if (t.overlap <= -reach) return false;
  // On the axis itself every radial direction is deepest; pick x for determinism.
  t.normal = rho > 0 ? Vec3(core.x() / rho, core.y() / rho, 0) : Vec3(Vec3::UnitX());
  t.point = core + (margin - 0.5 * t.overlap) * t.normal;
  return true;
}

/// Contact of a body (A) with a plane (B): the deepest point is the support point
/// against the plane normal. Normal points from the body into the wall.
/// False beyond a gap of `reach` (m); the overlap may be negative down to -reach. A touching
/// contact's point is placed by `options` (the crowned point by default). out.support
/// is read as where the feature search starts (ContactGeometry::support); every other field
/// of `out` is the answer.
bool collidePlane(const Pose& body, const PlaneWall& wall, double reach, ContactGeometry& out,
                  const ContactPointOptions& options = {});

/// Contact with the inside of the cylinder. The deepest point maximises the distance from
/// the axis, a convex function, so over a polytope core it is attained at a vertex (exact
/// by a vertex scan); for a sphere it is analytic; for an ellipsoid or cylinder core it is
/// found by an ascent over support points (to 1e-12 in direction), plus the rounding.
/// The contact point is placed against the wall's tangent plane at the deepest point, which
/// is exact for a vessel much wider than the particle. out.support as for collidePlane.
bool collideCylinder(const Pose& body, const CylinderWall& wall, double reach, ContactGeometry& out,
                     const ContactPointOptions& options = {});

}  // namespace cdem::collision
