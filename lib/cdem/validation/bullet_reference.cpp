// Bullet adapter, reference pipeline (validation only). Includes Bullet headers.
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <btBulletCollisionCommon.h>

#include <limits>

#include "cdem/collision/bullet_cores.h"
#include "cdem/validation/bullet_reference.h"

static_assert(sizeof(btScalar) == 8, "Bullet must be used in double precision (bullet-float64)");

namespace cdem::collision {

namespace {
btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
}  // namespace

struct BulletReference::Impl {
  double scale = 1.0;
  std::vector<std::unique_ptr<btConvexShape>> shapes;
  btDefaultCollisionConfiguration config;

  btTransform pose(const Pose& p) const {
    const Quat& q = p.orientation;
    return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(p.position / scale));
  }

  // One fresh world per query, so that no manifold point survives from an earlier pose.
  ReferenceContact run(btCollisionShape* sa, const btTransform& ta, btCollisionShape* sb,
                       const btTransform& tb) {
    ReferenceContact out;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btCollisionWorld world(&dispatcher, &broadphase, &config);
    btCollisionObject oa, ob;
    oa.setCollisionShape(sa);
    oa.setWorldTransform(ta);
    ob.setCollisionShape(sb);
    ob.setWorldTransform(tb);
    world.addCollisionObject(&oa);
    world.addCollisionObject(&ob);
    world.performDiscreteCollisionDetection();
    double deepest = std::numeric_limits<double>::infinity();
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
      const btPersistentManifold* man = dispatcher.getManifoldByIndexInternal(m);
      const bool swapped = man->getBody0() != &oa;
      for (int k = 0; k < man->getNumContacts(); ++k) {
        const btManifoldPoint& pt = man->getContactPoint(k);
        ++out.points;
        if (pt.getDistance() >= deepest) continue;
        deepest = pt.getDistance();
        // m_normalWorldOnB points from body 1 towards body 0.
        const Vec3 n = -eig(pt.m_normalWorldOnB);
        out.normal = swapped ? Vec3(-n) : n;
        out.point = 0.5 * (eig(pt.getPositionWorldOnA()) + eig(pt.getPositionWorldOnB())) * scale;
      }
    }
    world.removeCollisionObject(&ob);
    world.removeCollisionObject(&oa);
    if (out.points > 0 && deepest < 0) {
      out.touching = true;
      out.overlap = -deepest * scale;
    }
    return out;
  }
};

BulletReference::BulletReference(const std::vector<geometry::Shape>& shapes, double lengthScale)
    : impl_(std::make_unique<Impl>()) {
  impl_->scale = lengthScale;
  for (const geometry::Shape& shape : shapes) {
    std::unique_ptr<btConvexShape> core = makeBulletCore(shape, 1.0 / lengthScale);
    // Hulls get the rigid-body pipeline's face clipping (btPolyhedralContactClipping).
    if (shape.kind == geometry::ShapeKind::Polyhedron)
      static_cast<btConvexHullShape*>(core.get())->initializePolyhedralFeatures();
    impl_->shapes.push_back(std::move(core));
  }
}
BulletReference::~BulletReference() = default;

ReferenceContact BulletReference::pair(ShapeId shapeA, const Pose& a, ShapeId shapeB,
                                       const Pose& b) const {
  btCollisionShape* sa = impl_->shapes[static_cast<std::size_t>(shapeA)].get();
  btCollisionShape* sb = impl_->shapes[static_cast<std::size_t>(shapeB)].get();
  if (!sa || !sb) return ReferenceContact{false};
  return impl_->run(sa, impl_->pose(a), sb, impl_->pose(b));
}

ReferenceContact BulletReference::plane(ShapeId shapeA, const Pose& a, const PlaneWall& wall) const {
  btCollisionShape* sa = impl_->shapes[static_cast<std::size_t>(shapeA)].get();
  if (!sa) return ReferenceContact{false};
  btStaticPlaneShape plane(bt(wall.normal), wall.offset / impl_->scale);
  // A plane is a half-space with no margin of its own.
  plane.setMargin(0);
  return impl_->run(sa, impl_->pose(a), &plane, btTransform::getIdentity());
}

}  // namespace cdem::collision
