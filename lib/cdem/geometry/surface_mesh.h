#pragma once
// Surface triangles for visualisation only; contact never uses them.
#include <array>
#include <vector>

#include "cdem/common.h"
#include "cdem/geometry/convex_polyhedron.h"

namespace cdem::geometry {

struct TriangleMesh {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise seen from outside
};

/// Icosphere of the given radius (m, > 0) centred at the origin; `subdivisions` (0..7) = 2
/// gives 320 triangles (20 * 4^subdivisions). Points lie on the sphere.
TriangleMesh sphereMesh(double radius, int subdivisions = 2);

/// Surface of core (+) ball(r): offset faces, edge strips with `arcSegments` segments
/// per exterior angle, vertex caps. With r = 0 this is the core triangulated.
/// r in m (finite, >= 0); arcSegments in 1..64. The mesh is closed and consistently
/// oriented, and its points lie on the rounded surface (so it is inscribed in the body).
/// Throws cdem::Error for invalid arguments or an empty core.
TriangleMesh roundedPolyhedronMesh(const ConvexPolyhedron& core, double r, int arcSegments = 3);

/// Surface of core ellipsoid (+) ball(r), the core's semi-axes `coreSemiAxes` (m, finite, > 0)
/// along x, y, z, r in m (finite, >= 0): the icosphere (`subdivisions` in 0..7,
/// 20 * 4^subdivisions triangles) stretched onto the core by diag(coreSemiAxes), each point
/// then moved out by r along the core's normal there. Closed, oriented, inscribed in the body.
TriangleMesh roundedEllipsoidMesh(const Vec3& coreSemiAxes, double r, int subdivisions = 3);

/// Surface of core cylinder (+) ball(r) about the z axis: core radius and half-length (m,
/// finite, > 0), r (m, finite, >= 0). A surface of revolution with `segments` (3..1024) around:
/// two flat caps (fans about the axis), two rims of `arcSegments` (1..64) quarter-circle steps,
/// and the straight side. Closed, oriented, inscribed in the body.
TriangleMesh roundedCylinderMesh(double coreRadius, double coreHalfLength, double r,
                                 int segments = 32, int arcSegments = 3);

}  // namespace cdem::geometry
