// The packing analysis in vessels of triangles: the same packing measured in a meshed
// cylinder and in the analytic [vessel], and a lattice of spheres in an open cone against a
// brute-force count with the cone's own geometry. Points outside the walls are not bed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "cdem/analysis/packing.h"
#include "support/analysis_checks.h"
#include "support/helpers.h"

namespace cdem {
namespace {

constexpr double kR = 0.004;  // m: the spheres' radius

SceneDef sphereScene() {
  ShapeDef ball;
  ball.name = "ball";
  ball.type = ShapeType::Sphere;
  ball.radius = kR;
  return test::glassScene(ball);
}

void addSphere(SceneDef& s, const Vec3& x) {
  ParticleDef p;
  p.shape = "ball";
  p.material = "glass";
  p.position = x;
  s.particles.push_back(p);
}

WallDef wallOf(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles) {
  WallDef w;
  w.sourceFile = "vessel.obj";
  w.material = "glass";
  w.vertices = std::move(vertices);
  w.triangles = std::move(triangles);
  return w;
}

// Spheres on a simple-cubic lattice (spacing 2 r) wherever `fits` says a whole ball fits.
template <class Fits>
void fillLattice(SceneDef& s, double half, int layers, Fits&& fits) {
  const int n = static_cast<int>(half / (2 * kR)) + 1;
  for (int k = 0; k < layers; ++k)
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) {
        const Vec3 x(2 * kR * i, 2 * kR * j, kR + 2 * kR * k);
        if (fits(x)) addSphere(s, x);
      }
}

double combined(double a, double b) { return std::sqrt(a * a + b * b); }

// The same spheres in the analytic vessel and in a cylinder of 256 facets with a floor:
// the same core, to the sampling error, and the same core volume, to its own (the meshed
// core's volume is sampled; the facets' apothem is R cos(pi / 256), 7.5e-5 R inside). The
// floor's and the side's exclusions differ, so a floor kept by the side's gap (or the side
// by the floor's) would change the core's volume by a tenth.
TEST(VesselWallsAnalysis, AMeshedCylinderMeasuresTheSamePackingAsTheVessel) {
  const double R = 0.05;
  SceneDef cylinder = sphereScene();
  fillLattice(cylinder, R, 10, [&](const Vec3& x) { return std::hypot(x.x(), x.y()) + kR < R; });
  SceneDef meshed = cylinder;
  cylinder.vessel.present = true;
  cylinder.vessel.radius = R;
  cylinder.vessel.height = 0.2;
  cylinder.vessel.material = "glass";
  const test::CylinderMesh mesh = test::cylinderMesh(256, R, 0.0, 0.2, true, false);
  meshed.meshWalls.push_back(wallOf(mesh.vertices, mesh.triangles));
  const World a(cylinder), b(meshed);
  analysis::PackingOptions o;
  o.bottomExclusion = 3.0;
  o.wallExclusion = 1.5;
  const analysis::PackingAnalysis in = analysis::analyzePacking(a, o), walls = analysis::analyzePacking(b, o);
  ASSERT_TRUE(in.cylindrical);
  ASSERT_FALSE(walls.cylindrical);
  EXPECT_EQ(walls.wallTriangles, 3u * 256u);
  EXPECT_EQ(walls.particlesOutside, 0);
  ASSERT_TRUE(walls.coreMeasured) << walls.coreReason;
  std::printf("core: vessel %.5f +- %.5f, meshed %.5f +- %.5f; overall %.5f, %.5f\n", in.coreSolidFraction,
              in.coreStandardError, walls.coreSolidFraction, walls.coreStandardError, in.overallSolidFraction,
              walls.overallSolidFraction);
  EXPECT_NEAR(walls.coreSolidFraction, in.coreSolidFraction,
              4 * combined(in.coreStandardError, walls.coreStandardError));
  EXPECT_NEAR(walls.coreVolume, in.coreVolume, 0.01 * in.coreVolume);
  EXPECT_EQ(walls.bedTop, in.bedTop);
  EXPECT_NEAR(walls.coreTop, in.coreTop, 1e-15);
  // The overall fraction over the cylinder's volume to the bed's top: the pool's points
  // inside, about pi / 4 of the box's.
  const double poolError = 0.5 / std::sqrt(0.78 * o.samples);
  EXPECT_NEAR(walls.overallSolidFraction, in.overallSolidFraction, 4 * combined(poolError, 0.5 / std::sqrt(o.samples)));
  EXPECT_NEAR(walls.wallReach, R, 0.02 * R) << "m: the axis is R from the wall";
  // Each particle's distance from the wall is its distance from the side, but near the floor.
  for (std::size_t i = 0; i < in.order.size(); ++i) {
    const double side = in.order[i].wallDistance, floor = a.particles().position[i].z();
    EXPECT_NEAR(walls.order[i].wallDistance, std::min(side, floor), 1e-4 * R) << "particle " << i;
  }
  test::expectTheSameOnTwoThreads(b, o, walls);
}

// A cone, tip down at the origin and open at the top, of 64 facets: its inside is the
// points within every facet's plane below the rim, and a point's distance from its wall
// is the least distance from those planes (the inside of a pyramid is convex).
struct Cone {
  static constexpr int kFacets = 64;
  double R = 0.05, h = 0.06;
  std::vector<Vec3> normals;  // unit, inward
  Cone() {
    for (int k = 0; k < kFacets; ++k) {
      const double a = 2 * kPi * (k + 0.5) / kFacets, apothem = R * std::cos(kPi / kFacets);
      normals.push_back(Vec3(-h * std::cos(a), -h * std::sin(a), apothem).normalized());
    }
  }
  double distance(const Vec3& x) const {
    double least = HUGE_VAL;
    for (const Vec3& n : normals) least = std::min(least, n.dot(x));
    return least;
  }
  WallDef wall() const {
    std::vector<Vec3> v{Vec3::Zero()};
    std::vector<std::array<int, 3>> t;
    for (int k = 0; k < kFacets; ++k)
      v.emplace_back(R * std::cos(2 * kPi * k / kFacets), R * std::sin(2 * kPi * k / kFacets), h);
    for (int k = 0; k < kFacets; ++k) t.push_back({0, 1 + k, 1 + (k + 1) % kFacets});
    return wallOf(v, t);
  }
};

TEST(VesselWallsAnalysis, SpheresInAnOpenConeAgainstABruteForceCount) {
  const Cone cone;
  SceneDef s = sphereScene();
  fillLattice(s, cone.R, 7, [&](const Vec3& x) { return cone.distance(x) > kR + 1e-6; });
  const std::size_t inside = s.particles.size();
  ASSERT_GT(inside, 100u);
  addSphere(s, Vec3(0, 0, -0.03));  // fallen out below the tip: not bed
  s.meshWalls.push_back(cone.wall());
  const World w(s);
  analysis::PackingOptions o;
  const analysis::PackingAnalysis a = analysis::analyzePacking(w, o);
  EXPECT_EQ(a.particlesOutside, 1);
  double top = 0;
  for (std::size_t i = 0; i < inside; ++i) top = std::max(top, s.particles[i].position.z() + kR);
  EXPECT_NEAR(a.bedTop, top, 1e-15) << "the bed's top is that of the grains inside";

  // The overall fraction: the balls' volume over the pyramid's below the bed's top.
  const double apothem = cone.R * std::cos(kPi / Cone::kFacets) * a.bedTop / cone.h;
  const double volume = Cone::kFacets * apothem * apothem * std::tan(kPi / Cone::kFacets) * a.bedTop / 3;
  const double exact = static_cast<double>(inside) * 4.0 / 3.0 * kPi * kR * kR * kR / volume;
  std::printf("overall %.5f, exact %.5f\n", a.overallSolidFraction, exact);
  EXPECT_NEAR(a.overallSolidFraction, exact, 4 * 0.5 / std::sqrt(o.samples));

  // The core by brute force: points drawn in the cone's box, kept 2 d from every facet and
  // 2 d below the top, each tested against the lattice's nearest ball.
  ASSERT_TRUE(a.coreMeasured) << a.coreReason;
  const double d = 2 * kR, coreTop = a.bedTop - 2 * d;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> ux(-cone.R, cone.R), uz(0.0, coreTop);
  std::int64_t points = 0, solid = 0;
  constexpr int kDraws = 8000000;
  for (int k = 0; k < kDraws; ++k) {
    const Vec3 x(ux(rng), ux(rng), uz(rng));
    if (cone.distance(x) < 2 * d) continue;
    ++points;
    const Vec3 c(2 * kR * std::round(x.x() / (2 * kR)), 2 * kR * std::round(x.y() / (2 * kR)),
                 kR + 2 * kR * std::round((x.z() - kR) / (2 * kR)));
    solid += (x - c).norm() <= kR ? 1 : 0;
  }
  const double brute = static_cast<double>(solid) / static_cast<double>(points);
  const double bruteError = std::sqrt(brute * (1 - brute) / static_cast<double>(points));
  std::printf("core %.5f +- %.5f, brute force %.5f +- %.5f\n", a.coreSolidFraction, a.coreStandardError, brute,
              bruteError);
  EXPECT_NEAR(a.coreSolidFraction, brute, 4 * combined(a.coreStandardError, bruteError));
  const double coreVolume = 4 * cone.R * cone.R * coreTop * static_cast<double>(points) / kDraws;
  EXPECT_NEAR(a.coreVolume, coreVolume, 0.03 * coreVolume);
}

TEST(VesselWallsAnalysis, AShallowBedOrNoWallsSayWhy) {
  const Cone cone;
  SceneDef s = sphereScene();
  fillLattice(s, cone.R, 2, [&](const Vec3& x) { return cone.distance(x) > kR + 1e-6; });
  s.meshWalls.push_back(cone.wall());
  const analysis::PackingAnalysis a = analysis::analyzePacking(World(s));
  EXPECT_FALSE(a.coreMeasured);
  EXPECT_NE(a.coreReason.find("too shallow"), std::string::npos) << a.coreReason;
  SceneDef none = sphereScene();
  addSphere(none, Vec3::Zero());
  test::expectThrowsWith([&] { analysis::analyzePacking(World(none)); }, "the scene has no walls");
}

}  // namespace
}  // namespace cdem
