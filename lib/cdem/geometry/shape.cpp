#include "cdem/geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "cdem/geometry/curved_mass.h"

namespace cdem::geometry {
namespace {

double equivalentDiameterOf(double volume) { return std::cbrt(6.0 * volume / kPi); }

// The outer body core (+) ball(r) is a valid particle only if the core survives with room to
// spare; a quarter of the inradius keeps the faces and the contact normals well defined.
// `sizeName` says what `size` is, for the message.
void checkRounding(const std::string& name, double rounding, double size,
                   const std::string& sizeName = "the inradius") {
  if (!std::isfinite(rounding))
    throw Error("shape '" + name + "': rounding must be finite, got " + formatNumber(rounding));
  if (rounding < 0.0)
    throw Error("shape '" + name + "': rounding must be >= 0 (or kDefaultRounding = -1 for " +
                "the default), got " + formatNumber(rounding));
  if (rounding > 0.25 * size)
    throw Error("shape '" + name + "': rounding " + formatNumber(rounding) +
                " m is too large; it must be at most a quarter of " + sizeName + ", i.e. <= " +
                formatNumber(0.25 * size) + " m");
}

// A hair more than 1, so that a curved core touching a circumscribing polytope's faces stays
// inside it after rounding.
constexpr double kCircumscribedSlack = 1.0 + 1e-12;

// Icosahedron whose faces touch the ellipsoid with semi-axes a: the icosahedron with vertices
// the cyclic permutations of (0, +-1, +-phi) has inradius phi^2 / sqrt(3); scaled to inradius
// 1 it holds the unit ball, and the map diag(a) takes that ball onto the ellipsoid.
ConvexPolyhedron circumscribedEllipsoidPolytope(const Vec3& a) {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  const double scale = kCircumscribedSlack * std::sqrt(3.0) / (phi * phi);
  std::vector<Vec3> v;
  for (double s1 : {-1.0, 1.0})
    for (double s2 : {-phi, phi}) {
      v.emplace_back(0.0, s1, s2);
      v.emplace_back(s1, s2, 0.0);
      v.emplace_back(s2, 0.0, s1);
    }
  for (Vec3& p : v) p = scale * a.cwiseProduct(p);
  return ConvexPolyhedron::fromPoints(v);
}

// Regular octagonal prism around the cylinder of radius a and half-length h (apothem a): the
// radial overshoot is 1 / cos(pi / 8) - 1 = 8%.
ConvexPolyhedron circumscribedCylinderPolytope(double a, double h) {
  const double rho = kCircumscribedSlack * a / std::cos(kPi / 8.0);
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) {
    const double t = (k + 0.5) * kPi / 4.0;
    for (double z : {-h, h})
      v.emplace_back(rho * std::cos(t), rho * std::sin(t), kCircumscribedSlack * z);
  }
  return ConvexPolyhedron::fromPoints(v);
}

}  // namespace

Vec3 closestPointOnEllipsoid(const Vec3& a, const Vec3& q) {
  double inside = 0;
  for (int i = 0; i < 3; ++i) inside += q[i] * q[i] / (a[i] * a[i]);
  if (inside <= 1) return q;
  double t = 0;
  for (int it = 0; it < 200; ++it) {
    double v = -1, dv = 0;
    for (int i = 0; i < 3; ++i) {
      const double e = a[i] * q[i] / (a[i] * a[i] + t);
      v += e * e;
      dv -= 2 * e * e / (a[i] * a[i] + t);
    }
    if (v <= 0) break;
    const double next = t - v / dv;
    if (!(next > t)) break;
    t = next;
  }
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = a[i] * a[i] * q[i] / (a[i] * a[i] + t);
  return y;
}

namespace {
// Distance from p to the segment [a, b].
double segmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp(d.dot(p - a) / d.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

// Distance from p to a convex polytope: 0 inside; otherwise the nearest boundary feature.
// A face counts when p's projection on its plane falls inside it; edges cover the rest
// (and the vertices, as their ends).
double polytopeDistance(const ConvexPolyhedron& hull, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  bool inside = true;
  const auto& v = hull.vertices();
  for (const Face& f : hull.faces()) {
    const double d = f.normal.dot(p) - f.offset;
    if (d <= 0) continue;
    inside = false;
    const Vec3 q = p - d * f.normal;
    bool within = true;
    for (std::size_t k = 0; k < f.vertices.size() && within; ++k) {
      const Vec3& a = v[static_cast<std::size_t>(f.vertices[k])];
      const Vec3& b = v[static_cast<std::size_t>(f.vertices[(k + 1) % f.vertices.size()])];
      within = f.normal.dot((b - a).cross(q - a)) >= 0;  // counter-clockwise seen from outside
    }
    if (within) best = std::min(best, d);
  }
  if (inside) return 0.0;
  for (const auto& e : hull.edges())
    best = std::min(best, segmentDistance(p, v[static_cast<std::size_t>(e.a)], v[static_cast<std::size_t>(e.b)]));
  return best;
}
}  // namespace

double Shape::coreDistance(const Vec3& p) const {
  switch (kind) {
    case ShapeKind::Sphere:
      return p.norm();
    case ShapeKind::Ellipsoid:
      return (p - closestPointOnEllipsoid(semiAxes, p)).norm();
    case ShapeKind::Cylinder:
      return planarLength(std::max(planarLength(p.x(), p.y()) - coreRadius, 0.0),
                        std::max(std::abs(p.z()) - coreHalfLength, 0.0));
    case ShapeKind::Polyhedron:
      return polytopeDistance(core, p);
  }
  return 0.0;
}

bool Shape::contains(const Vec3& p) const {
  if (p.squaredNorm() > boundingRadius * boundingRadius) return false;
  if (kind == ShapeKind::Polyhedron) {
    // The distance to a convex polytope is at least the largest height over its face
    // planes, and 0 when none is positive: only a point in the rounding's shell needs the
    // exact distance, which scans every edge (a packing's analysis tests a million points).
    double height = -std::numeric_limits<double>::infinity();
    for (const Face& f : core.faces()) height = std::max(height, f.normal.dot(p) - f.offset);
    if (height <= 0) return true;
    if (height > margin()) return false;
  }
  return coreDistance(p) <= margin();
}

Vec3 Shape::coreSupport(const Vec3& d) const {
  switch (kind) {
    case ShapeKind::Sphere:
      return Vec3::Zero();
    case ShapeKind::Polyhedron:
      return core.support(d);
    case ShapeKind::Ellipsoid: {
      const Vec3 ad = semiAxes.cwiseProduct(d);
      const double len = ad.norm();
      return len > 0.0 ? Vec3(semiAxes.cwiseProduct(ad) / len) : Vec3::Zero();
    }
    case ShapeKind::Cylinder: {
      const double dxy = planarLength(d.x(), d.y());
      const double z = d.z() > 0.0 ? coreHalfLength : (d.z() < 0.0 ? -coreHalfLength : 0.0);
      if (!(dxy > 0.0)) return Vec3(0.0, 0.0, z);
      return Vec3(coreRadius * d.x() / dxy, coreRadius * d.y() / dxy, z);
    }
  }
  return Vec3::Zero();
}

Vec3 Shape::support(const Vec3& direction) const {
  const double len = direction.norm();
  const Vec3 unit = len > 0.0 ? Vec3(direction / len) : Vec3::Zero();
  if (kind == ShapeKind::Sphere) return radius * unit;
  return coreSupport(direction) + rounding * unit;
}

std::vector<FlatFace> Shape::flatFaces() const {
  std::vector<FlatFace> out;
  if (kind == ShapeKind::Polyhedron) {
    for (const Face& f : core.faces()) {
      FlatFace face;
      face.normal = f.normal;
      face.offset = f.offset + rounding;
      for (int v : f.vertices) face.polygon.push_back(core.vertices()[v] + rounding * f.normal);
      out.push_back(face);
    }
  } else if (kind == ShapeKind::Cylinder) {
    for (double side : {1.0, -1.0}) {
      FlatFace cap;
      cap.normal = Vec3(0, 0, side);
      cap.offset = coreHalfLength + rounding;
      cap.centre = Vec3(0, 0, side * cap.offset);
      cap.discRadius = coreRadius;
      out.push_back(cap);
    }
  }
  return out;
}

Shape makeSphere(const std::string& name, double radius) {
  if (!std::isfinite(radius) || !(radius > 0.0))
    throw Error("sphere '" + name + "': radius must be a finite number > 0 (m), got " +
                formatNumber(radius));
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
  s.coreInradius = std::numeric_limits<double>::infinity();
  for (const Face& f : s.core.faces()) s.coreInradius = std::min(s.coreInradius, f.offset);
  s.equivalentDiameter = equivalentDiameterOf(mp.volume);
  s.surface = roundedPolyhedronMesh(s.core, rounding);
  return s;
}

Shape makeCuboid(const std::string& name, const Vec3& edges, double rounding) {
  if (!edges.allFinite() || !(edges.minCoeff() > 0.0))
    throw Error("cuboid '" + name + "': edge lengths must be finite numbers > 0 (m), got (" +
                formatNumber(edges.x()) + ", " + formatNumber(edges.y()) + ", " + formatNumber(edges.z()) + ")");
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
                formatNumber(edge));
  // Alternate corners of a cube of side edge / sqrt(2): all six edges have length `edge`.
  const double a = edge / (2.0 * std::sqrt(2.0));
  return makePolyhedron(name, {Vec3(a, a, a), Vec3(a, -a, -a), Vec3(-a, a, -a), Vec3(-a, -a, a)},
                        rounding);
}

Shape makeEllipsoid(const std::string& name, const Vec3& semiAxes, double rounding) {
  if (!semiAxes.allFinite() || !(semiAxes.minCoeff() > 0.0))
    throw Error("ellipsoid '" + name + "': semi-axes must be finite numbers > 0 (m), got (" +
                formatNumber(semiAxes.x()) + ", " + formatNumber(semiAxes.y()) + ", " + formatNumber(semiAxes.z()) + ")");
  const double smallest = semiAxes.minCoeff();
  if (rounding == kDefaultRounding)
    rounding = std::min(kDefaultRoundingFraction * 2.0 * std::cbrt(semiAxes.prod()),
                        0.25 * smallest);
  checkRounding(name, rounding, smallest, "the smallest semi-axis");

  Shape s;
  s.name = name;
  s.kind = ShapeKind::Ellipsoid;
  s.rounding = rounding;
  s.semiAxes = semiAxes - Vec3::Constant(rounding);
  MassProperties mp;
  try {
    mp = roundedEllipsoidMassProperties(s.semiAxes, rounding);
  } catch (const Error& e) {
    throw Error("ellipsoid '" + name + "': " + e.what());
  }
  s.volume = mp.volume;
  s.principalMoments = mp.inertia.diagonal();
  // The core's longest semi-axis plus r: the support point along that axis is the farthest.
  s.boundingRadius = s.semiAxes.maxCoeff() + rounding;
  s.equivalentDiameter = equivalentDiameterOf(mp.volume);
  s.core = circumscribedEllipsoidPolytope(s.semiAxes);
  s.surface = roundedEllipsoidMesh(s.semiAxes, rounding);
  return s;
}

Shape makeCylinder(const std::string& name, double diameter, double length, double rounding) {
  if (!std::isfinite(diameter) || !(diameter > 0.0))
    throw Error("cylinder '" + name + "': diameter must be a finite number > 0 (m), got " +
                formatNumber(diameter));
  if (!std::isfinite(length) || !(length > 0.0))
    throw Error("cylinder '" + name + "': length must be a finite number > 0 (m), got " +
                formatNumber(length));
  const double radius = 0.5 * diameter, halfLength = 0.5 * length;
  const double smallest = std::min(radius, halfLength);
  // Equivalent diameter of the outer cylinder: cbrt(6 V / pi) with V = pi R^2 L.
  if (rounding == kDefaultRounding)
    rounding = std::min(kDefaultRoundingFraction * std::cbrt(6.0 * radius * radius * length),
                        0.25 * smallest);
  checkRounding(name, rounding, smallest, "min(radius, half-length)");

  Shape s;
  s.name = name;
  s.kind = ShapeKind::Cylinder;
  s.rounding = rounding;
  s.coreRadius = radius - rounding;
  s.coreHalfLength = halfLength - rounding;
  const MassProperties mp = roundedCylinderMassProperties(s.coreRadius, s.coreHalfLength, rounding);
  s.volume = mp.volume;
  s.principalMoments = mp.inertia.diagonal();
  // The core's farthest points are on its rims.
  s.boundingRadius = planarLength(s.coreRadius, s.coreHalfLength) + rounding;
  s.coreInradius = std::min(s.coreRadius, s.coreHalfLength);
  s.equivalentDiameter = equivalentDiameterOf(mp.volume);
  s.core = circumscribedCylinderPolytope(s.coreRadius, s.coreHalfLength);
  s.surface = roundedCylinderMesh(s.coreRadius, s.coreHalfLength, rounding);
  return s;
}

namespace {
// The largest of q(n) = n^T M n over the arc of the great circle from unit a to unit b
// (shorter way, not antipodal), ends included.
double largestOnArc(const Mat3& m, const Vec3& a, const Vec3& b) {
  const Vec3 c = b - a.dot(b) * a;
  if (!(c.squaredNorm() > 1e-24)) return std::max(a.dot(m * a), b.dot(m * b));
  const Vec3 u = c.normalized();  // n(t) = cos t a + sin t u, t in [0, span]
  const double span = std::atan2(b.dot(u), a.dot(b));
  const double qa = a.dot(m * a), qu = u.dot(m * u), qau = a.dot(m * u);
  // q(t) = (qa + qu)/2 + (qa - qu)/2 cos 2t + qau sin 2t: largest at 2t = atan2(qau, (qa - qu)/2).
  double t = 0.5 * std::atan2(qau, 0.5 * (qa - qu));
  if (t < 0) t += kPi;  // the maximum recurs every pi
  double best = std::max(qa, b.dot(m * b));
  if (t <= span) {
    const Vec3 n = std::cos(t) * a + std::sin(t) * u;
    best = std::max(best, n.dot(m * n));
  }
  return best;
}
}  // namespace

double surfaceMassRatio(const Shape& shape) {
  if (shape.kind == ShapeKind::Sphere) return 1.0;
  // Per unit mass: the principal moments over the volume (both per unit density).
  const Vec3 inverseInertia = (shape.principalMoments / shape.volume).cwiseInverse();
  // The rounding moves a point along its own normal, which adds nothing to r x n: the
  // core's support point p stands for the surface point of normal n, and with
  // q = (p x n)^T I^-1 (p x n) m = n^T M(p) n the ratio is 1 / (1 + q).
  auto form = [&](const Vec3& p) {
    Mat3 cross;
    cross << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
    return Mat3(cross.transpose() * inverseInertia.asDiagonal() * cross);
  };
  double largest = 0.0;
  if (shape.kind == ShapeKind::Polyhedron) {
    // A vertex is the support point of every normal in its cone, the spherical polygon of
    // its faces' normals. q's largest over the cone lies at a corner, on a side (an edge's
    // arc between its two faces' normals), or inside at M's top eigenvector: all three are
    // tried, so this is exact.
    const auto& vertices = shape.core.vertices();
    const auto& faces = shape.core.faces();
    std::vector<Mat3> forms;
    for (const Vec3& v : vertices) forms.push_back(form(v));
    for (const auto& e : shape.core.edges()) {
      const Vec3& l = faces[static_cast<std::size_t>(e.faceLeft)].normal;
      const Vec3& r = faces[static_cast<std::size_t>(e.faceRight)].normal;
      for (int v : {e.a, e.b}) largest = std::max(largest, largestOnArc(forms[static_cast<std::size_t>(v)], l, r));
    }
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(forms[k]);
      const Vec3 top = eig.eigenvectors().col(2);
      for (const Vec3& n : {top, Vec3(-top)}) {
        // Inside the cone when this vertex is the support point along n.
        const double h = vertices[k].dot(n);
        const bool inside = std::all_of(vertices.begin(), vertices.end(),
                                        [&](const Vec3& w) { return w.dot(n) <= h + 1e-12 * (1 + std::abs(h)); });
        if (inside) largest = std::max(largest, eig.eigenvalues()(2));
      }
    }
    return 1.0 / (1.0 + largest);
  }
  auto consider = [&](const Vec3& p, const Vec3& n) { largest = std::max(largest, n.dot(form(p) * n)); };
  if (shape.kind == ShapeKind::Cylinder)  // a rim point under the side's and the cap's normals
    for (int i = 0; i < 720; ++i) {
      const double phi = 2.0 * kPi * i / 720;
      const Vec3 radial(std::cos(phi), std::sin(phi), 0.0);
      const Vec3 rim = shape.coreRadius * radial + shape.coreHalfLength * Vec3::UnitZ();
      consider(rim, radial);
      consider(rim, Vec3::UnitZ());
    }
  // Fibonacci directions: even cover of the sphere, the same for every run.
  const int count = 20000;
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count, rho = std::sqrt(1.0 - z * z);
    const double phi = 2.399963229728653 * i;  // the golden angle
    const Vec3 n(rho * std::cos(phi), rho * std::sin(phi), z);
    consider(shape.coreSupport(n), n);
  }
  return 1.0 / (1.0 + largest);
}

}  // namespace cdem::geometry
