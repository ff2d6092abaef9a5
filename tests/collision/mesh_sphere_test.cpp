// A sphere against mesh walls, against the analytic answers: rolled over a roof's ridge at a
// fixed depth it has one contact all the way, with the depth and the normal of the true
// surface, face to ridge to face; in a valley it has two, each the plane's own bits (the
// analytic wedge); beside a floor it touches its rim and corner, once each; on a floor of
// 200 triangles it has one contact, the plane's.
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

constexpr double kR = 0.004;      // m: the sphere's radius
constexpr double kReach = 2e-4;   // m
constexpr double kDepth = 1e-6;   // m: how deep the sphere is pressed in

/// Two slopes of `deg` degrees meeting at the line x = 0 (y from 0 to 0.1), 5 cm each way,
/// facing up: falling away from it (a roof) or rising (a valley).
MeshWall slopes(double deg, bool roof) {
  const double w = 0.05, z = (roof ? -1.0 : 1.0) * w * std::tan(deg * kPi / 180.0);
  return buildMeshWall({{0, 0, 0}, {0, 0.1, 0}, {-w, 0, z}, {-w, 0.1, z}, {w, 0, z}, {w, 0.1, z}},
                       {{0, 1, 3}, {0, 3, 2}, {1, 0, 4}, {1, 4, 5}});
}

std::vector<MeshHit> touches(const MeshWall& wall, const TriangleTree& tree, const Pose& sphere) {
  Aabb box;
  box.lo = sphere.position - Vec3::Constant(kR + kReach);
  box.hi = sphere.position + Vec3::Constant(kR + kReach);
  std::vector<int> near;
  tree.query(box, near);
  std::vector<MeshHit> hits;
  collideSphereWithMesh(sphere, wall, near, kReach, hits);
  return hits;
}

TEST(MeshSphere, OverARidgeOneContactWithTheTrueDepthAndNormal) {
  const geometry::Shape sphere = geometry::makeSphere("s", kR);
  const double a = 15.0 * kPi / 180.0;
  const MeshWall roof = slopes(15.0, true);
  const TriangleTree tree(roof);
  const Vec3 left(-std::sin(a), 0, std::cos(a)), right(std::sin(a), 0, std::cos(a));
  ASSERT_EQ(roof.patches.size(), 2u);
  // The centres at distance kR - kDepth from the roof: along the left slope, round the
  // ridge, down the right slope.
  const double d = kR - kDepth;
  int ridge = 0;
  for (int k = 0; k <= 400; ++k) {
    const double s = -0.02 + 0.04 * k / 400.0;  // arc-length-like parameter, m
    Vec3 foot, n;
    const double turn = 2 * a * d;  // the arc about the ridge, measured along the centre's path
    if (s < -0.5 * turn) {
      n = left;
      foot = Vec3(-std::cos(a), 0, -std::sin(a)) * (-s - 0.5 * turn);
    } else if (s > 0.5 * turn) {
      n = right;
      foot = Vec3(std::cos(a), 0, -std::sin(a)) * (s - 0.5 * turn);
    } else {
      const double phi = -a + 2 * a * (s + 0.5 * turn) / turn;
      n = Vec3(std::sin(phi), 0, std::cos(phi));
      foot = Vec3::Zero();
    }
    const Vec3 centre = foot + Vec3(0, 0.05, 0) + d * n;
    const std::vector<MeshHit> hits = touches(roof, tree, Pose{&sphere, centre, Quat::Identity()});
    ASSERT_EQ(hits.size(), 1u) << "at s = " << s;
    const ContactGeometry& g = hits[0].geometry;
    EXPECT_NEAR(g.overlap, kDepth, 1e-12) << s;
    EXPECT_NEAR((g.normal + n).norm(), 0.0, 1e-9) << s;
    EXPECT_NEAR((g.point - (centre - (kR - 0.5 * kDepth) * n)).norm(), 0.0, 1e-12) << s;
    ridge += hits[0].feature >= roof.edgeFeature(0);
  }
  EXPECT_GE(ridge, 15) << "the ridge holds the contact round the turn";
  EXPECT_LT(ridge, 380);
}

TEST(MeshSphere, InAValleyTwoContactsEachThePlanes) {
  const geometry::Shape sphere = geometry::makeSphere("s", kR);
  const MeshWall valley = slopes(20.0, false);
  const TriangleTree tree(valley);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(-0.003, 0.003), y(0.01, 0.09), depth(0.0, 1e-5);
  for (int k = 0; k < 200; ++k) {
    // Resting on the left slope's plane, a little down or up from the crease.
    const Vec3 n0 = valley.patches[0].normal, n1 = valley.patches[1].normal;
    Vec3 c(x(rng), y(rng), 0.0);
    c.z() = 0.02;
    // Lower it until it touches the higher of the two planes by `depth`.
    const double h0 = n0.dot(c) - valley.patches[0].offset, h1 = n1.dot(c) - valley.patches[1].offset;
    c -= (std::min(h0 / n0.z(), h1 / n1.z()) - (kR - depth(rng)) / std::max(n0.z(), n1.z())) * Vec3::UnitZ();
    const Pose body{&sphere, c, Quat::Identity()};
    const std::vector<MeshHit> hits = touches(valley, tree, body);
    for (const MeshHit& h : hits) EXPECT_LT(h.feature, valley.edgeFeature(0)) << "faces only, never the groove";
    // Each face's contact is its plane's, bit for bit; a face is touched exactly when its
    // plane is (the sphere's feet lie on the slopes).
    int planes = 0;
    for (int p = 0; p < 2; ++p) {
      ContactGeometry g;
      if (!collidePlane(body, PlaneWall{valley.patches[static_cast<std::size_t>(p)].normal,
                                        valley.patches[static_cast<std::size_t>(p)].offset},
                        kReach, g))
        continue;
      ++planes;
      const auto it = std::find_if(hits.begin(), hits.end(), [&](const MeshHit& h) { return h.feature == p; });
      ASSERT_NE(it, hits.end()) << "face " << p << " at " << c.transpose();
      EXPECT_EQ(it->geometry.normal, g.normal);
      EXPECT_EQ(it->geometry.overlap, g.overlap);
      EXPECT_EQ(it->geometry.point, g.point);
    }
    EXPECT_EQ(static_cast<int>(hits.size()), planes);
  }
}

TEST(MeshSphere, BesideAFloorItTouchesTheRimOrTheCornerOnce) {
  const geometry::Shape sphere = geometry::makeSphere("s", kR);
  const MeshWall floor = testing::grid(3, 0.1, 2u);
  const TriangleTree tree(floor);
  const double d = kR - kDepth;
  // Level with the floor, past its edge x = 0.1: the rim, pushing the sphere out along +x.
  std::vector<MeshHit> hits = touches(floor, tree, Pose{&sphere, Vec3(0.1 + d, 0.03, 0), Quat::Identity()});
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_GE(hits[0].feature, floor.edgeFeature(0));
  EXPECT_LT(hits[0].feature, floor.vertexFeature(0));
  EXPECT_NEAR(hits[0].geometry.overlap, kDepth, 1e-12);
  EXPECT_NEAR((hits[0].geometry.normal - Vec3(-1, 0, 0)).norm(), 0.0, 1e-12);
  // Up and out at 45 degrees from the corner (0.1, 0.1, 0): the corner.
  const Vec3 out = Vec3(1, 1, 1).normalized();
  hits = touches(floor, tree, Pose{&sphere, Vec3(0.1, 0.1, 0) + d * out, Quat::Identity()});
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_GE(hits[0].feature, floor.vertexFeature(0));
  EXPECT_NEAR(hits[0].geometry.overlap, kDepth, 1e-12);
  EXPECT_NEAR((hits[0].geometry.normal + out).norm(), 0.0, 1e-12);
  // Below the floor, its centre behind it: nothing (the wall is one-sided).
  hits = touches(floor, tree, Pose{&sphere, Vec3(0.05, 0.05, -0.5 * kR), Quat::Identity()});
  EXPECT_TRUE(hits.empty());
}

TEST(MeshSphere, OnAFloorOfTrianglesOneContactThePlanes) {
  const geometry::Shape sphere = geometry::makeSphere("s", kR);
  const MeshWall floor = testing::grid(11, 0.1, 8u);  // 200 triangles
  const TriangleTree tree(floor);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(kR, 0.1 - kR), depth(-0.5 * kReach, 1e-5);
  std::vector<Vec3> centres;
  for (int k = 0; k < 300; ++k) centres.emplace_back(xy(rng), xy(rng), kR - depth(rng));
  // Right over every inner vertex, where six triangles meet.
  for (std::size_t v = 0; v < floor.vertices.size(); ++v)
    if (floor.vertexKinds[v] == MeshWall::VertexKind::Flat) centres.push_back(floor.vertices[v] + (kR - kDepth) * Vec3::UnitZ());
  for (const Vec3& c : centres) {
    const Pose body{&sphere, c, Quat::Identity()};
    ContactGeometry plane;
    const bool touching = collidePlane(body, PlaneWall{Vec3::UnitZ(), 0.0}, kReach, plane);
    const std::vector<MeshHit> hits = touches(floor, tree, body);
    ASSERT_EQ(hits.size(), touching ? 1u : 0u) << c.transpose();
    if (!touching) continue;
    EXPECT_EQ(hits[0].feature, 0);
    EXPECT_EQ(hits[0].geometry.normal, plane.normal);
    EXPECT_EQ(hits[0].geometry.overlap, plane.overlap);
    EXPECT_EQ(hits[0].geometry.point, plane.point);
  }
}

}  // namespace
}  // namespace cdem::collision
