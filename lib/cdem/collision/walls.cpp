#include "cdem/collision/walls.h"

#include <cmath>

namespace cdem::collision {

bool collidePlane(const Pose& body, const PlaneWall& wall, double reach, ContactGeometry& out) {
  const Vec3& n = wall.normal;
  // Quick rejection: the body lies entirely on the free side.
  if (n.dot(body.position) - wall.offset >= body.shape->boundingRadius + reach) return false;
  const Vec3 deepest = supportWorld(body, -n);
  const double overlap = wall.offset - n.dot(deepest);
  if (overlap <= -reach) return false;
  out.normal = -n;
  out.overlap = overlap;
  out.point = deepest + 0.5 * overlap * n;
  return true;
}

bool collideCylinder(const Pose& body, const CylinderWall& wall, double reach, ContactGeometry& out) {
  const geometry::Shape& shape = *body.shape;
  const Vec3& x = body.position;
  const double rhoCentre = std::hypot(x.x(), x.y());
  if (rhoCentre + shape.boundingRadius + reach <= wall.radius) return false;

  // Core point farthest from the axis, and the rounding radius around it.
  Vec3 core = x;
  double margin = shape.radius;
  if (shape.kind == geometry::ShapeKind::Polyhedron) {
    margin = shape.rounding;
    double best = -1;
    for (const Vec3& v : shape.core.vertices()) {
      const Vec3 w = x + body.orientation * v;
      const double rho2 = w.x() * w.x() + w.y() * w.y();
      if (rho2 > best) {
        best = rho2;
        core = w;
      }
    }
  }
  const double rho = std::hypot(core.x(), core.y());
  const double overlap = rho + margin - wall.radius;
  if (overlap <= -reach) return false;
  // On the axis itself every radial direction is deepest; pick x for determinism.
  const Vec3 radial = rho > 0 ? Vec3(core.x() / rho, core.y() / rho, 0) : Vec3(Vec3::UnitX());
  out.normal = radial;
  out.overlap = overlap;
  out.point = core + (margin - 0.5 * overlap) * radial;
  return true;
}

}  // namespace cdem::collision
