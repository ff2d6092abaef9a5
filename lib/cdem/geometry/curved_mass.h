#pragma once
// Volume and inertia of the rounded curved bodies: a core ellipsoid or cylinder Minkowski-summed
// with a ball of radius r. Both are symmetric under reflection in the coordinate planes, so the
// centroid is the origin and the inertia tensor is diagonal in the core's own axes.
#include "cdem/common.h"
#include "cdem/geometry/mass_properties.h"

namespace cdem::geometry {

/// Distance (m) from the centre to the surface of core (+) ball(r) along the unit vector `unit`,
/// where the core is the ellipsoid with semi-axes `coreSemiAxes` (m, > 0) along x, y, z and
/// r >= 0 (m). The rounded body is convex and contains the centre, so this radial function
/// describes it completely. Solved to rounding error by a bracketed Newton iteration.
double roundedEllipsoidRadius(const Vec3& coreSemiAxes, double r, const Vec3& unit);

/// Mass properties of core ellipsoid (+) ball(r), per unit density: the volume (m^3), the
/// centroid (the origin) and the inertia tensor (m^5), diagonal, with its moments about x, y, z.
/// The parallel body of an ellipsoid has no closed form: the volume and second moments are
/// integrals of powers of the radial function over directions, u = A w / |A w| with w on the
/// unit sphere (A = diag(coreSemiAxes)), by a Gauss-Legendre times midpoint product rule in w
/// on one octant. Its order is doubled from 16 nodes per direction until volume and moments
/// change by less than 1e-10 relative; the integrand is analytic, so the error of the accepted
/// rule is below that change (typically ~1e-13; 32 to 128 nodes per direction suffice even for
/// aspect ratios of 100). With r = 0 the rule is exact: V = 4/3 pi a b c and
/// I_x = V (b^2 + c^2) / 5 to rounding. If `relativeChange` is given it receives that last
/// change. Throws cdem::Error for invalid arguments, or if 1024 nodes per direction are not
/// enough (not seen for rounding >= 1e-3 of the smallest semi-axis).
MassProperties roundedEllipsoidMassProperties(const Vec3& coreSemiAxes, double r,
                                              double* relativeChange = nullptr);

/// Mass properties of core cylinder (+) ball(r), per unit density, in closed form; the core
/// has radius `coreRadius` and half-length `coreHalfLength` (m, > 0) about the z axis, r >= 0
/// (m). The body splits into the cylinder of radius coreRadius + r over the core's length, two
/// end discs of the core's radius and thickness r, and two rims: solids of revolution of a
/// quarter disc of radius r centred at distance coreRadius from the axis (Pappus).
MassProperties roundedCylinderMassProperties(double coreRadius, double coreHalfLength, double r);

}  // namespace cdem::geometry
