// Any body against a ridge or a rim of a mesh wall: the search over the edge's normal cone
// against its twins (a sphere's closed form, and a dense scan of the cone for ellipsoids,
// cylinders and cubes at random poses), and against what statics needs of a flat face: a
// cube level across a ridge, or pressed flat against a floor's rim, is held under the middle
// of the stretch of the edge it covers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "cdem/collision/mesh_contact.h"
#include "cdem/collision/triangle_tree.h"
#include "cdem/geometry/shape.h"
#include "test_meshes.h"

namespace cdem::collision {
namespace {

constexpr double kReach = 2e-4;  // m

/// A roof: two slopes of 15 degrees falling from the ridge x = 0, y in [0, 0.1].
MeshWall roof() {
  const double w = 0.05, z = -w * std::tan(15.0 * kPi / 180.0);
  return buildMeshWall({{0, 0, 0}, {0, 0.1, 0}, {-w, 0, z}, {-w, 0.1, z}, {w, 0, z}, {w, 0.1, z}},
                       {{0, 1, 3}, {0, 3, 2}, {1, 0, 4}, {1, 4, 5}});
}

int ridgeOf(const MeshWall& m) {
  for (std::size_t e = 0; e < m.edges.size(); ++e)
    if (m.edges[e].kind == MeshWall::EdgeKind::Convex) return static_cast<int>(e);
  return -1;
}

TEST(MeshEdge, TheConeSearchIsTheSpheresClosedForm) {
  const MeshWall wall = roof();
  const int ridge = ridgeOf(wall);
  ASSERT_GE(ridge, 0);
  const geometry::Shape sphere = geometry::makeSphere("s", 0.004);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> phi(-0.2, 0.2), y(0.01, 0.09), depth(-1e-4, 1e-5);
  int compared = 0;
  for (int k = 0; k < 300; ++k) {
    const double f = phi(rng);
    const Vec3 centre = Vec3(0, y(rng), 0) + (0.004 - depth(rng)) * Vec3(std::sin(f), 0, std::cos(f));
    const Pose body{&sphere, centre, Quat::Identity()};
    ContactGeometry general;
    const bool found = collideEdge(body, wall, ridge, kReach, general);
    std::vector<MeshHit> hits;
    collideSphereWithMesh(body, wall, {0, 1, 2, 3}, kReach, hits);
    const MeshHit* closed = nullptr;
    for (const MeshHit& h : hits)
      if (h.feature == wall.edgeFeature(ridge)) closed = &h;
    ASSERT_EQ(found, closed != nullptr) << "phi " << f;
    if (!found) continue;
    ++compared;
    EXPECT_NEAR(general.overlap, closed->geometry.overlap, 1e-15);
    // The depth is flat to second order at its least: directions within 1e-8 rad of the
    // closed form's change it by less than its round-off, so the search stops there.
    EXPECT_NEAR((general.normal - closed->geometry.normal).norm(), 0.0, 1e-7);
    EXPECT_NEAR((general.point - closed->geometry.point).norm(), 0.0, 1e-12);
  }
  EXPECT_GT(compared, 100);
}

TEST(MeshEdge, TheConeSearchFindsTheLeastDepthOfADenseScan) {
  const MeshWall wall = roof();
  const int ridge = ridgeOf(wall);
  const std::vector<geometry::Shape> shapes = {geometry::makeEllipsoid("e", Vec3(0.006, 0.004, 0.003)),
                                               geometry::makeCylinder("c", 0.008, 0.01),
                                               geometry::makeCuboid("b", Vec3(0.01, 0.008, 0.006))};
  const double a = 15.0 * kPi / 180.0;
  std::mt19937 rng(7);
  for (const geometry::Shape& s : shapes) {
    int edges = 0;
    for (int k = 0; k < 100; ++k) {
      // Over the ridge, turned at random, lowered onto the line of the ridge by a little.
      Pose body{&s, Vec3(0, 0.05, 0), testing::randomTurn(rng)};
      body.position.z() = -supportWorld(body, -Vec3::UnitZ()).z() - 2e-6;
      // The depth n . a + h(-n) over 20 001 directions of the cone, a at the origin.
      double least = std::numeric_limits<double>::infinity();
      int where = 0;
      const double step = 2 * a / 20000;
      for (int j = 0; j <= 20000; ++j) {
        const double f = -a + j * step;
        const double d = -Vec3(std::sin(f), 0, std::cos(f)).dot(supportWorld(body, -Vec3(std::sin(f), 0, std::cos(f))));
        if (d < least) {
          least = d;
          where = j;
        }
      }
      ContactGeometry g;
      const bool found = collideEdge(body, wall, ridge, kReach, g);
      // The scan's least well inside the cone and within reach: the ridge must hold the
      // contact (the body's deepest point is over the ridge's middle, far from its ends). A
      // body lowered onto the ridge's plane beside its line is apart from the line.
      if (where > 2 && where < 19998 && least > -kReach + 1e-9) {
        EXPECT_TRUE(found) << s.name << " " << k << " at " << where;
      }
      if (!found) continue;
      ++edges;
      // The scan misses the least by at most half its step times the body's size.
      EXPECT_LE(g.overlap, least + 1e-15) << s.name << " " << k;
      EXPECT_GT(g.overlap, least - 0.5 * step * s.boundingRadius) << s.name << " " << k;
    }
    EXPECT_GT(edges, 10) << s.name << ": bodies lowered onto a ridge often touch it there";
  }
}

TEST(MeshEdge, ACubeLevelAcrossARidgeIsHeldUnderTheMiddleOfItsFace) {
  const MeshWall wall = roof();
  const int ridge = ridgeOf(wall);
  const geometry::Shape cube = geometry::makeCuboid("b", Vec3(0.01, 0.008, 0.006));
  const double depth = 1e-6;
  // Level, its centre 2 mm right of the ridge: still held on the ridge's line, under the
  // middle of the face's stretch along it, so that its weight tips it to the right.
  for (const double dx : {0.0, 0.002}) {
    Pose body{&cube, Vec3(dx, 0.04, 0), Quat::Identity()};
    body.position.z() = -supportWorld(body, -Vec3::UnitZ()).z() - depth;
    ContactGeometry g;
    ASSERT_TRUE(collideEdge(body, wall, ridge, kReach, g)) << dx;
    EXPECT_NEAR(g.overlap, depth, 1e-12);
    EXPECT_NEAR((g.normal + Vec3::UnitZ()).norm(), 0.0, 1e-9);
    EXPECT_NEAR((g.point - Vec3(0, 0.04, -0.5 * depth)).norm(), 0.0, 1e-12) << dx;
    // The whole wall: the ridge alone, the slopes' planes being lower under the face.
    const TriangleTree tree(wall);
    Aabb box;
    box.lo = body.position - Vec3::Constant(cube.boundingRadius + kReach);
    box.hi = body.position + Vec3::Constant(cube.boundingRadius + kReach);
    std::vector<int> near;
    tree.query(box, near);
    std::vector<MeshHit> hits;
    collideWithMesh(body, wall, near, kReach, hits);
    ASSERT_EQ(hits.size(), 1u) << dx;
    EXPECT_EQ(hits[0].feature, wall.edgeFeature(ridge));
  }
}

TEST(MeshEdge, ACubeFlatAgainstAFloorsRimIsHeldUnderTheMiddleOfItsFace) {
  const MeshWall floor = testing::grid(3, 0.1, 4u);
  const geometry::Shape cube = geometry::makeCuboid("b", Vec3(0.01, 0.008, 0.006));
  const double depth = 1e-6;
  // Beside the floor, level with it, its -x face pushed 1 um past the rim x = 0.1.
  Pose body{&cube, Vec3(0, 0.03, 0), Quat::Identity()};
  body.position.x() = 0.1 - depth - supportWorld(body, -Vec3::UnitX()).x();
  int rim = -1;
  for (std::size_t e = 0; e < floor.edges.size(); ++e) {
    const auto& edge = floor.edges[e];
    const Vec3& p = floor.vertices[static_cast<std::size_t>(edge.v0)];
    const Vec3& q = floor.vertices[static_cast<std::size_t>(edge.v1)];
    if (p.x() == 0.1 && q.x() == 0.1 && std::min(p.y(), q.y()) <= 0.025 && std::max(p.y(), q.y()) >= 0.035)
      rim = static_cast<int>(e);
  }
  ASSERT_GE(rim, 0);
  ContactGeometry g;
  ASSERT_TRUE(collideEdge(body, floor, rim, kReach, g));
  EXPECT_NEAR(g.overlap, depth, 1e-12);
  EXPECT_NEAR((g.normal - Vec3(-1, 0, 0)).norm(), 0.0, 1e-9);
  // The face covers a stretch of the rim centred on y = 0.03: its middle, midway through the
  // overlap.
  EXPECT_NEAR((g.point - Vec3(0.1 - 0.5 * depth, 0.03, 0)).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace cdem::collision
