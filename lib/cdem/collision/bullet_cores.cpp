// Bullet adapter: cores of particle shapes as Bullet shapes. Includes Bullet headers.
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>

#include "cdem/collision/bullet_cores.h"

namespace cdem::collision {

namespace {
btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
}  // namespace

std::unique_ptr<btConvexShape> makeBulletCore(const geometry::Shape& shape, double s) {
  switch (shape.kind) {
    case geometry::ShapeKind::Sphere:
      return std::make_unique<btSphereShape>(shape.radius * s);
    case geometry::ShapeKind::Polyhedron: {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Vec3& v : shape.core.vertices()) hull->addPoint(bt(v * s), false);
      hull->recalcLocalAabb();
      hull->setMargin(shape.rounding * s);
      return hull;
    }
    case geometry::ShapeKind::Ellipsoid:
      return std::make_unique<EllipsoidCore>(bt(shape.semiAxes * s), shape.rounding * s);
    case geometry::ShapeKind::Cylinder: {
      // Bullet keeps the outer half extents and stores the core as halfExtents - margin;
      // setMargin re-derives the core from the old margin, so set the core last, exactly.
      const double outerRadius = shape.coreRadius + shape.rounding;
      const double outerHalf = shape.coreHalfLength + shape.rounding;
      auto cyl = std::make_unique<btCylinderShapeZ>(btVector3(outerRadius, outerRadius, outerHalf) * s);
      cyl->setMargin(shape.rounding * s);
      cyl->setImplicitShapeDimensions(
          btVector3(shape.coreRadius, shape.coreRadius, shape.coreHalfLength) * s);
      return cyl;
    }
  }
  return nullptr;
}

}  // namespace cdem::collision
