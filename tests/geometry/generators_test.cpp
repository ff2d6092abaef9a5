// Shape generators: the tetrahedron family against its closed forms, and random convex
// populations against the requested distributions, exact targets and determinism.
#include "cdem/geometry/generators.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "cdem/geometry/convex_polyhedron.h"
#include "cdem/geometry/mass_properties.h"

#include "support/helpers.h"

namespace cdem::geometry {
namespace {

using namespace cdem::test;

// ---------------------------------------------------------------------------------------
// Tetrahedron family

TEST(TetrahedronFamily, RegularHasSixEqualEdges) {
  const double a = 0.37;
  const std::vector<Vec3> v = tetrahedronVertices(a, 1.0, 0.0);
  ASSERT_EQ(v.size(), 4u);
  // Each edge length comes from a handful of rounded operations (sqrt(3), sqrt(2/3), a
  // difference, a norm): a few units of 2^-53, well inside 1e-14.
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      EXPECT_NEAR((v[i] - v[j]).norm() / a, 1.0, 1e-14) << "edge " << i << "-" << j;
}

TEST(TetrahedronFamily, BaseAndApexWhereDocumented) {
  const double a = 2.0e-3, ratio = 1.7, ecc = 0.6;
  const std::vector<Vec3> v = tetrahedronVertices(a, ratio, ecc);
  const double circumradius = a / std::sqrt(3.0);
  const Vec3 centroid = (v[0] + v[1] + v[2]) / 3.0;
  EXPECT_NEAR(centroid.norm(), 0.0, 1e-15 * a);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(v[i].z(), 0.0);
    EXPECT_NEAR(v[i].norm(), circumradius, 1e-15 * a);
  }
  // Counter-clockwise seen from +z.
  EXPECT_GT((v[1] - v[0]).cross(v[2] - v[0]).z(), 0.0);
  // Apex: height ratio * sqrt(2/3) a, projection at ecc * R towards vertex 0.
  EXPECT_NEAR(v[3].z(), ratio * std::sqrt(2.0 / 3.0) * a, 1e-15 * a);
  const Vec3 offset(v[3].x(), v[3].y(), 0.0);
  EXPECT_NEAR(offset.norm(), ecc * circumradius, 1e-15 * a);
  EXPECT_NEAR(offset.normalized().dot(v[0].normalized()), 1.0, 1e-15);
}

TEST(TetrahedronFamily, VolumeIsBaseAreaTimesHeightOverThree) {
  // A shear parallel to the base (moving the apex) preserves volume: V = A h / 3 for every
  // eccentricity, with A = sqrt(3)/4 a^2. The hull volume sums four signed tetrahedra, a few
  // dozen roundings of relative size 2^-53: 1e-14 is well above that and far below any
  // modelling error.
  const double a = 3.0e-3;
  for (double ratio : {0.2, 1.0, 2.5})
    for (double ecc : {0.0, 0.3, 1.0, 1.8}) {
      const double h = ratio * std::sqrt(2.0 / 3.0) * a;
      const double expected = std::sqrt(3.0) / 4.0 * a * a * h / 3.0;
      const MassProperties m =
          massProperties(ConvexPolyhedron::fromPoints(tetrahedronVertices(a, ratio, ecc)));
      EXPECT_NEAR(m.volume / expected, 1.0, 1e-14) << "ratio " << ratio << " ecc " << ecc;
    }
}

TEST(TetrahedronFamily, InvalidInputsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::string edge = "base edge must be a finite number > 0";
  const std::string height = "height ratio must be a finite number > 0";
  const std::string ecc = "eccentricity must be a finite number >= 0";
  expectThrowsWith([] { tetrahedronVertices(0.0, 1.0, 0.0); }, edge);
  expectThrowsWith([] { tetrahedronVertices(-1.0, 1.0, 0.0); }, edge);
  expectThrowsWith([&] { tetrahedronVertices(nan, 1.0, 0.0); }, edge);
  expectThrowsWith([&] { tetrahedronVertices(inf, 1.0, 0.0); }, edge);
  expectThrowsWith([] { tetrahedronVertices(1.0, 0.0, 0.0); }, height);
  expectThrowsWith([] { tetrahedronVertices(1.0, -0.5, 0.0); }, height);
  expectThrowsWith([&] { tetrahedronVertices(1.0, nan, 0.0); }, height);
  expectThrowsWith([&] { tetrahedronVertices(1.0, inf, 0.0); }, height);
  expectThrowsWith([] { tetrahedronVertices(1.0, 1.0, -0.1); }, ecc);
  expectThrowsWith([&] { tetrahedronVertices(1.0, 1.0, nan); }, ecc);
  expectThrowsWith([&] { tetrahedronVertices(1.0, 1.0, inf); }, ecc);
  EXPECT_NO_THROW(tetrahedronVertices(1.0, 1e-3, 5.0));
}

// ---------------------------------------------------------------------------------------
// Random populations

// What a grain is measured by: the equivalent-volume diameter of its hull and the hull's
// extents along x, y, z (as documented in generators.h).
struct Measured {
  double size = 0.0, elongation = 0.0, flatness = 0.0;
  Vec3 centroid = Vec3::Zero();
  std::size_t hullVertices = 0;
};

Measured measure(const std::vector<Vec3>& grain) {
  const ConvexPolyhedron hull = ConvexPolyhedron::fromPoints(grain);
  const MassProperties m = massProperties(hull);
  Vec3 lo = hull.vertices()[0], hi = lo;
  for (const Vec3& v : hull.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Vec3 ext = hi - lo;
  Measured out;
  out.size = std::cbrt(6.0 * m.volume / kPi);
  out.elongation = ext.y() / ext.x();
  out.flatness = ext.z() / ext.y();
  out.centroid = m.centroid;
  out.hullVertices = hull.vertices().size();
  return out;
}

// Sample mean and relative spread (sample standard deviation with n - 1, over the mean).
struct Sample {
  double mean = 0.0, spread = 0.0;
};

Sample sample(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  double sum = 0.0;
  for (double v : x) sum += v;
  const double mean = sum / n;
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return {mean, std::sqrt(ss / (n - 1.0)) / mean};
}

// Standard error of ln(s / xbar), the log of the sample relative spread, for n log-normal
// values with relative spread c. With w = 1 + c^2 the log-normal has skewness
// g1 = (w + 2) sqrt(w - 1) and excess kurtosis g2 = w^4 + 2 w^3 + 3 w^2 - 6. To first order
// (delta method): Var(s^2) = sigma^4 (2 + g2) / n, so Var(ln s) = (2 + g2) / (4 n);
// Var(ln xbar) = c^2 / n; Cov(ln s, ln xbar) = Cov(s^2, xbar) / (2 sigma^2 mean) = g1 c / (2 n).
// Hence Var(ln(s / xbar)) = [(2 + g2) / 4 + c^2 - g1 c] / n. For c = 0.2 and n = 400 this
// is 0.038, i.e. the measured spread scatters by about 4 % of itself.
double spreadStandardError(double c, int n) {
  const double w = 1.0 + c * c;
  const double g1 = (w + 2.0) * std::sqrt(w - 1.0);
  const double g2 = w * w * w * w + 2.0 * w * w * w + 3.0 * w * w - 6.0;
  return std::sqrt(((2.0 + g2) / 4.0 + c * c - g1 * c) / n);
}

// The measured mean must lie within 4 standard errors (c mean / sqrt(n)) of the requested
// one and the log of the measured relative spread within 4 of its standard errors of the log
// of the requested one: a correct generator fails either check for a given seed with a
// probability of about 6e-5.
void expectMatchesLogNormal(const std::vector<double>& x, double mean, double spread,
                            const std::string& what) {
  const int n = static_cast<int>(x.size());
  const Sample s = sample(x);
  EXPECT_NEAR(s.mean, mean, 4.0 * spread * mean / std::sqrt(static_cast<double>(n))) << what;
  EXPECT_NEAR(std::log(s.spread / spread), 0.0, 4.0 * spreadStandardError(spread, n)) << what;
}

PopulationParams baseParams() {
  PopulationParams p;
  p.count = 20;
  p.sizeMean = 2.0e-3;
  p.sizeSpread = 0.2;
  p.elongationMean = 0.6;
  p.elongationSpread = 0.15;
  p.flatnessMean = 0.5;
  p.flatnessSpread = 0.2;
  p.vertices = 24;
  p.seed = 12345;
  return p;
}

TEST(Generators, PopulationMatchesRequestedDistributions) {
  // Aspect means well below 1 so that clamping at 1 is negligible: ln(1 / 0.6) is 3.5 of the
  // log-normal's sigma = 0.149 above its median for the elongation (tail 2e-4) and ln(1 / 0.5)
  // is 3.6 sigma for the flatness, so of 400 grains about 0.1 are clamped; the clamp at 0.05
  // is more than 10 sigma away.
  PopulationParams p = baseParams();
  p.count = 400;
  const auto grains = randomConvexPopulation(p);
  ASSERT_EQ(grains.size(), 400u);
  std::vector<double> size, elongation, flatness;
  for (const auto& g : grains) {
    const Measured m = measure(g);
    size.push_back(m.size);
    elongation.push_back(m.elongation);
    flatness.push_back(m.flatness);
  }
  expectMatchesLogNormal(size, p.sizeMean, p.sizeSpread, "size");
  expectMatchesLogNormal(elongation, p.elongationMean, p.elongationSpread, "elongation");
  expectMatchesLogNormal(flatness, p.flatnessMean, p.flatnessSpread, "flatness");
}

TEST(Generators, ZeroSpreadGivesExactTargets) {
  // The generator meets its targets on its own hull to 1e-13; scaling by the size adds one
  // rounding per coordinate and the measurement here (a fresh hull, std::cbrt) a few more.
  PopulationParams p = baseParams();
  p.count = 50;
  p.sizeMean = 3.0e-3;
  p.elongationMean = 0.7;
  p.flatnessMean = 0.4;
  p.sizeSpread = p.elongationSpread = p.flatnessSpread = 0.0;
  for (const auto& g : randomConvexPopulation(p)) {
    const Measured m = measure(g);
    EXPECT_NEAR(m.size / p.sizeMean, 1.0, 1e-12);
    EXPECT_NEAR(m.elongation / p.elongationMean, 1.0, 1e-12);
    EXPECT_NEAR(m.flatness / p.flatnessMean, 1.0, 1e-12);
    EXPECT_NEAR(m.centroid.norm(), 0.0, 1e-12 * p.sizeMean);
  }
}

TEST(Generators, GrainsAreConvexUniqueHullVertexSets) {
  PopulationParams p = baseParams();
  p.count = 200;
  p.vertices = 8;  // the fewest allowed, the most likely to give degenerate hulls
  const auto grains = randomConvexPopulation(p);
  for (std::size_t i = 0; i < grains.size(); ++i) {
    ASSERT_GE(grains[i].size(), 4u);
    ASSERT_LE(grains[i].size(), 8u);
    // Every returned point is a vertex of the hull of the set (fromPoints would throw for a
    // non-convex or degenerate set and drop interior points).
    EXPECT_EQ(measure(grains[i]).hullVertices, grains[i].size()) << "grain " << i;
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(grains[i], grains[j]) << i << " = " << j;
  }
}

TEST(Generators, AspectRatiosAreClampedAndOrdered) {
  // Mean 1 with spread 0.5 puts about half the draws above 1: those are clamped to exactly 1.
  PopulationParams p = baseParams();
  p.count = 100;
  p.elongationMean = 1.0;
  p.elongationSpread = 0.5;
  p.flatnessMean = 0.06;
  p.flatnessSpread = 1.0;
  int clampedHigh = 0, clampedLow = 0;
  for (const auto& g : randomConvexPopulation(p)) {
    const Measured m = measure(g);
    EXPECT_LE(m.elongation, 1.0 + 1e-12);
    EXPECT_GE(m.flatness, kMinAspectRatio * (1.0 - 1e-12));
    if (std::abs(m.elongation - 1.0) < 1e-12) ++clampedHigh;
    if (std::abs(m.flatness / kMinAspectRatio - 1.0) < 1e-12) ++clampedLow;
  }
  EXPECT_GT(clampedHigh, 20);
  EXPECT_GT(clampedLow, 20);
}

TEST(Generators, SameSeedSameOutputDifferentSeedDifferent) {
  const PopulationParams p = baseParams();
  const auto a = randomConvexPopulation(p);
  const auto b = randomConvexPopulation(p);
  EXPECT_EQ(a, b);  // bit for bit: Eigen's == compares every coordinate exactly
  PopulationParams q = p;
  q.seed = p.seed + 1;
  const auto c = randomConvexPopulation(q);
  ASSERT_EQ(c.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NE(a[i], c[i]) << "grain " << i;
}

TEST(Generators, SmallerPopulationIsPrefix) {
  PopulationParams p = baseParams();
  const auto all = randomConvexPopulation(p);
  p.count = 5;
  const auto first = randomConvexPopulation(p);
  ASSERT_EQ(first.size(), 5u);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i], all[i]) << "grain " << i;
}

TEST(Generators, SpreadsDoNotChangeTheRandomPoints) {
  // Only the size spread differs: the unit-size grains are bit-identical, so each grain of
  // one population is the other's times a factor, up to one rounding per coordinate.
  PopulationParams p = baseParams();
  p.elongationSpread = p.flatnessSpread = 0.0;
  p.sizeSpread = 0.0;
  const auto fixed = randomConvexPopulation(p);
  p.sizeSpread = 0.3;
  const auto varied = randomConvexPopulation(p);
  ASSERT_EQ(fixed.size(), varied.size());
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    ASSERT_EQ(fixed[i].size(), varied[i].size());
    const double factor = measure(varied[i]).size / measure(fixed[i]).size;
    for (std::size_t k = 0; k < fixed[i].size(); ++k)
      EXPECT_LE((varied[i][k] - factor * fixed[i][k]).norm(), 1e-12 * factor * p.sizeMean)
          << "grain " << i << " vertex " << k;
  }
}

// FNV-1a over the bit patterns of every coordinate.
std::uint64_t fingerprint(const std::vector<std::vector<Vec3>>& grains) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const auto& g : grains)
    for (const Vec3& v : g)
      for (int k = 0; k < 3; ++k) {
        std::uint64_t bits = 0;
        const double x = v[k];
        std::memcpy(&bits, &x, sizeof bits);
        for (int byte = 0; byte < 8; ++byte) {
          h ^= (bits >> (8 * byte)) & 0xffu;
          h *= 0x100000001b3ull;
        }
      }
  return h;
}

TEST(Generators, OutputIsPinned) {
  // The population for given parameters is part of the contract (scenes name a seed and
  // expect the same grains everywhere). This fingerprint was recorded on x86-64 and is the
  // same with GCC and Clang at -O0 to -O3; a different value on another platform or compiler
  // breaks the cross-platform promise (look for fused multiply-adds first, see generators.h),
  // and a deliberate change of the algorithm, the hull or the volume integration must update
  // it.
  EXPECT_EQ(fingerprint(randomConvexPopulation(baseParams())), 0xdbff56427589e424ull);
}

TEST(Generators, InvalidParametersThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto with = [](const std::function<void(PopulationParams&)>& change) {
    PopulationParams p = baseParams();
    change(p);
    return [p] { randomConvexPopulation(p); };
  };
  expectThrowsWith(with([](PopulationParams& p) { p.count = 0; }), "count must be >= 1");
  expectThrowsWith(with([](PopulationParams& p) { p.vertices = 7; }), "vertices");
  expectThrowsWith(with([](PopulationParams& p) { p.sizeMean = 0.0; }),
                   "size mean must be a finite number > 0");
  expectThrowsWith(with([&](PopulationParams& p) { p.sizeMean = nan; }),
                   "size mean must be a finite number > 0");
  expectThrowsWith(with([](PopulationParams& p) { p.elongationMean = 1.1; }),
                   "elongation mean must be in (0, 1]");
  expectThrowsWith(with([](PopulationParams& p) { p.flatnessMean = 0.0; }),
                   "flatness mean must be in (0, 1]");
  expectThrowsWith(with([](PopulationParams& p) { p.sizeSpread = -0.1; }),
                   "size spread (std / mean) must be in [0, 1]");
  expectThrowsWith(with([](PopulationParams& p) { p.elongationSpread = 1.5; }),
                   "elongation spread");
  expectThrowsWith(with([&](PopulationParams& p) { p.flatnessSpread = nan; }),
                   "flatness spread");
}

}  // namespace
}  // namespace cdem::geometry

namespace cdem::geometry {
namespace {

TEST(PolyhedralVersions, PrismAndEllipsoidHullsHaveTheInscribedVolumes) {
  // Regular n-gon prism inscribed in a cylinder of radius R, length L:
  // V = (n/2) sin(2 pi/n) R^2 L, exactly.
  for (int n : {6, 16, 64}) {
    const ConvexPolyhedron prism = ConvexPolyhedron::fromPoints(cylinderPrismVertices(0.004, 0.003, n));
    const double expected = 0.5 * n * std::sin(2 * kPi / n) * 0.002 * 0.002 * 0.003;
    EXPECT_NEAR(massProperties(prism).volume, expected, 1e-12 * expected) << n;
    EXPECT_EQ(prism.faces().size(), static_cast<std::size_t>(n + 2)) << n;
  }
  // The inscribed ellipsoid polyhedron approaches 4/3 pi abc from below, with an error
  // falling as 1/n^2 (the chord error of each facet).
  const Vec3 a(0.003, 0.002, 0.001);
  const double exact = 4.0 / 3.0 * kPi * a.prod();
  double previous = 1;
  for (int n : {8, 16, 32, 64}) {
    const double v = massProperties(ConvexPolyhedron::fromPoints(ellipsoidPolyhedronVertices(a, n))).volume;
    const double err = 1 - v / exact;
    EXPECT_GT(err, 0) << n;
    if (n > 8) {
      EXPECT_NEAR(previous / err, 4.0, 0.8) << n;
    }
    previous = err;
  }
  EXPECT_THROW(cylinderPrismVertices(0.004, 0.003, 5), Error);
  EXPECT_THROW(ellipsoidPolyhedronVertices(a, 4), Error);
}

}  // namespace
}  // namespace cdem::geometry
