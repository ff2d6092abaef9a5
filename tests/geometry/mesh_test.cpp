// Visualisation meshes: closed, outward oriented, on the surface, close in volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "cdem/geometry/convex_polyhedron.h"
#include "cdem/geometry/mass_properties.h"
#include "cdem/geometry/surface_mesh.h"

namespace cdem::geometry {
namespace {

// Closed and consistently oriented: every directed edge occurs once and its reverse once.
void expectClosedOriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      ASSERT_NE(t[k], t[(k + 1) % 3]);
      ++directed[{t[k], t[(k + 1) % 3]}];
    }
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1);
    auto reverse = directed.find({edge.second, edge.first});
    ASSERT_NE(reverse, directed.end());
    EXPECT_EQ(reverse->second, 1);
  }
}

// Signed volume enclosed by the triangles (divergence theorem); positive when outward.
double meshVolume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += m.points[t[0]].dot(m.points[t[1]].cross(m.points[t[2]])) / 6.0;
  return v;
}

double distanceToPolyhedron(const ConvexPolyhedron& p, const Vec3& x) {
  const auto& vs = p.vertices();
  bool inside = true;
  for (const Face& f : p.faces()) inside = inside && f.normal.dot(x) <= f.offset;
  if (inside) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const Face& f : p.faces()) {
    const double h = f.normal.dot(x) - f.offset;
    if (h < 0.0) continue;
    const Vec3 y = x - h * f.normal;
    const std::size_t k = f.vertices.size();
    bool within = true;
    for (std::size_t i = 0; i < k; ++i)
      within = within && (vs[f.vertices[(i + 1) % k]] - vs[f.vertices[i]])
                                 .cross(y - vs[f.vertices[i]])
                                 .dot(f.normal) >= 0.0;
    if (within) best = std::min(best, h);
    for (std::size_t i = 0; i < k; ++i) {
      const Vec3& a = vs[f.vertices[i]];
      const Vec3& b = vs[f.vertices[(i + 1) % k]];
      const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (x - (a + t * (b - a))).norm());
    }
  }
  return best;
}

ConvexPolyhedron randomHull(unsigned seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), 0.7 * u(rng), 0.5 * u(rng));
  return ConvexPolyhedron::fromPoints(pts);
}

TEST(SphereMesh, IcosphereCountsAndShape) {
  const TriangleMesh ico = sphereMesh(1.0, 0);
  EXPECT_EQ(ico.points.size(), 12u);
  EXPECT_EQ(ico.triangles.size(), 20u);
  const double radius = 2.5;
  const TriangleMesh m = sphereMesh(radius, 2);
  EXPECT_EQ(m.triangles.size(), 320u);
  EXPECT_EQ(m.points.size(), 162u);  // V = F / 2 + 2
  expectClosedOriented(m);
  for (const Vec3& p : m.points) EXPECT_NEAR(p.norm(), radius, 1e-14);
  // Inscribed: the volume is below the sphere's; the 320-triangle icosphere misses 3.4 %, and
  // the deficit falls about fourfold per subdivision.
  const double exact = 4.0 / 3.0 * kPi * radius * radius * radius;
  const double v = meshVolume(m);
  EXPECT_LT(v, exact);
  EXPECT_GT(v, 0.96 * exact);
  EXPECT_GT(meshVolume(sphereMesh(radius, 4)), 0.995 * exact);
  EXPECT_THROW(sphereMesh(0.0), Error);
  EXPECT_THROW(sphereMesh(1.0, -1), Error);
}

TEST(RoundedMesh, ZeroRadiusIsTheTriangulatedCore) {
  const ConvexPolyhedron p = randomHull(3, 30);
  const TriangleMesh m = roundedPolyhedronMesh(p, 0.0);
  EXPECT_EQ(m.points, p.vertices());
  std::size_t triangles = 0;
  for (const Face& f : p.faces()) triangles += f.vertices.size() - 2;
  EXPECT_EQ(m.triangles.size(), triangles);
  expectClosedOriented(m);
  EXPECT_NEAR(meshVolume(m), massProperties(p).volume, 1e-14);
}

void expectGoodRoundedMesh(const ConvexPolyhedron& core, double r) {
  const double exact = roundedMassProperties(core, r).volume;
  double previous = 0.0;
  for (int arcs : {1, 3, 8}) {
    const TriangleMesh m = roundedPolyhedronMesh(core, r, arcs);
    expectClosedOriented(m);
    // Every point lies on the rounded surface (distance r from the core); checked on the
    // coarser meshes, which use the same construction.
    if (arcs <= 3) {
      for (const Vec3& x : m.points)
        EXPECT_NEAR(distanceToPolyhedron(core, x), r, 1e-12 * (1.0 + r));
    }
    // Inscribed in the rounded body, so below its volume, and converging with the arcs. Only
    // the rounded shell is approximated; its chords sag by r (1 - cos(theta / 2 arcs)) for an
    // exterior angle theta, 3.4 % of r for 3 segments over a right angle.
    const double v = meshVolume(m);
    EXPECT_GT(v, 0.0);
    EXPECT_LT(v, exact);
    EXPECT_GT(v, previous);
    previous = v;
    if (arcs == 3) {
      EXPECT_GT(v, 0.98 * exact);
    }
    if (arcs == 8) {
      EXPECT_GT(v, 0.995 * exact);
    }
  }
}

TEST(RoundedMesh, CubeIsClosedOrientedAndClose) {
  std::vector<Vec3> c;
  for (double x : {0.0, 1.0})
    for (double y : {0.0, 2.0})
      for (double z : {0.0, 0.5}) c.emplace_back(x, y, z);
  expectGoodRoundedMesh(ConvexPolyhedron::fromPoints(c), 0.1);
}

TEST(RoundedMesh, RandomHullIsClosedOrientedAndClose) {
  expectGoodRoundedMesh(randomHull(9, 25), 0.05);
  expectGoodRoundedMesh(randomHull(10, 12), 0.3);
}

TEST(RoundedMesh, RejectsBadArguments) {
  const ConvexPolyhedron p = randomHull(3, 10);
  EXPECT_THROW(roundedPolyhedronMesh(p, -1.0), Error);
  EXPECT_THROW(roundedPolyhedronMesh(p, 0.1, 0), Error);
  EXPECT_THROW(roundedPolyhedronMesh(ConvexPolyhedron(), 0.1), Error);
}

}  // namespace
}  // namespace cdem::geometry
