// Ellipsoids and cylinders in the narrow phase and on the walls, against references that share
// no code with the library: the core distance by nested golden-section searches over a convex
// parametrisation of one core with closed-form (or separately solved) point distances to the
// other, and the walls against dense samples of the core surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include "cdem/collision/core_probe.h"
#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"
#include "cdem/random.h"
#include "support/helpers.h"

namespace cdem {
namespace {

using namespace cdem::test;

// The narrow phase's own answer, the geometric overlap of the rounded bodies, with no
// contact-point method on top (the crowned default lowers the depth by the crowns).
const ContactPointOptions kDetection{ContactPointMethod::Epa};

using collision::Pose;

// ---------------------------------------------------------------------------------------------
// Reference geometry. A core is described independently of geometry::Shape's support code: its
// kind, centre, rotation and dimensions, a point of it for parameters in a nested convex domain,
// and the distance from any point to it.

enum class CoreKind { Point, Box, Cylinder, Ellipsoid };

struct RefCore {
  CoreKind kind = CoreKind::Point;
  Vec3 centre = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();  // local -> world
  Vec3 dims =
      Vec3::Zero();  // box: half extents; cylinder: (radius, -, half-length); ellipsoid: semi-axes
};

RefCore refCore(const geometry::Shape& s, const Vec3& x, const Quat& q) {
  RefCore c;
  c.centre = x;
  c.rotation = q.toRotationMatrix();
  switch (s.kind) {
    case geometry::ShapeKind::Sphere:
      c.kind = CoreKind::Point;
      break;
    case geometry::ShapeKind::Polyhedron:
      // Only boxes are used here; their core is axis-aligned in the principal frame.
      c.kind = CoreKind::Box;
      for (const Vec3& v : s.core.vertices()) c.dims = c.dims.cwiseMax(v.cwiseAbs());
      break;
    case geometry::ShapeKind::Cylinder:
      c.kind = CoreKind::Cylinder;
      c.dims = Vec3(s.coreRadius, 0.0, s.coreHalfLength);
      break;
    case geometry::ShapeKind::Ellipsoid:
      c.kind = CoreKind::Ellipsoid;
      c.dims = s.semiAxes;
      break;
  }
  return c;
}

// Closest point of core c to world point p.
Vec3 closestOn(const RefCore& c, const Vec3& p) {
  const Vec3 q = c.rotation.transpose() * (p - c.centre);
  Vec3 y = Vec3::Zero();
  switch (c.kind) {
    case CoreKind::Point:
      break;
    case CoreKind::Box:
      y = q.cwiseMax(-c.dims).cwiseMin(c.dims);
      break;
    case CoreKind::Cylinder: {
      const double rho = std::hypot(q.x(), q.y()), a = c.dims.x();
      const double s = rho > a ? a / rho : 1.0;
      y = Vec3(s * q.x(), s * q.y(), std::clamp(q.z(), -c.dims.z(), c.dims.z()));
      break;
    }
    case CoreKind::Ellipsoid:
      y = geometry::closestPointOnEllipsoid(c.dims, q);
      break;
  }
  return c.centre + c.rotation * y;
}

// Minimum of a convex function on [lo, hi] by golden section, to a bracket of `tol`. At a
// smooth minimum the value is then exact to ~f'' tol^2, at a kink or an end to ~slope * tol.
double goldenMin(const std::function<double(double)>& f, double lo, double hi, double tol) {
  if (!(hi - lo > tol)) return f(0.5 * (lo + hi));
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  while (hi - lo > tol) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return std::min(f1, f2);
}

struct RefDistance {
  double distance = std::numeric_limits<double>::infinity();
  Vec3 onA = Vec3::Zero(), onB = Vec3::Zero();
  Vec3 normal() const { return (onB - onA).normalized(); }
};

// Distance between cores A and B: the minimum over A's points of the (convex) distance to B,
// over a nested convex parametrisation of A, so that each partial minimum is convex in the
// outer parameter and golden section applies at every level. The best point evaluated is kept:
// for the min-norm point x* of the convex set B - A, any pair of points at distance d + e has
// |(q - p) - x*|^2 <= 2 d e, so its direction is within sqrt(2 e / d) of the normal.
RefDistance coreDistance(const RefCore& A, const RefCore& B, double L) {
  const double tol = 1e-11 * L;
  RefDistance best;
  auto at = [&](const Vec3& local) {
    const Vec3 p = A.centre + A.rotation * local;
    const Vec3 q = closestOn(B, p);
    const double d = (q - p).norm();
    if (d < best.distance) best = RefDistance{d, p, q};
    return d;
  };
  switch (A.kind) {
    case CoreKind::Point:
      at(Vec3::Zero());
      break;
    case CoreKind::Box: {
      const Vec3 h = A.dims;
      goldenMin(
          [&](double x) {
            return goldenMin(
                [&](double y) {
                  return goldenMin([&](double z) { return at(Vec3(x, y, z)); }, -h.z(), h.z(), tol);
                },
                -h.y(), h.y(), tol);
          },
          -h.x(), h.x(), tol);
      break;
    }
    case CoreKind::Cylinder: {
      const double a = A.dims.x(), h = A.dims.z();
      goldenMin(
          [&](double z) {
            return goldenMin(
                [&](double x) {
                  const double w = std::sqrt(std::max(a * a - x * x, 0.0));
                  return goldenMin([&](double y) { return at(Vec3(x, y, z)); }, -w, w, tol);
                },
                -a, a, tol);
          },
          -h, h, tol);
      break;
    }
    case CoreKind::Ellipsoid: {
      const Vec3 s = A.dims;
      const double tolUnit = tol / s.maxCoeff();
      goldenMin(
          [&](double u) {
            const double wv = std::sqrt(std::max(1 - u * u, 0.0));
            return goldenMin(
                [&](double v) {
                  const double ww = std::sqrt(std::max(1 - u * u - v * v, 0.0));
                  return goldenMin(
                      [&](double w) { return at(Vec3(s.x() * u, s.y() * v, s.z() * w)); }, -ww, ww,
                      tolUnit);
                },
                -wv, wv, tolUnit);
          },
          -1, 1, tolUnit);
      break;
    }
  }
  // Alternating projections from there sharpen the pair's direction (they never lengthen it).
  RefDistance polished = best;
  for (int it = 0; it < 2000; ++it) {
    const Vec3 p = closestOn(A, polished.onB);
    const Vec3 q = closestOn(B, p);
    const double d = (q - p).norm();
    if (!(d <= polished.distance)) break;
    polished = RefDistance{d, p, q};
  }
  return polished;
}

// ---------------------------------------------------------------------------------------------

class CurvedAtScale : public ::testing::TestWithParam<double> {};

TEST_P(CurvedAtScale, BulletCoresAreOurCores) {
  // The cores handed to Bullet, queried through the paths GJK (no margin) and EPA (margin)
  // take, against Shape::coreSupport and Shape::support. btCylinderShapeZ keeps its core as
  // the half extents minus the margin: this checks that it is the core we mean.
  const double L = GetParam();
  const std::vector<geometry::Shape> shapes{
      geometry::makeEllipsoid("e", L * Vec3(0.5, 0.35, 0.25), 0.02 * L),
      geometry::makeCylinder("c", 0.8 * L, 1.0 * L, 0.03 * L)};
  Random rng(1);
  for (const geometry::Shape& s : shapes) {
    const bool ellipsoid = s.kind == geometry::ShapeKind::Ellipsoid;
    for (int k = 0; k < 200; ++k) {
      const Vec3 d = rng.rotation() * Vec3::UnitX() * rng.uniform(0.5, 2.0);
      const collision::CoreProbe p = collision::probeBulletCore(s, L, d);
      EXPECT_EQ(p.customType, ellipsoid);
      EXPECT_NEAR(p.margin, s.rounding, 1e-15 * L);
      EXPECT_EQ(p.coreRadius, s.rounding);
      EXPECT_LT((p.support - s.coreSupport(d)).norm(), 1e-14 * L);
      EXPECT_LT((p.supportWithMargin - s.support(d)).norm(), 1e-14 * L);
    }
    // Along the cylinder's axis Bullet returns a rim point of the cap and we its centre: the
    // same support value.
    for (const Vec3& d : {Vec3(Vec3::UnitZ()), Vec3(-Vec3::UnitZ()), Vec3(Vec3::UnitX())}) {
      const collision::CoreProbe p = collision::probeBulletCore(s, L, d);
      EXPECT_NEAR(p.support.dot(d), s.coreSupport(d).dot(d), 1e-14 * L);
    }
  }
}

struct PairCase {
  const char* name;
  int a, b;  // indices into the shape list
};

TEST_P(CurvedAtScale, CoreDistanceMatchesBruteForce) {
  // Shallow contacts (cores apart, gap in (0.05, 1.95) r): GJK's distance against the
  // reference distance, for every pair kind with a curved core.
  const double L = GetParam();
  const double r = 0.02 * L;
  const std::vector<geometry::Shape> shapes{
      geometry::makeEllipsoid("ellipsoid", L * Vec3(0.5, 0.35, 0.25), r),
      geometry::makeCylinder("cylinder", 0.8 * L, 1.0 * L, r),
      geometry::makeCuboid("cube", L * Vec3(0.8, 0.8, 0.8), r),
      geometry::makeSphere("sphere", 0.3 * L)};
  collision::NarrowPhase np(shapes, L, kDetection);
  const PairCase pairs[] = {{"ellipsoid-ellipsoid", 0, 0}, {"ellipsoid-cube", 0, 2},
                            {"ellipsoid-sphere", 0, 3},    {"cylinder-cylinder", 1, 1},
                            {"cylinder-sphere", 1, 3},     {"cylinder-cube", 1, 2},
                            {"ellipsoid-cylinder", 0, 1}};
  Random rng(11);
  for (const PairCase& pc : pairs) {
    const geometry::Shape& A = shapes[static_cast<std::size_t>(pc.a)];
    const geometry::Shape& B = shapes[static_cast<std::size_t>(pc.b)];
    const double ra = A.kind == geometry::ShapeKind::Sphere ? A.radius : A.rounding;
    const double rb = B.kind == geometry::ShapeKind::Sphere ? B.radius : B.rounding;
    NarrowPhaseStats stats;
    double worstDepth = 0, worstAngle = 0, worstAxis = 0;
    for (int k = 0; k < 5; ++k) {
      const Quat qa = rng.rotation(), qb = rng.rotation();
      const Vec3 xa = L * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      const Vec3 u = rng.rotation() * Vec3::UnitX();
      // Apart along u by the target, then moved along the reference normal by the remainder:
      // translating B along the closest points' direction n changes the distance by exactly
      // the shift. Then the reference distance once more, where B ends up.
      const double target = r * rng.uniform(0.05, 1.95);
      const Vec3 hu = A.coreSupport(qa.conjugate() * u), hb = B.coreSupport(qb.conjugate() * -u);
      Vec3 xb = xa + (u.dot(qa * hu) - u.dot(qb * hb) + target) * u;
      const RefCore ca = refCore(A, xa, qa);
      const RefDistance d0 = coreDistance(ca, refCore(B, xb, qb), L);
      xb += (target - d0.distance) * d0.normal();
      const RefDistance ref = coreDistance(ca, refCore(B, xb, qb), L);
      ASSERT_GT(ref.distance, 0.1 * target) << pc.name;
      ContactGeometry g;
      const Pose pa{&A, xa, qa}, pb{&B, xb, qb};
      ASSERT_TRUE(np.collide(pc.a, pa, pc.b, pb, Vec3::Zero(), 0.0, g, stats)) << pc.name;
      const double overlap = ra + rb - ref.distance;
      worstDepth = std::max(worstDepth, std::abs(g.overlap - overlap) / L);
      worstAngle = std::max(worstAngle, angleBetween(g.normal, ref.normal()));
      // The overlap along GJK's normal by two support queries: at least the true overlap,
      // and above it only to second order in the normal's error.
      worstAxis = std::max(worstAxis,
                           std::abs(collision::overlapAlongAxis(pa, pb, g.normal) - overlap) / L);
    }
    // Cores apart: GJK answers all of them, and its answers pass the support check.
    EXPECT_EQ(stats.epaFallbacks, 0) << pc.name;
    // The reference is good to ~1e-11 L (golden-section brackets of 1e-11 L, polished by
    // alternating projections). GJK stops once its gap estimate stalls; on these curved cores
    // its distance is within ~5e-11 L of the truth. Its normal, like any direction taken from
    // a distance accurate to e, is good only to ~sqrt(2 e / gap) (1e-5 rad at the smallest
    // gaps here), but the overlap along it is off only to second order.
    EXPECT_LT(worstDepth, 1e-9) << pc.name;
    EXPECT_LT(worstAxis, 1e-9) << pc.name;
    EXPECT_LT(worstAngle, 1e-4) << pc.name;
  }
}

// Least overlap along axes near n: a compass search on the sphere over eight tangent
// directions (enough to follow the creases of the overlap function, which is not smooth where
// a support point jumps across a flat face), halving the step when none helps.
double compassLeast(const std::function<double(const Vec3&)>& overlapAlong, Vec3 n) {
  double least = overlapAlong(n);
  for (double step = 0.05; step > 1e-10;) {
    const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    bool moved = false;
    for (int k = 0; k < 8; ++k) {
      const double phi = k * kPi / 4;
      const Vec3 trial = (n + step * (std::cos(phi) * t1 + std::sin(phi) * t2)).normalized();
      const double v = overlapAlong(trial);
      if (v < least) {
        least = v;
        n = trial;
        moved = true;
      }
    }
    if (!moved) step *= 0.5;
  }
  return least;
}

TEST_P(CurvedAtScale, DeepOverlapIsTheLeastOverlapOverAxes) {
  // Overlapping cores go to EPA, whose answer is checked and improved with support queries.
  // Reference: the penetration depth of two convex bodies is the least overlap over all axes,
  // min_n h_A(n) + h_B(-n) - n . (x_B - x_A); here the least over 4000 directions, refined
  // by compass searches from the best few of them and from the narrow phase's own normal.
  const double L = GetParam();
  const double r = 0.01 * L;
  const std::vector<geometry::Shape> shapes{
      geometry::makeEllipsoid("ellipsoid", L * Vec3(0.5, 0.35, 0.25), r),
      geometry::makeCylinder("cylinder", 0.8 * L, 1.0 * L, r),
      geometry::makeCuboid("cube", L * Vec3(0.8, 0.8, 0.8), r)};
  collision::NarrowPhase np(shapes, L, kDetection);
  Random rng(21);
  std::vector<Vec3> dirs;
  for (int k = 0; k < 4000; ++k) dirs.push_back(rng.rotation() * Vec3::UnitX());
  const PairCase pairs[] = {{"ellipsoid-ellipsoid", 0, 0},
                            {"cylinder-cylinder", 1, 1},
                            {"cylinder-cube", 1, 2},
                            {"ellipsoid-cylinder", 0, 1}};
  for (const PairCase& pc : pairs) {
    const geometry::Shape& A = shapes[static_cast<std::size_t>(pc.a)];
    const geometry::Shape& B = shapes[static_cast<std::size_t>(pc.b)];
    NarrowPhaseStats stats;
    double worst = 0;
    for (int k = 0; k < 8;) {
      const Pose pa{&A, Vec3::Zero(), rng.rotation()};
      const Vec3 u = rng.rotation() * Vec3::UnitX();
      // The rounded bodies' extents along u overlap by 3 r to 0.05 L. That only bounds their
      // overlap from above; pairs whose cores turn out not to overlap are skipped.
      const double depth = rng.uniform(3 * r, 0.05 * L);
      Pose pb{&B, Vec3::Zero(), rng.rotation()};
      pb.position =
          (collision::supportWorld(pa, u).dot(u) - collision::supportWorld(pb, -u).dot(u) - depth) *
          u;
      auto overlapAlong = [&](const Vec3& n) {
        return collision::overlapAlongAxis(pa, pb, n.normalized());
      };
      std::vector<std::pair<double, Vec3>> sampled;
      for (const Vec3& d : dirs) sampled.emplace_back(overlapAlong(d), d);
      std::partial_sort(sampled.begin(), sampled.begin() + 3, sampled.end(),
                        [](const auto& x, const auto& y) { return x.first < y.first; });
      if (sampled[0].first < 2.5 * r) continue;
      ++k;
      ContactGeometry g;
      ASSERT_TRUE(np.collide(pc.a, pa, pc.b, pb, Vec3::Zero(), 0.0, g, stats)) << pc.name;
      double least = compassLeast(overlapAlong, g.normal);
      for (int j = 0; j < 3; ++j)
        least = std::min(least,
                         compassLeast(overlapAlong, sampled[static_cast<std::size_t>(j)].second));
      // The answer is the overlap along its own normal, an upper bound on the depth. (A few
      // pairs, whose sampled least overlap overstates the depth, have cores apart and get
      // GJK's answer, which agrees with its normal's overlap to ~1e-12 L.)
      EXPECT_NEAR(g.overlap, overlapAlong(g.normal), 1e-10 * L) << pc.name;
      worst = std::max(worst, (g.overlap - least) / L);
    }
    EXPECT_GT(stats.epaFallbacks, 0) << pc.name;
    EXPECT_EQ(stats.failures, 0) << pc.name;
    // The descent stops when a step turns the axis by less than 1e-10 rad. At a smooth
    // minimum the overlap is stationary, so that costs only second order; at a crease (a
    // cylinder's side against a flat face) the compass search and the descent meet within
    // ~3e-11 L.
    EXPECT_LT(worst, 1e-9) << pc.name;
  }
}

// Maximum of f over the extreme points of a placed core, by dense sampling and zooming in.
// The functions maximised here (the distance from the vessel's axis, the depth below the floor) are
// convex, so over the core their maximum is at an extreme point: any point of an ellipsoid's
// surface, or a point of a cylinder's two rim circles. A grid, then eight rounds of a finer
// grid around the best point, each a quarter of the previous window.
double maxOverCore(const geometry::Shape& s, const Pose& p,
                   const std::function<double(const Vec3&)>& f) {
  const Mat3 R = p.orientation.toRotationMatrix();
  if (s.kind == geometry::ShapeKind::Ellipsoid) {
    const Vec3 a = s.semiAxes;
    auto at = [&](double th, double ph) {
      return f(p.position + R * Vec3(a.x() * std::sin(th) * std::cos(ph),
                                     a.y() * std::sin(th) * std::sin(ph), a.z() * std::cos(th)));
    };
    double bt = 0, bp = 0, best = -std::numeric_limits<double>::infinity();
    const int nt = 60, np = 120;
    for (int i = 0; i <= nt; ++i)
      for (int j = 0; j < np; ++j) {
        const double th = kPi * i / nt, ph = 2 * kPi * j / np, v = at(th, ph);
        if (v > best) std::tie(best, bt, bp) = std::tuple(v, th, ph);
      }
    double wt = 1.5 * kPi / nt, wp = 1.5 * 2 * kPi / np;
    for (int round = 0; round < 8; ++round, wt *= 0.25, wp *= 0.25) {
      const double ct = bt, cp = bp;
      for (int i = -4; i <= 4; ++i)
        for (int j = -4; j <= 4; ++j) {
          const double th = std::clamp(ct + wt * i / 4, 0.0, kPi), ph = cp + wp * j / 4,
                       v = at(th, ph);
          if (v > best) std::tie(best, bt, bp) = std::tuple(v, th, ph);
        }
    }
    return best;
  }
  // Cylinder: the rims.
  double best = -std::numeric_limits<double>::infinity();
  for (double z : {-s.coreHalfLength, s.coreHalfLength}) {
    auto at = [&](double t) {
      return f(p.position + R * Vec3(s.coreRadius * std::cos(t), s.coreRadius * std::sin(t), z));
    };
    const int n = 720;
    double bt = 0, b = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j)
      if (at(2 * kPi * j / n) > b)
        std::tie(b, bt) = std::tuple(at(2 * kPi * j / n), 2 * kPi * j / n);
    double w = 1.5 * 2 * kPi / n;
    for (int round = 0; round < 10; ++round, w *= 0.25) {
      const double c = bt;
      for (int j = -4; j <= 4; ++j)
        if (at(c + w * j / 4) > b) std::tie(b, bt) = std::tuple(at(c + w * j / 4), c + w * j / 4);
    }
    best = std::max(best, b);
  }
  return best;
}

TEST_P(CurvedAtScale, WallsMatchDenseSamplingOfTheCore) {
  // The deepest point against a plane (support query) and inside a cylinder (ascent over
  // support points), against the maximum over samples of the core plus the rounding: both
  // walls' depth functions have unit gradient, so the rounded body reaches r beyond its core.
  const double L = GetParam();
  const std::vector<geometry::Shape> shapes{
      geometry::makeEllipsoid("ellipsoid", L * Vec3(0.5, 0.35, 0.25), 0.03 * L),
      geometry::makeEllipsoid("needle", L * Vec3(0.6, 0.12, 0.1), 0.01 * L),
      geometry::makeCylinder("cylinder", 0.8 * L, 1.0 * L, 0.03 * L),
      geometry::makeCylinder("disc", 1.0 * L, 0.2 * L, 0.02 * L),
      geometry::makeCylinder("rod", 0.2 * L, 1.2 * L, 0.02 * L)};
  Random rng(13);
  auto rho = [](const Vec3& x) { return std::hypot(x.x(), x.y()); };
  const double reach = 100 * L;  // every pose reports its overlap, touching or not
  for (const geometry::Shape& s : shapes) {
    double worst = 0;
    for (int k = 0; k < 30; ++k) {
      const Quat q = rng.rotation();
      ContactGeometry g;
      const Pose onPlane{&s, Vec3(L * rng.uniform(-1, 1), L * rng.uniform(-1, 1), 0.15 * L), q};
      ASSERT_TRUE(
          collision::collidePlane(onPlane, collision::PlaneWall{Vec3::UnitZ(), 0.0}, reach, g, kDetection));
      const double planeRef =
          maxOverCore(s, onPlane, [](const Vec3& x) { return -x.z(); }) + s.rounding;
      // Sampling can only miss the deepest point, never find a deeper one.
      EXPECT_GE(g.overlap, planeRef - 1e-12 * L) << s.name;
      worst = std::max(worst, (g.overlap - planeRef) / L);

      // A large vessel with the body at its wall, and a vessel not much larger than the body
      // with the body anywhere inside, down to straddling the axis.
      const double phi = rng.uniform(0, 2 * kPi);
      for (const auto& [R, rhoCentre] : {std::pair{3.0 * L, 3.0 * L - 0.15 * L},
                                         std::pair{0.9 * L, L * rng.uniform(0.0, 0.4)}}) {
        const Pose inside{&s, Vec3(rhoCentre * std::cos(phi), rhoCentre * std::sin(phi), L), q};
        ASSERT_TRUE(collision::collideCylinder(inside, collision::CylinderWall{R}, reach, g, kDetection));
        const double wallRef = maxOverCore(s, inside, rho) + s.rounding - R;
        EXPECT_GE(g.overlap, wallRef - 1e-12 * L) << s.name;
        worst = std::max(worst, (g.overlap - wallRef) / L);
        // The normal is the radial direction at the contact point, which lies on the body's
        // surface displaced by half the overlap.
        const Vec3 radial(g.point.x() / rho(g.point), g.point.y() / rho(g.point), 0);
        EXPECT_LT((g.normal - radial).norm(), 1e-12) << s.name;
        EXPECT_NEAR(rho(g.point), R + 0.5 * g.overlap, 1e-12 * L) << s.name;
      }
    }
    // The zoomed samples are within ~1e-12 L of the maximum.
    EXPECT_LT(worst, 1e-9) << s.name;
  }
}

TEST_P(CurvedAtScale, CylinderOnWallsInSpecialPosesIsExact) {
  // Poses where the support set in the radial direction is flat: the ascent must not stop at
  // the middle of a side segment or the centre of a cap. Core radius a, half-length h.
  const double L = GetParam();
  const geometry::Shape s = geometry::makeCylinder("c", 0.6 * L, 1.0 * L, 0.02 * L);
  const double a = s.coreRadius, h = s.coreHalfLength, r = s.rounding;
  const double R = 2 * L, x0 = 1.5 * L;
  const Quat axisTangential(Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitX()));  // axis along y
  const Quat axisRadial(Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitY()));      // axis along x
  struct Case {
    Quat q;
    double rhoMax;  // the core's largest distance from the axis
  };
  for (const Case& c : {Case{Quat::Identity(), x0 + a}, Case{axisTangential, std::hypot(x0 + a, h)},
                        Case{axisRadial, std::hypot(x0 + h, a)}}) {
    ContactGeometry g;
    ASSERT_TRUE(collision::collideCylinder(Pose{&s, Vec3(x0, 0, L), c.q},
                                           collision::CylinderWall{R}, 10 * L, g, kDetection));
    EXPECT_NEAR(g.overlap, c.rhoMax + r - R, 1e-14 * L);
  }
  // Flat on the floor: the cap's whole face is deepest.
  ContactGeometry g;
  ASSERT_TRUE(collision::collidePlane(Pose{&s, Vec3(0, 0, 0.49 * L), Quat::Identity()},
                                      collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, g, kDetection));
  EXPECT_NEAR(g.overlap, 0.01 * L, 1e-14 * L);
  EXPECT_LT((g.normal + Vec3::UnitZ()).norm(), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Units, CurvedAtScale, ::testing::Values(1.0, 1e-3));

}  // namespace
}  // namespace cdem
