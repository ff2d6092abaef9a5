// Rounded ellipsoids and cylinders: mass properties against closed forms, Steiner's formula,
// independent integrations and Monte Carlo; support functions and meshes against the surface
// described independently (parametrically and by point distances); the makers' fields and
// input checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cdem/geometry/curved_mass.h"
#include "cdem/geometry/shape.h"
#include "cdem/geometry/surface_mesh.h"

#include "support/helpers.h"

namespace cdem::geometry {
namespace {

using namespace cdem::test;

// Distance from q to the solid ellipsoid with semi-axes a.
double ellipsoidDistance(const Vec3& a, const Vec3& q) {
  return (q - geometry::closestPointOnEllipsoid(a, q)).norm();
}

// Distance from q to the solid cylinder of radius a and half-length h about z.
double cylinderDistance(double a, double h, const Vec3& q) {
  return std::hypot(std::max(std::hypot(q.x(), q.y()) - a, 0.0),
                    std::max(std::abs(q.z()) - h, 0.0));
}

// Gauss-Legendre rule on [-1, 1] (Newton on the three-term recurrence), for the test's own
// integrations.
void gaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(static_cast<std::size_t>(n), 0);
  w.assign(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p = 1, q = 0;
      for (int j = 1; j <= n; ++j) {
        const double next = ((2 * j - 1) * z * p - (j - 1) * q) / j;
        q = p;
        p = next;
      }
      dp = n * (z * p - q) / (z * z - 1);
      const double dz = p / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[static_cast<std::size_t>(i)] = z;
    w[static_cast<std::size_t>(i)] = 2 / ((1 - z * z) * dp * dp);
  }
}

// Integrals over the core ellipsoid's surface, parametrised by z = cos(theta) (Gauss-Legendre)
// and the azimuth (trapezoid, spectral for periodic integrands): the point y, its unit normal
// n, the mean and Gauss curvatures H, K, and the area element. For x^2/a^2 + ... = 1 with
// h = 1 / |(x/a^2, y/b^2, z/c^2)| (the distance of the tangent plane from the centre),
// K = h^4 / (a b c)^2 and H = h^3 (a^2 + b^2 + c^2 - |y|^2) / (2 (a b c)^2); the area element
// is sqrt(b^2 c^2 s^2 cos^2 phi + a^2 c^2 s^2 sin^2 phi + a^2 b^2 z^2) dz dphi, s^2 = 1 - z^2.
// All smooth in (z, phi).
void overEllipsoidSurface(
    const Vec3& a, int n,
    const std::function<void(const Vec3& y, const Vec3& nrm, double H, double K, double dA)>& f) {
  std::vector<double> zs, ws;
  gaussLegendre(n, zs, ws);
  const int m = 2 * n;
  const double abc2 = std::pow(a.x() * a.y() * a.z(), 2);
  for (std::size_t i = 0; i < zs.size(); ++i) {
    const double z = zs[i], s = std::sqrt(1 - z * z);
    for (int j = 0; j < m; ++j) {
      const double phi = 2 * kPi * j / m, c = std::cos(phi), sn = std::sin(phi);
      const Vec3 y(a.x() * s * c, a.y() * s * sn, a.z() * z);
      const Vec3 g(y.x() / (a.x() * a.x()), y.y() / (a.y() * a.y()), y.z() / (a.z() * a.z()));
      const double h = 1 / g.norm();
      const double K = std::pow(h, 4) / abc2;
      const double H = std::pow(h, 3) * (a.squaredNorm() - y.squaredNorm()) / (2 * abc2);
      const double dA =
          std::sqrt(std::pow(a.y() * a.z() * s * c, 2) + std::pow(a.x() * a.z() * s * sn, 2) +
                    std::pow(a.x() * a.y() * z, 2)) *
          ws[i] * (2 * kPi / m);
      f(y, g * h, H, K, dA);
    }
  }
}

struct Rounded {
  Vec3 core;
  double r;
};
const Rounded kEllipsoids[] = {{Vec3(0.5, 0.35, 0.25), 0.05},      // rounding a fifth of c
                               {Vec3(1.0, 0.2, 0.2), 0.01},        // prolate 5 : 1
                               {Vec3(1.0, 1.0, 0.2), 0.02},        // oblate
                               {Vec3(0.3, 0.3, 0.3), 0.05},        // a sphere: (R + r) closed form
                               {Vec3(0.02, 0.013, 0.011), 2e-4}};  // grain-sized

TEST(CurvedMass, EllipsoidWithoutRoundingIsTheClosedForm) {
  for (const Vec3& a : {Vec3(1, 1, 1), Vec3(1, 0.5, 0.2), Vec3(0.3, 1.5, 0.7), Vec3(1, 0.2, 0.2),
                        Vec3(1, 1, 0.2), Vec3(2e-3, 1e-3, 3e-3)}) {
    double change = 1;
    const MassProperties mp = roundedEllipsoidMassProperties(a, 0.0, &change);
    const double V = 4.0 / 3.0 * kPi * a.prod();
    EXPECT_NEAR(mp.volume, V, 1e-10 * V);
    const Vec3 I(V * (a.y() * a.y() + a.z() * a.z()) / 5, V * (a.x() * a.x() + a.z() * a.z()) / 5,
                 V * (a.x() * a.x() + a.y() * a.y()) / 5);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.inertia(k, k), I[k], 1e-10 * I[k]);
    EXPECT_EQ((mp.inertia - Mat3(mp.inertia.diagonal().asDiagonal())).norm(), 0.0);
    EXPECT_EQ(mp.centroid.norm(), 0.0);
    EXPECT_LT(change, 1e-10);
  }
}

TEST(CurvedMass, RoundedEllipsoidVolumeIsSteinersFormula) {
  // V(E + rB) = V + S r + M r^2 + 4/3 pi r^3, with the core's area S and integrated mean
  // curvature M from the surface integration above (Gauss-Legendre in z; doubling its 200
  // nodes changes S and M by less than 3e-13 for these shapes).
  for (const Rounded& e : kEllipsoids) {
    double S = 0, M = 0;
    overEllipsoidSurface(e.core, 200, [&](const Vec3&, const Vec3&, double H, double, double dA) {
      S += dA;
      M += H * dA;
    });
    const double r = e.r;
    const double steiner =
        4.0 / 3.0 * kPi * e.core.prod() + S * r + M * r * r + 4.0 / 3.0 * kPi * r * r * r;
    const MassProperties mp = roundedEllipsoidMassProperties(e.core, r);
    EXPECT_NEAR(mp.volume, steiner, 1e-10 * steiner) << e.core.transpose();
  }
}

TEST(CurvedMass, RoundedEllipsoidMomentsMatchTheShellIntegral) {
  // The shell between the core and the rounded surface is swept by y + s n, 0 <= s <= r, with
  // volume element (1 + 2 H s + K s^2) ds dA. So int x_i^2 over the body is the ellipsoid's
  // closed form plus int dA int_0^r (y_i + s n_i)^2 (1 + 2 H s + K s^2) ds, a polynomial in s
  // integrated exactly: independent of the radial-function quadrature.
  for (const Rounded& e : kEllipsoids) {
    const Vec3& a = e.core;
    const double r = e.r, V0 = 4.0 / 3.0 * kPi * a.prod();
    Vec3 second = V0 / 5 * a.cwiseProduct(a);  // int x_i^2 over the core
    double volume = V0;
    overEllipsoidSurface(a, 200, [&](const Vec3& y, const Vec3& n, double H, double K, double dA) {
      volume += (r + H * r * r + K * r * r * r / 3) * dA;
      for (int i = 0; i < 3; ++i) {
        const double c[5] = {y[i] * y[i], 2 * y[i] * n[i] + 2 * H * y[i] * y[i],
                             n[i] * n[i] + 4 * H * y[i] * n[i] + K * y[i] * y[i],
                             2 * H * n[i] * n[i] + 2 * K * y[i] * n[i], K * n[i] * n[i]};
        double integral = 0, rk = r;
        for (int k = 0; k < 5; ++k, rk *= r) integral += c[k] * rk / (k + 1);
        second[i] += integral * dA;
      }
    });
    const MassProperties mp = roundedEllipsoidMassProperties(a, r);
    EXPECT_NEAR(mp.volume, volume, 1e-10 * volume);
    const Vec3 I(second.y() + second.z(), second.x() + second.z(), second.x() + second.y());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.inertia(k, k), I[k], 1e-10 * I[k]) << a.transpose();
    if (a.x() == a.y() && a.y() == a.z()) {  // a ball of radius a + r
      const double R = a.x() + r, Vb = 4.0 / 3.0 * kPi * R * R * R;
      EXPECT_NEAR(mp.volume, Vb, 1e-12 * Vb);
      EXPECT_NEAR(mp.inertia(0, 0), 0.4 * Vb * R * R, 1e-12 * Vb * R * R);
    }
  }
}

TEST(CurvedMass, EllipsoidRadialFunctionReachesTheRoundedSurface) {
  // rho(u) u is at distance exactly r from the core (an independent point distance), and
  // along the axes it is the semi-axis plus r.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const Rounded& e : kEllipsoids) {
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(roundedEllipsoidRadius(e.core, e.r, Vec3::Unit(k)), e.core[k] + e.r,
                  1e-15 * e.core.maxCoeff());
    for (int k = 0; k < 200; ++k) {
      const Vec3 u = Vec3(g(rng), g(rng), g(rng)).normalized();
      const double rho = roundedEllipsoidRadius(e.core, e.r, u);
      EXPECT_NEAR(ellipsoidDistance(e.core, rho * u), e.r, 1e-14 * e.core.maxCoeff());
      double q = 0;
      for (int i = 0; i < 3; ++i) q += u[i] * u[i] / (e.core[i] * e.core[i]);
      EXPECT_NEAR(roundedEllipsoidRadius(e.core, 0.0, u), 1 / std::sqrt(q),
                  1e-15 * e.core.maxCoeff());
    }
  }
}

// The rounded cylinder, sliced across its axis: a disc of radius a + r over |z| <= h and of
// radius a + sqrt(r^2 - (|z| - h)^2) beyond. With z = h + r sin t over the ends the integrands
// are smooth in t, so a 40-point Gauss rule is exact to rounding.
MassProperties slicedCylinder(double a, double h, double r) {
  const double R = a + r;
  double V = 2 * kPi * R * R * h, J = kPi * std::pow(R, 4) * h,
         K = 2 * kPi * R * R * std::pow(h, 3) / 3;
  std::vector<double> x, w;
  gaussLegendre(40, x, w);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = 0.25 * kPi * (x[i] + 1), dt = 0.25 * kPi * w[i];
    const double rho = a + r * std::cos(t), z = h + r * std::sin(t), dz = r * std::cos(t) * dt;
    V += 2 * kPi * rho * rho * dz;             // both ends
    J += 2 * kPi * std::pow(rho, 4) / 2 * dz;  // int (x^2 + y^2) over a disc: pi rho^4 / 2
    K += 2 * kPi * rho * rho * z * z * dz;
  }
  MassProperties mp;
  mp.volume = V;
  mp.inertia = Vec3(J / 2 + K, J / 2 + K, J).asDiagonal();
  return mp;
}

TEST(CurvedMass, CylinderClosedFormsAndSteiner) {
  // Unrounded: V = pi R^2 L, I_z = V R^2 / 2, I_x = V (R^2 / 4 + L^2 / 12).
  const double R = 0.4, L = 1.3;
  const MassProperties flat = roundedCylinderMassProperties(R, 0.5 * L, 0.0);
  const double V = kPi * R * R * L;
  EXPECT_NEAR(flat.volume, V, 1e-15 * V);
  EXPECT_NEAR(flat.inertia(2, 2), V * R * R / 2, 1e-15 * V);
  EXPECT_NEAR(flat.inertia(0, 0), V * (R * R / 4 + L * L / 12), 1e-15 * V);
  EXPECT_NEAR(flat.inertia(1, 1), flat.inertia(0, 0), 1e-15 * V);
  // Rounded: Steiner's formula for the core cylinder, S = 2 pi a^2 + 4 pi a h and
  // M = 2 pi h (the side, H = 1 / 2a) + pi^2 a (two rim edges, each half its length times
  // its exterior angle pi / 2); and the moments by slicing.
  for (const auto& [a, h, r] : {std::tuple{0.3, 0.5, 0.1}, std::tuple{0.4, 0.1, 0.025},
                                std::tuple{0.05, 1.0, 0.01}, std::tuple{2e-3, 3e-3, 1e-4}}) {
    const MassProperties mp = roundedCylinderMassProperties(a, h, r);
    const double steiner = 2 * kPi * a * a * h + (2 * kPi * a * a + 4 * kPi * a * h) * r +
                           (2 * kPi * h + kPi * kPi * a) * r * r + 4.0 / 3.0 * kPi * r * r * r;
    EXPECT_NEAR(mp.volume, steiner, 1e-14 * steiner);
    const MassProperties sliced = slicedCylinder(a, h, r);
    EXPECT_NEAR(mp.volume, sliced.volume, 1e-14 * steiner);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(mp.inertia(k, k), sliced.inertia(k, k), 1e-13 * sliced.inertia(k, k));
  }
}

TEST(CurvedMass, RoundedCylinderAgainstMonteCarlo) {
  // Uniform points in the bounding box, kept where the distance to the core is at most r.
  // Each estimate is a box volume times a sample mean; it must lie within 4 standard errors.
  const double a = 0.3, h = 0.4, r = 0.1;  // the rims carry 6 % of the volume
  const MassProperties mp = roundedCylinderMassProperties(a, h, r);
  const Vec3 half(a + r, a + r, h + r);
  const double box = 8 * half.prod();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 400000;
  double s[3] = {0, 0, 0}, s2[3] = {0, 0, 0};  // samples of 1, x^2 + y^2, z^2 (inside)
  for (int i = 0; i < n; ++i) {
    const Vec3 p(half.x() * u(rng), half.y() * u(rng), half.z() * u(rng));
    if (cylinderDistance(a, h, p) > r) continue;
    const double v[3] = {1.0, p.x() * p.x() + p.y() * p.y(), p.z() * p.z()};
    for (int k = 0; k < 3; ++k) {
      s[k] += v[k];
      s2[k] += v[k] * v[k];
    }
  }
  const double J = mp.inertia(2, 2), K = mp.inertia(0, 0) - J / 2;
  const double exact[3] = {mp.volume, J, K};
  for (int k = 0; k < 3; ++k) {
    const double mean = s[k] / n, var = s2[k] / n - mean * mean;
    const double sigma = box * std::sqrt(var / n);
    EXPECT_NEAR(box * mean, exact[k], 4 * sigma) << "quantity " << k;
  }
}

// Dense samples of the rounded surface, described without the library's support code:
// ellipsoid: core points y(theta, phi) plus r times their normal; cylinder: caps, side and
// rims from their own parametrisations.
std::vector<Vec3> roundedSurfaceSamples(const Shape& s, int n) {
  std::vector<Vec3> pts;
  if (s.kind == ShapeKind::Ellipsoid) {
    const Vec3& a = s.semiAxes;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j < 2 * n; ++j) {
        const double th = kPi * i / n, ph = kPi * j / n;
        const Vec3 y(a.x() * std::sin(th) * std::cos(ph), a.y() * std::sin(th) * std::sin(ph),
                     a.z() * std::cos(th));
        const Vec3 g = y.cwiseQuotient(a.cwiseProduct(a));
        pts.push_back(y + s.rounding * g.normalized());
      }
    return pts;
  }
  const double a = s.coreRadius, h = s.coreHalfLength, r = s.rounding;
  for (int j = 0; j < 4 * n; ++j) {
    const double ph = 2 * kPi * j / (4 * n), c = std::cos(ph), sn = std::sin(ph);
    for (int i = 0; i <= n; ++i) {
      const double f = static_cast<double>(i) / n, t = 0.5 * kPi * f;
      for (double side : {-1.0, 1.0}) {
        pts.emplace_back(f * a * c, f * a * sn, side * (h + r));  // cap
        pts.emplace_back((a + r * std::cos(t)) * c, (a + r * std::cos(t)) * sn,
                         side * (h + r * std::sin(t)));  // rim
      }
      pts.emplace_back((a + r) * c, (a + r) * sn, h * (2 * f - 1));  // side
    }
  }
  return pts;
}

// Distance of p from the core (independent of Shape).
double coreDistance(const Shape& s, const Vec3& p) {
  return s.kind == ShapeKind::Ellipsoid ? ellipsoidDistance(s.semiAxes, p)
                                        : cylinderDistance(s.coreRadius, s.coreHalfLength, p);
}

TEST(CurvedShape, SupportMatchesTheSurface) {
  const std::vector<Shape> shapes{makeEllipsoid("e", Vec3(0.5, 0.35, 0.25), 0.04),
                                  makeEllipsoid("needle", Vec3(0.6, 0.1, 0.12), 0.01),
                                  makeCylinder("c", 0.8, 1.0, 0.05),
                                  makeCylinder("disc", 1.0, 0.2, 0.02)};
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const Shape& s : shapes) {
    const std::vector<Vec3> samples =
        roundedSurfaceSamples(s, s.kind == ShapeKind::Ellipsoid ? 200 : 100);
    const double size = s.boundingRadius;
    for (int k = 0; k < 150; ++k) {
      const Vec3 d = Vec3(g(rng), g(rng), g(rng)) * (0.1 + std::abs(g(rng)));  // not unit
      const Vec3 u = d.normalized();
      const Vec3 p = s.support(d);
      // On the rounded surface, with u its outward normal there: p - r u is the core's
      // support point, at distance r from p.
      EXPECT_NEAR(coreDistance(s, p), s.rounding, 1e-14 * size) << s.name;
      EXPECT_LT((p - s.rounding * u - s.coreSupport(u)).norm(), 1e-15 * size);
      EXPECT_NEAR(coreDistance(s, s.coreSupport(d)), 0.0, 1e-14 * size);
      // No sample beyond the support plane; the densest comes within the grid's sag.
      double best = -std::numeric_limits<double>::infinity();
      for (const Vec3& x : samples) best = std::max(best, x.dot(u));
      EXPECT_LE(best, p.dot(u) + 1e-14 * size) << s.name;
      EXPECT_GT(best, p.dot(u) - 5e-3 * size) << s.name;
    }
  }
  // The cylinder's flat parts: along the axis the cap (its centre), square to it the side.
  const Shape& c = shapes[2];
  EXPECT_LT((c.support(Vec3(0, 0, 2)) - Vec3(0, 0, 0.5)).norm(), 1e-16);
  EXPECT_LT((c.support(Vec3(0, 0, -1)) - Vec3(0, 0, -0.5)).norm(), 1e-16);
  EXPECT_LT((c.support(Vec3(0, 3, 0)) - Vec3(0, 0.4, 0)).norm(), 1e-16);
  EXPECT_LT((c.support(Vec3(1, 1, 0)) - Vec3(0.4, 0.4, 0) / std::sqrt(2.0)).norm(), 1e-16);
}

TEST(CurvedShape, EllipsoidFields) {
  const Vec3 outer(0.5, 0.35, 0.25);
  const Shape s = makeEllipsoid("egg", outer, 0.02);
  EXPECT_EQ(s.kind, ShapeKind::Ellipsoid);
  EXPECT_EQ(s.name, "egg");
  EXPECT_EQ(s.rounding, 0.02);
  EXPECT_LT((s.semiAxes - (outer - Vec3::Constant(0.02))).norm(), 1e-16);
  // The body reaches the given semi-axes, and holds the ellipsoid with them (Minkowski's
  // inequality |A n| <= |(A - r) n| + r), so its volume is at least 4/3 pi a b c.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.support(Vec3::Unit(k)).dot(Vec3::Unit(k)), outer[k], 1e-16);
    EXPECT_NEAR(-s.support(-Vec3::Unit(k)).dot(Vec3::Unit(k)), outer[k], 1e-16);
  }
  EXPECT_GT(s.volume, 4.0 / 3.0 * kPi * outer.prod());
  EXPECT_LT(s.volume, 8 * outer.prod());
  EXPECT_NEAR(s.boundingRadius, 0.5, 1e-16);
  EXPECT_NEAR(s.equivalentDiameter, std::cbrt(6 * s.volume / kPi), 1e-15);
  EXPECT_EQ(s.rotationFromInput, Mat3::Identity());
  EXPECT_EQ(s.centroidInInput, Vec3::Zero());
  // Moments about the shape's own axes: smallest about the longest semi-axis.
  EXPECT_LT(s.principalMoments.x(), s.principalMoments.y());
  EXPECT_LT(s.principalMoments.y(), s.principalMoments.z());
  // The stand-in polytope `core` holds the core: its support values are never below.
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 u = Vec3(g(rng), g(rng), g(rng)).normalized();
    EXPECT_GE(s.core.support(u).dot(u), s.coreSupport(u).dot(u));
    EXPECT_LE(s.core.support(u).dot(u), 1.26 * s.coreSupport(u).dot(u));
  }
  // Default rounding: 1 % of the outer ellipsoid's equivalent diameter 2 cbrt(a b c), capped
  // at a quarter of the smallest semi-axis for flat ones.
  EXPECT_NEAR(makeEllipsoid("d", outer).rounding, 0.02 * std::cbrt(outer.prod()), 1e-17);
  EXPECT_NEAR(makeEllipsoid("flat", Vec3(1, 1, 0.01)).rounding, 0.0025, 1e-17);
}

TEST(CurvedShape, CylinderFields) {
  const Shape s = makeCylinder("can", 0.8, 1.0, 0.05);
  EXPECT_EQ(s.kind, ShapeKind::Cylinder);
  EXPECT_EQ(s.rounding, 0.05);
  EXPECT_NEAR(s.coreRadius, 0.35, 1e-16);
  EXPECT_NEAR(s.coreHalfLength, 0.45, 1e-16);
  EXPECT_NEAR(s.boundingRadius, std::hypot(0.35, 0.45) + 0.05, 1e-16);
  const MassProperties mp = roundedCylinderMassProperties(0.35, 0.45, 0.05);
  EXPECT_NEAR(s.volume, mp.volume, 1e-15);
  EXPECT_LT((s.principalMoments - mp.inertia.diagonal()).norm(), 1e-15);
  EXPECT_LT(s.volume, kPi * 0.16 * 1.0);  // the rims are cut off the outer cylinder
  EXPECT_NEAR(s.equivalentDiameter, std::cbrt(6 * s.volume / kPi), 1e-15);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 u = Vec3(g(rng), g(rng), g(rng)).normalized();
    EXPECT_GE(s.core.support(u).dot(u), s.coreSupport(u).dot(u));
  }
  // Default rounding: 1 % of cbrt(6 R^2 L), capped at a quarter of min(R, L / 2).
  EXPECT_NEAR(makeCylinder("d", 0.8, 1.0).rounding, 0.01 * std::cbrt(6 * 0.16 * 1.0), 1e-17);
  EXPECT_NEAR(makeCylinder("coin", 1.0, 0.01).rounding, 0.00125, 1e-17);
  EXPECT_NEAR(makeCylinder("wire", 0.004, 1.0).rounding, 0.01 * std::cbrt(6 * 4e-6 * 1.0), 1e-17);
  EXPECT_NEAR(makeCylinder("needle", 0.0004, 1.0).rounding, 0.00005, 1e-17);
}

TEST(CurvedShape, InvalidInputsThrowWithHints) {
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  expectThrowsWith([] { makeEllipsoid("e", Vec3(1, 0, 1)); },
                   "ellipsoid 'e': semi-axes must be finite numbers > 0");
  expectThrowsWith([&] { makeEllipsoid("e", Vec3(1, nan, 1)); },
                   "semi-axes must be finite numbers > 0");
  expectThrowsWith([&] { makeEllipsoid("e", Vec3(inf, 1, 1)); },
                   "semi-axes must be finite numbers > 0");
  EXPECT_NO_THROW(makeEllipsoid("e", Vec3(1, 0.4, 2), 0.1));
  expectThrowsWith([] { makeEllipsoid("e", Vec3(1, 0.4, 2), 0.11); },
                   "at most a quarter of the smallest semi-axis, i.e. <= 0.1 m");
  expectThrowsWith([] { makeEllipsoid("e", Vec3(1, 1, 1), -0.5); }, "rounding must be >= 0");
  expectThrowsWith([&] { makeEllipsoid("e", Vec3(1, 1, 1), nan); }, "rounding must be finite");
  expectThrowsWith([] { makeCylinder("c", 0.0, 1.0); },
                   "cylinder 'c': diameter must be a finite number > 0");
  expectThrowsWith([&] { makeCylinder("c", 1.0, inf); }, "length must be a finite number > 0");
  expectThrowsWith([&] { makeCylinder("c", 1.0, nan); }, "length must be a finite number > 0");
  EXPECT_NO_THROW(makeCylinder("c", 1.0, 0.4, 0.05));
  expectThrowsWith([] { makeCylinder("c", 1.0, 0.4, 0.051); },
                   "at most a quarter of min(radius, half-length), i.e. <= 0.05 m");
  EXPECT_NO_THROW(makeEllipsoid("sharp", Vec3(1, 0.5, 0.3), 0.0));
  EXPECT_NO_THROW(makeCylinder("sharp", 1.0, 0.4, 0.0));
}

// Every edge of a closed, consistently oriented mesh is used once in each direction.
void expectClosedAndOriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      ++edges[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
  for (const auto& [e, count] : edges) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(edges.count({e.second, e.first}), 1u);
  }
}

double meshVolume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v +=
        m.points[static_cast<std::size_t>(t[0])].dot(m.points[static_cast<std::size_t>(t[1])].cross(
            m.points[static_cast<std::size_t>(t[2])])) /
        6;
  return v;
}

TEST(CurvedShape, MeshesAreClosedOrientedAndOnTheSurface) {
  for (const Shape& s : {makeEllipsoid("e", Vec3(0.5, 0.35, 0.25), 0.04),
                         makeEllipsoid("sharp", Vec3(0.6, 0.1, 0.12), 0.0),
                         makeCylinder("c", 0.8, 1.0, 0.05), makeCylinder("sharp", 0.8, 1.0, 0.0)}) {
    const TriangleMesh& m = s.surface;
    expectClosedAndOriented(m);
    // Inscribed in the body and close to it: positive (outward) orientation, a little less
    // volume than the body.
    const double v = meshVolume(m);
    EXPECT_LT(v, s.volume) << s.name;
    EXPECT_GT(v, 0.98 * s.volume) << s.name;
    for (const Vec3& p : m.points)
      EXPECT_NEAR(coreDistance(s, p), s.rounding, 1e-14 * s.boundingRadius) << s.name;
  }
  const Shape c = makeCylinder("c", 0.8, 1.0, 0.05);
  EXPECT_EQ(c.surface.triangles.size(), 32u * (2 + 2 * (2 * 3 + 1)));
  // Flat caps: every point of the top and bottom faces at exactly +-L/2.
  int onCaps = 0;
  for (const Vec3& p : c.surface.points)
    if (std::hypot(p.x(), p.y()) <= c.coreRadius + 1e-15) {
      EXPECT_EQ(std::abs(p.z()), c.coreHalfLength + c.rounding);
      ++onCaps;
    }
  EXPECT_EQ(onCaps, 2 * (1 + 32));
  EXPECT_EQ(makeEllipsoid("e", Vec3(1, 1, 1)).surface.triangles.size(), 1280u);
  EXPECT_THROW(roundedCylinderMesh(0.3, 0.5, 0.01, 2), Error);
  EXPECT_THROW(roundedEllipsoidMesh(Vec3(1, 0, 1), 0.01), Error);
}

}  // namespace
}  // namespace cdem::geometry
