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

bool NarrowPhase::collide(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                          const Vec3& guess, double reach, ContactGeometry& out,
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
    if (guess.squaredNorm() > 0.5 && overlapAlongAxis(a, b, guess) <= -reach)
      ++stats.axisRejections;
    else
      hit = collideCores(shapeA, a, shapeB, b, guess, reach, out, stats);
  }
  // Apart with no separating direction found this step: the guess is still the best start.
  if (!hit && !(out.normal.squaredNorm() > 0.5)) out.normal = guess;
  return hit;
}

}  // namespace cdem::collision
