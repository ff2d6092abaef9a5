#include "cdem/collision/depth_check.h"

#include <algorithm>

namespace cdem::collision {

namespace {
std::vector<Vec3> distinctEdgeDirections(const geometry::Shape& shape) {
  std::vector<Vec3> dirs;
  if (shape.kind != geometry::ShapeKind::Polyhedron) return dirs;
  const auto& v = shape.core.vertices();
  for (const auto& e : shape.core.edges()) {
    const Vec3 d = (v[static_cast<std::size_t>(e.b)] - v[static_cast<std::size_t>(e.a)]).normalized();
    const bool known = std::any_of(dirs.begin(), dirs.end(), [&](const Vec3& k) {
      return k.cross(d).squaredNorm() < 1e-16;
    });
    if (!known) dirs.push_back(d);
  }
  return dirs;
}
}  // namespace

PolytopeAxes::PolytopeAxes(const geometry::Shape& shape) : edgeDirections(distinctEdgeDirections(shape)) {
  if (shape.kind == geometry::ShapeKind::Polyhedron) edgeArcs = collision::edgeArcs(shape.core);
}

void checkPolytopeAxes(const PolytopeAxes& axesA, const PolytopeAxes& axesB, AxisSearch& search) {
  const Pose& a = search.a;
  const Pose& b = search.b;
  // A face of the Minkowski difference A - B is a face of A, crossed by B moving along its
  // outward normal, or a face of B, crossed along the reverse of B's: one way each.
  if (a.shape->kind == geometry::ShapeKind::Polyhedron)
    for (const geometry::Face& f : a.shape->core.faces()) search.tryOrientedAxis(a.orientation * f.normal);
  if (b.shape->kind == geometry::ShapeKind::Polyhedron)
    for (const geometry::Face& f : b.shape->core.faces()) search.tryOrientedAxis(-(b.orientation * f.normal));
  // Edge against edge: the axes square to an edge of each (needed when two edges cross,
  // where no face normal separates). Only when both are polytopes.
  const auto& ea = axesA.edgeDirections;
  const auto& eb = axesB.edgeDirections;
  if (ea.empty() || eb.empty()) return;
  if (ea.size() * eb.size() > kScannedEdgePairs) {
    forMinkowskiEdgeAxes(axesA.edgeArcs, a.orientation, axesB.edgeArcs, b.orientation,
                         [&](const Vec3& axis) { search.tryOrientedAxis(axis); });
    return;
  }
  for (const Vec3& da : ea) {
    const Vec3 wa = a.orientation * da;
    for (const Vec3& db : eb) {
      const Vec3 c = wa.cross(b.orientation * db);
      if (c.squaredNorm() > 1e-12) search.tryAxis(c.normalized());
    }
  }
}

void checkCurvedAxes(const Vec3& guess, AxisSearch& search) {
  // EPA on curved cores stops on a polytope of at most 64 support points and now and then
  // (~1% of deep ellipsoid pairs) returns a normal far from the answer. More candidates: a
  // cylinder's caps (its flat faces, normal along its axis), last step's normal and the
  // line of centres; then a descent from the best of them.
  const Pose& a = search.a;
  const Pose& b = search.b;
  for (const Pose* body : {&a, &b})
    if (body->shape->kind == geometry::ShapeKind::Cylinder) search.tryAxis(body->orientation * Vec3::UnitZ());
  if (guess.squaredNorm() > 0.5) search.tryAxis(guess.normalized());
  const Vec3 ab = b.position - a.position;
  if (ab.squaredNorm() > 0) search.tryOrientedAxis(ab.normalized());
  descendOverlapAxis(a, b, search.axis, search.best);
}

void descendOverlapAxis(const Pose& a, const Pose& b, Vec3& n, double& f) {
  // The overlap along n is the support function of the Minkowski difference, whose gradient
  // is the difference of the support points, w = s_A(n) - s_B(-n); its part square to n
  // points uphill. Steps with backtracking (the step doubles after a success, halves after a
  // failure) until the step turns n by less than 1e-10.
  double t = -1;
  for (int it = 0; it < 200; ++it) {
    const Vec3 w = supportWorld(a, n) - supportWorld(b, -n);
    const Vec3 g = w - w.dot(n) * n;
    const double gn = g.norm();
    if (!(gn > 1e-14 * w.norm())) return;
    if (t < 0) t = 0.1 / gn;  // first trial: turn n by about 0.1 rad
    bool moved = false;
    while (t * gn > 1e-10) {
      const Vec3 trial = (n - t * g).normalized();
      const double ft = overlapAlongAxis(a, b, trial);
      if (ft < f) {
        n = trial;
        f = ft;
        t *= 2;
        moved = true;
        break;
      }
      t *= 0.5;
    }
    if (!moved) return;
  }
}

}  // namespace cdem::collision
