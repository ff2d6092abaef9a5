#include "cdem/geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace cdem::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

double equivalentDiameterOf(double volume) { return std::cbrt(6.0 * volume / kPi); }

// The outer body core (+) ball(r) is a valid particle only if the core survives with room to
// spare; a quarter of the inradius keeps the faces and the contact normals well defined.
void checkRounding(const std::string& name, double rounding, double inradius) {
  if (!std::isfinite(rounding))
    throw Error("shape '" + name + "': rounding must be finite, got " + num(rounding));
  if (rounding < 0.0)
    throw Error("shape '" + name + "': rounding must be >= 0 (or kDefaultRounding = -1 for " +
                "the default), got " + num(rounding));
  if (rounding > 0.25 * inradius)
    throw Error("shape '" + name + "': rounding " + num(rounding) +
                " m is too large; it must be at most a quarter of the inradius, i.e. <= " +
                num(0.25 * inradius) + " m");
}

}  // namespace

Vec3 Shape::support(const Vec3& direction) const {
  const double len = direction.norm();
  const Vec3 unit = len > 0.0 ? Vec3(direction / len) : Vec3::Zero();
  if (kind == ShapeKind::Sphere) return radius * unit;
  return core.support(direction) + rounding * unit;
}

Shape makeSphere(const std::string& name, double radius) {
  if (!std::isfinite(radius) || !(radius > 0.0))
    throw Error("sphere '" + name + "': radius must be a finite number > 0 (m), got " +
                num(radius));
  Shape s;
  s.name = name;
  s.kind = ShapeKind::Sphere;
  s.radius = radius;
  const MassProperties mp = sphereMassProperties(radius);
  s.volume = mp.volume;
  s.principalMoments = mp.inertia.diagonal();
  s.boundingRadius = radius;
  s.equivalentDiameter = 2.0 * radius;
  s.surface = sphereMesh(radius);
  return s;
}

Shape makePolyhedron(const std::string& name, const std::vector<Vec3>& vertices, double rounding) {
  ConvexPolyhedron hull;
  try {
    hull = ConvexPolyhedron::fromPoints(vertices);
  } catch (const Error& e) {
    throw Error("polyhedron '" + name + "': " + e.what());
  }
  const MassProperties flat = massProperties(hull);
  double inradius = std::numeric_limits<double>::infinity();
  for (const Face& f : hull.faces())
    inradius = std::min(inradius, f.offset - f.normal.dot(flat.centroid));
  // The default is capped at the largest valid value so that thin plates and needles, whose
  // inradius is small compared with their size, still get a valid default.
  if (rounding == kDefaultRounding)
    rounding =
        std::min(kDefaultRoundingFraction * equivalentDiameterOf(flat.volume), 0.25 * inradius);
  checkRounding(name, rounding, inradius);

  Shape s;
  s.name = name;
  s.kind = ShapeKind::Polyhedron;
  s.rounding = rounding;
  ConvexPolyhedron core;
  try {
    core = rounding > 0.0 ? hull.shrunk(rounding) : hull;
  } catch (const Error& e) {
    throw Error("polyhedron '" + name + "': " + e.what());
  }
  const MassProperties mp = roundedMassProperties(core, rounding);
  const PrincipalFrame frame = principalFrame(mp.inertia);
  s.rotationFromInput = frame.axes.transpose();
  s.centroidInInput = mp.centroid;
  s.core = core.transformed(s.rotationFromInput, -(s.rotationFromInput * mp.centroid));
  s.volume = mp.volume;
  s.principalMoments = frame.moments;
  s.boundingRadius = s.core.boundingRadius() + rounding;
  s.equivalentDiameter = equivalentDiameterOf(mp.volume);
  s.surface = roundedPolyhedronMesh(s.core, rounding);
  return s;
}

Shape makeCuboid(const std::string& name, const Vec3& edges, double rounding) {
  if (!edges.allFinite() || !(edges.minCoeff() > 0.0))
    throw Error("cuboid '" + name + "': edge lengths must be finite numbers > 0 (m), got (" +
                num(edges.x()) + ", " + num(edges.y()) + ", " + num(edges.z()) + ")");
  const Vec3 h = 0.5 * edges;
  std::vector<Vec3> corners;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      for (double sz : {-1.0, 1.0}) corners.emplace_back(sx * h.x(), sy * h.y(), sz * h.z());
  return makePolyhedron(name, corners, rounding);
}

Shape makeRegularTetrahedron(const std::string& name, double edge, double rounding) {
  if (!std::isfinite(edge) || !(edge > 0.0))
    throw Error("tetrahedron '" + name + "': edge length must be a finite number > 0 (m), got " +
                num(edge));
  // Alternate corners of a cube of side edge / sqrt(2): all six edges have length `edge`.
  const double a = edge / (2.0 * std::sqrt(2.0));
  return makePolyhedron(name, {Vec3(a, a, a), Vec3(a, -a, -a), Vec3(-a, a, -a), Vec3(-a, -a, a)},
                        rounding);
}

}  // namespace cdem::geometry
