#include "cdem/collision/walls.h"

#include <cmath>

#include "cdem/collision/contact_point.h"

namespace cdem::collision {

bool collidePlane(const Pose& body, const PlaneWall& wall, double reach, ContactGeometry& out,
                  const ContactPointOptions& options) {
  const SupportHint support = out.support;  // where the feature search starts
  out = ContactGeometry{};  // every other field is this call's answer
  out.support = support;
  const Vec3& n = wall.normal;
  // Quick rejection: the body lies entirely on the free side.
  if (outOfReach(body.position, body.shape->boundingRadius, wall, reach)) return false;
  const Vec3 deepest = supportWorld(body, -n);
  const double overlap = wall.offset - n.dot(deepest);
  if (overlap <= -reach) {
    out.apartBy = -overlap;
    return false;
  }
  out.normal = -n;
  out.overlap = overlap;
  out.point = deepest + 0.5 * overlap * n;
  if (overlap > 0 || placesPointBeforeTouch(options.method))
    placeWallContactPoint(body, wall.offset * n, options, out);
  return true;
}

namespace {

// Relative size of a direction component below which the cylinder's support set is treated as
// flat (a side segment or a cap disc) rather than a single rim point.
constexpr double kFlatTolerance = 1e-12;

double axisDistance(const Vec3& p) { return planarLength(p.x(), p.y()); }

// Of the core's support set in the horizontal world direction u, the point farthest from the
// axis. Every point of the set has the same u . p, but a flat part of a cylinder (its side
// segment when u is square to the axis, a cap when u is along it) also holds points farther
// out than the segment's middle or the cap's centre that Shape::coreSupport returns; taking
// the farthest keeps the ascent below from stopping there.
Vec3 farthestCoreSupport(const Pose& body, const Vec3& u) {
  const geometry::Shape& shape = *body.shape;
  const Vec3 local = body.orientation.conjugate() * u;
  if (shape.kind != geometry::ShapeKind::Cylinder)
    return body.position + body.orientation * shape.coreSupport(local);
  const double a = shape.coreRadius, h = shape.coreHalfLength;
  const double dxy = planarLength(local.x(), local.y());
  const Vec3 axis = body.orientation * Vec3::UnitZ();
  auto better = [](const Vec3& p, const Vec3& q) {
    return axisDistance(q) > axisDistance(p) ? q : p;
  };
  if (dxy <= kFlatTolerance) {
    // A cap faces u: its rim points farthest from the axis lie along the cap's horizontal
    // direction square to u (the cap's plane holds the vertical).
    const Vec3 centre = body.position + (local.z() >= 0 ? h : -h) * axis;
    Vec3 side = Vec3::UnitZ().cross(axis);
    if (side.squaredNorm() == 0) side = Vec3::UnitX();
    side.normalize();
    return better(centre + a * side, centre - a * side);
  }
  const Vec3 radial = body.orientation * Vec3(a * local.x() / dxy, a * local.y() / dxy, 0.0);
  if (std::abs(local.z()) <= kFlatTolerance)  // the side segment: the end farther out
    return better(body.position + radial + h * axis, body.position + radial - h * axis);
  return body.position + radial + (local.z() > 0 ? h : -h) * axis;
}

// The core point farthest from the axis. Its distance is max over horizontal unit u of the
// core's support value h(u), and u -> radial direction of the support point in u is an ascent
// for it: rho(p_{k+1}) >= u_{k+1} . p_{k+1} >= u_{k+1} . p_k = rho(p_k). Started from the
// centre's radial direction, whose support point is the core point reaching farthest along
// it; for a body much smaller than the vessel the ascent contracts by about size / radius per
// step, and for a cylinder it ends at a rim point in one or two steps.
Vec3 farthestCurvedCorePoint(const Pose& body) {
  const Vec3& x = body.position;
  const double rhoCentre = planarLength(x.x(), x.y());
  Vec3 u = rhoCentre > 0 ? Vec3(x.x() / rhoCentre, x.y() / rhoCentre, 0) : Vec3(Vec3::UnitX());
  Vec3 p = farthestCoreSupport(body, u);
  for (int it = 0; it < 200; ++it) {
    const double rho = axisDistance(p);
    if (!(rho > 0)) break;
    const Vec3 next(p.x() / rho, p.y() / rho, 0.0);
    const double step = (next - u).norm();
    u = next;
    if (step <= 1e-12) break;
    p = farthestCoreSupport(body, u);
  }
  return p;
}

}  // namespace

bool collideCylinder(const Pose& body, const CylinderWall& wall, double reach, ContactGeometry& out,
                     const ContactPointOptions& options) {
  const SupportHint support = out.support;  // where the feature search starts
  out = ContactGeometry{};  // every other field is this call's answer
  out.support = support;
  const geometry::Shape& shape = *body.shape;
  const Vec3& x = body.position;
  if (outOfReach(x, shape.boundingRadius, wall, reach)) return false;

  // Core point farthest from the axis, and the rounding radius around it.
  Vec3 core = x;
  double margin = shape.radius;
  if (shape.kind == geometry::ShapeKind::Ellipsoid || shape.kind == geometry::ShapeKind::Cylinder) {
    margin = shape.rounding;
    core = farthestCurvedCorePoint(body);
  } else if (shape.kind == geometry::ShapeKind::Polyhedron) {
    margin = shape.rounding;
    // The farthest vertex chosen through the rotation matrix (cheaper per vertex than the
    // quaternion), its point then placed as every other body point is.
    const Mat3 r = body.orientation.toRotationMatrix();
    const auto& vertices = shape.core.vertices();
    double best = -1;
    std::size_t far = 0;
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      const Vec3& v = vertices[k];
      const double wx = x.x() + r.row(0).dot(v), wy = x.y() + r.row(1).dot(v);
      const double rho2 = wx * wx + wy * wy;
      if (rho2 > best) {
        best = rho2;
        far = k;
      }
    }
    core = x + body.orientation * vertices[far];
  }
  PointTouch t;
  if (!roundedPointOnCylinder(core, margin, wall, reach, t)) {
    out.apartBy = -t.overlap;
    return false;
  }
  out.normal = t.normal;
  out.overlap = t.overlap;
  out.point = t.point;
  if (t.overlap > 0 || placesPointBeforeTouch(options.method))
    placeWallContactPoint(body, Vec3(wall.radius * t.normal.x(), wall.radius * t.normal.y(), core.z()),
                          options, out);
  return true;
}

}  // namespace cdem::collision
