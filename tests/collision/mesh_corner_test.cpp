// Any body against a corner of a mesh wall: the search for the least depth against its twins
// (a sphere's closed form, and a dense scan of every direction for ellipsoids, cylinders and
// cubes at random poses, the corner holding it only inside its normal cone), and the corner left to its edges and faces where they are as
// deep. The corner is (1, 1, 1) of the unit cube facing outward: its cone is the octant of
// directions with every component positive.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "cdem/collision/mesh_contact.h"
#include "cdem/geometry/shape.h"
#include "test_meshes.h"

namespace cdem::collision {
namespace {

constexpr double kReach = 2e-4;  // m

int cornerOf(const MeshWall& m, const Vec3& p) {
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    if ((m.vertices[v] - p).norm() < 1e-12) return static_cast<int>(v);
  return -1;
}

// A direction of the octant drawn uniformly, each component at least `inset`.
Vec3 intoOctant(std::mt19937& rng, double inset) {
  std::uniform_real_distribution<double> u(inset, 1.0);
  return Vec3(u(rng), u(rng), u(rng)).normalized();
}

TEST(MeshCorner, TheConeSearchIsTheSpheresClosedForm) {
  const MeshWall wall = testing::cube(false);
  const int corner = cornerOf(wall, Vec3(1, 1, 1));
  ASSERT_GE(corner, 0);
  ASSERT_EQ(wall.vertexKinds[static_cast<std::size_t>(corner)], MeshWall::VertexKind::Convex);
  const geometry::Shape sphere = geometry::makeSphere("s", 0.004);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> depth(-1e-4, 1e-5);
  int compared = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3 u = intoOctant(rng, 0.05);
    const Pose body{&sphere, Vec3(1, 1, 1) + (0.004 - depth(rng)) * u, Quat::Identity()};
    ContactGeometry general;
    ASSERT_TRUE(collideVertex(body, wall, corner, kReach, general)) << k;
    ++compared;
    EXPECT_NEAR(general.overlap, 0.004 - (body.position - Vec3(1, 1, 1)).norm(), 1e-14);
    EXPECT_NEAR((general.normal + u).norm(), 0.0, 1e-6);
    EXPECT_NEAR((general.point - (Vec3(1, 1, 1) - 0.5 * general.overlap * u)).norm(), 0.0, 1e-9);
  }
  EXPECT_EQ(compared, 300);
}

TEST(MeshCorner, TheConeSearchFindsTheLeastDepthOfADenseScan) {
  const MeshWall wall = testing::cube(false);
  const int corner = cornerOf(wall, Vec3(1, 1, 1));
  const std::vector<geometry::Shape> shapes = {geometry::makeEllipsoid("e", Vec3(0.006, 0.004, 0.003)),
                                               geometry::makeCylinder("c", 0.008, 0.01),
                                               geometry::makeCuboid("b", Vec3(0.01, 0.008, 0.006))};
  std::mt19937 rng(5);
  constexpr int kScan = 200;  // the grid's steps from pole to pole
  for (const geometry::Shape& s : shapes) {
    int held = 0;
    for (int k = 0; k < 100; ++k) {
      // Turned at random, moved in from a direction of the octant until its surface is a
      // little past the corner.
      const Vec3 from = intoOctant(rng, 0.2);
      Pose body{&s, Vec3(1, 1, 1), testing::randomTurn(rng)};
      body.position += (from.dot(Vec3(1, 1, 1) - supportWorld(body, -from)) - 2e-6) * from;
      // The depth n . p + h(-n) over every direction, on a grid of spherical coordinates.
      double least = std::numeric_limits<double>::infinity();
      Vec3 where = Vec3::Zero();
      for (int i = 0; i <= kScan; ++i)
        for (int j = 0; j < 2 * kScan; ++j) {
          const double theta = kPi * i / kScan, phi = kPi * j / kScan;
          const Vec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
          const double d = n.dot(Vec3(1, 1, 1) - supportWorld(body, -n));
          if (d < least) {
            least = d;
            where = n;
          }
        }
      ContactGeometry g;
      const bool found = collideVertex(body, wall, corner, kReach, g);
      // The scan's least well inside the octant and within reach: the corner holds it; well
      // outside, a face or an edge does. The grid misses the least by at most its spacing
      // times the body's size.
      const double spacing = kPi / kScan;
      const bool inside = where.minCoeff() > 0.02;
      if (inside && least > -kReach + spacing * s.boundingRadius) {
        EXPECT_TRUE(found) << s.name << " " << k;
        ++held;
      }
      if (where.minCoeff() < -0.02) {
        EXPECT_FALSE(found) << s.name << " " << k;
      }
      if (!found) continue;
      // Touching, the search finds the least; apart within reach it may stop short of it at
      // a crease of a cylinder's rim (a contact apart carries no force).
      if (least > 0) {
        EXPECT_LE(g.overlap, least + 1e-12) << s.name << " " << k;
      }
      EXPECT_GT(g.overlap, least - spacing * s.boundingRadius) << s.name << " " << k;
      EXPECT_GT(-g.normal.minCoeff(), 0) << "strictly inside the cone";
    }
    // A body pressed onto the corner touches it along its own surface's normal there: for a
    // curved body often inside the octant; a cube mostly meets it with a corner of its own,
    // whose least depth lies on the octant's rim (the last test holds a cube's face).
    if (s.kind != geometry::ShapeKind::Polyhedron) {
      EXPECT_GE(held, 3) << s.name << ": the test needs bodies the corner holds";
    }
  }
}

TEST(MeshCorner, ACornerLeavesToItsFacesAndEdgesWhatTheyHold) {
  const MeshWall wall = testing::cube(false);
  const int corner = cornerOf(wall, Vec3(1, 1, 1));
  const geometry::Shape box = geometry::makeCuboid("b", Vec3(0.01, 0.01, 0.01));
  // Lying level on the top face, its bottom over the corner: the face is as deep at every
  // point, and holds it. Level across the edge along y at x = 1: the edge holds it.
  for (const Vec3& x : {Vec3(0.996, 0.996, 1.005 - 1e-5), Vec3(1.002, 0.996, 1.005 - 1e-5)}) {
    const Pose body{&box, x, Quat::Identity()};
    ContactGeometry g;
    EXPECT_FALSE(collideVertex(body, wall, corner, kReach, g)) << x.transpose();
  }
  // Face down along the corner's diagonal: the corner alone holds it.
  const Vec3 d = Vec3(1, 1, 1).normalized();
  const Pose tilted{&box, Vec3(1, 1, 1) + (0.005 - 1e-5) * d, Quat::FromTwoVectors(Vec3::UnitZ(), d)};
  ContactGeometry g;
  ASSERT_TRUE(collideVertex(tilted, wall, corner, kReach, g));
  EXPECT_NEAR(g.overlap, 1e-5, 1e-12);
  EXPECT_NEAR((g.normal + d).norm(), 0.0, 1e-6);
}

}  // namespace
}  // namespace cdem::collision
