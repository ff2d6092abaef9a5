// The narrow phase and the walls against exact answers.
#include <gtest/gtest.h>

#include <cmath>

#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"
#include "cdem/random.h"
#include "cdem/validation/exact_reference.h"
#include "support/helpers.h"

namespace cdem {
namespace {

using namespace cdem::test;

// The narrow phase's own answer, the geometric overlap of the rounded bodies, with no
// contact-point method on top (the crowned default lowers the depth by the crowns).
const ContactPointOptions kDetection{ContactPointMethod::Epa};

using collision::Pose;

// Every test runs at metre and at millimetre scale: the collision layer must not depend on
// the units (Bullet's constants are absolute).
class NarrowPhaseAtScale : public ::testing::TestWithParam<double> {};

TEST_P(NarrowPhaseAtScale, SphereSphereIsExact) {
  const double L = GetParam();
  std::vector<geometry::Shape> shapes{geometry::makeSphere("a", 0.5 * L), geometry::makeSphere("b", 0.3 * L)};
  collision::NarrowPhase np(shapes, L, kDetection);
  Random rng(7);
  NarrowPhaseStats stats;
  int touching = 0;
  for (int k = 0; k < 1000; ++k) {
    const Vec3 xa = L * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 dir = rng.rotation() * Vec3::UnitX();
    const double dist = L * rng.uniform(0.6, 0.9);
    const Vec3 xb = xa + dist * dir;
    ContactGeometry g;
    const bool hit = np.collide(0, Pose{&shapes[0], xa, rng.rotation()}, 1,
                                Pose{&shapes[1], xb, rng.rotation()}, Vec3::Zero(), 0.0, g, stats);
    ASSERT_EQ(hit, dist < 0.8 * L);
    if (!hit) continue;
    ++touching;
    EXPECT_NEAR(g.overlap, 0.8 * L - dist, 1e-14 * L);
    EXPECT_LT(angleBetween(g.normal, dir), 1e-14);
    // Midway between the two surface points on the line of centres.
    const Vec3 expected = xa + dir * (0.5 * L - 0.5 * (0.8 * L - dist));
    EXPECT_LT((g.point - expected).norm(), 1e-14 * L);
  }
  EXPECT_GT(touching, 300);
  EXPECT_LT(touching, 700);
}

TEST_P(NarrowPhaseAtScale, SpherePlaneAndCylinderWallAreExact) {
  const double L = GetParam();
  const geometry::Shape s = geometry::makeSphere("s", 0.5 * L);
  Random rng(3);
  for (int k = 0; k < 200; ++k) {
    const double h = L * rng.uniform(0.3, 0.7);
    const Vec3 x(L * rng.uniform(-5, 5), L * rng.uniform(-5, 5), h);
    ContactGeometry g;
    const bool hit = collision::collidePlane(Pose{&s, x, rng.rotation()}, collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, g, kDetection);
    ASSERT_EQ(hit, h < 0.5 * L);
    if (hit) {
      EXPECT_NEAR(g.overlap, 0.5 * L - h, 1e-14 * L);
      EXPECT_LT((g.normal + Vec3::UnitZ()).norm(), 1e-15);
      EXPECT_NEAR(g.point.z(), -0.5 * (0.5 * L - h), 1e-14 * L);
    }
    const double R = 10 * L, rho = R - L * rng.uniform(0.3, 0.7), phi = rng.uniform(0, 2 * kPi);
    const Vec3 y(rho * std::cos(phi), rho * std::sin(phi), L * rng.uniform(0, 5));
    const bool hitWall = collision::collideCylinder(Pose{&s, y, Quat::Identity()}, collision::CylinderWall{R}, 0.0, g, kDetection);
    ASSERT_EQ(hitWall, rho + 0.5 * L > R);
    if (hitWall) {
      EXPECT_NEAR(g.overlap, rho + 0.5 * L - R, 1e-13 * L);
      EXPECT_LT((g.normal - Vec3(std::cos(phi), std::sin(phi), 0)).norm(), 1e-14);
    }
  }
}

TEST_P(NarrowPhaseAtScale, RoundedPolytopesMatchBruteForceCoreDistance) {
  // Shallow contacts (cores apart): GJK's core distance against feature enumeration.
  const double L = GetParam();
  const double r = 0.02 * L;
  std::vector<geometry::Shape> shapes{
      geometry::makeCuboid("box", L * Vec3(1.0, 0.8, 0.6), r),
      geometry::makeRegularTetrahedron("tet", 1.2 * L, r)};
  collision::NarrowPhase np(shapes, L, kDetection);
  Random rng(11);
  NarrowPhaseStats stats;
  double worstDepth = 0, worstAngle = 0;
  for (int k = 0; k < 300; ++k) {
    const ShapeId ia = static_cast<ShapeId>(rng.below(2)), ib = static_cast<ShapeId>(rng.below(2));
    const Quat qa = rng.rotation(), qb = rng.rotation();
    const Vec3 xa = L * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 u = rng.rotation() * Vec3::UnitX();
    const auto A = reference::place(shapes[ia].core, xa, qa);
    // Bisect the separation along u for a core gap uniform in (0.05 r, 1.95 r).
    const double target = r * rng.uniform(0.05, 1.95);
    double lo = 0, hi = 4 * L;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      const auto B = reference::place(shapes[ib].core, xa + mid * u, qb);
      // Feature distances mean nothing for overlapping cores: SAT tells those apart.
      const bool apart = reference::satPenetration(A, B).first < 0;
      const bool closer = !apart || (reference::closestPoints(A, B).second -
                                     reference::closestPoints(A, B).first).norm() < target;
      (closer ? lo : hi) = mid;
    }
    const Vec3 xb = xa + hi * u;
    const auto B = reference::place(shapes[ib].core, xb, qb);
    const auto [p, q] = reference::closestPoints(A, B);
    const double gap = (q - p).norm();
    ContactGeometry g;
    ASSERT_TRUE(np.collide(ia, Pose{&shapes[ia], xa, qa}, ib, Pose{&shapes[ib], xb, qb}, Vec3::Zero(), 0.0, g, stats));
    worstDepth = std::max(worstDepth, std::abs(g.overlap - (2 * r - gap)) / L);
    worstAngle = std::max(worstAngle, angleBetween(g.normal, (q - p) / gap));
  }
  // Cores apart, so only GJK answers that fail their support check reach EPA (Bullet's GJK
  // occasionally reports a wrong separation; 1 of these 300 at metre scale).
  EXPECT_EQ(stats.epaFallbacks, stats.gjkRejected);
  EXPECT_LE(stats.gjkRejected, 3);
  // GJK's accuracy in double is 1e-12 of the scaled size; the normal of a short
  // gap vector is less precise than the depth by about size / gap.
  EXPECT_LT(worstDepth, 1e-9);
  EXPECT_LT(worstAngle, 1e-6);
}

TEST_P(NarrowPhaseAtScale, DeepPolytopeOverlapMatchesSeparatingAxes) {
  // Unrounded boxes overlap at once: the EPA fallback, checked against SAT.
  const double L = GetParam();
  std::vector<geometry::Shape> shapes{geometry::makeCuboid("box", L * Vec3(1.0, 0.8, 0.6), 0.0)};
  collision::NarrowPhase np(shapes, L, kDetection);
  Random rng(5);
  NarrowPhaseStats stats;
  double worstDepth = 0, worstAngle = 0;
  for (int k = 0; k < 300; ++k) {
    const Quat qa = rng.rotation(), qb = rng.rotation();
    const Vec3 xa = Vec3::Zero();
    const Vec3 u = rng.rotation() * Vec3::UnitX();
    const auto A = reference::place(shapes[0].core, xa, qa);
    const double target = L * rng.uniform(0.001, 0.02);
    double lo = 0, hi = 3 * L;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      const auto B = reference::place(shapes[0].core, xa + mid * u, qb);
      (reference::satPenetration(A, B).first > target ? lo : hi) = mid;
    }
    const Vec3 xb = xa + hi * u;
    const auto [depth, axis] = reference::satPenetration(A, reference::place(shapes[0].core, xb, qb));
    ContactGeometry g;
    ASSERT_TRUE(np.collide(0, Pose{&shapes[0], xa, qa}, 0, Pose{&shapes[0], xb, qb}, Vec3::Zero(), 0.0, g, stats)) << "k " << k << " depth " << depth << " failures " << stats.failures << " epa " << stats.epaFallbacks;
    worstDepth = std::max(worstDepth, std::abs(g.overlap - depth) / L);
    worstAngle = std::max(worstAngle, angleBetween(g.normal, axis));
  }
  EXPECT_EQ(stats.epaFallbacks, 300);
  EXPECT_EQ(stats.failures, 0);
  EXPECT_LT(worstDepth, 1e-6);
  EXPECT_LT(worstAngle, 1e-3);
}

TEST_P(NarrowPhaseAtScale, AlignedCubesGetTheFaceNormal) {
  // The known EPA failure (design notes): aligned unit cubes, offset 0.2 sideways, overlap
  // 0.01, no rounding. EPA alone gives 0.00707 along a diagonal.
  const double L = GetParam();
  std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", L * Vec3(1, 1, 1), 0.0)};
  collision::NarrowPhase np(shapes, L, kDetection);
  NarrowPhaseStats stats;
  ContactGeometry g;
  ASSERT_TRUE(np.collide(0, Pose{&shapes[0], Vec3::Zero(), Quat::Identity()}, 0,
                         Pose{&shapes[0], L * Vec3(0.2, 0, 0.99), Quat::Identity()}, Vec3::Zero(), 0.0, g, stats));
  EXPECT_NEAR(g.overlap, 0.01 * L, 1e-12 * L);
  EXPECT_LT(angleBetween(g.normal, Vec3::UnitZ()), 1e-12);
}

// A pair apart leaves in out.normal the axis for next step (the world keeps a record for
// it only then): the separating direction GJK found, else the guess carried on, and none
// for two spheres.
TEST_P(NarrowPhaseAtScale, PairsApartLeaveTheAxisForNextStep) {
  const double L = GetParam();
  std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", L * Vec3(1, 1, 1), 0.0),
                                      geometry::makeSphere("ball", 0.5 * L)};
  collision::NarrowPhase np(shapes, L, kDetection);
  NarrowPhaseStats stats;
  const Vec3 guess = Vec3(1, 2, 2) / 3.0;
  const Pose cube{&shapes[0], Vec3::Zero(), Quat::Identity()};
  ContactGeometry g;
  // Bounding spheres apart: no test at all, the guess is carried.
  EXPECT_FALSE(np.collide(0, cube, 0, Pose{&shapes[0], L * Vec3(5, 0, 0), Quat::Identity()}, guess,
                          0.0, g, stats));
  EXPECT_EQ(g.normal, guess);
  // Near, no guess: GJK's separating direction, here the face normal +x.
  EXPECT_FALSE(np.collide(0, cube, 0, Pose{&shapes[0], L * Vec3(1.2, 0, 0), Quat::Identity()},
                          Vec3::Zero(), 0.0, g, stats));
  EXPECT_LT(angleBetween(g.normal, Vec3::UnitX()), 1e-9);
  // Two spheres: nothing to keep, whatever the guess.
  const Pose ball{&shapes[1], Vec3::Zero(), Quat::Identity()};
  EXPECT_FALSE(np.collide(1, ball, 1, Pose{&shapes[1], L * Vec3(0, 0, 1.5), Quat::Identity()},
                          guess, 0.0, g, stats));
  EXPECT_EQ(g.normal, Vec3::Zero());
}

// A pair rejected as it was last step keeps all it had, so that the world may skip it while
// its bodies cannot have closed the gap the rejection states (docs/method.md).
TEST_P(NarrowPhaseAtScale, ARejectedPairKeepsItsRecordAndStatesItsGap) {
  const double L = GetParam();
  std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", L * Vec3(1, 1, 1), 0.0)};
  collision::NarrowPhase np(shapes, L, kDetection);
  const Pose cube{&shapes[0], Vec3::Zero(), Quat::Identity()};
  const double r = shapes[0].boundingRadius;  // sqrt(3) L / 2
  collision::PairHistory last{Vec3::UnitX(), KeptAxis{KeptAxisKind::FaceB, 3, 1}, SupportHint{2, 5}, true};
  auto keeps = [&](const ContactGeometry& g) {
    EXPECT_EQ(g.normal, last.normal);
    EXPECT_EQ(g.kept.kind, last.kept.kind);
    EXPECT_EQ(g.kept.a, last.kept.a);
    EXPECT_EQ(g.kept.b, last.kept.b);
    EXPECT_EQ(g.support.a, last.support.a);
    EXPECT_EQ(g.support.b, last.support.b);
  };
  // Bounding spheres apart: the gap between them.
  NarrowPhaseStats stats;
  ContactGeometry g;
  EXPECT_FALSE(np.collide(0, cube, 0, Pose{&shapes[0], L * Vec3(5, 0, 0), Quat::Identity()}, last, 0.1 * L, g, stats));
  keeps(g);
  EXPECT_NEAR(g.apartBy, 5 * L - 2 * r, 1e-12 * L);
  // Within the bounding spheres, apart along last step's axis by 0.5 L: that gap, without GJK.
  EXPECT_FALSE(np.collide(0, cube, 0, Pose{&shapes[0], L * Vec3(1.5, 0.2, 0), Quat::Identity()}, last, 0.1 * L, g,
                          stats));
  keeps(g);
  EXPECT_NEAR(g.apartBy, 0.5 * L, 1e-12 * L);
  EXPECT_EQ(stats.axisRejections, 1);
  EXPECT_EQ(stats.gjkCalls, 0);
  // The same pair, touching last step: its features come first, and the answer is new.
  last.apart = false;
  last.kept = KeptAxis{};
  EXPECT_FALSE(np.collide(0, cube, 0, Pose{&shapes[0], L * Vec3(1.5, 0.2, 0), Quat::Identity()}, last, 0.1 * L, g,
                          stats));
  EXPECT_EQ(g.apartBy, 0.0);
  // Walls: the exact gap of the body's lowest point, or of its point farthest out.
  const Pose high{&shapes[0], L * Vec3(0, 0, 0.8), Quat::Identity()};
  EXPECT_FALSE(collision::collidePlane(high, collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.1 * L, g, kDetection));
  EXPECT_NEAR(g.apartBy, 0.3 * L, 1e-12 * L);
  const Pose inside{&shapes[0], L * Vec3(1.2, 0, 0), Quat::Identity()};
  EXPECT_FALSE(collision::collideCylinder(inside, collision::CylinderWall{2.0 * L}, 0.1 * L, g, kDetection));
  EXPECT_NEAR(g.apartBy, 2.0 * L - std::hypot(1.7 * L, 0.5 * L), 1e-12 * L);
}

TEST_P(NarrowPhaseAtScale, RoundedBodiesOnWallsMatchDenseSampling) {
  // The deepest point against a plane and inside a cylinder, against the maximum over a
  // dense sample of the rounded surface (support points in 20 000 directions).
  const double L = GetParam();
  const geometry::Shape box = geometry::makeCuboid("box", L * Vec3(1.0, 0.7, 0.4), 0.05 * L);
  Random rng(13);
  std::vector<Vec3> dirs;
  for (int k = 0; k < 20000; ++k) dirs.push_back(rng.rotation() * Vec3::UnitX());
  for (int k = 0; k < 50; ++k) {
    const Quat q = rng.rotation();
    const Vec3 x(0, 0, 0.15 * L);  // below the smallest half-extent (0.2 L): always touching
    ContactGeometry g;
    ASSERT_TRUE(collision::collidePlane(Pose{&box, x, q}, collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, g, kDetection));
    double lowest = 1e300;
    for (const Vec3& d : dirs) lowest = std::min(lowest, collision::supportWorld(Pose{&box, x, q}, d).z());
    // Sampling can only miss the lowest point, so it never finds a deeper one.
    EXPECT_GE(g.overlap, -lowest - 1e-12 * L);
    EXPECT_NEAR(g.overlap, -lowest, 1e-3 * L);

    const double R = 3 * L;
    const Vec3 y(R - 0.15 * L, 0.1 * L, L);  // the smallest half-extent is 0.2 L
    ASSERT_TRUE(collision::collideCylinder(Pose{&box, y, q}, collision::CylinderWall{R}, 0.0, g, kDetection));
    double rhoMax = 0;
    for (const Vec3& d : dirs) {
      const Vec3 s = collision::supportWorld(Pose{&box, y, q}, d);
      rhoMax = std::max(rhoMax, std::hypot(s.x(), s.y()));
    }
    EXPECT_GE(g.overlap, rhoMax - R - 1e-12 * L);
    EXPECT_NEAR(g.overlap, rhoMax - R, 1e-3 * L);
  }
}

INSTANTIATE_TEST_SUITE_P(Units, NarrowPhaseAtScale, ::testing::Values(1.0, 1e-3));

}  // namespace
}  // namespace cdem
