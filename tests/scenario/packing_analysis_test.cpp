// Packing analysis against arrangements with known answers: lattices of cubes and spheres,
// aligned and random axes, and a cluster of known coordination.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cdem/analysis/packing.h"
#include "cdem/random.h"

namespace cdem {
namespace {

constexpr double kPi = 3.14159265358979323846;

SceneDef vesselScene(double radius, const ShapeDef& shape) {
  SceneDef s;
  s.sourceFile = "test";
  s.materials = {MaterialDef{"glass", 2500.0}};
  InteractionDef d;
  d.materialA = d.materialB = "glass";
  s.interactions = {d};
  s.shapes = {shape};
  s.vessel.present = true;
  s.vessel.radius = radius;
  s.vessel.height = 1.0;
  s.vessel.material = "glass";
  return s;
}

ParticleDef particle(const Vec3& x, const Quat& q = Quat::Identity()) {
  ParticleDef p;
  p.shape = "grain";
  p.material = "glass";
  p.position = x;
  p.orientation = q;
  return p;
}

// Grain centres on a simple-cubic lattice of spacing a, 8 layers, inside the vessel.
void fillLattice(SceneDef& s, double a, double radius, Random* random) {
  const int n = static_cast<int>(radius / a) + 1;
  for (int k = 0; k < 8; ++k)
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) {
        const Vec3 x(i * a, j * a, (k + 0.5) * a);
        if (std::hypot(x.x(), x.y()) + a > radius) continue;
        s.particles.push_back(particle(x, random ? random->rotation() : Quat::Identity()));
      }
}

ShapeDef cube(double edge, double rounding) {
  ShapeDef c;
  c.name = "grain";
  c.type = ShapeType::Cuboid;
  c.edges = Vec3::Constant(edge);
  c.rounding = rounding;
  return c;
}

ShapeDef sphere(double r) {
  ShapeDef c;
  c.name = "grain";
  c.type = ShapeType::Sphere;
  c.radius = r;
  return c;
}

// Sharp cubes filling a simple-cubic lattice leave no gap: the core's solid fraction is 1.
// Their axes are those of the vessel: P2 is 1 for the axis along z and -1/2 for the two
// others, and the cubatic order is 1.
TEST(PackingAnalysis, SimpleCubicLatticeOfCubesIsSolidInItsCore) {
  const double L = 0.01, R = 0.06;
  SceneDef s = vesselScene(R, cube(L, 0.0));
  fillLattice(s, L, R, nullptr);
  const World w(s);
  const analysis::PackingAnalysis a = analysis::analyzePacking(w);
  EXPECT_GT(a.coreSolidFraction, 1.0 - 1e-12);
  EXPECT_NEAR(a.bedTop, 8 * L, 1e-12);
  double sum = 0;
  for (double v : a.p2Vertical) sum += v;
  EXPECT_NEAR(sum, 0.0, 1e-12);  // one axis 1, two -1/2
  EXPECT_NEAR(*std::max_element(a.p2Vertical.begin(), a.p2Vertical.end()), 1.0, 1e-12);
  EXPECT_NEAR(a.cubatic, 1.0, 1e-12);
  // The same per particle and in every bin of the radial order profile.
  ASSERT_EQ(a.order.size(), w.particles().size());
  for (const analysis::ParticleOrder& o : a.order) EXPECT_NEAR(o.cubatic, 1.0, 1e-12);
  int binsWithParticles = 0;
  for (const analysis::OrderBin& b : a.orderRadial) {
    if (b.particles == 0) continue;
    ++binsWithParticles;
    EXPECT_NEAR(*std::max_element(b.vertical.begin(), b.vertical.end()), 1.0, 1e-12);
    EXPECT_NEAR(b.vertical[0] + b.vertical[1] + b.vertical[2], 0.0, 1e-12);
  }
  EXPECT_GE(binsWithParticles, 8);  // centres spread over the 6 d from the wall
  // Overall, the lattice's ragged edge and the gap to the wall leave less than 1.
  EXPECT_LT(a.overallSolidFraction, 0.95);
}

// Area of the intersection of two discs (radii a, b, centres d apart).
double lensArea(double a, double b, double d) {
  if (d >= a + b) return 0;
  if (d <= std::abs(a - b)) return kPi * std::min(a, b) * std::min(a, b);
  const double x = (d * d + a * a - b * b) / (2 * d);
  const double y = d - x;
  return a * a * std::acos(x / a) - x * std::sqrt(a * a - x * x) + b * b * std::acos(y / b) -
         y * std::sqrt(b * b - y * y);
}

// Spheres on a simple-cubic lattice (spacing 2r) fill pi/6 of space. In the finite core
// cylinder the spheres its side cuts make the exact answer differ from pi/6 by about 1%;
// the twin integrates each sphere's part inside the cylinder slice by slice (lens areas,
// 400 slices) and the sampled fraction must agree with it to 4 standard errors. With
// random orientations the spheres' axes have P2 near 0 and the cubatic order near 0.
TEST(PackingAnalysis, SpheresOnACubicLatticeFillPiOverSix) {
  const double r = 0.005, R = 0.06;
  SceneDef s = vesselScene(R, sphere(r));
  Random rng(3);
  fillLattice(s, 2 * r, R, &rng);
  const World w(s);
  analysis::PackingOptions o;
  o.samples = 200000;
  const analysis::PackingAnalysis a = analysis::analyzePacking(w, o);

  const double d = 2 * r, coreR = R - o.wallExclusion * d;
  const double z0 = o.bottomExclusion * d, z1 = a.bedTop - o.topExclusion * d;
  double solid = 0;
  for (const ParticleDef& p : s.particles) {
    if (p.position.z() < z0 || p.position.z() > z1) continue;  // layers lie whole in or out
    const double rho = std::hypot(p.position.x(), p.position.y());
    const int slices = 400;
    for (int k = 0; k < slices; ++k) {
      const double z = -r + (k + 0.5) * 2 * r / slices;
      solid += lensArea(std::sqrt(r * r - z * z), coreR, rho) * 2 * r / slices;
    }
  }
  const double exact = solid / (kPi * coreR * coreR * (z1 - z0));
  EXPECT_NEAR(exact, kPi / 6, 0.02 * kPi / 6);  // the cut spheres' effect is small
  EXPECT_NEAR(a.coreSolidFraction, exact, 4 * a.coreStandardError);
  EXPECT_LT(a.coreStandardError, 0.002);
  std::printf("core solid fraction %.5f +- %.5f, exact for this cylinder %.5f, pi/6 %.5f\n",
              a.coreSolidFraction, a.coreStandardError, exact, kPi / 6);
  // Random axes: P2 has a standard deviation of 2/sqrt(45) = 0.30 per particle.
  const double tol = 4 * 0.30 / std::sqrt(static_cast<double>(a.particles));
  for (double v : a.p2Vertical) EXPECT_NEAR(v, 0.0, tol);
  for (double v : a.p2Wall) EXPECT_NEAR(v, 0.0, tol);
  EXPECT_NEAR(a.cubatic, 0.0, 2 * tol);
}

// A centre sphere touched by six neighbours (+-x, +-y, +-z), the lowest resting on the
// floor: coordination 6 for the centre and 1 for each neighbour (mean 12/7), one wall
// contact, all point contacts. Two cubes stacked face to face give one face-face contact.
TEST(PackingAnalysis, HandBuiltClusterHasKnownCoordination) {
  const double r = 0.005, gap = 2 * r - 1e-6;  // overlaps of 1 um
  SceneDef s = vesselScene(0.05, sphere(r));
  const Vec3 c(0, 0, r + gap - 1e-6);
  s.particles.push_back(particle(c));
  for (const Vec3& e : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0),
                        Vec3(0, 0, 1), Vec3(0, 0, -1)})
    s.particles.push_back(particle(c + gap * e));
  const World w(s);
  const analysis::PackingAnalysis a = analysis::analyzePacking(w);
  EXPECT_EQ(a.coordination[0], 6);
  for (int i = 1; i <= 6; ++i) EXPECT_EQ(a.coordination[static_cast<std::size_t>(i)], 1);
  EXPECT_NEAR(a.meanCoordination, 12.0 / 7.0, 1e-12);
  ASSERT_EQ(a.coordinationHistogram.size(), 7u);
  EXPECT_EQ(a.coordinationHistogram[1], 6);
  EXPECT_EQ(a.coordinationHistogram[6], 1);
  EXPECT_NEAR(a.wallContactsPerParticle, 1.0 / 7.0, 1e-12);
  EXPECT_EQ(a.contactTypes.point, 6);

  SceneDef cubes = vesselScene(0.05, cube(0.01, -1.0));
  cubes.particles = {particle(Vec3(0, 0, 0.02)), particle(Vec3(0.002, 0, 0.03 - 1e-6))};
  const analysis::PackingAnalysis b = analysis::analyzePacking(World(cubes));
  EXPECT_EQ(b.contactTypes.faceFace, 1);
  EXPECT_EQ(b.contactTypes.point + b.contactTypes.edgeFace + b.contactTypes.edgeEdge, 0);
}

// The exact membership test behind the sampling: a rounded cube holds its face centres'
// inner side and not the corners of its bounding box, which the rounding cuts away.
TEST(PackingAnalysis, RoundedBodyMembershipIsExact) {
  const geometry::Shape c = geometry::makeCuboid("c", Vec3::Constant(1.0), 0.1);
  EXPECT_TRUE(c.contains(Vec3(0.499, 0, 0)));
  EXPECT_FALSE(c.contains(Vec3(0.501, 0, 0)));
  // Corner region: the core corner is at 0.4 each way; the rounded body reaches 0.1 beyond.
  const Vec3 corner(0.4, 0.4, 0.4);
  const Vec3 out = Vec3::Constant(1).normalized();
  EXPECT_TRUE(c.contains(corner + 0.099 * out));
  EXPECT_FALSE(c.contains(corner + 0.101 * out));
  EXPECT_NEAR(c.coreDistance(Vec3(0.45, 0.45, 0)), std::hypot(0.05, 0.05), 1e-12);  // an edge
  const geometry::Shape e = geometry::makeEllipsoid("e", Vec3(1.0, 0.5, 0.25), 0.05);
  EXPECT_TRUE(e.contains(Vec3(0.999, 0, 0)));
  EXPECT_FALSE(e.contains(Vec3(1.001, 0, 0)));
}

}  // namespace
}  // namespace cdem
