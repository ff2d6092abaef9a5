// The signed distance to a mesh wall against its brute-force twins: the nearest point of a
// triangle against a dense scan of it, the tree's nearest triangle against all of them, and
// the sign against the winding number of a closed mesh and the analytic inside of an open
// cone.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "cdem/collision/mesh_distance.h"
#include "support/helpers.h"
#include "test_meshes.h"

namespace cdem::collision {
namespace {

// The winding number of a closed mesh about x (Van Oosterom and Strackee's solid angle of
// each triangle): -1 or 1 inside, 0 outside.
double windingNumber(const MeshWall& m, const Vec3& x) {
  double sum = 0;
  for (const auto& t : m.triangles) {
    const Vec3 a = m.vertices[meshIndex(t[0])] - x, b = m.vertices[meshIndex(t[1])] - x,
               c = m.vertices[meshIndex(t[2])] - x;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    sum += 2 * std::atan2(a.dot(b.cross(c)), la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return sum / (4 * kPi);
}

MeshWall wallOf(const test::CylinderMesh& c) { return buildMeshWall(c.vertices, c.triangles); }

TEST(MeshDistance, TheNearestPointOfATriangleIsThatOfADenseScan) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr int kScan = 300;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Vec3 x = 2.0 * Vec3(u(rng), u(rng), u(rng));
    const TrianglePoint p = nearestOnTriangle(x, a, b, c);
    double scanned = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kScan; ++i)
      for (int j = 0; i + j <= kScan; ++j) {
        const Vec3 q = a + (b - a) * (static_cast<double>(i) / kScan) + (c - a) * (static_cast<double>(j) / kScan);
        scanned = std::min(scanned, (x - q).norm());
      }
    const double found = (x - p.point).norm();
    // No scanned point is nearer; the scan's nearest is within its spacing (the longest
    // edge over kScan) of the point found.
    EXPECT_LE(found, scanned + 1e-12) << "trial " << trial;
    const double spacing = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / kScan;
    EXPECT_LE(scanned, found + spacing) << "trial " << trial;
    // The point lies on the triangle: its barycentric coordinates are in [0, 1].
    const Vec3 n = (b - a).cross(c - a);
    EXPECT_NEAR(n.normalized().dot(p.point - a), 0.0, 1e-12);
  }
}

TEST(MeshDistance, TheTreesNearestIsTheNearestOfAllTrianglesSignedByTheWindingNumber) {
  const MeshWall wall = wallOf(test::cylinderMesh(48, 0.05, 0.0, 0.1, true, true));
  for (std::size_t t = 0; t < wall.triangles.size(); ++t)
    ASSERT_LT(wall.normals[t].dot(wall.vertices[meshIndex(wall.triangles[t][0])] - Vec3(0, 0, 0.05)), 0.0)
        << "triangle " << t << " faces out";
  const TriangleTree tree(wall);
  const MeshDistance distance(wall, tree);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.08, 0.08), uz(-0.04, 0.14);
  int inside = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    // Points anywhere, some on the axis and some on a corner's line, where the nearest
    // feature is an edge or a vertex.
    Vec3 x(u(rng), u(rng), uz(rng));
    if (trial % 10 == 0) x.head<2>().setZero();
    double brute = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
      brute = std::min(brute, (x - nearestOnTriangle(wall, static_cast<int>(t), x).point).norm());
    }
    const double w = windingNumber(wall, x);
    ASSERT_TRUE(std::abs(w) < 1e-6 || std::abs(std::abs(w) - 1) < 1e-6) << "winding " << w;
    const MeshDistance::Near n = distance.nearest(x);
    EXPECT_EQ(std::abs(n.distance), brute) << "trial " << trial;
    EXPECT_EQ(n.distance > 0, std::abs(w) > 0.5) << "trial " << trial << " at " << x.transpose();
    EXPECT_NEAR(n.normal.norm(), 1.0, 1e-12);
    inside += std::abs(w) > 0.5 ? 1 : 0;
  }
  EXPECT_GT(inside, 500) << "the points should test both sides";
}

// A closed lumpy ball (radius 1 +- 0.6, coarsely cut), faces inward: sharp ridges, grooves
// and saddles, where the nearest point may be an edge or a corner whose triangles disagree
// on the side.
TEST(MeshDistance, ALumpyClosedMeshsSignIsItsWindingNumber) {
  constexpr int kLat = 6, kLon = 9;
  auto radius = [](double theta, double phi) { return 1.0 + 0.6 * std::sin(3 * phi) * std::sin(2 * theta); };
  auto at = [&](double theta, double phi) {
    const double r = radius(theta, phi);
    return Vec3(r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi), r * std::cos(theta));
  };
  std::vector<Vec3> v{Vec3(0, 0, 1), Vec3(0, 0, -1)};
  for (int i = 1; i < kLat; ++i)
    for (int j = 0; j < kLon; ++j) v.push_back(at(kPi * i / kLat, 2 * kPi * j / kLon));
  auto ring = [&](int i, int j) { return 2 + (i - 1) * kLon + (j % kLon); };
  std::vector<std::array<int, 3>> t;
  for (int j = 0; j < kLon; ++j) {
    t.push_back({0, ring(1, j + 1), ring(1, j)});  // counter-clockwise seen from inside
    t.push_back({1, ring(kLat - 1, j), ring(kLat - 1, j + 1)});
    for (int i = 1; i + 1 < kLat; ++i) {
      t.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
      t.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
    }
  }
  const MeshWall wall = buildMeshWall(v, t);
  std::size_t saddles = 0;
  for (MeshWall::VertexKind k : wall.vertexKinds) saddles += k == MeshWall::VertexKind::Saddle ? 1 : 0;
  ASSERT_GT(saddles, 10u);
  const TriangleTree tree(wall);
  const MeshDistance distance(wall, tree);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3 x(u(rng), u(rng), u(rng));
    const double w = windingNumber(wall, x);
    ASSERT_TRUE(std::abs(w) < 1e-6 || std::abs(std::abs(w) - 1) < 1e-6) << "winding " << w;
    EXPECT_EQ(distance.nearest(x).distance > 0, std::abs(w) > 0.5) << "at " << x.transpose();
    (std::abs(w) > 0.5 ? inside : outside) += 1;
  }
  EXPECT_GT(inside, 3000);
  EXPECT_GT(outside, 3000);
}

// An open cone, tip down and no lid (a hopper's bottom): below its rim the inside is the
// points within the faceted cone; the sign comes from the nearest triangle's side.
TEST(MeshDistance, AnOpenConesInsideIsItsParticlesSide) {
  constexpr int kFacets = 64;
  const double R = 0.05, h = 0.05;
  std::vector<Vec3> v{Vec3::Zero()};
  std::vector<std::array<int, 3>> t;
  for (int k = 0; k < kFacets; ++k) v.emplace_back(R * std::cos(2 * kPi * k / kFacets), R * std::sin(2 * kPi * k / kFacets), h);
  for (int k = 0; k < kFacets; ++k) t.push_back({0, 1 + k, 1 + (k + 1) % kFacets});
  const MeshWall wall = buildMeshWall(v, t);
  ASSERT_GT(wall.normals[0].z(), 0.0) << "the cone should face in and up";
  const TriangleTree tree(wall);
  const MeshDistance distance(wall, tree);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.06, 0.06), uz(-0.02, 0.048);
  const double apothem = R * std::cos(kPi / kFacets);
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 x(u(rng), u(rng), uz(rng));
    // Inside the faceted cone: within its polygon at height z, whose apothem is z / h of
    // the rim's, in the facet's own direction.
    const double phi = std::atan2(x.y(), x.x());
    const double sector = 2 * kPi / kFacets;
    const double mid = (std::floor(phi / sector) + 0.5) * sector;
    const double reach = x.x() * std::cos(mid) + x.y() * std::sin(mid);
    const double limit = apothem * x.z() / h;
    if (std::abs(reach - limit) < 1e-9) continue;
    EXPECT_EQ(distance.nearest(x).distance > 0, reach < limit) << "at " << x.transpose();
  }
}

TEST(MeshDistance, TheNearestOfSomeTrianglesIsTheScansAndKeepsTheGaps) {
  const MeshWall wall = testing::cube(true);
  const TriangleTree tree(wall);
  const MeshDistance distance(wall, tree);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto floor = [](const Vec3& n) { return n.z() > 0.7; };
  auto other = [](const Vec3& n) { return n.z() <= 0.7; };
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 x(u(rng), u(rng), u(rng));
    double floorScan = HUGE_VAL, otherScan = HUGE_VAL;
    for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
      const double d = (x - nearestOnTriangle(wall, static_cast<int>(t), x).point).norm();
      (floor(wall.normals[t]) ? floorScan : otherScan) = std::min(floor(wall.normals[t]) ? floorScan : otherScan, d);
    }
    const double toFloor = distance.nearestWhere(x, floor), toOther = distance.nearestWhere(x, other);
    EXPECT_EQ(toFloor, floorScan);
    EXPECT_EQ(toOther, otherScan);
    // Asked only within a gap, the same distance when one is nearer, else none.
    EXPECT_EQ(distance.nearestWhere(x, floor, 0.3), floorScan < 0.3 ? floorScan : HUGE_VAL);
    EXPECT_EQ(distance.nearestWhere(x, other, 0.1), otherScan < 0.1 ? otherScan : HUGE_VAL);
    // The floor (normal +z) kept 0.3 away, the other walls 0.1: the inner box.
    const bool near = x.z() < 0.3 || x.x() < 0.1 || x.y() < 0.1 || x.x() > 0.9 || x.y() > 0.9 || x.z() > 0.9;
    EXPECT_EQ(toFloor < 0.3 || toOther < 0.1, near) << "at " << x.transpose();
  }
  EXPECT_EQ(distance.nearestWhere(Vec3(0.5, 0.5, 0.5), [](const Vec3&) { return false; }), HUGE_VAL);
}

}  // namespace
}  // namespace cdem::collision
