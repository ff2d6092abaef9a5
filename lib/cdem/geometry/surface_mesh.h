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

}  // namespace cdem::geometry
