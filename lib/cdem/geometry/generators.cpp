#include "cdem/geometry/generators.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "cdem/geometry/convex_polyhedron.h"
#include "cdem/geometry/mass_properties.h"
#include "cdem/random.h"

namespace cdem::geometry {
namespace {

// ---------------------------------------------------------------------------------------
// Platform-independent randomness and elementary functions.
//
// std:: distributions are not specified bit for bit, and std::exp, std::log and std::cbrt
// need not be correctly rounded, so their last bits differ between C libraries. Everything
// the population depends on is therefore built here from operations that IEEE 754 defines
// exactly: +, -, *, /, sqrt, and the exact exponent manipulations frexp, ldexp and floor.
// The functions below are accurate to a few units in the last place, which is all the
// statistics need; what matters is that they give the same bits everywhere.

// The project's seeded generator (SplitMix64); uniform(-1, 1) is exact (2u - 1 needs no
// more than 53 bits), so the draws are the same bits everywhere.
using SplitMix64 = cdem::Random;

// ln 2 split so that k * kLn2Hi is exact for |k| < 2^20 (the low 21 bits of kLn2Hi are zero);
// kLn2Lo = ln 2 - kLn2Hi to double precision (the split used by fdlibm).
constexpr double kLn2Hi = 0x1.62e42fee00000p-1;
constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
constexpr double kInvLn2 = 0x1.71547652b82fep+0;
constexpr double kSqrtHalf = 0x1.6a09e667f3bcdp-1;

// 2 atanh(t) = ln((1 + t) / (1 - t)) = 2 (t + t^3/3 + t^5/5 + ...), for |t| <= 1/3. The term
// t^(2j+1)/(2j+1) is below 2^-53 t from j = 16 on when |t| = 1/3 (9^-16 / 33 = 2e-17), so the
// 18 terms j = 0..17 reach full precision; for smaller |t| the last terms round to nothing.
double twoAtanh(double t) {
  const double t2 = t * t;
  double p = 1.0 / 35.0;
  for (int j = 16; j >= 0; --j) p = 1.0 / (2 * j + 1) + t2 * p;
  return 2.0 * t * p;
}

// ln(1 + x) for x in [0, 1]: 1 + x = (1 + t) / (1 - t) with t = x / (2 + x) in [0, 1/3]. This
// keeps full relative precision for tiny x, where forming 1 + x would lose it.
double log1pSmall(double x) { return twoAtanh(x / (2.0 + x)); }

// ln x for finite x > 0: x = m 2^k with m in [sqrt(1/2), sqrt(2)), so that
// t = (m - 1) / (m + 1) has |t| <= 0.172 (m - 1 is exact by Sterbenz's lemma).
double logPortable(double x) {
  int k = 0;
  double m = std::frexp(x, &k);  // m in [1/2, 1)
  if (m < kSqrtHalf) {
    m *= 2.0;
    --k;
  }
  const double kd = static_cast<double>(k);
  return kd * kLn2Hi + (kd * kLn2Lo + twoAtanh((m - 1.0) / (m + 1.0)));
}

// e^x for |x| <= 700: x = k ln 2 + r with integer k and |r| <= ln(2)/2 = 0.347, e^x =
// 2^k e^r. The first omitted Taylor term of e^r, 0.347^17 / 17!, is 4e-23, far below 2^-53.
// The callers need |x| of order ten.
double expPortable(double x) {
  const double k = std::floor(x * kInvLn2 + 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  double p = 1.0;
  for (int j = 16; j >= 1; --j) p = 1.0 + p * r / j;
  return std::ldexp(p, static_cast<int>(k));
}

// Cube root of finite x > 0: x = m 2^(3q) with m in [1/2, 4), then Newton's iteration
// y <- (2 y + m / y^2) / 3 from y = 1. It converges for every positive start, from the first
// step on monotonically from above; the initial error is below 40 %, which ten quadratically
// convergent steps reduce far below rounding.
double cbrtPortable(double x) {
  int k = 0;
  double m = std::frexp(x, &k);
  const int shift = ((k % 3) + 3) % 3;
  m = std::ldexp(m, shift);
  k -= shift;
  double y = 1.0;
  for (int i = 0; i < 10; ++i) y = (2.0 * y + m / (y * y)) / 3.0;
  return std::ldexp(y, k / 3);
}

// A standard normal deviate by Marsaglia's polar method (Marsaglia and Bray, SIAM Review 6,
// 1964): for (u, v) uniform on the unit disc, s = u^2 + v^2, u sqrt(-2 ln s / s) is N(0, 1).
// Unlike Box-Muller it needs no sine or cosine. The second deviate, v sqrt(...), is dropped:
// it keeps every draw self-contained at negligible cost.
double standardNormal(SplitMix64& rng) {
  for (;;) {
    const double u = rng.uniform(-1.0, 1.0);
    const double v = rng.uniform(-1.0, 1.0);
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * logPortable(s) / s);
  }
}

// A log-normal deviate with mean `mean` and relative spread c = std / mean:
// X = mean * exp(sigma Z - sigma^2 / 2) with Z ~ N(0, 1). Since E[exp(a Z)] = exp(a^2 / 2),
//   E[X]   = mean * exp(-sigma^2/2) * exp(sigma^2/2)  = mean,
//   E[X^2] = mean^2 * exp(-sigma^2) * exp(2 sigma^2) = mean^2 exp(sigma^2),
// so (std / mean)^2 = exp(sigma^2) - 1 = c^2, i.e. sigma^2 = ln(1 + c^2). (This is the
// textbook mu = ln(mean) - sigma^2 / 2 without forming ln(mean).) The deviate Z is drawn even
// for c = 0, so that a spread changes no other draw; c = 0 returns `mean` exactly.
double logNormal(SplitMix64& rng, double mean, double spread) {
  const double z = standardNormal(rng);
  if (spread == 0.0) return mean;
  const double sigma2 = log1pSmall(spread * spread);
  return mean * expPortable(std::sqrt(sigma2) * z - 0.5 * sigma2);
}

// A point at a distance uniform in [kShellInnerRadius, 1] from the origin, in a uniformly
// distributed direction (rejection from the cube [-1, 1)^3 to the unit ball, then projection
// to the sphere; the tiny inner ball is rejected too so the projection is well conditioned).
Vec3 shellPoint(SplitMix64& rng) {
  for (;;) {
    // One statement per draw: the evaluation order of constructor arguments is unspecified
    // (GCC and Clang differ), so Vec3(draw(), draw(), draw()) would not be portable.
    const double x = rng.uniform(-1.0, 1.0);
    const double y = rng.uniform(-1.0, 1.0);
    const double z = rng.uniform(-1.0, 1.0);
    const Vec3 p(x, y, z);
    const double r2 = p.x() * p.x() + p.y() * p.y() + p.z() * p.z();
    if (r2 > 1e-6 && r2 < 1.0) {
      const double radius = kShellInnerRadius + (1.0 - kShellInnerRadius) * rng.uniform();
      return (radius / std::sqrt(r2)) * p;
    }
  }
}

Vec3 extents(const std::vector<Vec3>& points) {
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi - lo;
}

void validate(const PopulationParams& p) {
  const std::string where = "random convex population: ";
  if (p.count < 1) throw Error(where + "count must be >= 1, got " + std::to_string(p.count));
  if (p.vertices < 8)
    throw Error(where + "vertices (points per grain) must be >= 8, got " +
                std::to_string(p.vertices));
  if (!std::isfinite(p.sizeMean) || !(p.sizeMean > 0.0))
    throw Error(where + "size mean must be a finite number > 0 (m), got " + formatNumber(p.sizeMean));
  const auto aspect = [&](const char* name, double mean) {
    if (!(mean > 0.0 && mean <= 1.0))
      throw Error(where + name + " mean must be in (0, 1], got " + formatNumber(mean));
  };
  aspect("elongation", p.elongationMean);
  aspect("flatness", p.flatnessMean);
  const auto spread = [&](const char* name, double s) {
    if (!(s >= 0.0 && s <= 1.0))
      throw Error(where + name + " spread (std / mean) must be in [0, 1], got " + formatNumber(s));
  };
  spread("size", p.sizeSpread);
  spread("elongation", p.elongationSpread);
  spread("flatness", p.flatnessSpread);
}

// The output meets its targets to this relative tolerance; a few hundred times the rounding
// error of a hull volume, which sums some 50 tetrahedra.
constexpr double kTargetTolerance = 1e-13;
constexpr int kMaxRescales = 5;

// One grain of equivalent diameter 1 with extents along x, y, z proportional to
// (1, elongation, elongation * flatness) and its centroid at the origin, as hull vertices.
std::vector<Vec3> unitGrain(SplitMix64& rng, int pointCount, double elongation,
                            double flatness, int index) {
  std::vector<Vec3> points(static_cast<std::size_t>(pointCount));
  for (Vec3& p : points) p = shellPoint(rng);

  // Affine maps commute with taking the hull, so scaling the points first only makes sure
  // the hull's tolerances act on the final proportions.
  const Vec3 target(1.0, elongation, elongation * flatness);
  const Vec3 ext0 = extents(points);
  for (Vec3& p : points) p = p.cwiseProduct(target).cwiseQuotient(ext0);

  // The extremes along x, y, z are hull vertices, so the hull's extents are those of its
  // vertices and scale exactly with them; the volume scales with the product of the axis
  // factors. One rescale therefore hits both targets up to rounding; the loop confirms it on
  // the rebuilt hull and repeats if rounding (or a tolerance decision of the hull) moved it.
  const double unitVolume = kPi / 6.0;  // sphere of diameter 1
  std::vector<Vec3> vs = std::move(points);
  for (int round = 0;; ++round) {
    const ConvexPolyhedron hull = ConvexPolyhedron::fromPoints(vs);
    vs = hull.vertices();
    const MassProperties mp = massProperties(hull);
    const Vec3 ext = extents(vs);
    const double volumeError = std::abs(mp.volume / unitVolume - 1.0);
    const double elongationError = std::abs(ext.y() / ext.x() / elongation - 1.0);
    const double flatnessError = std::abs(ext.z() / ext.y() / flatness - 1.0);
    // Round 0 always rescales, which also moves the centroid to the origin.
    if (round > 0 && volumeError <= 3.0 * kTargetTolerance &&
        elongationError <= kTargetTolerance && flatnessError <= kTargetTolerance)
      return vs;
    if (round == kMaxRescales)
      throw Error("random convex population: grain " + std::to_string(index) +
                  " did not reach its target size and aspect ratios (relative errors " +
                  formatNumber(volumeError / 3.0) + ", " + formatNumber(elongationError) + ", " +
                  formatNumber(flatnessError) + ")");
    const Vec3 axis(1.0, elongation * ext.x() / ext.y(),
                    elongation * flatness * ext.x() / ext.z());
    const double uniform = cbrtPortable(unitVolume / (mp.volume * axis.x() * axis.y() * axis.z()));
    for (Vec3& v : vs) v = uniform * axis.cwiseProduct(v - mp.centroid);
  }
}

}  // namespace

std::vector<Vec3> tetrahedronVertices(double baseEdge, double heightRatio, double eccentricity) {
  if (!std::isfinite(baseEdge) || !(baseEdge > 0.0))
    throw Error("tetrahedron: base edge must be a finite number > 0 (m), got " + formatNumber(baseEdge));
  if (!std::isfinite(heightRatio) || !(heightRatio > 0.0))
    throw Error("tetrahedron: height ratio must be a finite number > 0, got " + formatNumber(heightRatio));
  if (!std::isfinite(eccentricity) || !(eccentricity >= 0.0))
    throw Error("tetrahedron: eccentricity must be a finite number >= 0, got " +
                formatNumber(eccentricity));
  // Base vertices on the circle of the circumradius R = a / sqrt(3) at angles 0, 120 and 240
  // degrees: (R, 0), (-R/2, +-a/2). The regular tetrahedron's height is sqrt(2/3) a, since the
  // apex above the centroid is at distance a from every base vertex: h^2 = a^2 - R^2.
  const double a = baseEdge;
  const double circumradius = a / std::sqrt(3.0);
  const double height = heightRatio * std::sqrt(2.0 / 3.0) * a;
  return {Vec3(circumradius, 0.0, 0.0), Vec3(-0.5 * circumradius, 0.5 * a, 0.0),
          Vec3(-0.5 * circumradius, -0.5 * a, 0.0),
          Vec3(eccentricity * circumradius, 0.0, height)};
}

std::vector<std::vector<Vec3>> randomConvexPopulation(const PopulationParams& params) {
  validate(params);
  SplitMix64 rng(params.seed);
  std::vector<std::vector<Vec3>> grains;
  grains.reserve(static_cast<std::size_t>(params.count));
  for (int i = 0; i < params.count; ++i) {
    // The draws come in a fixed order and their number does not depend on the means or
    // spreads, so changing those leaves every grain's random points unchanged.
    const double size = logNormal(rng, params.sizeMean, params.sizeSpread);
    const double elongation = std::clamp(
        logNormal(rng, params.elongationMean, params.elongationSpread), kMinAspectRatio, 1.0);
    const double flatness = std::clamp(
        logNormal(rng, params.flatnessMean, params.flatnessSpread), kMinAspectRatio, 1.0);
    if (!std::isfinite(size) || !(size > 0.0))
      throw Error("random convex population: grain " + std::to_string(i) + " drew size " +
                  formatNumber(size) + " m, outside the range of doubles; choose a size mean nearer 1");
    std::vector<Vec3> grain = unitGrain(rng, params.vertices, elongation, flatness, i);
    for (Vec3& v : grain) v *= size;
    grains.push_back(std::move(grain));
  }
  return grains;
}

namespace {
void checkFacets(int facets, bool sizesPositive) {
  if (facets < 6)
    throw Error("facets must be at least 6 (or 0 for the analytic shape), got " + std::to_string(facets));
  if (!sizesPositive) throw Error("sizes must be finite and > 0 (m)");
}
}  // namespace

std::vector<Vec3> ellipsoidPolyhedronVertices(const Vec3& a, int facets) {
  checkFacets(facets, a.allFinite() && a.minCoeff() > 0);
  std::vector<Vec3> out{Vec3(0, 0, a.z()), Vec3(0, 0, -a.z())};
  const int rings = facets / 2 - 1;
  for (int i = 1; i <= rings; ++i) {
    const double theta = kPi * i / (rings + 1);  // polar angle
    for (int j = 0; j < facets; ++j) {
      const double phi = 2 * kPi * j / facets;
      out.emplace_back(a.x() * std::sin(theta) * std::cos(phi), a.y() * std::sin(theta) * std::sin(phi),
                       a.z() * std::cos(theta));
    }
  }
  return out;
}

std::vector<Vec3> cylinderPrismVertices(double diameter, double length, int facets) {
  checkFacets(facets, std::isfinite(diameter) && std::isfinite(length) && diameter > 0 && length > 0);
  std::vector<Vec3> out;
  for (int j = 0; j < facets; ++j) {
    const double phi = 2 * kPi * j / facets;
    for (double z : {-0.5 * length, 0.5 * length})
      out.emplace_back(0.5 * diameter * std::cos(phi), 0.5 * diameter * std::sin(phi), z);
  }
  return out;
}

}  // namespace cdem::geometry
