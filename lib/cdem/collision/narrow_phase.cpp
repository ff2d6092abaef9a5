#include "cdem/collision/narrow_phase.h"

#include <cmath>

#include "cdem/collision/contact_point.h"

namespace cdem::collision {

namespace {
// Relative to the length scale; see the GJK check in collideCores.
constexpr double kGjkCheckTolerance = 1e-3;
// Of the size: GJK's distance and the gap along its normal this close are its converged answer.
constexpr double kGjkConvergedSlack = 1e-9;
}  // namespace

Vec3 supportWorld(const Pose& p, const Vec3& direction) {
  const Vec3 local = p.orientation.conjugate() * direction;
  return p.position + p.orientation * p.shape->support(local);
}

double overlapAlongAxis(const Pose& a, const Pose& b, const Vec3& n) {
  return supportWorld(a, n).dot(n) - supportWorld(b, -n).dot(n);
}

bool collideSpheres(const Vec3& xa, double ra, const Vec3& xb, double rb, double reach,
                    ContactGeometry& out) {
  PointTouch t;
  if (!collideSpheres(xa, ra, xb, rb, reach, t)) return false;
  out.normal = t.normal;
  out.overlap = t.overlap;
  out.point = t.point;
  return true;
}

NarrowPhase::NarrowPhase(const std::vector<geometry::Shape>& shapes, double lengthScale,
                         const ContactPointOptions& options)
    : detector_(shapes, lengthScale, options.method == ContactPointMethod::BulletManifold),
      options_(options),
      lengthScale_(lengthScale) {
  for (const geometry::Shape& shape : shapes) {
    axes_.emplace_back(shape);
    hulls_.push_back(shape.kind == geometry::ShapeKind::Polyhedron ? CoherentHull(shape.core) : CoherentHull());
  }
}
NarrowPhase::~NarrowPhase() = default;

bool NarrowPhase::answerApart(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                              const CoreDistance& d, double reach, ContactGeometry& out) const {
  const double ra = a.shape->margin(), rb = b.shape->margin();
  const double overlap = ra + rb - d.distance;
  out.normal = d.normal;
  if (overlap <= -reach) return false;
  out.overlap = overlap;
  // Midpoint of the two rounded surfaces' closest points.
  out.point = 0.5 * ((d.pointA + ra * d.normal) + (d.pointB - rb * d.normal));
  if (overlap > 0 || placesPointBeforeTouch(options_.method)) placePoint(shapeA, a, shapeB, b, out);
  return true;
}

bool NarrowPhase::collide(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const PairHistory& last,
                          double reach, ContactGeometry& out, NarrowPhaseStats& stats) const {
  out = ContactGeometry{};  // every field is this call's answer
  out.support = last.support;
  ++stats.pairsTested;
  const bool sphereA = a.shape->kind == geometry::ShapeKind::Sphere;
  const bool sphereB = b.shape->kind == geometry::ShapeKind::Sphere;
  if (sphereA && sphereB)
    return collideSpheres(a.position, a.shape->radius, b.position, b.shape->radius, reach, out);
  const Vec3& guess = last.normal;
  const bool hasAxis = guess.squaredNorm() > 0.5;
  // Rejected as last step was, the pair keeps all it had, so that a step that skips it
  // (ContactExtras::clearance) leaves the same state as one that tests it.
  auto keepApart = [&](double gap) {
    out.normal = guess;
    out.kept = last.kept;
    out.apartBy = gap;
    return false;
  };
  // Cheap rejections before any GJK work: bounding spheres, then, for a pair that was apart,
  // last step's separating axis (any direction along which the bodies are apart by `reach`
  // proves the pair is out of reach; between steps most near pairs stay apart along the
  // same axis).
  const double far = a.shape->boundingRadius + b.shape->boundingRadius + reach;
  const double centres2 = (b.position - a.position).squaredNorm();
  if (!(centres2 < far * far))
    return keepApart(hasAxis ? std::sqrt(centres2) - (far - reach) : 0.0);
  bool triedAxis = false;
  if (last.apart && hasAxis) {
    const double along = overlapAlongAxis(a, b, guess);
    if (along <= -reach) {
      ++stats.axisRejections;
      return keepApart(-along);
    }
    triedAxis = true;
  }
  bool hit = false;
  CoreDistance d;
  // Last step's closest features, when they still are: the exact distance, which decides
  // the reach too.
  KeptAxis held = last.kept;
  if (held.kind != KeptAxisKind::None && keepsAxes(shapeA, shapeB) &&
      checkKeptAxis(a, hulls_[static_cast<std::size_t>(shapeA)], b, hulls_[static_cast<std::size_t>(shapeB)], held,
                    keptAxisTolerance(), d)) {
    ++stats.keptAxisAnswers;
    out.kept = held;
    hit = answerApart(shapeA, a, shapeB, b, d, reach, out);
  } else if (!triedAxis && hasAxis && overlapAlongAxis(a, b, guess) <= -reach)
    ++stats.axisRejections;
  else
    hit = collideCores(shapeA, a, shapeB, b, guess, reach, out, stats);
  // Apart with no separating direction found this step: the guess is still the best start.
  if (!hit && !(out.normal.squaredNorm() > 0.5)) out.normal = guess;
  return hit;
}

bool NarrowPhase::collideCores(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                               const Vec3& guess, double reach, ContactGeometry& out,
                               NarrowPhaseStats& stats) const {
  // Bullet's search direction points from B to A.
  Vec3 search = guess.squaredNorm() > 0 ? Vec3(-guess) : Vec3(a.position - b.position);
  if (search.squaredNorm() == 0) search = Vec3::UnitX();
  ++stats.gjkCalls;
  CoreQuery q = detector_.distance(shapeA, a, shapeB, b, search);
  // Check GJK with two support queries: along its normal the bodies must overlap by just its
  // answer. It is rarely wrong (2 in 1e5 random overlapping box pairs without margin come
  // back "separated", with normals far off); such answers go to EPA. Over polytopes the
  // overlap along a direction varies linearly with its angle, so the tolerance (1e-3 of the
  // size) admits GJK's own normal error and catches only gross failures.
  const double margins = a.shape->margin() + b.shape->margin();
  const double tolerance = kGjkCheckTolerance * lengthScale_;
  // Along GJK's normal the cores' gap (two support queries) is a lower bound on their
  // distance, GJK's own an upper bound: `slack` is how far apart the two are.
  double slack = 0;
  auto consistent = [&](const CoreQuery& c) {
    if (c.answer != CoreAnswer::Apart || !(c.normal.squaredNorm() > 0.5)) return false;
    slack = c.distance - (margins - overlapAlongAxis(a, b, c.normal));
    return slack <= tolerance;
  };
  // Cores apart: the features that certify the distance, kept for the next step, and their
  // exact answer in place of GJK's.
  CoreDistance certified;
  auto certify = [&](const CoreQuery& c) {
    return c.distance > 0 && keepsAxes(shapeA, shapeB)
               ? findKeptAxis(a, hulls_[static_cast<std::size_t>(shapeA)], b,
                              hulls_[static_cast<std::size_t>(shapeB)], c.normal, keptAxisTolerance(), certified)
               : KeptAxis{};
  };
  bool apart = consistent(q);
  if (apart) out.kept = certify(q);
  // GJK's distance is an upper bound that a warm start can leave high: from last step's
  // normal it stopped 1e-3 of the size above the distance of a grain nearly touching a prism,
  // edge across edge, and missed the pair, or further, where the check sent a pair within
  // reach to EPA, which found the rounded bodies apart. Such an answer, and between polytopes
  // an uncertified one within reach whose bounds are not tight, is sought again from the
  // centres' direction, and the nearer consistent one kept. Bounds within 1e-9 of the size
  // are GJK converged: its features are the closest (most touching pairs, every step).
  // With `[contact] coherence = false` no pair is certified: the same rule holds for it.
  const bool loose = slack > kGjkConvergedSlack * lengthScale_;
  const bool polytopes = !hulls_[static_cast<std::size_t>(shapeA)].empty() && !hulls_[static_cast<std::size_t>(shapeB)].empty();
  const bool doubtful = !apart || (loose && out.kept.kind == KeptAxisKind::None && polytopes &&
                                   margins - q.distance > -reach - tolerance);
  if (doubtful && q.answer == CoreAnswer::Apart && guess.squaredNorm() > 0) {
    ++stats.gjkCalls;
    const Vec3 cold = (a.position - b.position).squaredNorm() > 0 ? Vec3(a.position - b.position) : Vec3::UnitX();
    const CoreQuery again = detector_.distance(shapeA, a, shapeB, b, cold);
    if (consistent(again) && (!apart || again.distance < q.distance)) {
      q = again;
      apart = true;
      out.kept = certify(q);
    }
  }
  if (apart) {
    if (out.kept.kind != KeptAxisKind::None) return answerApart(shapeA, a, shapeB, b, certified, reach, out);
    return answerApart(shapeA, a, shapeB, b, CoreDistance{q.distance, q.normal, q.pointA, q.pointB}, reach, out);
  }
  if (q.answer == CoreAnswer::Apart) ++stats.gjkRejected;
  return collideDeep(shapeA, a, shapeB, b, guess, search, reach, out, stats);
}

bool NarrowPhase::collideDeep(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const Vec3& guess,
                              const Vec3& search, double reach, ContactGeometry& out,
                              NarrowPhaseStats& stats) const {
  // A deep contact, beyond the rounding: EPA on the rounded bodies.
  ++stats.epaFallbacks;
  const CoreQuery q = detector_.penetration(shapeA, a, shapeB, b, search);
  if (q.answer == CoreAnswer::Apart) return false;  // EPA's own GJK finds the rounded bodies apart
  Vec3 n = q.normal;
  if (!(n.squaredNorm() > 0.5) || !std::isfinite(n.x())) {
    n = (b.position - a.position).normalized();
    if (q.answer == CoreAnswer::Indeterminate) ++stats.failures;
  }
  n.normalize();
  // Check EPA's answer: the overlap along its normal from two support queries, and the
  // candidate separating axes (EPA is known to return a diagonal for aligned faces). Keep the
  // axis of least overlap: that is the penetration depth.
  AxisSearch axes{a, b, overlapAlongAxis(a, b, n), n};
  checkPolytopeAxes(axes_[static_cast<std::size_t>(shapeA)], axes_[static_cast<std::size_t>(shapeB)], axes);
  if (curvedCore(*a.shape) || curvedCore(*b.shape)) checkCurvedAxes(guess, axes);
  if (axes.axis != n) ++stats.epaCorrected;
  if (axes.best <= -reach) return false;
  out.normal = axes.axis;
  out.overlap = axes.best;
  out.point = 0.5 * (supportWorld(a, axes.axis) + supportWorld(b, -axes.axis));
  if (axes.best > 0 || placesPointBeforeTouch(options_.method)) placePoint(shapeA, a, shapeB, b, out);
  return true;
}

void NarrowPhase::placePoint(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                             ContactGeometry& out) const {
  switch (options_.method) {
    case ContactPointMethod::FaceCentroid:
      out.centroidFallback = !faceCentroidPoint(a, b, options_, out);
      return;
    case ContactPointMethod::Crowned:
      out.centroidFallback = !crownedPoint(a, b, options_, out);
      return;
    case ContactPointMethod::Epa:
      return;
    case ContactPointMethod::BulletManifold:
      detector_.manifoldPoint(shapeA, a, shapeB, b, out);
      return;
  }
}

}  // namespace cdem::collision
