// Bullet adapter, narrow phase. Only the bullet_*.cpp files include Bullet headers.
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <cmath>

#include "cdem/collision/bullet_cores.h"
#include "cdem/collision/core_probe.h"
#include "cdem/collision/narrow_phase.h"

static_assert(sizeof(btScalar) == 8, "Bullet must be used in double precision (bullet-float64)");

namespace cdem::collision {

namespace {
// Relative to the length scale; see the GJK check in collideCores.
constexpr double kGjkCheckTolerance = 1e-3;

btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
btTransform btPose(const Pose& p, double inverseScale) {
  const Quat& q = p.orientation;
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(p.position * inverseScale));
}

// Ellipsoid and cylinder cores: curved, so EPA's polytope only approximates them.
bool curved(const Pose& p) {
  return p.shape->kind == geometry::ShapeKind::Ellipsoid ||
         p.shape->kind == geometry::ShapeKind::Cylinder;
}

// Lowers the overlap along the unit axis n (A -> B), f = overlapAlongAxis(a, b, n), by
// gradient descent on the sphere. That overlap is the support function of the Minkowski
// difference, whose gradient is the difference of the support points, w = s_A(n) - s_B(-n);
// its part square to n points uphill. Steps with backtracking (the step doubles after a
// success, halves after a failure) until the step turns n by less than 1e-10. Every value is
// the overlap along some axis, so the result stays an upper bound on the penetration depth.
void descendOverlapAxis(const Pose& a, const Pose& b, Vec3& n, double& f) {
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
}  // namespace

/// The cores as Bullet convex shapes (makeBulletCore), scaled by 1/lengthScale, and the
/// radius GJK's core distance is reduced by. The margins matter only to EPA; GJK's distance
/// is taken between the bare cores.
class BulletShapes {
 public:
  BulletShapes(const std::vector<geometry::Shape>& shapes, double lengthScale) {
    const double s = 1.0 / lengthScale;
    for (const geometry::Shape& shape : shapes) {
      convex_.push_back(makeBulletCore(shape, s));
      coreRadius_.push_back(shape.kind == geometry::ShapeKind::Sphere ? shape.radius
                                                                       : shape.rounding);
    }
  }
  const btConvexShape* shape(ShapeId id) const { return convex_[id].get(); }
  /// The rounding radius around the core (m): the radius for spheres.
  double margin(ShapeId id) const { return coreRadius_[id]; }

 private:
  std::vector<std::unique_ptr<btConvexShape>> convex_;
  std::vector<double> coreRadius_;
};

NarrowPhase::NarrowPhase(const std::vector<geometry::Shape>& shapes, double lengthScale)
    : bullet_(std::make_unique<BulletShapes>(shapes, lengthScale)), lengthScale_(lengthScale) {}
NarrowPhase::~NarrowPhase() = default;

bool NarrowPhase::collideCores(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                               const Vec3& guess, double reach, ContactGeometry& out,
                               NarrowPhaseStats& stats) const {
  const double inv = 1.0 / lengthScale_;
  const btTransform ta = btPose(a, inv), tb = btPose(b, inv);
  const double ra = bullet_->margin(shapeA), rb = bullet_->margin(shapeB);
  // GJK works in A's local frame: its search direction points from B to A.
  Vec3 dir = guess.squaredNorm() > 0 ? Vec3(-guess) : Vec3(a.position - b.position);
  if (dir.squaredNorm() == 0) dir = Vec3::UnitX();
  const btVector3 localGuess = bt(a.orientation.conjugate() * dir);

  btGjkEpaSolver2::sResults r;
  ++stats.gjkCalls;
  if (btGjkEpaSolver2::Distance(bullet_->shape(shapeA), ta, bullet_->shape(shapeB), tb,
                                localGuess, r)) {
    const double distance = r.distance * lengthScale_;
    const double overlap = ra + rb - distance;
    // Bullet returns the normal in A's local frame, pointing from B to A.
    const Vec3 n = -(a.orientation * eig(r.normal));
    // Check GJK with two support queries: along its normal the bodies must overlap by just
    // its answer. It is rarely wrong (2 in 1e5 random overlapping box pairs without margin
    // come back "separated", with normals far off); such answers go to EPA. Over polytopes
    // the overlap along a direction varies linearly with its angle, so the tolerance
    // (1e-3 of the size) admits GJK's own normal error and catches only gross failures.
    const bool consistent = n.squaredNorm() > 0.5 &&
                            overlapAlongAxis(a, b, n) <= overlap + kGjkCheckTolerance * lengthScale_;
    if (consistent) {
      out.normal = n;
      if (overlap <= -reach) return false;
      const Vec3 wa = eig(r.witnesses[0]) * lengthScale_, wb = eig(r.witnesses[1]) * lengthScale_;
      out.normal = n;
      out.overlap = overlap;
      // Midpoint of the two rounded surfaces' witness points.
      out.point = 0.5 * ((wa + ra * n) + (wb - rb * n));
      return true;
    }
    ++stats.gjkRejected;
  }

  // The cores overlap: a deep contact, beyond the rounding. EPA on the rounded bodies.
  ++stats.epaFallbacks;
  btGjkEpaSolver2::sResults p;
  const bool ok = btGjkEpaSolver2::Penetration(bullet_->shape(shapeA), ta, bullet_->shape(shapeB),
                                               tb, localGuess, p, true);
  if (!ok && p.status == btGjkEpaSolver2::sResults::Separated) {
    // EPA's own GJK finds the rounded bodies apart: no contact.
    return false;
  }
  Vec3 n = Vec3::Zero();
  if (ok) n = -(a.orientation * eig(p.normal));
  if (!(n.squaredNorm() > 0.5) || !std::isfinite(n.x())) {
    n = (b.position - a.position).normalized();
    if (!ok) ++stats.failures;
  }
  n.normalize();
  // Check EPA's answer: the overlap along its normal from two support queries, and the
  // cores' face normals (EPA is known to return a diagonal for aligned faces). Keep the
  // axis of least overlap: that is the penetration depth.
  double best = overlapAlongAxis(a, b, n);
  Vec3 bestAxis = n;
  auto tryAxis = [&](const Vec3& axis) {
    const double d = overlapAlongAxis(a, b, axis);
    if (d < best) {
      best = d;
      bestAxis = axis;
    }
  };
  const Vec3 ab = b.position - a.position;
  if (a.shape->kind == geometry::ShapeKind::Polyhedron)
    for (const geometry::Face& f : a.shape->core.faces()) {
      const Vec3 w = a.orientation * f.normal;
      tryAxis(w.dot(ab) >= 0 ? w : Vec3(-w));
    }
  if (b.shape->kind == geometry::ShapeKind::Polyhedron)
    for (const geometry::Face& f : b.shape->core.faces()) {
      const Vec3 w = b.orientation * f.normal;
      tryAxis(w.dot(ab) >= 0 ? w : Vec3(-w));
    }
  if (curved(a) || curved(b)) {
    // EPA on curved cores stops on a polytope of at most 64 support points and now and then
    // (~1% of deep ellipsoid pairs) returns a normal far from the answer. More candidates: a
    // cylinder's caps (its flat faces, normal along its axis), last step's normal and the
    // line of centres; then a descent from the best of them.
    for (const Pose* body : {&a, &b})
      if (body->shape->kind == geometry::ShapeKind::Cylinder) {
        const Vec3 w = body->orientation * Vec3::UnitZ();
        tryAxis(w.dot(ab) >= 0 ? w : Vec3(-w));
      }
    if (guess.squaredNorm() > 0.5) tryAxis(guess.normalized());
    if (ab.squaredNorm() > 0) tryAxis(ab.normalized());
    descendOverlapAxis(a, b, bestAxis, best);
  }
  if (bestAxis != n) ++stats.epaCorrected;
  if (best <= -reach) return false;
  out.normal = bestAxis;
  out.overlap = best;
  out.point = 0.5 * (supportWorld(a, bestAxis) + supportWorld(b, -bestAxis));
  return true;
}

CoreProbe probeBulletCore(const geometry::Shape& shape, double lengthScale, const Vec3& direction) {
  const BulletShapes shapes({shape}, lengthScale);
  const btConvexShape* core = shapes.shape(0);
  CoreProbe p;
  p.support = eig(core->localGetSupportVertexWithoutMarginNonVirtual(bt(direction))) * lengthScale;
  p.supportWithMargin = eig(core->localGetSupportVertexNonVirtual(bt(direction))) * lengthScale;
  p.margin = core->getMarginNonVirtual() * lengthScale;
  p.coreRadius = shapes.margin(0);
  p.customType = core->getShapeType() == CUSTOM_CONVEX_SHAPE_TYPE;
  return p;
}

}  // namespace cdem::collision
