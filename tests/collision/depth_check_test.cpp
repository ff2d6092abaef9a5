// The Bullet-free depth check (depth_check.h) against brute force, and the thin Bullet
// adapter (core_detector.h) against known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cdem/collision/core_detector.h"
#include "cdem/collision/depth_check.h"
#include "cdem/geometry/generators.h"
#include "cdem/random.h"
#include "cdem/validation/exact_reference.h"

namespace cdem {
namespace {

using collision::AxisSearch;
using collision::Pose;
using collision::PolytopeAxes;

std::vector<geometry::Shape> polytopes() {
  std::vector<geometry::Shape> shapes;
  geometry::PopulationParams sand;
  sand.count = 3;
  sand.sizeMean = 1.0;
  sand.seed = 11;
  for (const auto& grain : geometry::randomConvexPopulation(sand))
    shapes.push_back(geometry::makePolyhedron("sand", grain));
  shapes.push_back(geometry::makeCuboid("cube", Vec3(1.0, 1.0, 1.0)));
  shapes.push_back(geometry::makeCuboid("plate", Vec3(1.2, 0.8, 0.3)));
  shapes.push_back(geometry::makeRegularTetrahedron("tet", 1.2));
  return shapes;
}

TEST(DepthCheck, PolytopeAxesListDistinctEdgeDirections) {
  EXPECT_EQ(PolytopeAxes(geometry::makeCuboid("c", Vec3(1, 2, 3))).edgeDirections.size(), 3u);
  EXPECT_EQ(PolytopeAxes(geometry::makeRegularTetrahedron("t", 1.0)).edgeDirections.size(), 6u);
  EXPECT_TRUE(PolytopeAxes(geometry::makeSphere("s", 1.0)).empty());
  EXPECT_TRUE(PolytopeAxes(geometry::makeEllipsoid("e", Vec3(1, 2, 3))).empty());
}

// Deep pairs of cubes, plates, tetrahedra and sand grains (both edge-pair paths: the plain
// scan and the Gauss-map pruning), each search started from a poor axis (the line of
// centres): the least overlap must be the separating-axis test's penetration of the cores
// over every face normal and every edge pair, plus the two roundings.
TEST(DepthCheck, PolytopeAxesGiveTheBruteForcePenetration) {
  const std::vector<geometry::Shape> shapes = polytopes();
  std::vector<PolytopeAxes> axes;
  for (const auto& s : shapes) axes.emplace_back(s);
  Random rng(23);
  int deep = 0;
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (std::size_t j = 0; j < shapes.size(); ++j)
      for (int k = 0; k < 25; ++k) {
        const Vec3 xa(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        const Vec3 xb = xa + rng.uniform(0.05, 0.6) * (rng.rotation() * Vec3::UnitX());
        const Pose a{&shapes[i], xa, rng.rotation()};
        const Pose b{&shapes[j], xb, rng.rotation()};
        const auto [core, axis] = reference::satPenetration(reference::place(a.shape->core, a.position, a.orientation),
                                                            reference::place(b.shape->core, b.position, b.orientation));
        if (!(core > 0)) continue;  // cores apart: not a deep pair
        const Vec3 centres = (xb - xa).normalized();
        AxisSearch search{a, b, collision::overlapAlongAxis(a, b, centres), centres};
        collision::checkPolytopeAxes(axes[i], axes[j], search);
        const double expected = core + a.shape->margin() + b.shape->margin();
        ASSERT_NEAR(search.best, expected, 1e-12) << shapes[i].name << " against " << shapes[j].name;
        // The axis found gives that overlap, so it is the brute force's (or a tie).
        EXPECT_NEAR(collision::overlapAlongAxis(a, b, search.axis), expected, 1e-12);
        ++deep;
      }
  EXPECT_GT(deep, 6 * 6 * 25 / 2);
}

// Two ellipsoids with equal semi-axes are spheres: the depth is r_A + r_B - |x_B - x_A|
// along the line of centres. From an axis 0.5 rad off, the descent must get there.
TEST(DepthCheck, DescentFindsTheDepthOfRoundBodies) {
  const geometry::Shape ra = geometry::makeEllipsoid("a", Vec3(1.0, 1.0, 1.0));
  const geometry::Shape rb = geometry::makeEllipsoid("b", Vec3(0.6, 0.6, 0.6));
  Random rng(4);
  for (int k = 0; k < 20; ++k) {
    const Vec3 d = rng.rotation() * Vec3::UnitX();
    const double dist = rng.uniform(0.5, 1.4);
    const Pose a{&ra, Vec3::Zero(), rng.rotation()};
    const Pose b{&rb, dist * d, rng.rotation()};
    const Vec3 off = d.cross(Vec3::UnitZ()).squaredNorm() > 1e-6 ? d.cross(Vec3::UnitZ()).normalized()
                                                                   : Vec3(Vec3::UnitX());
    Vec3 n = (std::cos(0.5) * d + std::sin(0.5) * off).normalized();
    double f = collision::overlapAlongAxis(a, b, n);
    collision::descendOverlapAxis(a, b, n, f);
    const double depth = 1.0 + 0.6 - dist;  // the semi-axes are the rounded body's
    EXPECT_NEAR(f, depth, 1e-9);
    EXPECT_LT((n - d).norm(), 1e-4);
  }
}

// Long ellipsoids crossed: the descent from the line of centres must do at least as well
// as the best of 40 000 directions spread over the sphere (every value is an upper bound
// on the depth, so lower is better), and no more than a grid's spacing below it.
TEST(DepthCheck, DescentBeatsADenseGridOfAxes) {
  const geometry::Shape needle = geometry::makeEllipsoid("needle", Vec3(1.5, 0.3, 0.3));
  Random rng(9);
  for (int k = 0; k < 5; ++k) {
    const Pose a{&needle, Vec3::Zero(), rng.rotation()};
    const Pose b{&needle, 0.25 * (rng.rotation() * Vec3::UnitX()), rng.rotation()};
    double grid = std::numeric_limits<double>::infinity();
    const int n = 40000;
    for (int i = 0; i < n; ++i) {  // Fibonacci sphere
      const double z = 1 - (2 * i + 1.0) / n, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
      grid = std::min(grid, collision::overlapAlongAxis(a, b, Vec3(r * std::cos(phi), r * std::sin(phi), z)));
    }
    Vec3 axis = (b.position - a.position).normalized();
    double f = collision::overlapAlongAxis(a, b, axis);
    collision::descendOverlapAxis(a, b, axis, f);
    EXPECT_LE(f, grid + 1e-12);
    // Spacing about 0.018 rad; a minimum of curvature up to ~1.5 misses by ~1.5 * 0.018^2.
    EXPECT_GT(f, grid - 5e-4);
  }
}

// The adapter's distance: two cubes of edge 1 (cores 1 - 2 rounding), faces parallel and a
// known gap between the cores.
TEST(CoreDetector, DistanceOfCubesApart) {
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", Vec3(1, 1, 1))};
  const collision::CoreDetector detector(shapes, 1.0, false);
  const double core = 1.0 - 2 * shapes[0].margin();
  const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
  const Pose b{&shapes[0], Vec3(core + 0.3, 0.2, -0.1), Quat::Identity()};
  const collision::CoreQuery q = detector.distance(0, a, 0, b, a.position - b.position);
  ASSERT_EQ(q.answer, collision::CoreAnswer::Apart);
  EXPECT_NEAR(q.distance, 0.3, 1e-9);
  EXPECT_NEAR(q.normal.x(), 1.0, 1e-9);
  EXPECT_NEAR((q.pointB - q.pointA).norm(), 0.3, 1e-9);
  EXPECT_NEAR(q.pointA.x(), 0.5 * core, 1e-9);
  // Overlapping cores: GJK gives no distance.
  const Pose c{&shapes[0], Vec3(0.5, 0.1, 0.0), Quat::Identity()};
  EXPECT_EQ(detector.distance(0, a, 0, c, a.position - c.position).answer, collision::CoreAnswer::Indeterminate);
}

// The adapter's penetration: a deep pair overlapping least along x gets a normal near x
// (EPA's, unchecked: within 1e-3, the GJK check's tolerance); bodies far apart are Apart.
TEST(CoreDetector, PenetrationOfCubes) {
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", Vec3(1, 1, 1))};
  const collision::CoreDetector detector(shapes, 1.0, false);
  const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
  const Pose b{&shapes[0], Vec3(0.9, 0.3, 0.2), Quat::Identity()};
  const collision::CoreQuery q = detector.penetration(0, a, 0, b, a.position - b.position);
  ASSERT_EQ(q.answer, collision::CoreAnswer::Overlapping);
  EXPECT_LT((q.normal.normalized() - Vec3::UnitX()).norm(), 1e-3);
  const Pose far{&shapes[0], Vec3(1.5, 0.0, 0.0), Quat::Identity()};
  EXPECT_EQ(detector.penetration(0, a, 0, far, a.position - far.position).answer, collision::CoreAnswer::Apart);
}

}  // namespace
}  // namespace cdem
