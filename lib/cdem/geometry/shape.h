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

/// Sphere: a ball. The others are sphero-shapes, core (+) ball(rounding): a convex polyhedron,
/// an ellipsoid or a circular cylinder as the core. Curved cores are never tessellated for
/// contact; they enter through their analytic support functions.
enum class ShapeKind { Sphere, Polyhedron, Ellipsoid, Cylinder };

/// A flat face of a rounded body's surface, in the principal frame: the outward unit
/// normal, the plane offset (normal . x = offset on the face), and its outline: a convex
/// polygon (counter-clockwise seen from outside), or for a cylinder's end cap a disc.
struct FlatFace {
  Vec3 normal = Vec3::Zero();
  double offset = 0.0;           ///< m
  std::vector<Vec3> polygon;     ///< m; empty for a disc
  Vec3 centre = Vec3::Zero();    ///< disc centre (m)
  double discRadius = 0.0;       ///< m; 0 for a polygon
};

struct Shape {
  std::string name;
  ShapeKind kind = ShapeKind::Sphere;
  /// Sphere: the radius (m). Other kinds: unused.
  double radius = 0.0;
  /// Polyhedron: the core, in the principal frame. The body is core (+) ball(rounding).
  /// Ellipsoid, Cylinder: a convex polytope circumscribing the curved core, never used for
  /// contact; it keeps code that bounds a body by its core's vertices plus `rounding` (the
  /// broad phase's boxes) conservative.
  ConvexPolyhedron core;
  /// Ellipsoid: the core's semi-axes along x, y, z (m): the given outer semi-axes minus the
  /// rounding. The body's extent along each axis is the given semi-axis.
  Vec3 semiAxes = Vec3::Zero();
  /// Cylinder, axis z: the core's radius and half-length (m), the given radius and half-length
  /// minus the rounding. The body has the given radius and length, with rims rounded by r.
  double coreRadius = 0.0;
  double coreHalfLength = 0.0;
  /// Rounding radius r (m): the margin around the core. 0 for spheres.
  double rounding = 0.0;
  /// The margin around the core (m): the radius for a sphere, whose core is its centre, the
  /// rounding for the others.
  double margin() const { return kind == ShapeKind::Sphere ? radius : rounding; }
  /// Distance (m) from the centroid to the nearest plane of the core's flat faces: a
  /// polyhedron's nearest face, min(coreRadius, coreHalfLength) for a cylinder; 0 otherwise.
  double coreInradius = 0.0;
  /// Volume (m^3) and principal moments per unit density (m^5) of the rounded body, about the
  /// principal frame's x, y, z axes. Polyhedra have them in ascending order; ellipsoids and
  /// cylinders keep their own axes (semi-axes along x, y, z; cylinder axis z), in any order.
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

  /// The flat faces of the rounded body: a polyhedron's core faces pushed out by the
  /// rounding, a cylinder's two end caps; none for spheres and ellipsoids.
  std::vector<FlatFace> flatFaces() const;

  /// Support point (m) of the rounded body in `direction` (any nonzero vector; only its
  /// direction matters), principal frame.
  Vec3 support(const Vec3& direction) const;
  /// Support point (m) of the core alone; support = coreSupport + rounding * unit direction.
  /// A sphere's core is its centre (with `radius` as the margin). Ellipsoid: A^2 d / |A d|,
  /// A = diag(semiAxes). Cylinder: coreRadius d_xy / |d_xy| (0 if d_xy = 0) plus
  /// sign(d_z) coreHalfLength along z (0 if d_z = 0): on a flat part, its centre.
  Vec3 coreSupport(const Vec3& direction) const;
  /// Distance (m) from a point (principal frame) to the core; 0 inside it. Exact for every
  /// kind: plane distances and the faces', edges' and vertices' distances for a polytope,
  /// Newton on the closest-point equation for an ellipsoid, closed forms otherwise.
  double coreDistance(const Vec3& point) const;
  /// True when the point (principal frame) lies in the rounded body: coreDistance <= r.
  bool contains(const Vec3& point) const;
};

/// The least mass that a point of the body's surface presents along its normal, as a
/// fraction of the body's mass: min over the surface of 1 / (1 + m (r x n)^T I^-1 (r x n)),
/// r the point from the centroid, n its outward normal, I the inertia. 1 for a sphere; 1/4
/// for a sharp cube, at a corner pushed along a face's normal. A contact there oscillates
/// sqrt of this ratio faster than at the centre. Exact for polytopes (each vertex's cone of
/// normals: its corners, its sides, its inside); for curved bodies taken over 20 000 spread
/// normals and a cylinder's side and cap normals along its rims, within 1e-3 of a dense search.
double surfaceMassRatio(const Shape& shape);

/// Closest point to q on the solid ellipsoid with semi-axes a (q itself when inside):
/// y_i = a_i^2 q_i / (a_i^2 + t), t >= 0 the root of sum (a_i q_i / (a_i^2 + t))^2 = 1, a
/// decreasing convex function of t, so Newton from t = 0 rises monotonically to it.
Vec3 closestPointOnEllipsoid(const Vec3& a, const Vec3& q);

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

/// Rounded ellipsoid with outer semi-axes `semiAxes` (m, finite and > 0) along x, y, z: the
/// core ellipsoid has semi-axes semiAxes - rounding, so that the body reaches exactly
/// +-semiAxes along the axes (it slightly contains the ellipsoid with those semi-axes).
/// `rounding` = kDefaultRounding (-1) selects kDefaultRoundingFraction of the outer ellipsoid's
/// equivalent diameter, capped at a quarter of the smallest semi-axis; otherwise it must be
/// finite and in [0, smallest semi-axis / 4]. The principal frame is the input frame.
/// Throws cdem::Error for invalid arguments.
Shape makeEllipsoid(const std::string& name, const Vec3& semiAxes,
                    double rounding = kDefaultRounding);

/// Rounded circular cylinder of the given outer `diameter` and `length` (m, finite and > 0),
/// axis z: the core has radius diameter / 2 - rounding and half-length length / 2 - rounding,
/// so flat caps and the side are where given and the rims are rounded with radius `rounding`.
/// `rounding` = kDefaultRounding (-1) selects kDefaultRoundingFraction of the outer cylinder's
/// equivalent diameter, capped at a quarter of min(radius, half-length); otherwise it must be
/// finite and in [0, min(radius, half-length) / 4]. The principal frame is the input frame.
/// Throws cdem::Error for invalid arguments.
Shape makeCylinder(const std::string& name, double diameter, double length,
                   double rounding = kDefaultRounding);

}  // namespace cdem::geometry
