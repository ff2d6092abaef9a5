#pragma once
// Where the contact force acts: the face-centroid point of Seelen et al. (2018).
//
// The narrow phase gives the normal n and the depth; its witness point is one point of the
// touching area, usually a corner of it. On flat faces that corner gives a torque that is
// not there, and stacks of flat-faced grains rock and topple. The face-centroid point puts
// the force at the centroid of the touching area instead:
//  1. each body's support feature along the normal: a face, an edge or a vertex
//     (a cylinder's caps are faces, its side along the normal is an edge);
//  2. both projected onto the contact plane (square to n);
//  3. intersected exactly: convex polygon clipping, segment against polygon, or two segments;
//  4. the centroid of the intersection, put at mid-depth between the two surfaces.
// Centroids are weighted by the local depth of the overlap by default (see CentroidWeight).
#include <cstdint>

#include "cdem/collision/pose.h"
#include "cdem/contact/contact.h"

namespace cdem::collision {

/// The crowned contact's reference depth, of the core's circumradius rho: beyond it the
/// crown deepens with the depth (crowned_point.cpp), which caps the rocking stiffness at
/// about kDeepCrownDepth / crownAngle kn rho^2 (20 kn rho^2 at the default crown angle).
inline constexpr double kDeepCrownDepth = 2e-3;

/// Sides of the equal-area polygon that stands for a cylinder's cap: the radial deviation
/// from the circle is below 0.1% of the radius.
inline constexpr int kCapPolygonSides = 64;

/// The support feature of a placed body in world direction `direction` (unit), on the
/// rounded surface. Point: points[0]. Segment: points[0..1]. Face: the polygon, and the
/// plane's outward normal in `normal`.
struct SupportFeature {
  FeatureKind kind = FeatureKind::Point;
  int count = 0;
  static constexpr int kMaxPoints = 128;
  Vec3 points[kMaxPoints];
  Vec3 normal = Vec3::Zero();
  bool ordered = true;  ///< a face's points go round it (false: a patch of vertices)
};
SupportFeature supportFeature(const Pose& body, const Vec3& direction, double featureAngle);

/// Replaces g.point by the face-centroid point of bodies A and B (g.normal from A to B) and
/// records both features in g. Returns false, leaving g.point as it was, when the
/// projected features do not intersect (the tolerances disagree): the caller counts it.
bool faceCentroidPoint(const Pose& a, const Pose& b, const ContactPointOptions& options,
                       ContactGeometry& g);

/// The same against a wall whose surface near the contact is the plane through `wallPoint`
/// with normal -g.normal (a plane wall, or the vessel's tangent plane there).
bool faceCentroidPointOnWall(const Pose& body, const Vec3& wallPoint,
                             const ContactPointOptions& options, ContactGeometry& g);

/// The crowned contact (ContactPointMethod::Crowned, crowned_point.cpp) of bodies A and B,
/// g.normal from A to B: sets g's point, its overlap (the crowned depth, which may be <= 0
/// for bodies whose uncrowned surfaces just touch), the features and the rocking tensor.
/// Returns false when two faces or edges do not meet within the tolerances (the caller
/// counts it); g then holds the witness point, with its depth less the crowns.
bool crownedPoint(const Pose& a, const Pose& b, const ContactPointOptions& options,
                  ContactGeometry& g);

/// The same against a wall whose surface near the contact is the plane through `wallPoint`
/// with normal -g.normal.
bool crownedPointOnWall(const Pose& body, const Vec3& wallPoint, const ContactPointOptions& options,
                        ContactGeometry& g);

/// Bullet's manifold against a wall: the vertices of the body's support feature that lie
/// inside the wall, reduced to the 4 that btPersistentManifold keeps, as one force (see
/// applyManifold). Keeps the witness point for a curved body or a single vertex.
void manifoldPointOnWall(const Pose& body, const Vec3& wallPoint, double featureAngle,
                         ContactGeometry& g);

/// Puts the contact point of a touching body-wall contact by options.method.
void placeWallContactPoint(const Pose& body, const Vec3& wallPoint,
                           const ContactPointOptions& options, ContactGeometry& g);

}  // namespace cdem::collision
