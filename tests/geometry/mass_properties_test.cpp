// Volume, centroid and inertia of polyhedra and rounded polyhedra against closed forms,
// independent decompositions and Monte Carlo estimates.
#include "cdem/geometry/mass_properties.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "cdem/geometry/convex_polyhedron.h"

namespace cdem::geometry {
namespace {

ConvexPolyhedron box(const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> c;
  for (double x : {lo.x(), hi.x()})
    for (double y : {lo.y(), hi.y()})
      for (double z : {lo.z(), hi.z()}) c.emplace_back(x, y, z);
  return ConvexPolyhedron::fromPoints(c);
}

ConvexPolyhedron regularTetrahedron(double edge) {
  const double a = edge / (2.0 * std::sqrt(2.0));
  return ConvexPolyhedron::fromPoints(
      {Vec3(a, a, a), Vec3(a, -a, -a), Vec3(-a, a, -a), Vec3(-a, -a, a)});
}

ConvexPolyhedron randomHull(unsigned seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(1.3 * u(rng), u(rng), 0.8 * u(rng));
  return ConvexPolyhedron::fromPoints(pts);
}

// |a - b| <= rel * scale for every entry.
void expectMatNear(const Mat3& a, const Mat3& b, double tol) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a(i, j), b(i, j), tol) << "entry " << i << j;
}

// Independent moments: tetrahedra from vertex 0 (not an interior point) over fans rooted at
// each face's last vertex, each integrated through the affine map x = p0 + A xi from the
// unit tetrahedron, where int xi = (1/24)(1,1,1) and int xi xi^T = (1 + 1 1^T) / 120
// (from int x^a y^b z^c = a! b! c! / (a+b+c+3)!).
MassProperties affineTetraMoments(const ConvexPolyhedron& p) {
  const auto& vs = p.vertices();
  const Vec3 p0 = vs[0];
  const Vec3 m0 = Vec3::Constant(1.0 / 24.0);
  const Mat3 c0 = (Mat3::Identity() + Mat3::Ones()) / 120.0;
  double v = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
  for (const Face& f : p.faces()) {
    const int k = static_cast<int>(f.vertices.size());
    const Vec3 apex = vs[f.vertices[k - 1]];
    for (int i = 0; i + 2 < k; ++i) {
      Mat3 a;
      a.col(0) = apex - p0;
      a.col(1) = vs[f.vertices[i]] - p0;
      a.col(2) = vs[f.vertices[i + 1]] - p0;
      const double j = a.determinant();
      v += j / 6.0;
      first += j * (p0 / 6.0 + a * m0);
      second += j * (p0 * p0.transpose() / 6.0 + p0 * (a * m0).transpose() +
                     (a * m0) * p0.transpose() + a * c0 * a.transpose());
    }
  }
  MassProperties out;
  out.volume = v;
  out.centroid = first / v;
  const Mat3 c = second - v * out.centroid * out.centroid.transpose();
  out.inertia = c.trace() * Mat3::Identity() - c;
  return out;
}

TEST(MassProperties, UnitCube) {
  const MassProperties m = massProperties(box(Vec3::Zero(), Vec3::Ones()));
  EXPECT_NEAR(m.volume, 1.0, 1e-15);
  EXPECT_LT((m.centroid - Vec3::Constant(0.5)).norm(), 1e-15);
  expectMatNear(m.inertia, Mat3::Identity() / 6.0, 1e-15);
}

TEST(MassProperties, Box) {
  const Vec3 e(0.3, 1.7, 2.2);
  const MassProperties m = massProperties(box(Vec3(1.0, -2.0, 0.5), Vec3(1.0, -2.0, 0.5) + e));
  const double v = e.prod();
  EXPECT_NEAR(m.volume, v, 1e-14 * v);
  EXPECT_LT((m.centroid - (Vec3(1.0, -2.0, 0.5) + 0.5 * e)).norm(), 1e-14);
  // Solid box about its centroid: I_xx = V (b^2 + c^2) / 12.
  const Vec3 e2 = e.cwiseProduct(e);
  const Mat3 expected =
      (v / 12.0 * Vec3(e2.y() + e2.z(), e2.x() + e2.z(), e2.x() + e2.y())).asDiagonal();
  expectMatNear(m.inertia, expected, 1e-13 * expected.norm());
}

TEST(MassProperties, RegularTetrahedron) {
  const double a = 0.7;
  const MassProperties m = massProperties(regularTetrahedron(a));
  // V = a^3 / (6 sqrt 2); the inertia is isotropic, I = V a^2 / 20 about any centroidal axis.
  const double v = a * a * a / (6.0 * std::sqrt(2.0));
  EXPECT_NEAR(m.volume, v, 1e-15 * v);
  EXPECT_LT(m.centroid.norm(), 1e-15);
  expectMatNear(m.inertia, v * a * a / 20.0 * Mat3::Identity(), 1e-13 * v * a * a);
}

TEST(MassProperties, RandomHullMatchesIndependentDecomposition) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const ConvexPolyhedron p = randomHull(seed, 40);
    const MassProperties m = massProperties(p);
    const MassProperties ref = affineTetraMoments(p);
    EXPECT_NEAR(m.volume, ref.volume, 1e-12 * ref.volume);
    EXPECT_LT((m.centroid - ref.centroid).norm(), 1e-12);
    expectMatNear(m.inertia, ref.inertia, 1e-12 * ref.inertia.norm());
    // Rigid motions: the volume is invariant, the centroid moves, I -> R I R^T.
    const Mat3 rot = Quat(Eigen::AngleAxisd(0.9, Vec3(1.0, -1.0, 2.0).normalized())).matrix();
    const Vec3 shift(5.0, -3.0, 2.0);
    const MassProperties moved = massProperties(p.transformed(rot, shift));
    EXPECT_NEAR(moved.volume, m.volume, 1e-12 * m.volume);
    EXPECT_LT((moved.centroid - (rot * m.centroid + shift)).norm(), 1e-12);
    expectMatNear(moved.inertia, rot * m.inertia * rot.transpose(), 1e-12 * m.inertia.norm());
  }
}

TEST(MassProperties, Sphere) {
  const MassProperties m = sphereMassProperties(0.5);
  const double v = 4.0 / 3.0 * kPi * 0.125;
  EXPECT_NEAR(m.volume, v, 1e-15);
  expectMatNear(m.inertia, 0.4 * 0.25 * v * Mat3::Identity(), 1e-15);
  EXPECT_THROW(sphereMassProperties(0.0), Error);
  EXPECT_THROW(sphereMassProperties(std::nan("")), Error);
}

// --- rounded bodies -------------------------------------------------------------------

double steinerVolume(const ConvexPolyhedron& p, double r) {
  return massProperties(p).volume + p.surfaceArea() * r + p.meanCurvatureIntegral() * r * r +
         4.0 / 3.0 * kPi * r * r * r;
}

TEST(RoundedMassProperties, VolumeIsSteinersFormula) {
  const std::vector<ConvexPolyhedron> bodies{box(Vec3::Zero(), Vec3(1.0, 2.0, 3.0)),
                                             regularTetrahedron(1.0), randomHull(4, 60),
                                             randomHull(5, 12)};
  for (const ConvexPolyhedron& p : bodies)
    for (double r : {0.0, 1e-3, 0.05, 0.3, 2.0}) {
      const double v = roundedMassProperties(p, r).volume;
      EXPECT_NEAR(v, steinerVolume(p, r), 1e-12 * v) << "r = " << r;
    }
}

// Rounded box with half-edges (A, B, C) and radius r, I_zz = int (x^2 + y^2) dV summed over
// the pieces: core box, six slabs, twelve quarter cylinders, eight sphere octants. Over a
// quarter disc int cos = int sin = 1 (times r^3/3) and int cos^2 = pi/4; over a sphere octant
// int u_x dOmega = pi/4 and int u_x^2 dOmega = pi/6.
double roundedBoxIzz(double a, double b, double c, double r) {
  const double pi = kPi, r2 = r * r, r3 = r2 * r, r4 = r3 * r, r5 = r4 * r;
  double i = 8.0 * a * b * c * (a * a + b * b) / 3.0;
  // Slabs normal to x, y, z (two each).
  i += 2.0 *
       (4.0 * b * c * (std::pow(a + r, 3) - a * a * a) / 3.0 + r * 2.0 * c * 2.0 * b * b * b / 3.0);
  i += 2.0 *
       (4.0 * a * c * (std::pow(b + r, 3) - b * b * b) / 3.0 + r * 2.0 * c * 2.0 * a * a * a / 3.0);
  i += 2.0 * r * (2.0 * b * 2.0 * a * a * a / 3.0 + 2.0 * a * 2.0 * b * b * b / 3.0);
  // Quarter cylinders along z (length 2C, about the corner (A, B)), x and y (four each).
  i += 4.0 * 2.0 * c * ((a * a + b * b) * pi * r2 / 4.0 + 2.0 * r3 / 3.0 * (a + b) + pi * r4 / 8.0);
  i += 4.0 * (pi * r2 / 4.0 * 2.0 * a * a * a / 3.0 +
              2.0 * a * (b * b * pi * r2 / 4.0 + 2.0 * b * r3 / 3.0 + pi * r4 / 16.0));
  i += 4.0 * (pi * r2 / 4.0 * 2.0 * b * b * b / 3.0 +
              2.0 * b * (a * a * pi * r2 / 4.0 + 2.0 * a * r3 / 3.0 + pi * r4 / 16.0));
  // Sphere octants at the eight corners.
  i += 8.0 * ((a * a + b * b) * r3 / 3.0 * pi / 2.0 + 2.0 * (a + b) * r4 / 4.0 * pi / 4.0 +
              r5 / 5.0 * pi / 3.0);
  return i;
}

TEST(RoundedMassProperties, RoundedBoxClosedForm) {
  const double a = 0.5, b = 1.0, c = 1.5, r = 0.2;
  const MassProperties m = roundedMassProperties(box(-Vec3(a, b, c), Vec3(a, b, c)), r);
  const double v = 8.0 * a * b * c + 8.0 * r * (a * b + b * c + c * a) +
                   2.0 * kPi * r * r * (a + b + c) + 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(m.volume, v, 1e-13 * v);
  EXPECT_LT(m.centroid.norm(), 1e-14);
  const Mat3 expected =
      Vec3(roundedBoxIzz(b, c, a, r), roundedBoxIzz(c, a, b, r), roundedBoxIzz(a, b, c, r))
          .asDiagonal();
  expectMatNear(m.inertia, expected, 1e-12 * expected.norm());
}

TEST(RoundedMassProperties, TinyCoreApproachesSphere) {
  // Core of size 1e-5 with r = 1: the body is a unit ball to O(1e-5).
  const MassProperties m = roundedMassProperties(regularTetrahedron(1e-5), 1.0);
  const double v = 4.0 / 3.0 * kPi;
  EXPECT_NEAR(m.volume, v, 1e-4 * v);
  expectMatNear(m.inertia, 0.4 * v * Mat3::Identity(), 1e-4);
}

TEST(RoundedMassProperties, RigidMotionCovariance) {
  const ConvexPolyhedron p = randomHull(8, 25);
  const double r = 0.15;
  const MassProperties m = roundedMassProperties(p, r);
  const Mat3 rot = Quat(Eigen::AngleAxisd(2.1, Vec3(0.2, 1.0, -0.4).normalized())).matrix();
  const Vec3 shift(-1.0, 4.0, 0.5);
  const MassProperties moved = roundedMassProperties(p.transformed(rot, shift), r);
  EXPECT_NEAR(moved.volume, m.volume, 1e-12 * m.volume);
  EXPECT_LT((moved.centroid - (rot * m.centroid + shift)).norm(), 1e-12);
  expectMatNear(moved.inertia, rot * m.inertia * rot.transpose(), 1e-12 * m.inertia.norm());
}

// Distance from x to the solid convex polyhedron: 0 inside, else the distance to the
// nearest face polygon (the nearest point of a convex body to an outside point is on its
// boundary). Written independently of the library's decomposition.
double distanceToPolyhedron(const ConvexPolyhedron& p, const Vec3& x) {
  const auto& vs = p.vertices();
  bool inside = true;
  for (const Face& f : p.faces()) inside = inside && f.normal.dot(x) <= f.offset;
  if (inside) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const Face& f : p.faces()) {
    const double h = f.normal.dot(x) - f.offset;
    if (h < 0.0) continue;  // the nearest point lies on a face that x is in front of
    const Vec3 y = x - h * f.normal;
    const std::size_t k = f.vertices.size();
    bool within = true;
    for (std::size_t i = 0; i < k; ++i) {
      const Vec3& a = vs[f.vertices[i]];
      const Vec3& b = vs[f.vertices[(i + 1) % k]];
      within = within && (b - a).cross(y - a).dot(f.normal) >= 0.0;
    }
    if (within) {
      best = std::min(best, h);
      continue;
    }
    for (std::size_t i = 0; i < k; ++i) {
      const Vec3& a = vs[f.vertices[i]];
      const Vec3& b = vs[f.vertices[(i + 1) % k]];
      const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (x - (a + t * (b - a))).norm());
    }
  }
  return best;
}

// Monte Carlo over the bounding box of core (+) ball(r): volume, first moment and inertia
// about a fixed point q, each with its standard error; the exact values must agree within
// four standard errors.
void expectMatchesMonteCarlo(const ConvexPolyhedron& core, double r, int samples, unsigned seed) {
  Vec3 lo = core.vertices()[0], hi = lo, q = Vec3::Zero();
  for (const Vec3& v : core.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    q += v;
  }
  q /= static_cast<double>(core.vertices().size());
  lo -= Vec3::Constant(r);
  hi += Vec3::Constant(r);
  const double boxVolume = (hi - lo).prod();
  // std::mt19937_64 is fully specified by the standard, and the top 53 bits give a uniform
  // double in [0, 1); drawing the coordinates one by one keeps the sample sequence, and so
  // the test outcome, the same on every platform.
  std::mt19937_64 rng(seed);
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  // Quantities: volume, 3 first moments, 6 inertia components about q.
  constexpr int kQ = 10;
  std::array<double, kQ> sum{}, sumSq{};
  for (int s = 0; s < samples; ++s) {
    Vec3 x;
    for (int k = 0; k < 3; ++k) x[k] = lo[k] + uniform() * (hi[k] - lo[k]);
    if (distanceToPolyhedron(core, x) > r) continue;
    const Vec3 d = x - q;
    const double d2 = d.squaredNorm();
    const std::array<double, kQ> f{1.0,
                                   d.x(),
                                   d.y(),
                                   d.z(),
                                   d2 - d.x() * d.x(),
                                   d2 - d.y() * d.y(),
                                   d2 - d.z() * d.z(),
                                   -d.x() * d.y(),
                                   -d.x() * d.z(),
                                   -d.y() * d.z()};
    for (int k = 0; k < kQ; ++k) {
      sum[k] += f[k];
      sumSq[k] += f[k] * f[k];
    }
  }
  const MassProperties m = roundedMassProperties(core, r);
  const Vec3 g = m.centroid - q;
  const Mat3 iq = m.inertia + m.volume * (g.squaredNorm() * Mat3::Identity() - g * g.transpose());
  const std::array<double, kQ> exact{m.volume, m.volume * g.x(), m.volume * g.y(), m.volume * g.z(),
                                     iq(0, 0), iq(1, 1),         iq(2, 2),         iq(0, 1),
                                     iq(0, 2), iq(1, 2)};
  const double n = static_cast<double>(samples);
  for (int k = 0; k < kQ; ++k) {
    const double mean = sum[k] / n;
    const double sigma = boxVolume * std::sqrt((sumSq[k] / n - mean * mean) / n);
    EXPECT_NEAR(boxVolume * mean, exact[k], 4.0 * sigma) << "quantity " << k;
  }
  // The rounding must matter at this r: the shell is a sizeable part of the volume.
  EXPECT_GT(m.volume / massProperties(core).volume, 1.3);
}

TEST(RoundedMassProperties, RandomHullMatchesMonteCarlo) {
  // Size about 2, r = 0.2 (10 % of the size).
  expectMatchesMonteCarlo(randomHull(11, 20), 0.2, 200000, 2024);
}

TEST(RoundedMassProperties, RoundedTetrahedronMatchesMonteCarlo) {
  // r = half the edge: the vertex sectors carry a large share of the inertia.
  expectMatchesMonteCarlo(regularTetrahedron(1.0), 0.5, 200000, 77);
  expectMatchesMonteCarlo(box(Vec3::Zero(), Vec3(1.0, 0.6, 0.3)), 0.1, 100000, 78);
}

TEST(RoundedMassProperties, RejectsBadRadius) {
  const ConvexPolyhedron p = regularTetrahedron(1.0);
  EXPECT_THROW(roundedMassProperties(p, -0.1), Error);
  EXPECT_THROW(roundedMassProperties(p, std::numeric_limits<double>::infinity()), Error);
  EXPECT_THROW(massProperties(ConvexPolyhedron()), Error);
}

// --- principal frame ------------------------------------------------------------------

TEST(PrincipalFrame, RecoversRotatedDiagonalTensor) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 rot = Quat(g(rng), g(rng), g(rng), g(rng)).normalized().matrix();
    const Vec3 moments(0.7, 1.3, 2.9);
    const Mat3 inertia = rot * moments.asDiagonal() * rot.transpose();
    const PrincipalFrame f = principalFrame(inertia);
    EXPECT_LT((f.moments - moments).norm(), 1e-13);
    EXPECT_NEAR(f.axes.determinant(), 1.0, 1e-13);
    EXPECT_LT((f.axes.transpose() * f.axes - Mat3::Identity()).norm(), 1e-13);
    expectMatNear(f.axes * f.moments.asDiagonal() * f.axes.transpose(), inertia, 1e-13);
    // Each axis is +-the corresponding column of the rotation.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::abs(f.axes.col(c).dot(rot.col(c))), 1.0, 1e-12);
    // Sign convention: the largest component of the first two axes is positive.
    for (int c = 0; c < 2; ++c) {
      Eigen::Index k = 0;
      f.axes.col(c).cwiseAbs().maxCoeff(&k);
      EXPECT_GT(f.axes(k, c), 0.0);
    }
    // Same input, same output.
    EXPECT_EQ(principalFrame(inertia).axes, f.axes);
  }
}

TEST(PrincipalFrame, RepeatedMomentsKeepInputAxes) {
  const PrincipalFrame iso = principalFrame(2.0 * Mat3::Identity());
  expectMatNear(iso.axes, Mat3::Identity(), 1e-15);
  // Square prism: two equal moments about x and y; x, y stay axes, z is the odd one.
  const PrincipalFrame prism = principalFrame(Vec3(3.0, 3.0, 1.0).asDiagonal());
  EXPECT_LT((prism.moments - Vec3(1.0, 3.0, 3.0)).norm(), 1e-15);
  EXPECT_NEAR(std::abs(prism.axes(2, 0)), 1.0, 1e-15);
  EXPECT_NEAR(prism.axes.determinant(), 1.0, 1e-15);
  EXPECT_NEAR(prism.axes.col(1).cwiseAbs().maxCoeff(), 1.0, 1e-15);
  EXPECT_THROW(principalFrame(Mat3::Constant(std::nan(""))), Error);
}

}  // namespace
}  // namespace cdem::geometry
