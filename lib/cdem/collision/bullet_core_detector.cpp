// Bullet adapter of the narrow phase (core_detector.h). Only the bullet_*.cpp files include
// Bullet headers.
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btConvexPolyhedron.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletCollision/NarrowPhaseCollision/btPolyhedralContactClipping.h>

#include "cdem/collision/bullet_cores.h"
#include "cdem/collision/contact_point.h"
#include "cdem/collision/core_detector.h"
#include "cdem/collision/core_probe.h"

static_assert(sizeof(btScalar) == 8, "Bullet must be used in double precision (bullet-float64)");

namespace cdem::collision {

namespace {
btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
btTransform btPose(const Pose& p, double inverseScale) {
  const Quat& q = p.orientation;
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(p.position * inverseScale));
}
}  // namespace

/// The cores as Bullet convex shapes (makeBulletCore), scaled by 1/lengthScale. Their
/// margins (Shape::margin) matter only to EPA; GJK's distance is taken between the bare cores.
class BulletCores {
 public:
  BulletCores(const std::vector<geometry::Shape>& shapes, double lengthScale, bool withPolyhedra) {
    const double s = 1.0 / lengthScale;
    for (const geometry::Shape& shape : shapes) {
      convex_.push_back(makeBulletCore(shape, s));
      // Bullet's polyhedral features (faces for its clipping) on a separate copy of the
      // core, so that GJK sees the same shape whichever contact-point method runs.
      std::unique_ptr<btConvexHullShape> hull;
      if (withPolyhedra && shape.kind == geometry::ShapeKind::Polyhedron) {
        hull.reset(static_cast<btConvexHullShape*>(makeBulletCore(shape, s).release()));
        hull->initializePolyhedralFeatures();
      }
      polyhedral_.push_back(std::move(hull));
    }
  }
  const btConvexShape* shape(ShapeId id) const { return convex_[id].get(); }
  /// Bullet's polyhedron of a polytope core, or null.
  const btConvexPolyhedron* polyhedron(ShapeId id) const {
    return polyhedral_[id] ? polyhedral_[id]->getConvexPolyhedron() : nullptr;
  }

 private:
  std::vector<std::unique_ptr<btConvexShape>> convex_;
  std::vector<std::unique_ptr<btConvexHullShape>> polyhedral_;
};

namespace {
// Collects the points of Bullet's clipping into a persistent manifold, which keeps 4 of them
// (the deepest and those spanning the largest area) the way Bullet's rigid solver sees them.
struct ManifoldCollector final : btDiscreteCollisionDetectorInterface::Result {
  btPersistentManifold manifold{nullptr, nullptr, 0, BT_LARGE_FLOAT, BT_LARGE_FLOAT};
  void setShapeIdentifiersA(int, int) override {}
  void setShapeIdentifiersB(int, int) override {}
  void addContactPoint(const btVector3& normalOnB, const btVector3& point, btScalar depth) override {
    manifold.addManifoldPoint(btManifoldPoint(point, point, normalOnB, depth));
  }
};

// The manifold's points as one force. With the stiffness split equally between the N points,
// point i pushes with (k / N) d_i: together k * mean(d_i), acting at the depth-weighted mean
// of the points. `depthOf(i)` is point i's overlap (m), `pointOf(i)` its mid-depth point.
template <class Depth, class Point>
void applyManifold(const btPersistentManifold& m, Depth depthOf, Point pointOf, ContactGeometry& g) {
  double sum = 0;
  Vec3 moment = Vec3::Zero();
  int n = 0;
  for (int i = 0; i < m.getNumContacts(); ++i) {
    const double d = depthOf(m.getContactPoint(i));
    if (!(d > 0)) continue;
    sum += d;
    moment += d * pointOf(m.getContactPoint(i), d);
    ++n;
  }
  if (n == 0) return;  // nothing clipped inside: keep the witness
  g.overlap = sum / n;
  g.point = moment / sum;
}
}  // namespace

CoreDetector::CoreDetector(const std::vector<geometry::Shape>& shapes, double lengthScale, bool withManifolds)
    : cores_(std::make_unique<BulletCores>(shapes, lengthScale, withManifolds)), lengthScale_(lengthScale) {}
CoreDetector::~CoreDetector() = default;

CoreQuery CoreDetector::distance(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                                 const Vec3& search) const {
  const double inv = 1.0 / lengthScale_;
  // GJK works in A's local frame.
  btGjkEpaSolver2::sResults r;
  CoreQuery q;
  if (!btGjkEpaSolver2::Distance(cores_->shape(shapeA), btPose(a, inv), cores_->shape(shapeB), btPose(b, inv),
                                 bt(a.orientation.conjugate() * search), r))
    return q;
  q.answer = CoreAnswer::Apart;
  q.distance = r.distance * lengthScale_;
  // Bullet returns the normal in A's local frame, pointing from B to A.
  q.normal = -(a.orientation * eig(r.normal));
  q.pointA = eig(r.witnesses[0]) * lengthScale_;
  q.pointB = eig(r.witnesses[1]) * lengthScale_;
  return q;
}

CoreQuery CoreDetector::penetration(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                                    const Vec3& search) const {
  const double inv = 1.0 / lengthScale_;
  btGjkEpaSolver2::sResults p;
  CoreQuery q;
  const bool ok = btGjkEpaSolver2::Penetration(cores_->shape(shapeA), btPose(a, inv), cores_->shape(shapeB),
                                               btPose(b, inv), bt(a.orientation.conjugate() * search), p, true);
  if (ok) {
    q.answer = CoreAnswer::Overlapping;
    q.normal = -(a.orientation * eig(p.normal));
  } else if (p.status == btGjkEpaSolver2::sResults::Separated) {
    q.answer = CoreAnswer::Apart;
  }
  return q;
}

void CoreDetector::manifoldPoint(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                                 ContactGeometry& out) const {
  const btConvexPolyhedron* pa = cores_->polyhedron(shapeA);
  const btConvexPolyhedron* pb = cores_->polyhedron(shapeB);
  if (!pa || !pb) return;  // Bullet clips polytope pairs only; others keep the witness
  const double inv = 1.0 / lengthScale_;
  const double ra = a.shape->margin(), rb = b.shape->margin();
  ManifoldCollector collector;
  // Bullet's clipping buffers grow on the heap; one pair per thread, reused across calls.
  thread_local btVertexArray work1, work2;
  // Bullet's separating normal points from B to A. Its points lie on B's core, with depth the
  // signed distance of the cores there.
  const Vec3 n = out.normal;
  btPolyhedralContactClipping::clipHullAgainstHull(bt(-n), *pa, *pb, btPose(a, inv), btPose(b, inv),
                                                   -BT_LARGE_FLOAT, (ra + rb) * inv, work1, work2,
                                                   collector);
  applyManifold(
      collector.manifold,
      [&](const btManifoldPoint& p) { return ra + rb - p.getDistance() * lengthScale_; },
      [&](const btManifoldPoint& p, double d) {
        return Vec3(eig(p.m_localPointB) * lengthScale_ - (rb - 0.5 * d) * n);
      },
      out);
}

void manifoldPointOnWall(const Pose& body, const Vec3& wallPoint, double featureAngle,
                         ContactGeometry& g) {
  const Vec3 n = g.normal;  // from the body into the wall
  const SupportFeature f = supportFeature(body, n, featureAngle);
  if (f.kind == FeatureKind::Point) return;
  ManifoldCollector collector;
  for (int i = 0; i < f.count; ++i) {
    const double depth = n.dot(f.points[i] - wallPoint);
    if (depth > 0) collector.addContactPoint(bt(-n), bt(f.points[i]), -depth);
  }
  applyManifold(
      collector.manifold, [](const btManifoldPoint& p) { return -p.getDistance(); },
      [&](const btManifoldPoint& p, double d) { return Vec3(eig(p.m_localPointB) - 0.5 * d * n); },
      g);
}

CoreProbe probeBulletCore(const geometry::Shape& shape, double lengthScale, const Vec3& direction) {
  const BulletCores cores({shape}, lengthScale, false);
  const btConvexShape* core = cores.shape(0);
  CoreProbe p;
  p.support = eig(core->localGetSupportVertexWithoutMarginNonVirtual(bt(direction))) * lengthScale;
  p.supportWithMargin = eig(core->localGetSupportVertexNonVirtual(bt(direction))) * lengthScale;
  p.margin = core->getMarginNonVirtual() * lengthScale;
  p.coreRadius = shape.margin();
  p.customType = core->getShapeType() == CUSTOM_CONVEX_SHAPE_TYPE;
  return p;
}

}  // namespace cdem::collision
