// A body on a mesh wall's patch against the same body on the plane: on floors of 2, 8 and
// 200 triangles, every shape at random poses and right over shared vertices and edges gets
// the plane's contact, bit for bit, from the one patch under it; beside the floor it gets
// none; on a roof only the side under it is touched, though the other side's plane runs
// through the body; and a face overhanging the patch's rim by more than half is held at the
// rim, continuously, so that its weight beyond tips it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "cdem/collision/mesh_contact.h"
#include "cdem/geometry/shape.h"
#include "test_meshes.h"

namespace cdem::collision {
namespace {

constexpr double kFloor = 0.1;    // m: the floor is [0, kFloor]^2
constexpr double kReach = 2e-4;   // m

std::vector<geometry::Shape> bodies() {
  return {geometry::makeCuboid("cube", Vec3(0.01, 0.008, 0.006)), geometry::makeSphere("sphere", 0.005),
          geometry::makeEllipsoid("ellipsoid", Vec3(0.006, 0.004, 0.003)),
          geometry::makeCylinder("cylinder", 0.008, 0.01)};
}

/// The body at (x, y) turned by q, lowered so that its lowest point is `depth` below z = 0.
Pose placed(const geometry::Shape& s, double x, double y, const Quat& q, double depth) {
  Pose p{&s, Vec3(x, y, 0.0), q};
  p.position.z() = -supportWorld(p, -Vec3::UnitZ()).z() - depth;
  return p;
}

void expectThePlanesContact(const Pose& body, const MeshWall& floor, const std::string& where) {
  ContactGeometry plane, patch;
  const bool touches = collidePlane(body, PlaneWall{Vec3::UnitZ(), 0.0}, kReach, plane);
  ASSERT_EQ(floor.patches.size(), 1u);
  const PatchTouch t = collidePatch(body, floor, 0, kReach, patch);
  ASSERT_EQ(t, touches ? PatchTouch::Inside : PatchTouch::Apart) << where;
  if (!touches) return;
  // The same bits: the patch's plane is the plane's, and so is the code that answers.
  EXPECT_EQ(patch.normal, plane.normal) << where;
  EXPECT_EQ(patch.overlap, plane.overlap) << where;
  EXPECT_EQ(patch.point, plane.point) << where;
  EXPECT_EQ(patch.featureA, plane.featureA) << where;
}

TEST(MeshContact, APatchIsTouchedAsItsPlaneOnEveryFloor) {
  const std::vector<geometry::Shape> shapes = bodies();
  std::mt19937 rng(11);
  for (const int n : {2, 3, 11}) {  // 2, 8 and 200 triangles
    const MeshWall floor = testing::grid(n, kFloor, 5u + static_cast<unsigned>(n));
    for (const geometry::Shape& s : shapes) {
      const double r = s.boundingRadius;
      std::uniform_real_distribution<double> xy(r, kFloor - r), depth(-0.5 * kReach, 1e-5);
      for (int k = 0; k < 100; ++k)
        expectThePlanesContact(placed(s, xy(rng), xy(rng), testing::randomTurn(rng), depth(rng)), floor,
                               s.name + " at random, " + std::to_string(n) + " x " + std::to_string(n));
      // Right over the inner vertices and the midpoints of the inner edges, upright: a sphere's
      // and a cube's contact point then falls on them.
      for (const auto& e : floor.edges) {
        if (e.kind != MeshWall::EdgeKind::Flat) continue;
        const Vec3 a = floor.vertices[static_cast<std::size_t>(e.v0)];
        const Vec3 mid = 0.5 * (a + floor.vertices[static_cast<std::size_t>(e.v1)]);
        for (const Vec3& p : {a, mid})
          if (p.x() > r && p.y() > r && p.x() < kFloor - r && p.y() < kFloor - r)
            expectThePlanesContact(placed(s, p.x(), p.y(), Quat::Identity(), 1e-6), floor,
                                   s.name + " over a shared edge or vertex");
      }
    }
  }
}

TEST(MeshContact, ABodyBesideTheFloorDoesNotTouchItsPlane) {
  const std::vector<geometry::Shape> shapes = bodies();
  const MeshWall floor = testing::grid(3, kFloor, 1u);
  ContactGeometry g;
  for (const geometry::Shape& s : shapes) {
    // In the floor's plane but a body's width past its rim: no table beyond the table's edge.
    EXPECT_EQ(collidePatch(placed(s, kFloor + 2 * s.boundingRadius, 0.5 * kFloor, Quat::Identity(), 1e-5), floor,
                           0, kReach, g),
              PatchTouch::Outside)
        << s.name;
    // Over the floor, a reach and a bit above it.
    EXPECT_EQ(collidePatch(placed(s, 0.5 * kFloor, 0.5 * kFloor, Quat::Identity(), -1.5 * kReach), floor, 0, kReach, g),
              PatchTouch::Apart)
        << s.name;
  }
}

TEST(MeshContact, OnARoofOnlyTheSideUnderTheBodyIsTouched) {
  // Two slopes of 10 degrees falling away from the ridge x = 0, y in [0, 0.1].
  const double t = std::tan(10.0 * kPi / 180.0), w = 0.05;
  const MeshWall roof = buildMeshWall({{0, 0, 0}, {0, 0.1, 0}, {-w, 0, -w * t}, {-w, 0.1, -w * t}, {w, 0, -w * t},
                                       {w, 0.1, -w * t}},
                                      {{0, 1, 3}, {0, 3, 2}, {1, 0, 4}, {1, 4, 5}});
  ASSERT_EQ(roof.patches.size(), 2u);
  const int left = roof.patches[0].normal.x() < 0 ? 0 : 1;
  const geometry::Shape sphere = geometry::makeSphere("s", 0.004);
  // Resting on the left slope, 3 cm from the ridge: its centre one radius out along the
  // left slope's normal, a micrometre deep.
  const Vec3 foot(-0.03, 0.05, -0.03 * t);
  const Vec3 nLeft = roof.patches[static_cast<std::size_t>(left)].normal;
  const Pose body{&sphere, foot + (0.004 - 1e-6) * nLeft, Quat::Identity()};
  ContactGeometry g;
  ASSERT_EQ(collidePatch(body, roof, left, kReach, g), PatchTouch::Inside);
  EXPECT_NEAR(g.overlap, 1e-6, 1e-12);
  EXPECT_NEAR((g.normal + nLeft).norm(), 0.0, 1e-15) << "from the body into the wall";
  // The right slope's plane, continued past the ridge, has the sphere's centre behind it:
  // as a plane it would hold the sphere 5 mm deep; as a patch it is not touched.
  ContactGeometry plane;
  ASSERT_TRUE(collidePlane(body, planeOf(roof.patches[static_cast<std::size_t>(1 - left)]), kReach, plane));
  EXPECT_GT(plane.overlap, 5e-3);
  EXPECT_EQ(collidePatch(body, roof, 1 - left, kReach, g), PatchTouch::Apart);
  // Over the ridge, 1 mm to its left and 2 mm up: in front of the right plane, and touching
  // it beside the right patch, Outside.
  const Pose high{&sphere, Vec3(-0.001, 0.05, 0.002), Quat::Identity()};
  ASSERT_TRUE(collidePlane(high, planeOf(roof.patches[static_cast<std::size_t>(1 - left)]), kReach, plane));
  EXPECT_EQ(collidePatch(high, roof, 1 - left, kReach, g), PatchTouch::Outside);
}

TEST(MeshContact, AFaceOverhangingARidgeIsHeldAtTheRidge) {
  // The roof of 10 degree slopes; a block lying flush on the left slope, slid down over the
  // ridge from 30 % to 70 % of its face past it.
  const double a = 10.0 * kPi / 180.0, t = std::tan(a), w = 0.05, depth = 1e-6;
  const MeshWall roof = buildMeshWall({{0, 0, 0}, {0, 0.1, 0}, {-w, 0, -w * t}, {-w, 0.1, -w * t}, {w, 0, -w * t},
                                       {w, 0.1, -w * t}},
                                      {{0, 1, 3}, {0, 3, 2}, {1, 0, 4}, {1, 4, 5}});
  const int left = roof.patches[0].normal.x() < 0 ? 0 : 1;
  const Vec3 n = roof.patches[static_cast<std::size_t>(left)].normal;
  const Vec3 down(-std::cos(a), 0, -std::sin(a));  // down the left slope, square to the ridge
  const geometry::Shape block = geometry::makeCuboid("b", Vec3(0.01, 0.008, 0.006));
  // Its largest face flush with the slope: the body axis of the smallest extent along n.
  Quat q = Quat::FromTwoVectors(Vec3::UnitZ(), n);
  const Pose probe{&block, Vec3::Zero(), q};
  const double half = down.dot(supportWorld(probe, down));  // the face's half-length down the slope
  ContactGeometry g, previous;
  const double ridgeY = 0.05;
  for (int k = 0; k <= 80; ++k) {
    const double past = 0.3 + 0.4 * k / 80.0;       // the face's fraction past the ridge
    const double centre = half * (1.0 - 2.0 * past);  // its middle's distance down the slope
    Pose body{&block, Vec3(0, ridgeY, 0) + centre * down, q};
    body.position += (-depth - n.dot(supportWorld(body, -n))) * n;
    const PatchTouch touch = collidePatch(body, roof, left, kReach, g);
    // Where the contact acts, down the slope from the ridge.
    const double at = down.dot(g.point);
    if (centre > 1e-12) {
      ASSERT_EQ(touch, PatchTouch::Inside) << past;
      ContactGeometry plane;
      ASSERT_TRUE(collidePlane(body, planeOf(roof.patches[static_cast<std::size_t>(left)]), kReach, plane));
      EXPECT_EQ(g.point, plane.point) << "the plane's bits while the point is over the patch";
    } else if (centre < -1e-12) {  // (at the halfway point exactly, either holds it)
      ASSERT_EQ(touch, PatchTouch::Rim) << past;
      EXPECT_NEAR(at, 0.5 * depth * down.dot(-n), 1e-12) << "on the ridge, midway through the overlap";
      EXPECT_NEAR(g.point.y(), ridgeY, 1e-9);
      // The weight acts past the support: the block tips over the ridge.
      EXPECT_LT(down.dot(body.position), at);
      // The whole roof: that one contact; not the ridge too, nor the other slope.
      std::vector<MeshHit> hits;
      collideWithMesh(body, roof, {0, 1, 2, 3}, kReach, hits);
      ASSERT_EQ(hits.size(), 1u) << past;
      EXPECT_EQ(hits[0].feature, roof.patchFeature(left));
    }
    EXPECT_NEAR(g.overlap, depth, 1e-9) << past;
    EXPECT_NEAR((g.normal + n).norm(), 0.0, 1e-12);
    // No jump as the support reaches the ridge: it moves no more than the block does.
    if (k > 0) {
      EXPECT_LE((g.point - previous.point).norm(), 0.4 * 2 * half / 80.0 + 1e-9) << past;
    }
    previous = g;
  }
}

}  // namespace
}  // namespace cdem::collision
