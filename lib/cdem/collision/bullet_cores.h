#pragma once
// Internal to the Bullet adapter (include only from bullet_*.cpp): the Bullet shape of a
// particle's core, shared by the narrow phase and the reference pipeline.
#include <BulletCollision/CollisionShapes/btConvexInternalShape.h>

#include <memory>

#include "cdem/geometry/shape.h"

namespace cdem::collision {

/// An ellipsoid core for Bullet: semi-axes a along the local axes, the rounding as margin.
/// Bullet has no ellipsoid (a scaled sphere keeps its whole body in the margin). GJK and EPA
/// reach it through btConvexShape::localGetSupportVertex(WithoutMargin)NonVirtual, which switch
/// on the shape type; CUSTOM_CONVEX_SHAPE_TYPE falls through to the virtual functions here, and
/// getMargin comes from btConvexInternalShape.
class EllipsoidCore final : public btConvexInternalShape {
 public:
  EllipsoidCore(const btVector3& semiAxes, btScalar margin) {
    m_shapeType = CUSTOM_CONVEX_SHAPE_TYPE;
    m_implicitShapeDimensions = semiAxes;
    btConvexInternalShape::setMargin(margin);
  }
  /// A^2 d / |A d|, A = diag(semi-axes): the point whose normal is d.
  btVector3 localGetSupportingVertexWithoutMargin(const btVector3& d) const override {
    const btVector3& a = m_implicitShapeDimensions;
    const btVector3 ad = a * d;
    const btScalar len = ad.length();
    return len > 0 ? a * ad / len : btVector3(0, 0, 0);
  }
  void batchedUnitVectorGetSupportingVertexWithoutMargin(const btVector3* d, btVector3* out,
                                                         int n) const override {
    for (int i = 0; i < n; ++i) out[i] = localGetSupportingVertexWithoutMargin(d[i]);
  }
  /// Exact box: along world axis k the core reaches sqrt(sum_j (R_kj a_j)^2).
  void getAabb(const btTransform& t, btVector3& aabbMin, btVector3& aabbMax) const override {
    const btMatrix3x3& R = t.getBasis();
    const btVector3& a = m_implicitShapeDimensions;
    btVector3 half;
    for (int k = 0; k < 3; ++k) half[k] = (R[k] * a).length() + getMargin();
    aabbMin = t.getOrigin() - half;
    aabbMax = t.getOrigin() + half;
  }
  /// Solid ellipsoid with the outer semi-axes (a + margin): never used by the narrow phase.
  void calculateLocalInertia(btScalar mass, btVector3& inertia) const override {
    const btScalar m = getMargin();
    const btVector3 e = m_implicitShapeDimensions + btVector3(m, m, m);
    inertia = mass / 5 * btVector3(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                                   e.x() * e.x() + e.y() * e.y());
  }
  const char* getName() const override { return "cdemEllipsoidCore"; }
};

/// The core of `shape` as a Bullet convex shape in coordinates multiplied by `inverseScale`,
/// with the rounding radius as margin. A sphere's core is its centre: btSphereShape has no
/// core (its support without margin is the origin) and its radius as margin. A polyhedron's
/// core is its hull, an ellipsoid's an EllipsoidCore, a cylinder's a btCylinderShapeZ whose
/// implicit dimensions (Bullet's core) are the core's radius and half-length.
std::unique_ptr<btConvexShape> makeBulletCore(const geometry::Shape& shape, double inverseScale);

}  // namespace cdem::collision
