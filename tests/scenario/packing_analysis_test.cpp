// Packing analysis against arrangements with known answers: lattices of cubes and spheres,
// aligned and random axes, and a cluster of known coordination.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cdem/analysis/packing.h"
#include "cdem/geometry/shape.h"
#include "cdem/random.h"
#include "support/analysis_checks.h"

namespace cdem {
namespace {

SceneDef vesselScene(double radius, const ShapeDef& shape) {
  SceneDef s = test::glassScene(shape);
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
    EXPECT_NEAR(b.order, 1.0, 1e-12);  // the cubes' own order parameter, cubatic
  }
  EXPECT_EQ(a.radialOrderKind, analysis::OrderKind::Cubatic);
  ASSERT_EQ(a.byShape.size(), 1u);
  EXPECT_EQ(a.byShape[0].orderKind, analysis::OrderKind::Cubatic);
  EXPECT_NEAR(a.byShape[0].order, 1.0, 1e-12);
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

  test::expectTheSameOnTwoThreads(w, o, a);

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

// A sphere of radius r touched by six neighbours along +-x, +-y and +-z, each overlapping
// it by 1 um, the lowest resting on the floor.
SceneDef sphereCluster(double r) {
  const double gap = 2 * r - 1e-6;
  SceneDef s = vesselScene(0.05, sphere(r));
  const Vec3 c(0, 0, r + gap - 1e-6);
  s.particles.push_back(particle(c));
  for (const Vec3& e : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0),
                        Vec3(0, 0, 1), Vec3(0, 0, -1)})
    s.particles.push_back(particle(c + gap * e));
  return s;
}

// A centre sphere touched by six neighbours (+-x, +-y, +-z), the lowest resting on the
// floor: coordination 6 for the centre and 1 for each neighbour (mean 12/7), one wall
// contact, all point contacts. Two cubes stacked face to face give one face-face contact.
TEST(PackingAnalysis, HandBuiltClusterHasKnownCoordination) {
  const double r = 0.005;
  const SceneDef s = sphereCluster(r);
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

// The cluster's contact measures: its six normals along +-x, +-y, +-z make an isotropic
// fabric (I / 3, anisotropy 0); its six overlaps are equal, so are its normal forces (one
// bin at f / <f> = 1, spread 0); and every grain is a rattler (with friction, below 2
// contacts: five neighbours have one, so the centre is left with the lowest one, which then
// has only the floor). A column of touching spheres
// has all its normals along z: fabric diag(0, 0, 1), anisotropy 15/2.
TEST(PackingAnalysis, ClusterAndColumnHaveTheirFabricForcesAndRattlers) {
  const double r = 0.005, gap = 2 * r - 1e-6;
  const SceneDef s = sphereCluster(r);
  const analysis::ContactFabric f = analysis::analyzePacking(World(s)).fabric;
  EXPECT_EQ(f.contacts, 6);
  EXPECT_LT((f.fabric - Mat3::Identity() / 3.0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(f.anisotropy, 0.0, 1e-9);
  EXPECT_NEAR(f.forceSpread, 0.0, 1e-9);
  double total = 0;
  for (std::size_t k = 0; k < f.forceBins.size(); ++k) {
    total += 0.1 * f.forceDensity[k];
    if (f.forceDensity[k] > 0) {
      EXPECT_NEAR(f.forceBins[k], 1.0, 0.1);
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(f.rattlerFraction, 1.0);

  SceneDef column = vesselScene(0.05, sphere(r));
  for (int k = 0; k < 5; ++k) column.particles.push_back(particle(Vec3(0, 0, r - 1e-6 + k * gap)));
  const analysis::ContactFabric g = analysis::analyzePacking(World(column)).fabric;
  EXPECT_EQ(g.contacts, 4);
  EXPECT_NEAR(g.fabric(2, 2), 1.0, 1e-12);
  EXPECT_NEAR(g.fabric.trace(), 1.0, 1e-12);
  EXPECT_NEAR(g.anisotropy, 7.5, 1e-9);
  EXPECT_NEAR(g.anisotropyError, 0.0, 1e-9);  // every contact the same
}

// A face-centred cubic lattice of touching spheres on the floor of the vessel (twelve
// neighbours inside, fewer at its surface), and a sphere on top touching one: the rattlers and the load-bearing coordination
// against a brute-force twin (sweeps over every particle until none is removed), and the
// fabric against the sums of the normals' squared components.
TEST(PackingAnalysis, LatticeRattlersAndFabricMatchABruteForceCount) {
  const double r = 0.005, R = 0.04, a = (2 * r - 1e-6) * std::sqrt(2.0);
  SceneDef s = vesselScene(R, sphere(r));
  const Vec3 basis[] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  for (int k = 0; k < 4; ++k)
    for (int i = -6; i <= 6; ++i)
      for (int j = -6; j <= 6; ++j)
        for (const Vec3& b : basis) {
          const Vec3 x = a * (Vec3(i, j, k) + b) + Vec3(0, 0, r - 1e-6);
          if (std::hypot(x.x(), x.y()) + 2 * r < R) s.particles.push_back(particle(x));
        }
  // A rattler: a sphere on top of one of the top layer's, touching only it.
  s.particles.push_back(particle(Vec3(0.5 * a, 0, 3.5 * a + r - 1e-6 + 2 * r - 1e-6)));
  const World w(s);
  const analysis::ContactFabric f = analysis::analyzePacking(w).fabric;
  const std::size_t n = w.particles().size();
  std::vector<int> count(n, 0);
  std::vector<std::uint8_t> gone(n, 0);
  Vec3 along = Vec3::Zero();
  int pp = 0;
  for (const ContactRecord& c : w.contacts()) {
    ++count[static_cast<std::size_t>(c.a)];
    if (isWall(c.b)) continue;
    ++count[static_cast<std::size_t>(c.b)];
    along += c.geometry.normal.cwiseProduct(c.geometry.normal);
    ++pp;
  }
  for (bool removed = true; removed;) {
    removed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (gone[i]) continue;
      int left = 0;
      for (const ContactRecord& c : w.contacts()) {
        const bool mine = static_cast<std::size_t>(c.a) == i || (!isWall(c.b) && static_cast<std::size_t>(c.b) == i);
        if (!mine) continue;
        const std::int32_t other = static_cast<std::size_t>(c.a) == i ? c.b : c.a;
        if (isWall(other) || !gone[static_cast<std::size_t>(other)]) ++left;
      }
      count[i] = left;
      if (left < analysis::loadBearingContacts(s)) gone[i] = removed = true;
    }
  }
  int kept = 0, sum = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!gone[i]) {
      ++kept;
      sum += count[i];
    }
  ASSERT_GT(kept, 0);
  ASSERT_LT(kept, static_cast<int>(n));
  EXPECT_EQ(f.contacts, pp);
  EXPECT_NEAR(f.rattlerFraction, 1.0 - static_cast<double>(kept) / static_cast<double>(n), 1e-12);
  EXPECT_NEAR(f.mechanicalCoordination, static_cast<double>(sum) / kept, 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.fabric(k, k), along(k) / pp, 1e-9);
  // Per particle, and per bin of the wall-distance profile over the core's height.
  const analysis::PackingAnalysis whole = analysis::analyzePacking(w);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(whole.fabric.loadContacts[i], gone[i] ? -1 : count[i]) << i;
  const double width = 0.25 * whole.meanDiameter;
  for (std::size_t b = 0; b < whole.orderRadial.size(); ++b) {
    double sumInBin = 0;
    int inBin = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& x = w.particles().position[i];
      const auto k = std::min(whole.orderRadial.size() - 1,
                              static_cast<std::size_t>(std::max(0.0, R - std::hypot(x.x(), x.y())) / width));
      if (gone[i] || k != b || x.z() < whole.coreBottom || x.z() > whole.coreTop) continue;
      sumInBin += count[i];
      ++inBin;
    }
    if (inBin == 0) {
      EXPECT_TRUE(std::isnan(whole.orderRadial[b].mechanicalCoordination)) << b;
    } else {
      EXPECT_NEAR(whole.orderRadial[b].mechanicalCoordination, sumInBin / inBin, 1e-12) << b;
    }
  }
  std::printf("%zu spheres: %d load-bearing, %.3f contacts each; fabric diagonal [%.4f %.4f %.4f]\n", n, kept,
              f.mechanicalCoordination, f.fabric(0, 0), f.fabric(1, 1), f.fabric(2, 2));
}

// The order parameter each shape suits, and its values: 1 for aligned frames, near 0 for
// uniformly random ones (cubatic: within 4 standard errors of 0; nematic: S of random axes
// is about 1.5 / sqrt(n) [Eppenga and Frenkel], below 3 / sqrt(n) here).
TEST(PackingAnalysis, EachShapeGetsTheOrderParameterOfItsSymmetry) {
  using analysis::OrderKind;
  EXPECT_EQ(analysis::orderKindOf(geometry::makeCuboid("c", Vec3::Constant(0.01))), OrderKind::Cubatic);
  EXPECT_EQ(analysis::orderKindOf(geometry::makeCuboid("rod", Vec3(0.03, 0.01, 0.01))), OrderKind::NematicLong);
  EXPECT_EQ(analysis::orderKindOf(geometry::makeCuboid("tile", Vec3(0.03, 0.03, 0.005))), OrderKind::NematicShort);
  EXPECT_EQ(analysis::orderKindOf(geometry::makeCylinder("rod", 0.01, 0.04)), OrderKind::NematicLong);
  EXPECT_EQ(analysis::orderKindOf(geometry::makeCylinder("disc", 0.04, 0.005)), OrderKind::NematicShort);
  EXPECT_EQ(analysis::orderKindOf(geometry::makeSphere("s", 0.01)), OrderKind::None);
  EXPECT_EQ(analysis::orderKindOf(geometry::makeRegularTetrahedron("t", 0.01)), OrderKind::None);

  const std::size_t n = 20000;
  std::vector<Mat3> aligned(n, Mat3::Identity()), random;
  Random rng(7);
  for (std::size_t i = 0; i < n; ++i) random.push_back(rng.rotation().toRotationMatrix());
  for (OrderKind k : {OrderKind::Cubatic, OrderKind::NematicLong, OrderKind::NematicShort}) {
    const auto [one, oneError] = analysis::shapeOrder(k, aligned);
    EXPECT_NEAR(one, 1.0, 1e-12) << analysis::orderKindName(k);
    EXPECT_NEAR(oneError, 0.0, 1e-9);  // the round-off of sums over n terms
    const auto [none, noneError] = analysis::shapeOrder(k, random);
    EXPECT_GT(noneError, 0.0);
    if (k == OrderKind::Cubatic)
      EXPECT_NEAR(none, 0.0, 4 * noneError);
    else
      EXPECT_LT(none, 3.0 / std::sqrt(static_cast<double>(n))) << analysis::orderKindName(k);
    std::printf("%s: aligned %.4f, random %.4f +- %.4f\n", analysis::orderKindName(k), one, none, noneError);
  }
}

// Whether the bed is at rest: a sphere resting on the floor is, with nothing in flight; one
// dropped at 1 m/s is not, and the warning says so and that it touches nothing.
TEST(PackingAnalysis, SaysWhetherTheBedIsAtRest) {
  const double r = 0.005;
  SceneDef s = vesselScene(0.05, sphere(r));
  s.particles.push_back(particle(Vec3(0, 0, r - 1e-7)));
  const analysis::BedState rest = analysis::analyzePacking(World(s)).state;
  EXPECT_TRUE(rest.settled);
  EXPECT_EQ(rest.warning, "");
  EXPECT_DOUBLE_EQ(rest.energyLimit, 1e-5);  // the [settle] defaults: the scene has none
  ParticleDef falling = particle(Vec3(0.02, 0, 0.05));
  falling.velocity = Vec3(0, 0, -1.0);
  s.particles.push_back(falling);
  const analysis::BedState moving = analysis::analyzePacking(World(s)).state;
  EXPECT_FALSE(moving.settled);
  EXPECT_NEAR(moving.touchingNothing, 0.5, 1e-12);
  EXPECT_NE(moving.warning.find("the bed was not at rest"), std::string::npos) << moving.warning;
  EXPECT_NE(moving.warning.find("50.0 % of the particles touch nothing"), std::string::npos) << moving.warning;
  // 1 m/s against sqrt(g d) = 0.31 m/s.
  EXPECT_NEAR(moving.speedRatio, 1.0 / std::sqrt(9.81 * 2 * r), 1e-9);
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

namespace cdem {
namespace {

// One layer of spheres on the floor is 1 d deep; the core leaves out 2 d at the bottom and
// 2 d below the top, so there is none, and the analysis says so with the numbers. A column
// of spheres in a vessel 1.5 d in radius is deep enough but too narrow (2 d at the wall).
TEST(PackingAnalysis, AShallowOrNarrowBedSaysWhyItHasNoCore) {
  const double r = 0.005;
  SceneDef s = vesselScene(0.06, sphere(r));
  for (int i = -3; i <= 3; ++i) s.particles.push_back(particle(Vec3(i * 2.5 * r, 0, r)));
  const analysis::PackingAnalysis a = analysis::analyzePacking(World(s));
  EXPECT_FALSE(a.coreMeasured);
  EXPECT_TRUE(std::isnan(a.coreSolidFraction));
  EXPECT_NE(a.coreReason.find("too shallow for a core"), std::string::npos) << a.coreReason;
  EXPECT_NE(a.coreReason.find("(1.00 d)"), std::string::npos) << a.coreReason;  // the bed's top
  EXPECT_NE(a.coreReason.find("2 d at the bottom and 2 d below the top"), std::string::npos) << a.coreReason;
  EXPECT_EQ(a.coreReason.find("narrow"), std::string::npos) << a.coreReason;
  // The radial profiles span the core's height: not measured, rather than a flat zero.
  EXPECT_FALSE(a.coreHeight());
  EXPECT_TRUE(a.radial.x.empty());
  EXPECT_TRUE(a.orderRadial.empty());
  EXPECT_FALSE(a.axial.x.empty());

  SceneDef column = vesselScene(3 * r, sphere(r));
  fillLattice(column, 2 * r, 3 * r, nullptr);
  ASSERT_EQ(column.particles.size(), 8u);  // the central column only
  const analysis::PackingAnalysis b = analysis::analyzePacking(World(column));
  EXPECT_FALSE(b.coreMeasured);
  EXPECT_TRUE(b.coreHeight());
  EXPECT_NE(b.coreReason.find("too narrow for a core"), std::string::npos) << b.coreReason;
  EXPECT_NE(b.coreReason.find("(1.50 d)"), std::string::npos) << b.coreReason;
  EXPECT_EQ(b.coreReason.find("shallow"), std::string::npos) << b.coreReason;
  // Eight grains reach no bin 20 times: the whole radial profile is marked sparse.
  ASSERT_FALSE(b.radial.sparse.empty());
  for (std::uint8_t f : b.radial.sparse) EXPECT_EQ(f, 1);
}

// Two shapes side by side: aligned cubes on a lattice, face to face (overlaps of 1 um; the
// rounded edges of diagonal neighbours stay apart), and spheres of random axes on a lattice,
// touching their neighbours, the bottom layer the floor. Per shape, the order must equal a
// brute force over each shape's particles from the orientations placed, the coordination
// the lattice neighbours (cubes) and the pairs closer than 2 r (spheres), and the cubes'
// cubatic order is 1 with P2 = (-1/2, -1/2, 1) against the vertical.
TEST(PackingAnalysis, MixedShapesGiveOrderAndCoordinationPerShape) {
  const double L = 0.01, r = 0.005, s = L - 1e-6, g = 2 * r - 1e-6;
  SceneDef scene = vesselScene(0.06, cube(L, -1.0));
  scene.shapes[0].name = "cube";
  ShapeDef ball = sphere(r);
  ball.name = "ball";
  scene.shapes.push_back(ball);
  Random rng(11);
  std::vector<Vec3> cubes, balls;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        ParticleDef c = particle(Vec3(-0.05 + i * s, -0.015 + j * s, 0.02 + k * s));
        c.shape = "cube";
        cubes.push_back(c.position);
        scene.particles.push_back(c);
        ParticleDef b = particle(Vec3(0.015 + i * g, -0.015 + j * g, r - 1e-6 + k * g), rng.rotation());
        b.shape = "ball";
        balls.push_back(b.position);
        scene.particles.push_back(b);
      }
  const World w(scene);
  const analysis::PackingAnalysis a = analysis::analyzePacking(w);
  ASSERT_EQ(a.byShape.size(), 2u);
  EXPECT_EQ(a.byShape[0].shape, "cube");
  EXPECT_EQ(a.byShape[1].shape, "ball");

  // Brute force, from the scene's own lists.
  for (std::size_t m = 0; m < 2; ++m) {
    const std::string name = m == 0 ? "cube" : "ball";
    const std::vector<Vec3>& xs = m == 0 ? cubes : balls;
    std::array<double, 3> p2v{}, p2w{};
    double cubatic = 0, contacts = 0;
    int n = 0;
    for (const ParticleDef& p : scene.particles) {
      if (p.shape != name) continue;
      const Mat3 axes = p.orientation.toRotationMatrix();
      const Vec3 radial = Vec3(p.position.x(), p.position.y(), 0).normalized();
      for (int k = 0; k < 3; ++k) {
        p2v[static_cast<std::size_t>(k)] += 1.5 * axes(2, k) * axes(2, k) - 0.5;
        const double c = radial.dot(axes.col(k));
        p2w[static_cast<std::size_t>(k)] += 1.5 * c * c - 0.5;
      }
      cubatic += (axes.array().pow(4).sum() - 1.8) / 1.2;
      for (const Vec3& y : xs) {
        const double dist = (y - p.position).norm();
        if (dist == 0) continue;
        // Cubes: face neighbours, one spacing apart; spheres: closer than 2 r.
        contacts += m == 0 ? (std::abs(dist - s) < 1e-9 ? 1 : 0) : (dist < 2 * r ? 1 : 0);
      }
      ++n;
    }
    const analysis::ShapeMeasures& got = a.byShape[m];
    ASSERT_EQ(got.particles, n);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(got.p2Vertical[k], p2v[k] / n, 1e-12) << name;
      EXPECT_NEAR(got.p2Wall[k], p2w[k] / n, 1e-12) << name;
    }
    EXPECT_NEAR(got.cubatic, cubatic / n, 1e-12) << name;
    EXPECT_NEAR(got.meanCoordination, contacts / n, 1e-12) << name;
  }
  // 2 x 4 x 4 face neighbours: 4 x 3 x 2 pairs along each of x and y, 16 along z; 2 x 64 / 32.
  EXPECT_NEAR(a.byShape[0].meanCoordination, 4.0, 1e-12);
  EXPECT_NEAR(a.byShape[0].cubatic, 1.0, 1e-12);
  EXPECT_NEAR(a.byShape[0].p2Vertical[0], -0.5, 1e-12);
  EXPECT_NEAR(a.byShape[0].p2Vertical[2], 1.0, 1e-12);
  EXPECT_NEAR(a.byShape[0].cubaticError, 0.0, 1e-12);  // every cube alike
  EXPECT_NEAR(a.byShape[1].meanCoordination, 4.0, 1e-12);
  EXPECT_NEAR(a.byShape[0].wallContactsPerParticle, 0.0, 1e-12);  // above the floor
  EXPECT_NEAR(a.byShape[1].wallContactsPerParticle, 0.5, 1e-12);  // the bottom layer
  // Random axes: P2 near 0 (spread 0.30 a particle), within 4 standard errors of 32.
  for (double v : a.byShape[1].p2Vertical) EXPECT_NEAR(v, 0.0, 4 * 0.30 / std::sqrt(32.0));
  EXPECT_GT(a.byShape[1].cubaticError, 0.0);
  // Overall is the mean over both.
  EXPECT_NEAR(a.meanCoordination, 4.0, 1e-12);
  EXPECT_NEAR(a.cubatic, 0.5 * (a.byShape[0].cubatic + a.byShape[1].cubatic), 1e-12);
}

// The sampled radial bins near the axis are thin cylinders that few grains reach. On the
// sphere lattice (8 layers of spacing d) with a core from 2.2 d to 5.8 d, the innermost bin
// (radius 0.1 d) is reached by the central column's four layers at 2.5 .. 5.5 d only (the
// next, 0.7 d from the core, and the next columns, 0.9 d from the bin, are beyond a radius),
// so it is marked; each horizontal slab of the axial profile meets a whole layer, so none is.
// Every bin's count must match a brute force over all spheres, and each order bin is
// marked exactly when it holds fewer than 10 centres.
TEST(PackingAnalysis, NearAxisBinsAreMarkedSparse) {
  const double r = 0.005, R = 0.06, d = 2 * r;
  SceneDef s = vesselScene(R, sphere(r));
  Random rng(5);
  fillLattice(s, d, R, &rng);
  analysis::PackingOptions o;
  o.bottomExclusion = o.topExclusion = 2.2;
  o.samples = 20000;
  const World w(s);
  const analysis::PackingAnalysis a = analysis::analyzePacking(w, o);
  ASSERT_TRUE(a.coreHeight());
  ASSERT_FALSE(a.radial.x.empty());
  EXPECT_EQ(a.radial.particles.back(), 4);
  EXPECT_EQ(a.radial.sparse.back(), 1);
  for (std::uint8_t f : a.axial.sparse) EXPECT_EQ(f, 0);

  // Brute force: a sphere reaches a ring when the ring's nearest point, found in 3D by
  // clamping the radius and the height, lies within r of its centre.
  const double bin = o.binWidth * a.meanDiameter;
  EXPECT_NEAR(a.meanDiameter, d, 1e-15);
  EXPECT_EQ(a.radial.x.size(), 60u);  // R / (0.1 d), no sliver from rounding
  std::size_t b = 0, marked = 0;
  for (; b < 60; ++b) {
    const double r1 = R - static_cast<double>(b) * bin, r0 = std::max(r1 - bin, 0.0);
    int reach = 0;
    for (const ParticleDef& p : s.particles) {
      const Vec3& x = p.position;
      const double rho = std::hypot(x.x(), x.y());
      const Vec3 out = rho > 0 ? Vec3(x.x() / rho, x.y() / rho, 0) : Vec3(1, 0, 0);
      const Vec3 nearest = std::clamp(rho, r0, r1) * out + std::clamp(x.z(), a.coreBottom, a.coreTop) * Vec3::UnitZ();
      reach += (nearest - x).norm() <= r ? 1 : 0;
    }
    ASSERT_LT(b, a.radial.particles.size());
    EXPECT_EQ(a.radial.particles[b], reach) << "bin " << b;
    EXPECT_EQ(a.radial.sparse[b], reach < o.minBinParticles ? 1 : 0);
    marked += a.radial.sparse[b];
    EXPECT_NEAR(a.radial.standardError[b],
                std::sqrt(a.radial.solidFraction[b] * (1 - a.radial.solidFraction[b]) / 2000), 1e-12);
  }
  EXPECT_GE(marked, 1u);
  EXPECT_LT(marked, b / 2);  // the thin cylinders near the axis, not the profile
  for (const analysis::OrderBin& ob : a.orderRadial) EXPECT_EQ(ob.sparse, ob.particles < o.minOrderBinParticles);
}

}  // namespace
}  // namespace cdem
