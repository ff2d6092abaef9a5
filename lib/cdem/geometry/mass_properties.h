#pragma once
// Exact volume, centroid and inertia of the bodies that are simulated.
#include "cdem/common.h"
#include "cdem/geometry/convex_polyhedron.h"

namespace cdem::geometry {

/// Mass properties per unit density: volume (m^3), centroid (m) and the inertia tensor
/// about the centroid (m^5; multiply by density for kg m^2), in the input frame.
struct MassProperties {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};

/// Exact polyhedral volume integrals (divergence theorem over the triangulated faces).
MassProperties massProperties(const ConvexPolyhedron& polyhedron);

/// The rounded body: core Minkowski-summed with a ball of radius r (a sphero-polyhedron).
/// Decomposed exactly into the core, one prism per face, one cylindrical wedge per edge and
/// one spherical sector per vertex. Every part is integrated in closed form, so volume,
/// centroid and inertia are exact up to rounding; the volume equals Steiner's formula
/// V + S r + M r^2 + 4/3 pi r^3. Throws cdem::Error for r < 0 or non-finite r.
MassProperties roundedMassProperties(const ConvexPolyhedron& core, double r);

/// Solid sphere of radius R centred at the origin.
MassProperties sphereMassProperties(double radius);

/// Principal axes: columns of `axes` (a proper rotation, det = +1) and the principal
/// moments in ascending order, so that inertia = axes * diag(moments) * axes^T.
struct PrincipalFrame {
  Mat3 axes = Mat3::Identity();
  Vec3 moments = Vec3::Zero();
};
PrincipalFrame principalFrame(const Mat3& inertia);

}  // namespace cdem::geometry
