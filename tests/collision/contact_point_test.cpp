// The face-centroid contact point against exact answers and against a brute-force twin that
// integrates the overlap's depth over a fine grid of the contact plane.
#include <gtest/gtest.h>

#include <cmath>

#include "cdem/collision/contact_point.h"
#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"
#include "cdem/random.h"

namespace cdem {
namespace {

using collision::Pose;
ContactPointOptions method(ContactPointMethod m, CentroidWeight w = CentroidWeight::Depth) {
  ContactPointOptions o;
  o.method = m;
  o.weight = w;
  return o;
}

// The contact of shapes[0] at pose a with shapes[1] at pose b, by the given method.
ContactGeometry contact(const std::vector<geometry::Shape>& shapes, double L, const Pose& a,
                        const Pose& b, const ContactPointOptions& options) {
  const collision::NarrowPhase np(shapes, L, options);
  ContactGeometry g;
  NarrowPhaseStats stats;
  EXPECT_TRUE(np.collide(0, a, 1, b, Vec3::Zero(), 0.0, g, stats));
  EXPECT_GT(g.overlap, 0.0);
  return g;
}

// The design's case: unit cubes, aligned, one on the other, offset (0.7, 0.2), overlap 0.01.
// The touching area is x in [0.2, 0.5], y in [-0.3, 0.5]: centroid (0.35, 0.1), at mid-depth
// z = 0.495. The rounding trims every face by the same r on each side, so the centroid of the
// flat parts is the same. The witness and Bullet's 4-point manifold miss it.
TEST(FaceCentroid, OffsetCubesTouchAtTheCentroidOfTheirOverlapRectangle) {
  for (double L : {1.0, 0.001}) {
    const std::vector<geometry::Shape> shapes{geometry::makeCuboid("a", Vec3::Constant(L)),
                                              geometry::makeCuboid("b", Vec3::Constant(L))};
    const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
    const Pose b{&shapes[1], L * Vec3(0.7, 0.2, 0.99), Quat::Identity()};
    const Vec3 expected = L * Vec3(0.35, 0.1, 0.495);
    const ContactGeometry fc = contact(shapes, L, a, b, method(ContactPointMethod::FaceCentroid));
    EXPECT_LT((fc.point - expected).norm(), 1e-9 * L);
    EXPECT_NEAR(fc.overlap, 0.01 * L, 1e-9 * L);
    EXPECT_EQ(fc.featureA, FeatureKind::Face);
    EXPECT_EQ(fc.featureB, FeatureKind::Face);
    const ContactGeometry area =
        contact(shapes, L, a, b, method(ContactPointMethod::FaceCentroid, CentroidWeight::Area));
    EXPECT_LT((area.point - expected).norm(), 1e-9 * L);

    const ContactGeometry epa = contact(shapes, L, a, b, method(ContactPointMethod::Epa));
    const ContactGeometry bm = contact(shapes, L, a, b, method(ContactPointMethod::BulletManifold));
    std::printf("L = %g: witness (%.3f, %.3f), Bullet manifold (%.3f, %.3f), centroid (0.35, 0.10)\n",
                L, epa.point.x() / L, epa.point.y() / L, bm.point.x() / L, bm.point.y() / L);
    // Bullet clips the rectangle to its 4 corners and keeps them all: their mean is the
    // centroid here (with more than 4 clipped points it is not, see the rotated case).
    EXPECT_NEAR(bm.overlap, 0.01 * L, 1e-6 * L);
    EXPECT_NEAR(bm.point.z(), expected.z(), 1e-6 * L);
  }
}

// Turned 30 degrees about the normal and offset, the touching area is a polygon of more than
// 4 corners. The face-centroid point is its centroid (the twin below checks it); the witness
// and Bullet's 4 kept points are elsewhere.
TEST(FaceCentroid, TurnedFacesShowWhereWitnessAndManifoldMiss) {
  const double L = 1.0;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("a", Vec3::Constant(L), 0.0),
                                            geometry::makeCuboid("b", Vec3::Constant(L), 0.0)};
  const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
  const Pose b{&shapes[1], Vec3(0.45, 0.3, 0.995), Quat(Eigen::AngleAxisd(kPi / 6, Vec3::UnitZ()))};
  const ContactGeometry fc = contact(shapes, L, a, b, method(ContactPointMethod::FaceCentroid));
  const ContactGeometry epa = contact(shapes, L, a, b, method(ContactPointMethod::Epa));
  const ContactGeometry bm = contact(shapes, L, a, b, method(ContactPointMethod::BulletManifold));
  std::printf("centroid (%.3f, %.3f), witness (%.3f, %.3f), Bullet manifold (%.3f, %.3f)\n",
              fc.point.x(), fc.point.y(), epa.point.x(), epa.point.y(), bm.point.x(), bm.point.y());
  EXPECT_GT((epa.point - fc.point).head<2>().norm(), 0.02 * L);
  EXPECT_GT((bm.point - fc.point).head<2>().norm(), 0.01 * L);
}

// A cube offset by 40% of its edge on another: the partial face contact.
TEST(FaceCentroid, FortyPercentOffsetGivesTheRectangleCentroid) {
  const double L = 0.01;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("a", Vec3::Constant(L)),
                                            geometry::makeCuboid("b", Vec3::Constant(L))};
  const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
  const Pose b{&shapes[1], L * Vec3(0.4, 0, 0.999), Quat::Identity()};
  const ContactGeometry g = contact(shapes, L, a, b, method(ContactPointMethod::FaceCentroid));
  // Overlap x in [-0.1, 0.5], y in [-0.5, 0.5].
  EXPECT_LT((g.point - L * Vec3(0.2, 0, 0.4995)).norm(), 1e-9 * L);
}

// A polytope given by its flat faces (rounding 0), placed: m . y <= c inside.
struct HalfSpaces {
  std::vector<Vec3> m;
  std::vector<double> c;
  explicit HalfSpaces(const Pose& p) {
    for (const geometry::FlatFace& f : p.shape->flatFaces()) {
      m.push_back(p.orientation * f.normal);
      c.push_back(f.offset + m.back().dot(p.position));
    }
  }
  // The body's extent [lo, hi] along the ray x + t n; false if the ray misses it.
  bool extentAlong(const Vec3& x, const Vec3& n, double& lo, double& hi) const {
    lo = -1e300;
    hi = 1e300;
    for (std::size_t k = 0; k < m.size(); ++k) {
      const double mn = m[k].dot(n), mx = m[k].dot(x);
      if (std::abs(mn) < 1e-15) {
        if (mx > c[k]) return false;
        continue;
      }
      const double t = (c[k] - mx) / mn;
      if (mn > 0) hi = std::min(hi, t);
      else lo = std::max(lo, t);
    }
    return lo <= hi;
  }
};

// The brute-force twin: the depth-weighted centroid of the overlap, integrated on a grid of
// the contact plane from the exact extents of both bodies.
Vec3 bruteForceCentroid(const Pose& a, const Pose& b, const ContactGeometry& g, double halfWidth,
                        int cells) {
  const HalfSpaces ha(a), hb(b);
  const Vec3 n = g.normal;
  const Vec3 u = n.unitOrthogonal(), v = n.cross(u);
  double W = 0;
  Vec3 M = Vec3::Zero();
  const double h = 2 * halfWidth / cells;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j) {
      const Vec3 x = g.point + (-halfWidth + (i + 0.5) * h) * u + (-halfWidth + (j + 0.5) * h) * v;
      double loA, hiA, loB, hiB;
      if (!ha.extentAlong(x, n, loA, hiA) || !hb.extentAlong(x, n, loB, hiB)) continue;
      const double depth = hiA - loB;  // A reaches up to hiA, B comes down to loB
      if (depth <= 0) continue;
      W += depth;
      M += depth * (x + 0.5 * (hiA + loB) * n);
    }
  return M / W;
}

// Random near-parallel flat contacts of sharp polytopes: cube on cube, cube on tetrahedron,
// tetrahedron on tetrahedron, each tilted below the feature angle, turned and offset at
// random. The fast path (clipping in the plane, a linear depth, exact triangle integrals)
// agrees with the grid integral to the grid's resolution.
TEST(FaceCentroid, DepthWeightedCentroidMatchesBruteForceIntegral) {
  const double L = 1.0;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", Vec3(1.0, 0.8, 0.6), 0.0),
                                            geometry::makeRegularTetrahedron("tet", 1.4, 0.0)};
  // Rests a shape on its face with outward normal -z in the body: the rotation taking the
  // given face normal to the given world direction.
  auto faceTo = [&](int shape, const Vec3& world) {
    const Vec3 nf = shapes[static_cast<std::size_t>(shape)].flatFaces()[0].normal;
    return Quat::FromTwoVectors(nf, world);
  };
  Random rng(11);
  int compared = 0;
  for (int k = 0; k < 60; ++k) {
    const int sa = k % 2, sb = (k / 2) % 2;
    const std::vector<geometry::Shape> pair{shapes[static_cast<std::size_t>(sa)],
                                            shapes[static_cast<std::size_t>(sb)]};
    const double tilt = rng.uniform(0.0, 0.009);  // inside the feature angle (0.01 rad)
    const Vec3 tiltAxis = Eigen::AngleAxisd(rng.uniform(0, 2 * kPi), Vec3::UnitZ()) * Vec3::UnitX();
    const Quat qa = faceTo(sa, Vec3::UnitZ());
    const Quat qb = Eigen::AngleAxisd(tilt, tiltAxis) *
                    Eigen::AngleAxisd(rng.uniform(0, 2 * kPi), Vec3::UnitZ()) * faceTo(sb, -Vec3::UnitZ());
    const Pose a{&pair[0], Vec3::Zero(), qa};
    const double topA = collision::supportWorld(a, Vec3::UnitZ()).z();
    Pose b{&pair[1], Vec3(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 0), qb};
    const double bottomB = collision::supportWorld(b, -Vec3::UnitZ()).z();
    b.position.z() = topA - bottomB - rng.uniform(0.002, 0.01);
    const collision::NarrowPhase np(pair, L, method(ContactPointMethod::FaceCentroid));
    ContactGeometry g;
    NarrowPhaseStats stats;
    // A tilted tetrahedron wider than the face below may reach down outside it: no contact.
    if (!np.collide(0, a, 1, b, Vec3::Zero(), 0.0, g, stats)) continue;
    if (g.featureA != FeatureKind::Face || g.featureB != FeatureKind::Face) continue;
    ASSERT_FALSE(g.centroidFallback);
    const Vec3 brute = bruteForceCentroid(a, b, g, 1.0, 1000);
    // The grid's cell is 1/500 of the width. Where the overlap is only a strip along an edge
    // (width about overlap / tilt), fewer cells cover it and the grid's error grows as the
    // strip narrows: the tolerance follows.
    const double strip = std::min(1.0, g.overlap / std::max(tilt, 1e-12));
    const double tolerance = 1e-3 * L * std::max(1.0, 0.1 / strip);
    EXPECT_LT((g.point - brute).norm(), tolerance)
        << "case " << k << " tilt " << tilt << " ours " << g.point.transpose() << " brute "
        << brute.transpose() << " normal " << g.normal.transpose() << " overlap " << g.overlap;
    ++compared;
  }
  EXPECT_GE(compared, 40);
}

// Edge on face: a cube turned 45 degrees about x stands on its edge on another cube, the
// edge overhanging the lower cube's side. The touching part is the edge over the face.
TEST(FaceCentroid, EdgeOnFaceTouchesAtTheMiddleOfTheCoveredPart) {
  const double L = 0.01;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("a", Vec3::Constant(L)),
                                            geometry::makeCuboid("b", Vec3::Constant(L))};
  const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
  const Quat q(Eigen::AngleAxisd(kPi / 4, Vec3::UnitX()));
  Pose b{&shapes[1], Vec3(0.6 * L, 0, 0), q};
  b.position.z() = 0.5 * L - collision::supportWorld(b, -Vec3::UnitZ()).z() - 1e-5 * L;
  const ContactGeometry g = contact(shapes, L, a, b, method(ContactPointMethod::FaceCentroid));
  EXPECT_EQ(g.featureA, FeatureKind::Face);
  EXPECT_EQ(g.featureB, FeatureKind::Segment);
  // B's edge (flat part) spans x in 0.6 L +- (L/2 - r); A's face (flat part) ends at L/2 - r.
  const double r = shapes[0].rounding;
  const double lo = 0.6 * L - (0.5 * L - r), hi = 0.5 * L - r;
  EXPECT_NEAR(g.point.x(), 0.5 * (lo + hi), 1e-9 * L);
  EXPECT_NEAR(g.point.y(), 0.0, 1e-9 * L);
}

// Edge across edge: the touching area is the crossing point.
TEST(FaceCentroid, CrossedEdgesTouchAtTheirCrossing) {
  const double L = 0.01;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("a", Vec3::Constant(L)),
                                            geometry::makeCuboid("b", Vec3::Constant(L))};
  const Pose a{&shapes[0], Vec3(0.1, 0.2, 0) * L, Quat(Eigen::AngleAxisd(kPi / 4, Vec3::UnitX()))};
  Pose b{&shapes[1], Vec3(0.3, -0.1, 0) * L, Quat(Eigen::AngleAxisd(kPi / 4, Vec3::UnitY()))};
  const double top = collision::supportWorld(a, Vec3::UnitZ()).z();
  b.position.z() = top - collision::supportWorld(b, -Vec3::UnitZ()).z() - 1e-4 * L;
  const ContactGeometry g = contact(shapes, L, a, b, method(ContactPointMethod::FaceCentroid));
  EXPECT_EQ(g.featureA, FeatureKind::Segment);
  EXPECT_EQ(g.featureB, FeatureKind::Segment);
  // A's top edge runs along x at y = 0.2 L; B's bottom edge along y at x = 0.3 L.
  EXPECT_NEAR(g.point.x(), 0.3 * L, 1e-9 * L);
  EXPECT_NEAR(g.point.y(), 0.2 * L, 1e-9 * L);
  EXPECT_NEAR(g.point.z(), top - 0.5e-4 * L, 1e-9 * L);
}

// Cap on cap, axes parallel and offset: the touching area is the lens of two discs, whose
// centroid the twin integrates on a grid. Caps are 64-gons of equal area.
TEST(FaceCentroid, CylinderCapsTouchAtTheLensCentroid) {
  const double d1 = 0.02, d2 = 0.012;
  const std::vector<geometry::Shape> shapes{geometry::makeCylinder("a", d1, 0.01),
                                            geometry::makeCylinder("b", d2, 0.01)};
  const double L = 0.01;
  const double s = 0.011;  // centre distance
  const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
  const Pose b{&shapes[1], Vec3(s, 0, 0.01 - 1e-5), Quat::Identity()};
  const ContactGeometry g = contact(shapes, L, a, b, method(ContactPointMethod::FaceCentroid));
  EXPECT_EQ(g.featureA, FeatureKind::Face);
  EXPECT_EQ(g.featureB, FeatureKind::Face);
  // Lens of the flat discs (radii d/2 - r) by grid integration.
  const double r1 = 0.5 * d1 - shapes[0].rounding, r2 = 0.5 * d2 - shapes[1].rounding;
  double area = 0, mx = 0;
  const int n = 2000;
  const double h = 2 * r1 / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = -r1 + (i + 0.5) * h, y = -r1 + (j + 0.5) * h;
      if (x * x + y * y <= r1 * r1 && (x - s) * (x - s) + y * y <= r2 * r2) {
        area += 1;
        mx += x;
      }
    }
  EXPECT_NEAR(g.point.x(), mx / area, 1e-3 * r2);
  EXPECT_NEAR(g.point.y(), 0.0, 1e-3 * r2);
}

// A cylinder lying on its side on a plane touches along a line: the point is its middle.
TEST(FaceCentroid, CylinderOnItsSideTouchesUnderItsCentre) {
  const std::vector<geometry::Shape> shapes{geometry::makeCylinder("c", 0.01, 0.03)};
  const Quat q(Eigen::AngleAxisd(kPi / 2, Vec3(1, 1, 0).normalized()));
  const Pose p{&shapes[0], Vec3(0.001, 0.002, 0.005 - 1e-6), q};
  ContactGeometry g;
  ASSERT_TRUE(collision::collidePlane(p, collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, g,
                                        method(ContactPointMethod::FaceCentroid)));
  EXPECT_EQ(g.featureA, FeatureKind::Segment);
  EXPECT_NEAR(g.point.x(), 0.001, 1e-12);
  EXPECT_NEAR(g.point.y(), 0.002, 1e-12);
  EXPECT_NEAR(g.point.z(), -0.5e-6, 1e-12);
}

// A cube on a plane, tilted by a small angle about y: over the face's projection, of
// half-width A, the depth grows linearly, d(X) = c + tan(tilt) X, and the weighted centroid is
// the integral of X d over that of d, over the part where d >= 0 (towards the deeper side).
// Flat, it is under the centre.
TEST(FaceCentroid, TiltedFaceOnPlaneShiftsTowardsTheDeeperSide) {
  const double L = 0.01;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("c", Vec3::Constant(L))};
  const double a = 0.5 * L - shapes[0].rounding;  // half-width of the flat face
  const double c = 2e-3 * L;                       // depth under the face's centre
  for (double tilt : {0.0, 0.002, 0.005, 0.009}) {
    const Quat q(Eigen::AngleAxisd(tilt, Vec3::UnitY()));
    Pose p{&shapes[0], Vec3(0.003, -0.001, 0), q};
    const Vec3 faceCentre = q * Vec3(0, 0, -0.5 * L);
    p.position.z() = -faceCentre.z() - c;
    ContactGeometry g;
    ASSERT_TRUE(collision::collidePlane(p, collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, g,
                                        method(ContactPointMethod::FaceCentroid)));
    EXPECT_EQ(g.featureA, FeatureKind::Face);
    // The face's lower side is +x (rotation about +y lowers it): d(X) = c + slope X.
    const double A = a * std::cos(tilt), slope = std::tan(tilt);
    const double lo = slope > 0 ? std::max(-A, -c / slope) : -A, hi = A;
    auto integral = [&](int power) {  // of X^power (c + slope X) over [lo, hi]
      auto F = [&](double X) {
        return c * std::pow(X, power + 1) / (power + 1) + slope * std::pow(X, power + 2) / (power + 2);
      };
      return F(hi) - F(lo);
    };
    const double expectedX = p.position.x() + faceCentre.x() + integral(1) / integral(0);
    EXPECT_NEAR(g.point.x(), expectedX, 1e-7 * L) << "tilt " << tilt;
    EXPECT_NEAR(g.point.y(), p.position.y(), 1e-9 * L);
  }
}

// The witness method leaves the narrow phase's point alone.
TEST(FaceCentroid, EpaMethodKeepsTheWitnessPoint) {
  const double L = 0.01;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("c", Vec3::Constant(L))};
  const Pose p{&shapes[0], Vec3(0, 0, 0.5 * L - 1e-5), Quat::Identity()};
  ContactGeometry witness, fc;
  ASSERT_TRUE(collision::collidePlane(p, collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, witness,
                                      method(ContactPointMethod::Epa)));
  ASSERT_TRUE(collision::collidePlane(p, collision::PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, fc,
                                      method(ContactPointMethod::FaceCentroid)));
  EXPECT_EQ(witness.featureA, FeatureKind::Point);
  EXPECT_GT(std::hypot(witness.point.x(), witness.point.y()), 0.3 * L);  // a corner
  EXPECT_LT(std::hypot(fc.point.x(), fc.point.y()), 1e-12);
}

// The check of EPA against candidate axes: aligned cubes deep enough that the cores overlap
// (EPA's case), where Bullet's EPA is known to return a diagonal.
TEST(FaceCentroid, DeepAlignedCubesGetTheFaceNormalAndTheTrueDepth) {
  const double L = 1.0;
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("a", Vec3::Constant(L), 0.0),
                                            geometry::makeCuboid("b", Vec3::Constant(L), 0.0)};
  for (const Vec3& offset : {Vec3(0.2, 0, 0.99), Vec3(0, 0, 0.9), Vec3(0.7, 0.2, 0.99)}) {
    const ContactGeometry g =
        contact(shapes, L, Pose{&shapes[0], Vec3::Zero(), Quat::Identity()},
                Pose{&shapes[1], offset, Quat::Identity()}, method(ContactPointMethod::FaceCentroid));
    EXPECT_NEAR(g.overlap, 1.0 - offset.z(), 1e-9);
    EXPECT_NEAR(g.normal.z(), 1.0, 1e-9);
  }
}

}  // namespace
}  // namespace cdem
