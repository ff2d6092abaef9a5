#pragma once
// The contact plane: the plane square to a contact's normal, where the two bodies' support
// features are projected and intersected. Shared by the contact-point methods
// (contact_point.cpp, crowned_point.cpp); internal to the collision layer.
#include <algorithm>

#include "cdem/collision/contact_point.h"

namespace cdem::collision::plane {

using Vec2 = Eigen::Vector2d;

/// The cosine and sine of a feature angle. Every contact of a run asks for the same angle
/// (or the few a deepened crown widens it to), so each thread keeps the last answer: two
/// transcendental calls per side were a tenth of a face contact's cost.
struct AngleBounds {
  double cos, sin;
};
AngleBounds angleBounds(double angle);

inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Polygons in the contact plane. A clip of an m-gon by an n-gon has at most m + n vertices.
constexpr int kMaxPolygon = 2 * SupportFeature::kMaxPoints + 4;
struct Polygon {
  int n = 0;
  Vec2 p[kMaxPolygon];
  Polygon() = default;
  // Copies only the vertices in use: the buffer is large and mostly empty.
  Polygon(const Polygon& o) : n(o.n) { std::copy(o.p, o.p + o.n, p); }
  Polygon& operator=(const Polygon& o) {
    n = o.n;
    std::copy(o.p, o.p + o.n, p);
    return *this;
  }
  void push(const Vec2& x) {
    if (n < kMaxPolygon) p[n++] = x;
  }
};

double signedArea(const Polygon& poly);
/// Andrew's monotone chain: the convex hull, counter-clockwise, of an unordered point set.
void convexHull2(Polygon& poly);

// A linear height along n over the contact plane: h(x) = c + g . x.
struct Height {
  double c = 0;
  Vec2 g = Vec2::Zero();
  double at(const Vec2& x) const { return c + g.dot(x); }
};

// Contact-plane coordinates: (u, v) span the plane, heights run along n; the origin is near
// the contact, so that coordinates stay small against the bodies' positions.
struct Frame {
  Vec3 origin, u, v, n;
  Frame(const Vec3& o, const Vec3& normal) : origin(o), n(normal) {
    // The world axis least aligned with n gives a well-conditioned basis, the same for the
    // same normal (determinism).
    const Vec3 a = std::abs(n.x()) <= std::abs(n.y()) && std::abs(n.x()) <= std::abs(n.z())
                       ? Vec3::UnitX()
                       : (std::abs(n.y()) <= std::abs(n.z()) ? Vec3::UnitY() : Vec3::UnitZ());
    u = n.cross(a).normalized();
    v = n.cross(u);
  }
  Vec2 project(const Vec3& p) const { return Vec2(u.dot(p - origin), v.dot(p - origin)); }
  double height(const Vec3& p) const { return n.dot(p - origin); }
  Vec3 lift(const Vec2& x, double h) const { return origin + x.x() * u + x.y() * v + h * n; }
  // The plane through `point` with normal m, as a height over the contact plane. Only called
  // for planes within the feature angle of the contact plane, so m . n is far from 0.
  Height plane(const Vec3& m, const Vec3& point) const {
    const double mn = m.dot(n);
    Height h;
    h.c = m.dot(point - origin) / mn;
    h.g = Vec2(-m.dot(u) / mn, -m.dot(v) / mn);
    return h;
  }
};

// A support feature in the contact plane.
struct Feature2 {
  FeatureKind kind = FeatureKind::Point;
  Polygon poly;  // Segment: p[0], p[1]. Face: counter-clockwise polygon.
  Height h;
};

Feature2 projectFeature(const Frame& fr, const SupportFeature& f);

/// Sutherland-Hodgman: keeps the part of `poly` where c + g . x >= 0; points within rounding
/// error of the line count as inside.
void clipHalfPlane(Polygon& poly, double c, const Vec2& g);
/// The part of convex `subject` inside convex counter-clockwise `clip`.
void clipPolygon(Polygon& subject, const Polygon& clip);
/// Clips the segment [p0, p1] to the convex counter-clockwise polygon (Cyrus-Beck); false if
/// nothing is left.
bool clipSegment(Vec2& p0, Vec2& p1, const Polygon& clip);

// The intersection of the two projected features: a polygon, a segment or a point.
struct Region {
  FeatureKind kind = FeatureKind::Point;
  Polygon poly;
};

/// The intersection of two projected features; false if they do not meet within the
/// tolerances that `featureAngle` sets.
bool intersect(const Feature2& a, const Feature2& b, double featureAngle, Region& r);

/// Area, area centroid and the mean of r r^T over a convex polygon (r from the centroid).
struct AreaMoments {
  double area = 0;
  Vec2 centroid = Vec2::Zero();
  double juu = 0, jvv = 0, juv = 0;  ///< m^2
};
AreaMoments areaMoments(const Polygon& poly);

/// The tensor K of ContactGeometry::rocking from the second moments of the touching area:
/// for r in the plane, s = r x n = r_v u - r_u v, and K = mean of s s^T.
Mat3 rockingTensor(const Frame& fr, double juu, double jvv, double juv);

/// A cylinder's cap as a face feature: the disc of `radius` (m) at height z (m, signed:
/// the cap facing +z or -z) on the body's axis, as the regular kCapPolygonSides-gon of the
/// same area, fixed in the body.
void setCap(SupportFeature& f, const Pose& body, double radius, double z);

/// A cylinder's feature along body-frame direction d on its surface grown by `offset` (m:
/// its rounding, or 0 for the core): a cap if d is within the feature angle of the axis
/// (|d.z| >= cosTol), the side's line if within it of square to the axis (|d.z| <= sinTol);
/// else false, and the feature is the support point of the surface meant.
bool cylinderCapOrSide(SupportFeature& f, const Pose& body, const Vec3& d, double cosTol, double sinTol,
                       double offset);

/// Face `face` of a polyhedron's core, moved out by `offset` (m) along its normal, as a face
/// feature; false if it has more vertices than a feature holds.
bool faceFeature(SupportFeature& f, const Pose& body, int face, double offset);

}  // namespace cdem::collision::plane
