#include "cdem/collision/narrow_phase.h"

#include <cmath>

namespace cdem::collision {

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

bool NarrowPhase::collide(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                          const Vec3& guess, const KeptAxis& kept, double reach, ContactGeometry& out,
                          NarrowPhaseStats& stats) const {
  out = ContactGeometry{};  // every field is this call's answer
  ++stats.pairsTested;
  const bool sphereA = a.shape->kind == geometry::ShapeKind::Sphere;
  const bool sphereB = b.shape->kind == geometry::ShapeKind::Sphere;
  if (sphereA && sphereB)
    return collideSpheres(a.position, a.shape->radius, b.position, b.shape->radius, reach, out);
  // Cheap rejections before any GJK work: bounding spheres, then last step's separating
  // axis (any direction along which the bodies are apart by `reach` proves the pair is out
  // of reach; between steps most near pairs stay apart along the same axis).
  const double far = a.shape->boundingRadius + b.shape->boundingRadius + reach;
  bool hit = false;
  if ((b.position - a.position).squaredNorm() < far * far) {
    CoreDistance d;
    // Last step's closest features, when they still are: the exact distance, which decides
    // the reach too.
    if (kept.kind != KeptAxisKind::None && keepsAxes(shapeA, shapeB) &&
        checkKeptAxis(a, hulls_[static_cast<std::size_t>(shapeA)], b, hulls_[static_cast<std::size_t>(shapeB)],
                      kept, keptAxisTolerance(), d)) {
      ++stats.keptAxisAnswers;
      out.kept = kept;
      hit = answerApart(shapeA, a, shapeB, b, d, reach, out);
    } else if (guess.squaredNorm() > 0.5 && overlapAlongAxis(a, b, guess) <= -reach)
      ++stats.axisRejections;
    else
      hit = collideCores(shapeA, a, shapeB, b, guess, reach, out, stats);
  }
  // Apart with no separating direction found this step: the guess is still the best start.
  if (!hit && !(out.normal.squaredNorm() > 0.5)) out.normal = guess;
  return hit;
}

}  // namespace cdem::collision
