// Particle shapes: principal frame, rounding, support function and input validation.
#include "cdem/geometry/shape.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include "cdem/geometry/generators.h"

#include "support/helpers.h"

namespace cdem::geometry {
namespace {

using namespace cdem::test;

std::vector<Vec3> randomPoints(unsigned seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(1.5 * u(rng), u(rng), 0.6 * u(rng));
  return pts;
}

// The stored frame is principal: the rounded body's centroid is the origin and its inertia
// is diagonal with the stored moments, in ascending order.
void expectPrincipal(const Shape& s) {
  const MassProperties m = roundedMassProperties(s.core, s.rounding);
  EXPECT_NEAR(m.volume, s.volume, 1e-12 * s.volume);
  EXPECT_LT(m.centroid.norm(), 1e-12 * s.boundingRadius);
  const Mat3 diag = s.principalMoments.asDiagonal();
  EXPECT_LT((m.inertia - diag).norm(), 1e-12 * diag.norm());
  EXPECT_LE(s.principalMoments[0], s.principalMoments[1]);
  EXPECT_LE(s.principalMoments[1], s.principalMoments[2]);
  EXPECT_NEAR(s.rotationFromInput.determinant(), 1.0, 1e-12);
  EXPECT_LT((s.rotationFromInput * s.rotationFromInput.transpose() - Mat3::Identity()).norm(),
            1e-12);
  EXPECT_NEAR(s.boundingRadius, s.core.boundingRadius() + s.rounding, 1e-15);
  EXPECT_NEAR(s.equivalentDiameter, std::cbrt(6.0 * s.volume / kPi), 1e-15);
  EXPECT_FALSE(s.surface.triangles.empty());
}

TEST(Shape, Sphere) {
  const Shape s = makeSphere("ball", 0.3);
  EXPECT_EQ(s.kind, ShapeKind::Sphere);
  EXPECT_EQ(s.name, "ball");
  const double v = 4.0 / 3.0 * kPi * 0.027;
  EXPECT_NEAR(s.volume, v, 1e-15);
  EXPECT_LT((s.principalMoments - Vec3::Constant(0.4 * 0.09 * v)).norm(), 1e-16);
  EXPECT_EQ(s.boundingRadius, 0.3);
  EXPECT_NEAR(s.equivalentDiameter, 0.6, 1e-15);
  EXPECT_EQ(s.surface.triangles.size(), 320u);
  EXPECT_LT((s.support(Vec3(0.0, 2.0, 0.0)) - Vec3(0.0, 0.3, 0.0)).norm(), 1e-15);
}

TEST(Shape, CuboidPrincipalFrameAndOuterFaces) {
  const Vec3 edges(1.0, 2.0, 3.0);
  const double r = 0.05;
  const Shape s = makeCuboid("brick", edges, r);
  EXPECT_EQ(s.kind, ShapeKind::Polyhedron);
  EXPECT_EQ(s.rounding, r);
  expectPrincipal(s);
  // Core half-edges (0.45, 0.95, 1.45); rounded-box volume from Steiner's formula.
  const double a = 0.45, b = 0.95, c = 1.45;
  const double v = 8.0 * a * b * c + 8.0 * r * (a * b + b * c + c * a) +
                   2.0 * kPi * r * r * (a + b + c) + 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(s.volume, v, 1e-13 * v);
  EXPECT_NEAR(s.boundingRadius, std::sqrt(a * a + b * b + c * c) + r, 1e-14);
  EXPECT_LT(s.centroidInInput.norm(), 1e-14);
  // The smallest moment is about the longest edge, so the principal axes are the input axes
  // in the order z, y, x (up to sign): the rotation is a signed permutation.
  const Mat3 absR = s.rotationFromInput.cwiseAbs();
  EXPECT_NEAR(absR(0, 2), 1.0, 1e-14);
  EXPECT_NEAR(absR(1, 1), 1.0, 1e-14);
  EXPECT_NEAR(absR(2, 0), 1.0, 1e-14);
  // The flat outer faces are the requested box: support distance = half edge along each axis.
  const Vec3 halfSorted(1.5, 1.0, 0.5);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.support(Vec3::Unit(k)).dot(Vec3::Unit(k)), halfSorted[k], 1e-14);
    EXPECT_NEAR(-s.support(-Vec3::Unit(k)).dot(Vec3::Unit(k)), halfSorted[k], 1e-14);
  }
}

TEST(Shape, DefaultRounding) {
  const Shape cube = makeCuboid("cube", Vec3::Ones());
  EXPECT_NEAR(cube.rounding, kDefaultRoundingFraction * std::cbrt(6.0 / kPi), 1e-15);
  expectPrincipal(cube);
  // Isotropic inertia: the principal frame keeps the input axes.
  EXPECT_LT((cube.rotationFromInput - Mat3::Identity()).norm(), 1e-12);

  const double edge = 0.02;
  const Shape tet = makeRegularTetrahedron("tet", edge);
  const double hullVolume = edge * edge * edge / (6.0 * std::sqrt(2.0));
  EXPECT_NEAR(tet.rounding, kDefaultRoundingFraction * std::cbrt(6.0 * hullVolume / kPi), 1e-17);
  expectPrincipal(tet);
  EXPECT_EQ(tet.core.vertices().size(), 4u);
  // Regular tetrahedron: isotropic inertia even when rounded.
  EXPECT_NEAR(tet.principalMoments[0], tet.principalMoments[2], 1e-12 * tet.principalMoments[2]);
  // Rounding removes volume near the edges and corners, so the body is below the hull.
  EXPECT_LT(tet.volume, hullVolume);
  EXPECT_GT(tet.volume, 0.9 * hullVolume);

  // Thin plate: 1 % of the equivalent diameter (2.7 mm) exceeds a quarter of the inradius
  // (0.005 m / 4), so the default is capped there.
  const Shape plate = makeCuboid("plate", Vec3(1.0, 1.0, 0.01));
  EXPECT_NEAR(plate.rounding, 0.25 * 0.005, 1e-15);
  expectPrincipal(plate);
}

TEST(Shape, RigidMotionOfTheInputChangesOnlyTheFrame) {
  const std::vector<Vec3> pts = randomPoints(17, 30);
  const Mat3 rot = Quat(Eigen::AngleAxisd(1.3, Vec3(-0.3, 0.8, 0.5).normalized())).matrix();
  const Vec3 shift(10.0, -4.0, 2.5);
  std::vector<Vec3> moved;
  for (const Vec3& p : pts) moved.push_back(rot * p + shift);
  const double r = 0.04;
  const Shape a = makePolyhedron("a", pts, r);
  const Shape b = makePolyhedron("b", moved, r);
  expectPrincipal(a);
  expectPrincipal(b);
  EXPECT_NEAR(b.volume, a.volume, 1e-12 * a.volume);
  EXPECT_LT((b.principalMoments - a.principalMoments).norm(), 1e-10 * a.principalMoments.norm());
  EXPECT_LT((b.centroidInInput - (rot * a.centroidInInput + shift)).norm(), 1e-12);

  // The hull of the input is the body's flat outer surface: mapped into the principal frame,
  // every input point is inside every outer face plane (core plane moved out by r), and each
  // outer plane is touched by the input.
  const ConvexPolyhedron hull = ConvexPolyhedron::fromPoints(moved);
  for (const Face& f : b.core.faces()) {
    double highest = -std::numeric_limits<double>::infinity();
    for (const Vec3& x : moved) {
      const Vec3 p = b.rotationFromInput * (x - b.centroidInInput);
      highest = std::max(highest, f.normal.dot(p) - (f.offset + r));
    }
    EXPECT_NEAR(highest, 0.0, 1e-12);
  }
  EXPECT_EQ(b.core.faces().size(), hull.faces().size());
}

TEST(Shape, SupportMatchesBruteForce) {
  const Shape s = makePolyhedron("rock", randomPoints(23, 40), 0.05);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)) * (0.1 + std::abs(g(rng)));  // not unit
    const Vec3 u = d.normalized();
    const Vec3 p = s.support(d);
    // Support value of core (+) ball(r) is max over core vertices of v . u, plus r.
    double h = -std::numeric_limits<double>::infinity();
    for (const Vec3& v : s.core.vertices()) h = std::max(h, v.dot(u));
    EXPECT_NEAR(p.dot(u), h + s.rounding, 1e-14);
    // The support point is on the body (a core vertex plus r u), and no surface sample lies
    // beyond it; the coarse mesh comes within the sag of its arcs.
    EXPECT_NEAR((p - s.rounding * u - s.core.support(u)).norm(), 0.0, 1e-15);
    double mesh = -std::numeric_limits<double>::infinity();
    for (const Vec3& x : s.surface.points) mesh = std::max(mesh, x.dot(u));
    EXPECT_LE(mesh, p.dot(u) + 1e-14);
    EXPECT_GT(mesh, p.dot(u) - s.rounding);
  }
}

// contains() decides most polytope points by the face planes alone; its brute-force twin is
// the exact distance to the core against the rounding, for every point.
TEST(Shape, ContainsMatchesTheExactDistance) {
  PopulationParams sand;
  sand.count = 2;
  sand.sizeMean = 1.0;
  sand.seed = 11;
  std::vector<Shape> shapes{makeCuboid("cube", Vec3(1.0, 1.0, 1.0), 0.08), makeRegularTetrahedron("tet", 1.0),
                            makePolyhedron("rock", randomPoints(23, 40), 0.05)};
  for (const auto& grain : randomConvexPopulation(sand)) shapes.push_back(makePolyhedron("sand", grain));
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Shape& s : shapes) {
    int in = 0, shell = 0;
    for (int k = 0; k < 20000; ++k) {
      const Vec3 p = s.boundingRadius * Vec3(u(rng), u(rng), u(rng));
      const double d = s.coreDistance(p);
      ASSERT_EQ(s.contains(p), p.norm() <= s.boundingRadius && d <= s.margin()) << s.name << " at " << p.transpose();
      in += s.contains(p) ? 1 : 0;
      shell += d > 0 && d <= s.margin() ? 1 : 0;
    }
    // Both answers, and points in the rounding's shell (the exact path), were tried.
    EXPECT_GT(in, 100) << s.name;
    EXPECT_LT(in, 19900) << s.name;
    EXPECT_GT(shell, 10) << s.name;
  }
}

TEST(Shape, InvalidInputsThrowWithHints) {
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  expectThrowsWith([] { makeSphere("s", 0.0); }, "radius must be a finite number > 0");
  expectThrowsWith([&] { makeSphere("s", nan); }, "radius must be a finite number > 0");
  expectThrowsWith([] { makeCuboid("c", Vec3(1.0, 0.0, 1.0)); },
                   "edge lengths must be finite numbers > 0");
  expectThrowsWith([&] { makeCuboid("c", Vec3(1.0, inf, 1.0)); },
                   "edge lengths must be finite numbers > 0");
  expectThrowsWith([] { makeRegularTetrahedron("t", -1.0); },
                   "edge length must be a finite number > 0");
  // Unit cube: inradius 0.5, so the rounding may be at most 0.125.
  EXPECT_NO_THROW(makeCuboid("c", Vec3::Ones(), 0.125));
  expectThrowsWith([] { makeCuboid("c", Vec3::Ones(), 0.13); },
                   "at most a quarter of the inradius");
  expectThrowsWith([] { makeCuboid("c", Vec3::Ones(), -0.5); }, "rounding must be >= 0");
  expectThrowsWith([&] { makeCuboid("c", Vec3::Ones(), nan); }, "rounding must be finite");
  EXPECT_NO_THROW(makeCuboid("c", Vec3::Ones(), 0.0));
  // Regular tetrahedron: inradius edge / (2 sqrt 6).
  const double limit = 0.25 / (2.0 * std::sqrt(6.0));
  EXPECT_NO_THROW(makeRegularTetrahedron("t", 1.0, 0.99 * limit));
  EXPECT_THROW(makeRegularTetrahedron("t", 1.0, 1.01 * limit), Error);
  expectThrowsWith(
      [] {
        makePolyhedron("flat", {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)});
      },
      "polyhedron 'flat': convex hull: degenerate point set, all points coplanar");
  expectThrowsWith(
      [&] {
        makePolyhedron("bad", {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, nan, 0), Vec3(0, 0, 1)});
      },
      "NaN or Inf in vertex 2");
}

}  // namespace
}  // namespace cdem::geometry

namespace cdem::geometry {
namespace {

TEST(FlatFaces, LieOnTheRoundedBodysSupportPlanes) {
  // Every flat face is part of the surface: the support point along its normal reaches its
  // plane, and every polygon corner lies on that plane and inside the body's extent.
  const Shape box = makeCuboid("box", Vec3(0.003, 0.002, 0.001));
  const Shape cyl = makeCylinder("cyl", 0.004, 0.002);
  const Shape egg = makeEllipsoid("egg", Vec3(0.003, 0.002, 0.001));
  const Shape ball = makeSphere("ball", 0.001);
  EXPECT_EQ(box.flatFaces().size(), 6u);
  EXPECT_EQ(cyl.flatFaces().size(), 2u);
  EXPECT_TRUE(egg.flatFaces().empty());
  EXPECT_TRUE(ball.flatFaces().empty());
  for (const Shape* s : {&box, &cyl}) {
    for (const FlatFace& f : s->flatFaces()) {
      EXPECT_NEAR(s->support(f.normal).dot(f.normal), f.offset, 1e-15) << s->name;
      for (const Vec3& p : f.polygon) EXPECT_NEAR(p.dot(f.normal), f.offset, 1e-15) << s->name;
    }
  }
  // The box's faces are its given faces: half-edges from the centre.
  for (const FlatFace& f : box.flatFaces())
    EXPECT_NEAR(f.offset, 0.5 * Vec3(0.003, 0.002, 0.001).cwiseAbs().dot(f.normal.cwiseAbs()), 1e-15);
  // The cylinder's caps: at half the length, of the core's radius (the rim is rounded).
  for (const FlatFace& f : cyl.flatFaces()) {
    EXPECT_NEAR(f.offset, 0.001, 1e-15);
    EXPECT_NEAR(f.discRadius, 0.002 - cyl.rounding, 1e-15);
  }
}

// The surface mass ratio against closed forms: a sharp cube meets its least mass at a corner
// pushed along a face's normal, 1 / (1 + m |r x n|^2 / I) = 1 / (1 + (a^2/2) / (a^2/6)) = 1/4;
// a sharp rod of L x w x w along a side face's normal at a corner, 1 / (1 + 3/2 +
// 3 L^2 / (L^2 + w^2)). A sphere and a round ellipsoid have no arm: 1.
TEST(SurfaceMassRatio, ClosedForms) {
  EXPECT_NEAR(surfaceMassRatio(makeCuboid("cube", Vec3(1, 1, 1), 0.0)), 0.25, 1e-12);
  const double L = 4, w = 1;
  EXPECT_NEAR(surfaceMassRatio(makeCuboid("rod", Vec3(L, w, w), 0.0)), 1 / (2.5 + 3 * L * L / (L * L + w * w)), 1e-12);
  EXPECT_EQ(surfaceMassRatio(makeSphere("ball", 0.3)), 1.0);
  EXPECT_NEAR(surfaceMassRatio(makeEllipsoid("round", Vec3(0.2, 0.2, 0.2))), 1.0, 1e-12);
  // Rounding moves mass to the surface and the corners in: a little heavier than sharp.
  const double rounded = surfaceMassRatio(makeCuboid("cube", Vec3(1, 1, 1)));
  EXPECT_GT(rounded, 0.25);
  EXPECT_LT(rounded, 0.27);
}

// Its brute-force twin. Polytopes: each vertex's cone of normals sampled by 20 000 random
// positive mixtures of its faces' normals; the cones' analysis is exact, so no sample may find
// less mass, and the samples come within 1e-3 of it. Curved bodies: a million random normals,
// which the 20 000 spread normals match to 1e-3.
TEST(SurfaceMassRatio, MatchesDenseSampling) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  PopulationParams sand;
  sand.count = 3;
  sand.sizeMean = 1.0;
  sand.seed = 7;
  std::vector<Shape> shapes{makeEllipsoid("egg", Vec3(0.003, 0.0015, 0.001)), makeCylinder("rod", 0.001, 0.006),
                            makeCylinder("disc", 0.006, 0.001), makeRegularTetrahedron("tet", 0.002),
                            makeCuboid("plate", Vec3(0.003, 0.002, 0.0005))};
  for (const auto& grain : randomConvexPopulation(sand)) shapes.push_back(makePolyhedron("sand", grain));
  for (const Shape& s : shapes) {
    const Vec3 j = s.principalMoments / s.volume;
    double largest = 0;
    auto consider = [&](const Vec3& p, const Vec3& n) {
      const Vec3 arm = p.cross(n);
      largest = std::max(largest, arm.cwiseQuotient(j).dot(arm));
    };
    if (s.kind == ShapeKind::Polyhedron) {
      // Each vertex's cone: its faces' normals and random positive mixtures of them.
      std::exponential_distribution<double> weight;
      for (int v = 0; v < static_cast<int>(s.core.vertices().size()); ++v) {
        const std::vector<int> around = s.core.facesAround(v);
        const Vec3& p = s.core.vertices()[static_cast<std::size_t>(v)];
        for (int f : around) consider(p, s.core.faces()[static_cast<std::size_t>(f)].normal);
        for (int i = 0; i < 20000; ++i) {
          Vec3 n = Vec3::Zero();
          for (int f : around) n += weight(rng) * s.core.faces()[static_cast<std::size_t>(f)].normal;
          consider(p, n.normalized());
        }
      }
    } else {
      for (int i = 0; i < 1000000; ++i) {
        const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
        consider(s.coreSupport(n), n);
      }
    }
    const double dense = 1 / (1 + largest), ratio = surfaceMassRatio(s);
    if (s.kind == ShapeKind::Polyhedron) {
      EXPECT_LE(ratio, dense + 1e-12) << s.name;
    }
    EXPECT_NEAR(ratio, dense, 1e-3 * dense) << s.name;
    EXPECT_LT(ratio, 1.0) << s.name;
  }
}

}  // namespace
}  // namespace cdem::geometry
