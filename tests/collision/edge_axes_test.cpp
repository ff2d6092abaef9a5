// The pruned edge-against-edge axes (edge_axes.h) against their brute-force twin: the cross
// products of every pair of edges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdem/collision/edge_axes.h"
#include "cdem/collision/pose.h"
#include "cdem/geometry/generators.h"
#include "cdem/random.h"

namespace cdem {
namespace {

using collision::Pose;

// The least overlap of A and B over candidate axes. Each overlap along an axis is an upper
// bound on the penetration depth; the depth itself is the least of them over the face normals
// and the edge-pair cross products, each tried both ways.
struct LeastOverlap {
  const Pose& a;
  const Pose& b;
  double best = std::numeric_limits<double>::infinity();
  int tried = 0;
  void tryOriented(const Vec3& n) {
    best = std::min(best, collision::overlapAlongAxis(a, b, n));
    ++tried;
  }
  void tryBothWays(const Vec3& n) {
    tryOriented(n);
    tryOriented(-n);
  }
  void tryFaces() {
    for (const Pose* body : {&a, &b})
      for (const geometry::Face& f : body->shape->core.faces())
        tryBothWays(body->orientation * f.normal);
  }
};

// The face normals and the pruned edge axes, as oriented by forMinkowskiEdgeAxes.
double prunedDepth(const Pose& a, const Pose& b, int& edgeAxes) {
  LeastOverlap search{a, b};
  search.tryFaces();
  const int faces = search.tried;
  collision::forMinkowskiEdgeAxes(collision::edgeArcs(a.shape->core), a.orientation,
                                  collision::edgeArcs(b.shape->core), b.orientation,
                                  [&](const Vec3& n) { search.tryOriented(n); });
  edgeAxes = search.tried - faces;
  return search.best;
}

// The face normals and every edge pair's cross product, both ways.
double bruteForceDepth(const Pose& a, const Pose& b) {
  LeastOverlap search{a, b};
  search.tryFaces();
  const auto& va = a.shape->core.vertices();
  const auto& vb = b.shape->core.vertices();
  for (const auto& ea : a.shape->core.edges()) {
    const Vec3 da = a.orientation * (va[static_cast<std::size_t>(ea.b)] - va[static_cast<std::size_t>(ea.a)]).normalized();
    for (const auto& eb : b.shape->core.edges()) {
      const Vec3 db = b.orientation * (vb[static_cast<std::size_t>(eb.b)] - vb[static_cast<std::size_t>(eb.a)]).normalized();
      const Vec3 c = da.cross(db);
      if (c.squaredNorm() > 1e-12) search.tryBothWays(c.normalized());
    }
  }
  return search.best;
}

std::vector<geometry::Shape> testShapes() {
  std::vector<geometry::Shape> shapes;
  geometry::PopulationParams sand;  // the scene type's defaults: 24 points drawn per grain
  sand.count = 4;
  sand.sizeMean = 1.0;
  sand.seed = 5;
  for (const auto& grain : geometry::randomConvexPopulation(sand))
    shapes.push_back(geometry::makePolyhedron("sand", grain));
  shapes.push_back(geometry::makeCuboid("cuboid", Vec3(1.0, 0.7, 0.4)));
  shapes.push_back(geometry::makeRegularTetrahedron("tet", 1.2));
  return shapes;
}

// Deep overlaps of random pairs: the pruned axes, one way each, give the depth of all edge
// pairs both ways, to rounding. A pair that makes no face of the Minkowski difference, or
// the other way along one that does, only ever overlaps more, so leaving them out must not
// change the least overlap.
TEST(EdgeAxes, PrunedAxesGiveTheBruteForceDepth) {
  const std::vector<geometry::Shape> shapes = testShapes();
  Random rng(31);
  int pairs = 0;
  for (std::size_t i = 0; i < shapes.size(); ++i)
    for (std::size_t j = 0; j < shapes.size(); ++j)
      for (int k = 0; k < 20; ++k) {
        const Vec3 xa(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        // Centres 0.05 to 0.5 apart: most pairs are deep, beyond the rounding.
        const Vec3 xb = xa + rng.uniform(0.05, 0.5) * (rng.rotation() * Vec3::UnitX());
        const Pose a{&shapes[i], xa, rng.rotation()};
        const Pose b{&shapes[j], xb, rng.rotation()};
        int tried = 0;
        const double pruned = prunedDepth(a, b, tried);
        const double brute = bruteForceDepth(a, b);
        ASSERT_NEAR(pruned, brute, 1e-12) << shapes[i].name << " against " << shapes[j].name
                                          << ", pair " << k;
        ++pairs;
      }
  EXPECT_EQ(pairs, 6 * 6 * 20);
}

// The point of the pruning: for sand grains only a small share of the edge pairs is tried.
TEST(EdgeAxes, SandGrainsTryFewEdgePairs) {
  const std::vector<geometry::Shape> shapes = testShapes();
  const geometry::Shape& grain = shapes[0];
  const std::size_t all = grain.core.edges().size() * shapes[1].core.edges().size();
  ASSERT_GT(all, 1000u);
  Random rng(8);
  int tried = 0;
  const int poses = 50;
  for (int k = 0; k < poses; ++k) {
    const Pose a{&grain, Vec3::Zero(), rng.rotation()};
    const Pose b{&shapes[1], 0.3 * (rng.rotation() * Vec3::UnitX()), rng.rotation()};
    int t = 0;
    prunedDepth(a, b, t);
    tried += t;
  }
  // Arcs of E_A and E_B edges on the sphere cross about E_A + E_B times, not E_A E_B.
  const double share = static_cast<double>(tried) / (poses * static_cast<double>(all));
  EXPECT_LT(share, 0.1);
  EXPECT_GT(tried, 0);
}

}  // namespace
}  // namespace cdem
