#include "cdem/validation/validation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"
#include "cdem/random.h"
#include "cdem/validation/bullet_reference.h"
#include "cdem/validation/exact_reference.h"

namespace cdem::collision {

namespace {

const ContactPointOptions kWitness{ContactPointMethod::Epa};


using geometry::Shape;
using geometry::ShapeKind;

struct Answer {
  bool available = false;
  double overlap = 0;  // signed: negative is a gap
  Vec3 normal = Vec3::Zero();
  bool hasPoint = false;  // a unique contact point (cores apart, or a sphere pair)
  Vec3 point = Vec3::Zero();
};

reference::WorldPolytope coreOf(const Shape& s, const Pose& p) {
  if (s.kind == ShapeKind::Sphere) {
    reference::WorldPolytope w;
    w.vertices.push_back(p.position);
    return w;
  }
  return reference::place(s.core, p.position, p.orientation);
}


bool exactKind(const Shape& s) { return s.kind == ShapeKind::Sphere || s.kind == ShapeKind::Polyhedron; }

/// Exact signed overlap of two rounded bodies whose cores are points or polytopes: the
/// feature-enumeration distance between separated cores, or the separating-axis depth of
/// overlapping ones, plus the two rounding radii.
Answer exactPair(const Shape& sa, const Pose& a, const Shape& sb, const Pose& b) {
  Answer out;
  if (!exactKind(sa) || !exactKind(sb)) return out;
  out.available = true;
  const double margins = sa.margin() + sb.margin();
  if (sa.kind == ShapeKind::Sphere && sb.kind == ShapeKind::Sphere) {
    const Vec3 d = b.position - a.position;
    out.overlap = margins - d.norm();
    out.normal = d.normalized();
    out.hasPoint = true;
    out.point = 0.5 * ((a.position + sa.margin() * out.normal) + (b.position - sb.margin() * out.normal));
    return out;
  }
  const auto A = coreOf(sa, a), B = coreOf(sb, b);
  const auto [depth, axis] = reference::satPenetration(A, B);
  if (depth > 0) {
    out.overlap = depth + margins;
    out.normal = axis;
    return out;
  }
  const auto [p, q] = reference::closestPoints(A, B);
  out.overlap = margins - (q - p).norm();
  out.normal = (q - p).normalized();
  out.hasPoint = true;
  out.point = 0.5 * ((p + sa.margin() * out.normal) + (q - sb.margin() * out.normal));
  return out;
}

/// Half the extent of a curved core along the unit direction n (world): for an ellipsoid
/// with semi-axes a, sqrt(sum_j (n . R e_j)^2 a_j^2); for a cylinder of radius rho and
/// half-length h about the axis u, |n.u| h + rho sqrt(1 - (n.u)^2). Closed forms, not
/// support mappings.
double curvedHalfExtent(const Shape& s, const Quat& q, const Vec3& n) {
  const Vec3 local = q.conjugate() * n;
  if (s.kind == ShapeKind::Ellipsoid) return local.cwiseProduct(s.semiAxes).norm();
  const double c = std::abs(local.z());
  return c * s.coreHalfLength + s.coreRadius * std::sqrt(std::max(0.0, 1 - c * c));
}

/// Exact wall overlaps by a scan of the core's vertices (or the sphere's centre); for
/// ellipsoids and cylinders on the plane, their closed-form extents.
Answer exactWall(const Shape& s, const Pose& p, bool cylinder, double wallRadius) {
  Answer out;
  if (!cylinder && (s.kind == ShapeKind::Ellipsoid || s.kind == ShapeKind::Cylinder)) {
    out.available = true;
    out.overlap = curvedHalfExtent(s, p.orientation, Vec3::UnitZ()) + s.rounding - p.position.z();
    out.normal = -Vec3::UnitZ();
    return out;
  }
  if (!exactKind(s)) return out;
  out.available = true;
  const auto C = coreOf(s, p);
  double best = -std::numeric_limits<double>::infinity();
  Vec3 at = C.vertices[0];
  for (const Vec3& v : C.vertices) {
    const double depth = cylinder ? planarLength(v.x(), v.y()) - wallRadius : -v.z();
    if (depth > best) {
      best = depth;
      at = v;
    }
  }
  out.overlap = best + s.margin();
  const double rho = planarLength(at.x(), at.y());
  out.normal = cylinder ? Vec3(at.x() / rho, at.y() / rho, 0) : Vec3(-Vec3::UnitZ());
  return out;
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) ;
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

/// Accumulates one reference's comparisons for one pair type.
struct Tally {
  ValidationRow row;
  std::vector<double> depth, angle, point;
  void addPoint(const Vec3& ours, const Vec3& ref, double size) {
    point.push_back((ours - ref).norm() / size);
  }
  /// `truth` is the best known signed overlap (exact, or else ours): poses within 1e-9 of
  /// the size from touching count as agreeing either way.
  void add(bool oursTouch, double oursOverlap, const Vec3& oursNormal, bool refTouch,
           double refOverlap, const Vec3& refNormal, double size, double truth) {
    ++row.compared;
    const bool borderline = std::abs(truth) < 1e-9 * size;
    if (oursTouch != refTouch && !borderline) ++row.overlapDisagree;
    if (oursTouch && refTouch) {
      ++row.touchingBoth;
      depth.push_back(std::abs(oursOverlap - refOverlap) / size);
      angle.push_back(angleDeg(oursNormal, refNormal));
    }
  }
  ValidationRow finish(const NarrowPhaseStats& s) {
    row.depthErrorMedian = quantile(depth, 0.5);
    row.depthErrorP99 = quantile(depth, 0.99);
    row.depthErrorMax = quantile(depth, 1.0);
    row.angleMedianDeg = quantile(angle, 0.5);
    row.angleP99Deg = quantile(angle, 0.99);
    row.angleMaxDeg = quantile(angle, 1.0);
    row.pointsCompared = static_cast<int>(point.size());
    row.pointErrorMedian = quantile(point, 0.5);
    row.pointErrorP99 = quantile(point, 0.99);
    row.gjkRejected = s.gjkRejected;
    row.epaFallbacks = s.epaFallbacks;
    row.epaCorrected = s.epaCorrected;
    row.failures = s.failures;
    return row;
  }
};

}  // namespace

std::vector<geometry::Shape> validationShapes(double size) {
  std::vector<Shape> shapes;
  shapes.push_back(geometry::makeSphere("sphere", 0.5 * size));
  shapes.push_back(geometry::makeCuboid("cuboid", size * Vec3(1.0, 0.8, 0.6)));
  shapes.push_back(geometry::makeRegularTetrahedron("tetrahedron", 1.2 * size));
  // A fixed random hull of 30 points with aspect ratios 1 : 0.8 : 0.6.
  Random rng(2018);
  std::vector<Vec3> points;
  for (int k = 0; k < 30; ++k) {
    const Vec3 u = rng.rotation() * Vec3::UnitX();
    points.push_back(0.5 * size * Vec3(u.x(), 0.8 * u.y(), 0.6 * u.z()));
  }
  shapes.push_back(geometry::makePolyhedron("hull", points));
  shapes.push_back(geometry::makeEllipsoid("ellipsoid", 0.5 * size * Vec3(1.0, 0.7, 0.4)));
  shapes.push_back(geometry::makeCylinder("cylinder", 0.8 * size, 1.2 * size));
  return shapes;
}

namespace {

// Bisects the separation along u so that `overlapAt` reaches the target, then returns the
// separation. overlapAt decreases as the bodies move apart.
template <class F>
double place(F overlapAt, double target, double far) {
  double lo = 0, hi = far;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (overlapAt(mid) > target ? lo : hi) = mid;
  }
  return hi;
}

// Shapes ia and ib in random poses, placed at overlaps in the options' range: the narrow
// phase against the exact answer and against Bullet's pipeline, a row each.
std::array<ValidationRow, 2> pairRows(const NarrowPhase& narrow, const BulletReference& bullet,
                                      const std::vector<Shape>& shapes, std::size_t ia, std::size_t ib,
                                      const ValidationOptions& options, std::uint64_t stream) {
  const Shape& sa = shapes[ia];
  const Shape& sb = shapes[ib];
  const double size = std::min(sa.equivalentDiameter, sb.equivalentDiameter);
  Tally exact, bt;
  exact.row.pair = bt.row.pair = sa.name + "-" + sb.name;
  exact.row.reference = "exact";
  bt.row.reference = "bullet";
  NarrowPhaseStats stats;
  Random rng(options.seed * 1000003ull + stream);
  for (int k = 0; k < options.samples; ++k) {
    const Quat qa = rng.rotation(), qb = rng.rotation();
    const Vec3 u = rng.rotation() * Vec3::UnitX();
    const double target = size * rng.uniform(options.overlapMin, options.overlapMax);
    const Pose a{&sa, Vec3::Zero(), qa};
    auto poseB = [&](double s) { return Pose{&sb, s * u, qb}; };
    auto oursAt = [&](double s) {
      ContactGeometry g;
      NarrowPhaseStats unused;
      return narrow.collide(static_cast<ShapeId>(ia), a, static_cast<ShapeId>(ib), poseB(s),
                            Vec3::Zero(), 2 * size, g, unused)
                 ? g.overlap
                 : -2 * size;
    };
    const bool haveExact = exactKind(sa) && exactKind(sb);
    const double far = 2 * (sa.boundingRadius + sb.boundingRadius);
    const double s = haveExact
                         ? place([&](double t) { return exactPair(sa, a, sb, poseB(t)).overlap; }, target, far)
                         : place(oursAt, target, far);
    const Pose b = poseB(s);
    ContactGeometry g;
    const bool ours = narrow.collide(static_cast<ShapeId>(ia), a, static_cast<ShapeId>(ib), b,
                                     Vec3::Zero(), 0.0, g, stats);
    ++exact.row.samples;
    ++bt.row.samples;
    double truth = ours ? g.overlap : target;
    if (haveExact) {
      const Answer ref = exactPair(sa, a, sb, b);
      truth = ref.overlap;
      exact.add(ours, g.overlap, g.normal, ref.overlap > 0, ref.overlap, ref.normal, size, truth);
      if (ours && ref.overlap > 0 && ref.hasPoint) exact.addPoint(g.point, ref.point, size);
    }
    const ReferenceContact ref = bullet.pair(static_cast<ShapeId>(ia), a, static_cast<ShapeId>(ib), b);
    if (ref.available) {
      bt.add(ours, g.overlap, g.normal, ref.touching, ref.overlap, ref.normal, size, truth);
      if (ours && ref.touching) bt.addPoint(g.point, ref.point, size);
    }
  }
  return {exact.finish(stats), bt.finish(stats)};
}

// Shape ia against a wall, a plane (z = 0, free space above) or the inside of a cylinder
// about z, the same way.
std::array<ValidationRow, 2> wallRows(const BulletReference& bullet, const Shape& sa, std::size_t ia,
                                      bool cylinder, const ValidationOptions& options, std::uint64_t stream) {
  const double size = sa.equivalentDiameter;
  const double R = 5 * size;
  Tally exact, bt;
  exact.row.pair = bt.row.pair = sa.name + (cylinder ? "-cylinder_wall" : "-plane");
  exact.row.reference = "exact";
  bt.row.reference = "bullet";
  NarrowPhaseStats stats;
  Random rng(options.seed * 1000003ull + stream);
  for (int k = 0; k < options.samples; ++k) {
    const Quat q = rng.rotation();
    const double target = size * rng.uniform(options.overlapMin, options.overlapMax);
    const double phi = rng.uniform(0, 2 * kPi);
    const Vec3 out = cylinder ? Vec3(std::cos(phi), std::sin(phi), 0) : Vec3(-Vec3::UnitZ());
    // The body's centre moves along `out`, from the wall's far side towards it.
    auto poseAt = [&](double t) {
      const Vec3 base = cylinder ? Vec3(0, 0, size) : Vec3(0, 0, 2 * size);
      return Pose{&sa, base + t * out, q};
    };
    auto oursAt = [&](double t) {
      ContactGeometry g;
      const Pose p = poseAt(t);
      const bool hit = cylinder ? collideCylinder(p, CylinderWall{R}, 2 * size, g, kWitness)
                                : collidePlane(p, PlaneWall{Vec3::UnitZ(), 0.0}, 2 * size, g, kWitness);
      return hit ? g.overlap : -2 * size;
    };
    // Moving along `out` deepens the contact: bisect on the negated distance.
    const double tMax = cylinder ? R + sa.boundingRadius : 2 * size + sa.boundingRadius;
    double lo = 0, hi = tMax;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      const Answer ex = exactWall(sa, poseAt(mid), cylinder, R);
      const double ov = ex.available ? ex.overlap : oursAt(mid);
      (ov < target ? lo : hi) = mid;
    }
    const Pose p = poseAt(lo);
    ContactGeometry g;
    const bool ours = cylinder ? collideCylinder(p, CylinderWall{R}, 0.0, g, kWitness)
                               : collidePlane(p, PlaneWall{Vec3::UnitZ(), 0.0}, 0.0, g, kWitness);
    ++exact.row.samples;
    ++bt.row.samples;
    const Answer ref = exactWall(sa, p, cylinder, R);
    const double truth = ref.available ? ref.overlap : (ours ? g.overlap : target);
    if (ref.available)
      exact.add(ours, g.overlap, g.normal, ref.overlap > 0, ref.overlap, ref.normal, size, truth);
    if (!cylinder) {
      // Bullet has no inside-of-cylinder shape; the plane has btStaticPlaneShape.
      const ReferenceContact rb = bullet.plane(static_cast<ShapeId>(ia), p, PlaneWall{Vec3::UnitZ(), 0.0});
      if (rb.available)
        bt.add(ours, g.overlap, g.normal, rb.touching, rb.overlap, rb.normal, size, truth);
    }
  }
  return {exact.finish(stats), bt.finish(stats)};
}

}  // namespace

std::vector<ValidationRow> validateDetection(const std::vector<Shape>& shapes,
                                             const ValidationOptions& options) {
  double L = std::numeric_limits<double>::infinity();
  for (const Shape& s : shapes) L = std::min(L, s.equivalentDiameter);
  // Detection alone: normal, depth and the witness midpoint, which the references also give.
  const NarrowPhase narrow(shapes, L, kWitness);
  const BulletReference bullet(shapes, L);
  std::vector<ValidationRow> rows;
  std::uint64_t stream = 0;
  for (std::size_t ia = 0; ia < shapes.size(); ++ia)
    for (std::size_t ib = ia; ib < shapes.size(); ++ib)
      for (ValidationRow& r : pairRows(narrow, bullet, shapes, ia, ib, options, stream++)) rows.push_back(std::move(r));
  for (std::size_t ia = 0; ia < shapes.size(); ++ia)
    for (bool cylinder : {false, true})
      for (ValidationRow& r : wallRows(bullet, shapes[ia], ia, cylinder, options, stream++)) rows.push_back(std::move(r));
  return rows;
}

std::string validationCsv(const std::vector<ValidationRow>& rows) {
  std::ostringstream s;
  s.precision(6);
  s << "pair,reference,samples,compared,overlap_disagree,touching_both,depth_err_median,"
       "depth_err_p99,depth_err_max,angle_median_deg,angle_p99_deg,angle_max_deg,points_compared,"
       "point_err_median,point_err_p99,gjk_rejected,epa_fallbacks,epa_corrected,failures\n";
  for (const ValidationRow& r : rows)
    s << r.pair << ',' << r.reference << ',' << r.samples << ',' << r.compared << ','
      << r.overlapDisagree << ',' << r.touchingBoth << ',' << r.depthErrorMedian << ','
      << r.depthErrorP99 << ',' << r.depthErrorMax << ',' << r.angleMedianDeg << ','
      << r.angleP99Deg << ',' << r.angleMaxDeg << ',' << r.pointsCompared << ','
      << r.pointErrorMedian << ',' << r.pointErrorP99 << ',' << r.gjkRejected << ',' << r.epaFallbacks
      << ',' << r.epaCorrected << ',' << r.failures << '\n';
  return s.str();
}

}  // namespace cdem::collision
