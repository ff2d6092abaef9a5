// The crowned contact point against a brute-force twin that maximises the crowned depth over
// the whole surfaces of both bodies on a fine grid of the contact plane (not only over the
// support features), and sweeps through feature changes that the depth and the point must
// cross without a step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>

#include "cdem/collision/contact_point.h"
#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"
#include "cdem/contact/force_law.h"
#include "cdem/geometry/generators.h"
#include "cdem/random.h"

namespace cdem {
namespace {

using collision::Pose;
ContactPointOptions crowned() {
  ContactPointOptions o;
  o.method = ContactPointMethod::Crowned;
  return o;
}

bool crowned(const Pose& p) {
  return p.shape->kind == geometry::ShapeKind::Polyhedron || p.shape->kind == geometry::ShapeKind::Cylinder;
}

// The crown of the model: c (|y|^2 - h^2), c = angle / (2 rho), y a core point from the centre.
double crownAt(const Pose& p, const Vec3& corePoint, double angle) {
  if (!crowned(p)) return 0;
  const geometry::Shape& s = *p.shape;
  const double c = angle / (2 * (s.boundingRadius - s.rounding));
  return c * ((corePoint - p.position).squaredNorm() - s.coreInradius * s.coreInradius);
}

// The crown's depth factor of the model at crowned depth D: 1 + phi(D / ref - 1), phi(u) =
// 0, u^2 / 2, u - 1/2 below 0, in [0, 1] and above, ref = kDeepCrownDepth rho (the smaller rho).
double crownFactor(double depth, const Pose& a, const Pose* b) {
  double rho = crowned(a) ? a.shape->boundingRadius - a.shape->rounding : 0.0;
  if (b && crowned(*b)) {
    const double rb = b->shape->boundingRadius - b->shape->rounding;
    rho = rho > 0 ? std::min(rho, rb) : rb;
  }
  if (!(rho > 0)) return 1.0;
  const double u = depth / (collision::kDeepCrownDepth * rho) - 1;
  return 1 + (u <= 0 ? 0 : u < 1 ? 0.5 * u * u : u - 0.5);
}

// Where the line x + t n enters (lower) and leaves (upper) a placed polytope core, or false.
// A line through a vertex or along an edge touches the core at one point; rounding may put
// its entry a hair after its exit, which counts as touching.
bool lineThroughCore(const Pose& p, const Vec3& x, const Vec3& n, double& lower, double& upper) {
  lower = -std::numeric_limits<double>::infinity();
  upper = std::numeric_limits<double>::infinity();
  for (const geometry::Face& f : p.shape->core.faces()) {
    const Vec3 m = p.orientation * f.normal;
    const double offset = f.offset + m.dot(p.position);
    const double mn = m.dot(n), t = (offset - m.dot(x)) / mn;
    if (mn > 0) upper = std::min(upper, t);
    else if (mn < 0) lower = std::max(lower, t);
    else if (m.dot(x) > offset) return false;
  }
  if (lower > upper + 1e-12 * p.shape->boundingRadius) return false;
  upper = std::max(upper, lower);
  lower = std::min(lower, upper);
  return true;
}

// The crowned depth along n at the line through x: A's core surface reaching up along n,
// B's (or the plane through wallPoint with normal -n, for a null b) coming down, over the
// whole surfaces; -inf where the line misses a body.
double crownedDepthAt(const Pose& a, const Pose* b, const Vec3& wallPoint, const Vec3& n, const Vec3& x,
                      double angle, double factor) {
  const double none = -std::numeric_limits<double>::infinity();
  double loA, hiA;
  if (!lineThroughCore(a, x, n, loA, hiA)) return none;
  double bottomB, crownB = 0;
  if (b) {
    double loB, hiB;
    if (!lineThroughCore(*b, x, n, loB, hiB)) return none;
    bottomB = loB;
    crownB = crownAt(*b, x + loB * n, angle);
  } else {
    bottomB = n.dot(wallPoint - x);
  }
  return hiA - bottomB + a.shape->rounding + (b ? b->shape->rounding : 0.0) -
         factor * (crownAt(a, x + hiA * n, angle) + crownB);
}

// Its maximum over a grid of the contact plane, refined around the best sample with
// windows a third as wide each time. `coarseCell` is the first grid's spacing: the depth's
// slope is below 2 (a corner's faces), so the true maximum is within 2 coarseCell of the best
// sample, and within 2 `cell` of it when the last window holds it.
struct Brute {
  double depth = -std::numeric_limits<double>::infinity();
  double coarseCell = 0, cell = 0;
};
Brute bruteForce(const Pose& a, const Pose* b, const Vec3& wallPoint, const Vec3& n, const Vec3& origin,
                 double halfWidth, double angle, double factor) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = n.cross(helper).normalized(), v = n.cross(u);
  Brute best;
  Vec3 centre = origin - n.dot(origin) * n;
  double half = halfWidth;
  const int cells = 150;
  for (int level = 0; level < 8; ++level) {
    Vec3 bestX = centre;
    for (int i = 0; i <= cells; ++i)
      for (int j = 0; j <= cells; ++j) {
        const Vec3 x = centre + half * ((2.0 * i / cells - 1) * u + (2.0 * j / cells - 1) * v);
        const double d = crownedDepthAt(a, b, wallPoint, n, x, angle, factor);
        if (d > best.depth) {
          best.depth = d;
          bestX = x;
        }
      }
    best.cell = 2 * half / cells;
    if (level == 0) best.coarseCell = best.cell;
    centre = bestX;
    half /= 3;
  }
  return best;
}

// The checks of the twin: no sample of the surfaces lies deeper than the answer; the answer
// is the surfaces' true depth at its own point (a depth that no surface point reaches, as a
// face's plane continued past its rim would give, fails here); and the best sample is within
// the grid's resolution of it. The answer's own depth is checked to 1e-11 L, about 1e-7 of
// the crown's height near a face's corner (the largest difference seen is 2e-12 L, where the
// point lies within 1e-3 L of two rims).
// Deep contacts scale the crown by the factor of their depth, which the answer's own depth
// gives (a fixed point of the model); the twin maximises with that factor.
void expectTheMaximum(const ContactGeometry& g, const Pose& a, const Pose* b, const Vec3& wallPoint,
                      double halfWidth, double angle, double L, const std::string& what) {
  const double factor = crownFactor(g.overlap, a, b);
  const Brute brute = bruteForce(a, b, wallPoint, g.normal, g.point, halfWidth, angle, factor);
  EXPECT_LE(brute.depth, g.overlap + 1e-12 * L) << what;
  EXPECT_NEAR(crownedDepthAt(a, b, wallPoint, g.normal, g.point, angle, factor), g.overlap, 1e-11 * L) << what;
  EXPECT_GE(brute.depth, g.overlap - 2 * brute.coarseCell) << what;
}

Quat tilt(double angle, double azimuth) {
  return Quat(Eigen::AngleAxisd(angle, Vec3(std::cos(azimuth), std::sin(azimuth), 0)));
}

TEST(Crowned, DepthIsTheMaximumOverTheWholeSurfacesOnAPlane) {
  const double L = 0.01;
  const ContactPointOptions o = crowned();
  const std::vector<geometry::Shape> shapes{
      geometry::makeCuboid("cube", Vec3::Constant(L)),
      geometry::makeCuboid("post", Vec3(L, 0.5 * L, 0.25 * L)),
      geometry::makePolyhedron("tet", geometry::tetrahedronVertices(L, 1.0, 0.0))};
  Random rng(7);
  int checked = 0;
  for (const geometry::Shape& shape : shapes)
    for (int k = 0; k < 40; ++k) {
      // A face near the floor: one of the body's faces turned down, tilted by up to three
      // feature angles, so that faces, edges and corners all come down first.
      const geometry::Face& face = shape.core.faces()[static_cast<std::size_t>(k) % shape.core.faces().size()];
      const Quat down = Quat::FromTwoVectors(face.normal, -Vec3::UnitZ());
      const Quat q = tilt(3 * o.featureAngle * rng.uniform(), 2 * kPi * rng.uniform()) *
                     Quat(Eigen::AngleAxisd(2 * kPi * rng.uniform(), Vec3::UnitZ())) * down;
      const Pose body{&shape, Vec3::Zero(), q};
      const Vec3 low = collision::supportWorld(body, -Vec3::UnitZ());
      const Pose placed{&shape, Vec3(0, 0, -1e-4 * L - low.z()), q};
      ContactGeometry g;
      ASSERT_TRUE(collision::collidePlane(placed, {Vec3::UnitZ(), 0.0}, 0.0, g, o));
      expectTheMaximum(g, placed, nullptr, Vec3::Zero(), shape.boundingRadius, o.crownAngle, L,
                       shape.name + " " + std::to_string(k));
      ++checked;
    }
  EXPECT_EQ(checked, 120);
}

TEST(Crowned, DepthIsTheMaximumOverTheWholeSurfacesOfTwoBodies) {
  const double L = 0.01;
  const ContactPointOptions o = crowned();
  const std::vector<geometry::Shape> shapes{
      geometry::makeCuboid("cube", Vec3::Constant(L)),
      geometry::makePolyhedron("tet", geometry::tetrahedronVertices(L, 1.0, 0.0)),
      geometry::makeCuboid("slab", Vec3(2 * L, 2 * L, 0.5 * L))};
  const collision::NarrowPhase np(shapes, L, o);
  Random rng(11);
  int checked = 0;
  for (std::size_t ia = 0; ia < shapes.size(); ++ia)
    for (std::size_t ib = 0; ib < shapes.size(); ++ib)
      for (int k = 0; k < 20; ++k) {
        // B's face k down on A's top face, offset sideways and tilted by up to three
        // feature angles, its lowest point 2e-3 of the size below A's highest.
        const geometry::Shape& sa = shapes[ia];
        const geometry::Shape& sb = shapes[ib];
        const geometry::Face& fa = sa.core.faces()[static_cast<std::size_t>(k) % sa.core.faces().size()];
        const geometry::Face& fb = sb.core.faces()[static_cast<std::size_t>(k + 1) % sb.core.faces().size()];
        const Quat qa = Quat::FromTwoVectors(fa.normal, Vec3::UnitZ());
        const Quat qb = tilt(3 * o.featureAngle * rng.uniform(), 2 * kPi * rng.uniform()) *
                        Quat(Eigen::AngleAxisd(2 * kPi * rng.uniform(), Vec3::UnitZ())) *
                        Quat::FromTwoVectors(fb.normal, -Vec3::UnitZ());
        const Pose a{&sa, Vec3::Zero(), qa};
        const double top = collision::supportWorld(a, Vec3::UnitZ()).z();
        const Vec3 shift(0.2 * L * (2 * rng.uniform() - 1), 0.2 * L * (2 * rng.uniform() - 1), 0);
        const Pose b0{&sb, shift, qb};
        const double bottom = collision::supportWorld(b0, -Vec3::UnitZ()).z();
        const Pose b{&sb, shift + Vec3(0, 0, top - bottom - 2e-3 * L), qb};
        ContactGeometry g;
        NarrowPhaseStats stats;
        // Not every lowest point of B lies over A: only the pairs that meet count.
        if (!np.collide(static_cast<ShapeId>(ia), a, static_cast<ShapeId>(ib), b, Vec3::Zero(), 0.0, g, stats))
          continue;
        EXPECT_FALSE(g.centroidFallback) << sa.name << "/" << sb.name << " " << k;
        expectTheMaximum(g, a, &b, Vec3::Zero(), std::min(sa.boundingRadius, sb.boundingRadius) + shift.norm(),
                         o.crownAngle, L, sa.name + "/" + sb.name + " " + std::to_string(k));
        ++checked;
      }
  EXPECT_GE(checked, 90);
}

// A corner of a tetrahedron over the rim of a cube's top face, inside and just beyond it
// (within the rounding): where the corner is beyond the face, the face's plane continued
// under it would rise above the cube.
TEST(Crowned, CornerNearTheRimOfAFaceTouchesTheSurfaceThatIsThere) {
  const double L = 0.01;
  const ContactPointOptions o = crowned();
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", Vec3::Constant(L)),
                                            geometry::makePolyhedron("tet", geometry::tetrahedronVertices(L, 1.0, 0.0))};
  const collision::NarrowPhase np(shapes, L, o);
  const double r = shapes[0].rounding, rim = 0.5 * L - r;
  Random rng(5);
  int beyond = 0, checked = 0;  // poses with the corner beyond the rim, and poses compared
  for (int k = 0; k < 150; ++k) {
    const Pose a{&shapes[0], Vec3::Zero(), Quat::Identity()};
    // The tetrahedron's corner straight down, turned at random about the vertical and tilted a
    // little, its tip between 2r inside and 2r beyond the rim.
    const geometry::Shape& tet = shapes[1];
    const Vec3 tip = tet.core.vertices()[0].normalized();
    const Quat q = tilt(0.02 * rng.uniform(), 2 * kPi * rng.uniform()) *
                   Quat(Eigen::AngleAxisd(2 * kPi * rng.uniform(), Vec3::UnitZ())) * Quat::FromTwoVectors(tip, -Vec3::UnitZ());
    const Pose b0{&tet, Vec3::Zero(), q};
    const Vec3 low = collision::supportWorld(b0, -Vec3::UnitZ());
    const double x = rim + r * (4 * rng.uniform() - 2);
    const Pose b{&tet, Vec3(x, 0.2 * L * (2 * rng.uniform() - 1), 0.5 * L - 2e-4 * L) - low, q};
    ContactGeometry g;
    NarrowPhaseStats stats;
    if (!np.collide(0, a, 1, b, Vec3::Zero(), 0.0, g, stats)) continue;
    if (collision::supportWorld(b, -g.normal).x() > rim) ++beyond;
    expectTheMaximum(g, a, &b, Vec3::Zero(), 2 * r + 0.001 * L, o.crownAngle, L, std::to_string(k));
    ++checked;
  }
  EXPECT_GE(checked, 80);
  EXPECT_GE(beyond, 5);
}

// A body on the floor tilted through the feature angle and beyond, about several axes: the
// crowned depth and its point move by at most what the tilt's step can move them (the depth by
// the lever arm, rho, the point by the crown's rolling radius, rho / crownAngle, per radian),
// where the face-centroid's Winkler depth jumps at the feature angle.
struct Sweep {
  double largestDepthStep = 0;  // |dD| / (rho dpsi)
  double largestPointStep = 0;  // |dx| / ((rho / crownAngle + rho) dpsi)
  int featureChanges = 0;
};
Sweep sweepOnFloor(const geometry::Shape& shape, const Quat& base, double azimuth, const ContactPointOptions& o,
                   double floorDepth = 1e-4) {
  const int steps = 3000;
  const double span = 3 * o.featureAngle;
  const double rho = shape.boundingRadius;
  Sweep s;
  double lastDepth = 0;
  Vec3 lastPoint = Vec3::Zero();
  FeatureKind lastFeature = FeatureKind::Point;
  for (int i = 0; i <= steps; ++i) {
    const double psi = -span + 2 * span * i / steps;
    const Quat q = tilt(psi, azimuth) * base;
    // The body's centre stays put; the floor sits floorDepth of rho above its lowest point.
    const Pose body{&shape, Vec3::Zero(), q};
    ContactGeometry g;
    const collision::PlaneWall floor{Vec3::UnitZ(), floorDepth * rho + collision::supportWorld(body, -Vec3::UnitZ()).z()};
    EXPECT_TRUE(collision::collidePlane(body, floor, 0.0, g, o));
    const double depth = o.method == ContactPointMethod::FaceCentroid && g.springDepth >= 0 ? g.springDepth : g.overlap;
    if (i > 0) {
      const double dpsi = 2 * span / steps;
      s.largestDepthStep = std::max(s.largestDepthStep, std::abs(depth - lastDepth) / (rho * dpsi));
      s.largestPointStep = std::max(s.largestPointStep, (g.point - lastPoint).norm() / ((rho / o.crownAngle + rho) * dpsi));
      if (g.featureA != lastFeature) ++s.featureChanges;
    }
    lastDepth = depth;
    lastPoint = g.point;
    lastFeature = g.featureA;
  }
  return s;
}

// The sweeps: a cube and a tetrahedron, face 0 down, tilted at four azimuths.
void forEachFloorSweep(const std::function<void(const geometry::Shape&, const Quat&, double)>& sweep) {
  const double L = 0.01;
  const std::vector<geometry::Shape> shapes{
      geometry::makeCuboid("cube", Vec3::Constant(L)),
      geometry::makePolyhedron("tet", geometry::tetrahedronVertices(L, 1.0, 0.0))};
  for (const geometry::Shape& shape : shapes) {
    const Quat down = Quat::FromTwoVectors(shape.core.faces()[0].normal, -Vec3::UnitZ());
    for (double azimuth : {0.0, 0.35, kPi / 4, 1.2}) sweep(shape, down, azimuth);
  }
}

TEST(Crowned, DepthAndPointAreContinuousThroughFeatureChangesOnTheFloor) {
  const ContactPointOptions o = crowned();
  ContactPointOptions winkler;
  winkler.method = ContactPointMethod::FaceCentroid;
  int changes = 0;
  double winklerStep = 0;
  forEachFloorSweep([&](const geometry::Shape& shape, const Quat& down, double azimuth) {
    const Sweep s = sweepOnFloor(shape, down, azimuth, o);
    std::printf("%s azimuth %.2f: %d feature changes, depth step %.3g, point step %.3g\n",
                shape.name.c_str(), azimuth, s.featureChanges, s.largestDepthStep, s.largestPointStep);
    EXPECT_LE(s.largestDepthStep, 1.0) << shape.name << " " << azimuth;
    EXPECT_LE(s.largestPointStep, 1.0) << shape.name << " " << azimuth;
    changes += s.featureChanges;
    winklerStep = std::max(winklerStep, sweepOnFloor(shape, down, azimuth, winkler).largestDepthStep);
  });
  EXPECT_GE(changes, 16);  // face to edge to corner and back, on every sweep
  // The same sweep finds the step in the face-centroid's spring depth (the Winkler layer's
  // mean depth changes to the edge's depth at the feature angle).
  std::printf("face_centroid: depth step %.3g\n", winklerStep);
  EXPECT_GT(winklerStep, 3.0);
}

// In a deep impact (10% of rho, as the scenes that allow 10 to 15% overlap reach: the crown
// deepened fiftyfold) a face's crowned surface slopes by twice the feature angle at its rim,
// so faces tilted beyond the feature angle can hold the deepest point: the features searched
// must widen with the depth (here they keep the face through the whole sweep), or the depth
// steps where the search changes from face to edge.
TEST(Crowned, DepthIsContinuousThroughFeatureChangesInADeepImpact) {
  const ContactPointOptions o = crowned();
  forEachFloorSweep([&](const geometry::Shape& shape, const Quat& down, double azimuth) {
    const Sweep s = sweepOnFloor(shape, down, azimuth, o, 0.1);
    std::printf("%s azimuth %.2f, deep: %d feature changes, depth step %.3g\n", shape.name.c_str(), azimuth,
                s.featureChanges, s.largestDepthStep);
    EXPECT_LE(s.largestDepthStep, 1.0) << shape.name << " " << azimuth;
  });
}

TEST(Crowned, FlatFaceOnTheFloorRestsOnItsCentreAndRollsWithTheTilt) {
  const double L = 0.01;
  const geometry::Shape cube = geometry::makeCuboid("cube", Vec3::Constant(L));
  const ContactPointOptions o = crowned();
  const Pose flat{&cube, Vec3(0, 0, 0.5 * L - 1e-6), Quat::Identity()};
  ContactGeometry g;
  ASSERT_TRUE(collision::collidePlane(flat, {Vec3::UnitZ(), 0.0}, 0.0, g, o));
  EXPECT_EQ(g.featureA, FeatureKind::Face);
  // The face centre is the foot of the centre: no crown there, the depth is the overlap.
  EXPECT_NEAR(g.overlap, 1e-6, 1e-15);
  EXPECT_LT(Vec3(g.point.x(), g.point.y(), 0).norm(), 1e-15);
  // Tilted by theta about x, the point rolls to rho theta / crownAngle (the crown's rolling
  // radius; rho the core's circumradius), still on the face.
  const double theta = 0.2 * o.crownAngle;
  const Quat q(Eigen::AngleAxisd(theta, Vec3::UnitX()));
  const Pose tilted{&cube, Vec3(0, 0, 0.5 * L - 1e-6), q};
  ASSERT_TRUE(collision::collidePlane(tilted, {Vec3::UnitZ(), 0.0}, 0.0, g, o));
  const double rho = cube.boundingRadius - cube.rounding;
  // The crown is least at the foot of the centre on the face, which the tilt moves back by
  // h theta (h the core face's distance from the centre).
  const double h = 0.5 * L - cube.rounding;
  const double expected = rho * theta / o.crownAngle - h * theta;
  EXPECT_NEAR(std::abs(g.point.y()), expected, 1e-6 * expected);
}

// Beyond its reference depth (kDeepCrownDepth of rho) the crown deepens with the depth, so
// that the point rolls across a face more slowly and the rocking stiffness F_n rho /
// (crownAngle lambda) stays bounded; the spring's scale is the depth's rate of change as the
// body is pressed in, which makes the force the gradient of kn D^2 / 2.
TEST(Crowned, DeepContactsRollSlowerAndTheirSpringScaleIsTheDepthsGradient) {
  const double L = 0.01;
  const geometry::Shape cube = geometry::makeCuboid("cube", Vec3::Constant(L));
  const ContactPointOptions o = crowned();
  const double rho = cube.boundingRadius - cube.rounding, ref = collision::kDeepCrownDepth * rho;
  const Quat q(Eigen::AngleAxisd(0.2 * o.crownAngle, Vec3::UnitX()));
  const double low = -collision::supportWorld(Pose{&cube, Vec3::Zero(), q}, -Vec3::UnitZ()).z();
  auto contact = [&](double depth) {
    ContactGeometry g;
    EXPECT_TRUE(collision::collidePlane(Pose{&cube, Vec3(0, 0, low - depth), q}, {Vec3::UnitZ(), 0.0}, 0.0, g, o));
    return g;
  };
  const double rolled = std::abs(contact(0.1 * ref).point.y());
  double last = -1;
  for (double depth : {0.5 * ref, ref, 1.5 * ref, 2 * ref, 5 * ref, 20 * ref}) {
    const ContactGeometry g = contact(depth);
    const double factor = crownFactor(g.overlap, Pose{&cube, Vec3::Zero(), q}, nullptr);
    // Rolled by rho theta / (crownAngle lambda), less the foot's shift h theta.
    const double h = 0.5 * L - cube.rounding, theta = 0.2 * o.crownAngle;
    EXPECT_NEAR(std::abs(g.point.y()), (rolled + h * theta) / factor - h * theta, 1e-3 * rolled) << depth / ref;
    // dD / d(depth): a central difference against the reported scale.
    const double step = 1e-4 * ref;
    const double slope = (contact(depth + step).overlap - contact(depth - step).overlap) / (2 * step);
    EXPECT_NEAR(slope, g.springScale, 1e-4) << depth / ref;
    EXPECT_LE(g.springScale, 1.0);
    EXPECT_GT(g.overlap, last);
    last = g.overlap;
  }
  EXPECT_DOUBLE_EQ(contact(0.5 * ref).springScale, 1.0);
  EXPECT_LT(contact(20 * ref).springScale, 1.0);
}

// The spring force is the gradient of its potential kn D^2 / 2: the force on B,
// kn D springScale (n + springTilt) at the contact point, is -kn D times the gradient of the
// crowned depth D over B's pose. Central differences of D (each a fresh call) over B's
// translation and turn, at poses where faces meet tilted by up to a few crown angles (the
// point then inside the touching area, on its rim or at a corner), against the force's
// direction and its moment about B's centre. The tilt is of the size of the crown's slope,
// 1e-5 here; without it (the narrow phase's normal alone, as before) the sideways part of
// the gradient is missed by all of it.
TEST(Crowned, SpringIsTheGradientOfItsPotential) {
  const double L = 0.01;
  const ContactPointOptions o = crowned();
  const std::vector<geometry::Shape> shapes{geometry::makeCuboid("cube", Vec3::Constant(L)),
                                            geometry::makeCuboid("slab", Vec3(2 * L, 2 * L, 0.5 * L)),
                                            geometry::makeCylinder("disc", L, 0.5 * L)};
  const collision::NarrowPhase np(shapes, L, o);
  Random rng(3);
  int checked = 0, tilted = 0;
  double worstForce = 0, worstTorque = 0;
  for (std::size_t ia = 0; ia < shapes.size(); ++ia)
    for (std::size_t ib = 0; ib < shapes.size(); ++ib)
      for (int k = 0; k < 12; ++k) {
        const geometry::Shape& sa = shapes[ia];
        const geometry::Shape& sb = shapes[ib];
        // A flat, B's bottom face on A's top one, offset and tilted by up to 3 crown angles.
        const Quat qa(sa.rotationFromInput.transpose());
        const Quat qb = tilt(3 * o.crownAngle * rng.uniform(), 2 * kPi * rng.uniform()) *
                        Quat(Eigen::AngleAxisd(2 * kPi * rng.uniform(), Vec3::UnitZ())) *
                        Quat(sb.rotationFromInput.transpose());
        const Pose a{&sa, Vec3::Zero(), qa};
        const double top = collision::supportWorld(a, Vec3::UnitZ()).z();
        const Vec3 shift(0.3 * L * (2 * rng.uniform() - 1), 0.3 * L * (2 * rng.uniform() - 1), 0);
        const Pose b0{&sb, shift, qb};
        const double bottom = collision::supportWorld(b0, -Vec3::UnitZ()).z();
        const Vec3 xb = shift + Vec3(0, 0, top - bottom - 1e-4 * L);
        auto depth = [&](const Vec3& x, const Quat& q, ContactGeometry& g) {
          NarrowPhaseStats stats;
          const bool hit = np.collide(static_cast<ShapeId>(ia), a, static_cast<ShapeId>(ib), Pose{&sb, x, q},
                                      Vec3::Zero(), 0.0, g, stats);
          return hit ? g.overlap : -1.0;
        };
        ContactGeometry g;
        if (!(depth(xb, qb, g) > 0)) continue;
        const Vec3 force = g.springScale * (g.normal + g.springTilt);  // / kn D, on B
        const Vec3 moment = (g.point + g.springArm * g.normal - xb).cross(force);
        const double h = 1e-7 * L, turn = 1e-7;
        Vec3 dDdx, dDdtheta;
        for (int c = 0; c < 3; ++c) {
          ContactGeometry scratch;
          const Vec3 e = Vec3::Unit(c);
          dDdx[c] = (depth(xb + h * e, qb, scratch) - depth(xb - h * e, qb, scratch)) / (2 * h);
          const Quat plus = Quat(Eigen::AngleAxisd(turn, e)) * qb, minus = Quat(Eigen::AngleAxisd(-turn, e)) * qb;
          dDdtheta[c] = (depth(xb, plus, scratch) - depth(xb, minus, scratch)) / (2 * turn);
        }
        // -grad D is the force per kn D; its part square to n is the tilt's.
        const Vec3 n = g.normal;
        const Vec3 sideways = -dDdx - n.dot(-dDdx) * n;
        const double forceError = (-dDdx - force).norm(), torqueError = (-dDdtheta - moment).norm();
        worstForce = std::max(worstForce, forceError);
        worstTorque = std::max(worstTorque, torqueError / L);
        if (g.springTilt.norm() > 1e-6) ++tilted;
        const std::string what = sa.name + "/" + sb.name + " " + std::to_string(k);
        // Differences of D to 1e-18 m over 2e-9 m: the gradient to about 1e-9. The sideways
        // part is held to 2 % of itself (the worst, 1.3 %, a disc's cap polygon at a rim),
        // the moment to 1e-4 of itself (the worst 1e-5 but for a cap's corners).
        EXPECT_LT(forceError, 2e-2 * g.springTilt.norm() + 1e-8) << what << ": tilt " << g.springTilt.norm()
                                                                    << ", sideways " << sideways.norm();
        EXPECT_LT(torqueError, 1e-4 * moment.norm() + 1e-9 * L) << what;
        ++checked;
      }
  std::printf("%d poses (%d with a tilt above 1e-6): force off the gradient by %.3g at most, moment by %.3g L\n",
              checked, tilted, worstForce, worstTorque);
  EXPECT_GE(checked, 60);
  EXPECT_GE(tilted, checked / 3);
}

}  // namespace
}  // namespace cdem
