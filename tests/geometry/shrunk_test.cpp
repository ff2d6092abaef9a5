// Inward offset of polyhedra (half-space intersection).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdem/geometry/convex_polyhedron.h"
#include "cdem/geometry/mass_properties.h"
#include "support/helpers.h"

namespace cdem::geometry {
namespace {

using namespace cdem::test;

TEST(Shrunk, CubeGivesSmallerCube) {
  const ConvexPolyhedron cube = ConvexPolyhedron::fromPoints(cubeCorners(0.0, 1.0));
  for (double d : {1e-6, 0.1, 0.3, 0.49}) {
    const ConvexPolyhedron s = cube.shrunk(d);
    EXPECT_EQ(s.vertices().size(), 8u);
    EXPECT_EQ(s.faces().size(), 6u);
    for (const Vec3& v : s.vertices())
      for (int k = 0; k < 3; ++k)
        EXPECT_TRUE(std::abs(v[k] - d) < 1e-14 || std::abs(v[k] - (1.0 - d)) < 1e-14)
            << v.transpose();
    const double edge = 1.0 - 2.0 * d;
    EXPECT_NEAR(massProperties(s).volume, edge * edge * edge, 1e-13);
  }
  // Zero distance is the identity.
  EXPECT_EQ(cube.shrunk(0.0).vertices(), cube.vertices());
}

// A polytope with an inscribed sphere (radius rho, centre c) shrinks to the homothetic copy
// scaled by (1 - d / rho) about c, so V(d) = V (1 - d / rho)^3.
TEST(Shrunk, SquarePyramidApexOfDegreeFour) {
  const double h = 1.5;
  const ConvexPolyhedron pyramid = ConvexPolyhedron::fromPoints(
      {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0), Vec3(0, 0, h)});
  // Incentre (0, 0, rho): distance rho to the base equals the distance (h - rho) / sqrt(1 + h^2)
  // to the lateral plane h x + z = h.
  const double rho = h / (1.0 + std::sqrt(1.0 + h * h));
  const double v = 4.0 * h / 3.0;
  for (double d : {0.05, 0.2, 0.4}) {
    const ConvexPolyhedron s = pyramid.shrunk(d);
    EXPECT_EQ(s.vertices().size(), 5u);
    EXPECT_EQ(s.faces().size(), 5u);
    const double scale = 1.0 - d / rho;
    EXPECT_NEAR(massProperties(s).volume, v * scale * scale * scale, 1e-12 * v);
    EXPECT_LT((s.support(Vec3::UnitZ()) - Vec3(0.0, 0.0, rho + (h - rho) * scale)).norm(), 1e-12);
  }
  EXPECT_THROW(pyramid.shrunk(rho * 1.001), Error);
}

TEST(Shrunk, OctahedronVerticesOfDegreeFour) {
  const ConvexPolyhedron oct =
      ConvexPolyhedron::fromPoints({Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0),
                                    Vec3(0, 0, 1), Vec3(0, 0, -1)});
  const double rho = 1.0 / std::sqrt(3.0), v = 4.0 / 3.0;
  for (double d : {0.01, 0.25, 0.5}) {
    const ConvexPolyhedron s = oct.shrunk(d);
    EXPECT_EQ(s.vertices().size(), 6u);
    EXPECT_EQ(s.faces().size(), 8u);
    const double scale = 1.0 - d / rho;
    EXPECT_NEAR(massProperties(s).volume, v * scale * scale * scale, 1e-12);
    for (const Vec3& x : s.vertices()) EXPECT_NEAR(x.cwiseAbs().maxCoeff(), scale, 1e-13);
  }
}

TEST(Shrunk, SmallFaceVanishes) {
  // Unit cube with the corner (1,1,1) cut by x + y + z <= 3 - c. Moving every plane by d, the
  // cut plane passes beyond the shrunk corner (1-d)(1,1,1) when 3 - c - sqrt(3) d >= 3 - 3d,
  // i.e. d >= c / (3 - sqrt 3); then the result is the plain cube of edge 1 - 2d.
  const double c = 0.1;
  std::vector<Vec3> pts = cubeCorners(0.0, 1.0);
  pts.erase(pts.begin() + 7);  // (1, 1, 1)
  pts.emplace_back(1.0 - c, 1.0, 1.0);
  pts.emplace_back(1.0, 1.0 - c, 1.0);
  pts.emplace_back(1.0, 1.0, 1.0 - c);
  const ConvexPolyhedron cut = ConvexPolyhedron::fromPoints(pts);
  ASSERT_EQ(cut.faces().size(), 7u);
  const double threshold = c / (3.0 - std::sqrt(3.0));
  const ConvexPolyhedron kept = cut.shrunk(0.5 * threshold);
  EXPECT_EQ(kept.faces().size(), 7u);
  const double d = 1.2 * threshold;
  const ConvexPolyhedron gone = cut.shrunk(d);
  EXPECT_EQ(gone.faces().size(), 6u);
  EXPECT_EQ(gone.vertices().size(), 8u);
  EXPECT_NEAR(massProperties(gone).volume, std::pow(1.0 - 2.0 * d, 3), 1e-13);
}

TEST(Shrunk, RandomHullIsTheInnerParallelBody) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 80; ++i) pts.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  const ConvexPolyhedron p = ConvexPolyhedron::fromPoints(pts);
  const double d = 0.1;
  const ConvexPolyhedron s = p.shrunk(d);
  // Every result vertex satisfies every moved constraint, and every result face lies on one
  // of the moved planes.
  for (const Vec3& v : s.vertices())
    for (const Face& f : p.faces()) EXPECT_LE(f.normal.dot(v), f.offset - d + 1e-12);
  for (const Face& sf : s.faces()) {
    bool found = false;
    for (const Face& f : p.faces())
      found = found ||
              ((sf.normal - f.normal).norm() < 1e-9 && std::abs(sf.offset - (f.offset - d)) < 1e-9);
    EXPECT_TRUE(found);
  }
  // Support functions: h_s(u) + d <= h_p(u), with equality for the original face normals
  // whose faces survive.
  for (int k = 0; k < 200; ++k) {
    const Vec3 u = Vec3(g(rng), g(rng), g(rng)).normalized();
    EXPECT_LE(s.support(u).dot(u) + d, p.support(u).dot(u) + 1e-12);
  }
  for (const Face& sf : s.faces()) {
    const double hs = s.support(sf.normal).dot(sf.normal);
    EXPECT_NEAR(hs + d, p.support(sf.normal).dot(sf.normal), 1e-9);
  }
}

TEST(Shrunk, TooLargeOrInvalidDistanceThrows) {
  const ConvexPolyhedron cube = ConvexPolyhedron::fromPoints(cubeCorners(0.0, 1.0));
  EXPECT_THROW(cube.shrunk(0.5), Error);  // collapses to a point
  EXPECT_THROW(cube.shrunk(0.7), Error);  // empty
  EXPECT_THROW(cube.shrunk(-0.1), Error);
  EXPECT_THROW(cube.shrunk(std::nan("")), Error);
  try {
    cube.shrunk(0.6);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inscribed sphere"), std::string::npos) << e.what();
  }
  // A flat box: its thin direction limits the distance.
  const ConvexPolyhedron slab = ConvexPolyhedron::fromPoints(
      {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 4, 0), Vec3(4, 4, 0), Vec3(0, 0, 0.2), Vec3(4, 0, 0.2),
       Vec3(0, 4, 0.2), Vec3(4, 4, 0.2)});
  EXPECT_NO_THROW(slab.shrunk(0.09));
  EXPECT_THROW(slab.shrunk(0.11), Error);
}

}  // namespace
}  // namespace cdem::geometry
