#pragma once
// A particle shape as the simulation sees it: stored in its principal frame
// (centroid at the origin, principal axes along x, y, z).
#include <optional>
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/geometry/convex_polyhedron.h"
#include "cdem/geometry/mass_properties.h"
#include "cdem/geometry/surface_mesh.h"

namespace cdem::geometry {

enum class ShapeKind { Sphere, Polyhedron };

struct Shape {
  std::string name;
  ShapeKind kind = ShapeKind::Sphere;
  /// Sphere: the radius (m). Polyhedron: unused.
  double radius = 0.0;
  /// Polyhedron: the core, in the principal frame. The body is core (+) ball(rounding).
  ConvexPolyhedron core;
  /// Rounding radius r (m): the margin around the core. 0 for spheres.
  double rounding = 0.0;
  /// Volume (m^3) and principal moments per unit density (m^5) of the rounded body.
  double volume = 0.0;
  Vec3 principalMoments = Vec3::Zero();
  /// Radius of the smallest origin-centred sphere that holds the body (m).
  double boundingRadius = 0.0;
  /// Diameter of the sphere of equal volume (m): the particle's size scale.
  double equivalentDiameter = 0.0;
  /// Rotation from the frame the shape was given in to the principal frame
  /// (principal = rotationFromInput * (input - centroidInInput)).
  Mat3 rotationFromInput = Mat3::Identity();
  Vec3 centroidInInput = Vec3::Zero();
  /// Visualisation surface of the rounded body, in the principal frame.
  TriangleMesh surface;

  /// Support point (m) of the rounded body in `direction` (any nonzero vector; only its
  /// direction matters), principal frame.
  Vec3 support(const Vec3& direction) const;
};

/// Default rounding radius as a fraction of the equivalent diameter.
inline constexpr double kDefaultRoundingFraction = 0.01;
/// Sentinel `rounding` argument that selects the default rounding radius.
inline constexpr double kDefaultRounding = -1.0;

/// Sphere of the given radius (m, finite and > 0).
Shape makeSphere(const std::string& name, double radius);

/// A convex polyhedron whose outer surface has these vertices' hull as its flat faces.
/// The core is the hull shrunk by `rounding` (m), so that core (+) ball(rounding) has the
/// given faces with rounded edges and corners. `rounding` = kDefaultRounding (-1) selects the
/// default (kDefaultRoundingFraction of the hull's equivalent diameter, capped at a quarter of
/// the inradius); otherwise it must be finite and in [0, inradius / 4], the inradius being the
/// smallest distance from the hull's centroid to a face plane. Throws cdem::Error if the hull
/// is degenerate or the rounding is invalid.
Shape makePolyhedron(const std::string& name, const std::vector<Vec3>& vertices,
                     double rounding = kDefaultRounding);

/// Box with edges ex, ey, ez (m, finite and > 0), centred on the origin.
Shape makeCuboid(const std::string& name, const Vec3& edges, double rounding = kDefaultRounding);

/// Regular tetrahedron with edge length `edge` (m, finite and > 0).
Shape makeRegularTetrahedron(const std::string& name, double edge,
                             double rounding = kDefaultRounding);

}  // namespace cdem::geometry
