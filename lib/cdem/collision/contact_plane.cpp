#include "cdem/collision/contact_plane.h"

#include <cmath>

namespace cdem::collision::plane {

AngleBounds angleBounds(double angle) {
  thread_local double last = -1.0;
  thread_local AngleBounds bounds{1.0, 0.0};
  if (angle != last) {
    bounds = {std::cos(angle), std::sin(angle)};
    last = angle;
  }
  return bounds;
}

double signedArea(const Polygon& poly) {
  double a = 0;
  for (int i = 0; i < poly.n; ++i) a += cross(poly.p[i], poly.p[(i + 1) % poly.n]);
  return 0.5 * a;
}

void convexHull2(Polygon& poly) {
  std::sort(poly.p, poly.p + poly.n, [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  Polygon h;
  for (int pass = 0; pass < 2; ++pass) {
    const int start = h.n;
    for (int k = 0; k < poly.n; ++k) {
      const Vec2& x = pass == 0 ? poly.p[k] : poly.p[poly.n - 1 - k];
      while (h.n >= start + 2 && cross(h.p[h.n - 1] - h.p[h.n - 2], x - h.p[h.n - 2]) <= 0) --h.n;
      h.push(x);
    }
    --h.n;  // the last point starts the other chain
  }
  poly = h;
}

Feature2 projectFeature(const Frame& fr, const SupportFeature& f) {
  Feature2 out;
  out.kind = f.kind;
  for (int i = 0; i < f.count; ++i) out.poly.push(fr.project(f.points[i]));
  if (f.kind == FeatureKind::Point) {
    out.h.c = fr.height(f.points[0]);
  } else if (f.kind == FeatureKind::Segment) {
    const double h0 = fr.height(f.points[0]), h1 = fr.height(f.points[1]);
    const Vec2 d = out.poly.p[1] - out.poly.p[0];
    const double len2 = d.squaredNorm();
    out.h.g = len2 > 0 ? Vec2((h1 - h0) / len2 * d) : Vec2(Vec2::Zero());
    out.h.c = h0 - out.h.g.dot(out.poly.p[0]);
  } else if (f.kind == FeatureKind::Face) {
    out.h = fr.plane(f.normal, f.points[0]);
    if (!f.ordered) convexHull2(out.poly);
    if (signedArea(out.poly) < 0) std::reverse(out.poly.p, out.poly.p + out.poly.n);
  }
  return out;
}

// Sutherland-Hodgman: keeps the part of `poly` where f(x) = c + g . x >= 0.
// Points within rounding error of the line count as inside, so that coincident polygons
// (two equal caps, one on the other) are not cut into slivers at every edge.
void clipHalfPlane(Polygon& poly, double c, const Vec2& g) {
  double f[kMaxPolygon];
  double extent = 0;
  for (int i = 0; i < poly.n; ++i) extent = std::max(extent, poly.p[i].cwiseAbs().maxCoeff());
  const double slack = 1e-12 * g.norm() * extent;
  bool allInside = true;
  for (int i = 0; i < poly.n; ++i) {
    f[i] = c + g.dot(poly.p[i]);
    if (f[i] >= -slack) f[i] = std::max(f[i], 0.0);
    allInside = allInside && f[i] >= 0;
  }
  if (allInside) return;  // the common case for a cap's many edges: nothing to cut
  Polygon out;
  for (int i = 0; i < poly.n; ++i) {
    const int j = i + 1 == poly.n ? 0 : i + 1;
    if (f[i] >= 0) out.push(poly.p[i]);
    if ((f[i] >= 0) != (f[j] >= 0)) out.push(poly.p[i] + (f[i] / (f[i] - f[j])) * (poly.p[j] - poly.p[i]));
  }
  poly = out;
}

// The part of convex `subject` inside convex counter-clockwise `clip`.
void clipPolygon(Polygon& subject, const Polygon& clip) {
  for (int i = 0; i < clip.n && subject.n > 0; ++i) {
    const Vec2& a = clip.p[i];
    const Vec2 e = clip.p[(i + 1) % clip.n] - a;
    // Inside: cross(e, x - a) >= 0, i.e. c + g . x >= 0 with g = (-e.y, e.x).
    const Vec2 g(-e.y(), e.x());
    clipHalfPlane(subject, -g.dot(a), g);
  }
}

// Clips the segment [p0, p1] to the convex counter-clockwise polygon (Cyrus-Beck).
bool clipSegment(Vec2& p0, Vec2& p1, const Polygon& clip) {
  double t0 = 0, t1 = 1;
  const Vec2 d = p1 - p0;
  for (int i = 0; i < clip.n; ++i) {
    const Vec2& a = clip.p[i];
    const Vec2 e = clip.p[(i + 1) % clip.n] - a;
    const double f0 = cross(e, p0 - a), fd = cross(e, d);  // f(t) = f0 + t fd >= 0
    if (fd == 0) {
      if (f0 < 0) return false;
    } else if (fd > 0) {
      t0 = std::max(t0, -f0 / fd);
    } else {
      t1 = std::min(t1, -f0 / fd);
    }
    if (t0 > t1) return false;
  }
  const Vec2 q0 = p0 + t0 * d, q1 = p0 + t1 * d;
  p0 = q0;
  p1 = q1;
  return true;
}

bool intersect(const Feature2& a, const Feature2& b, double featureAngle, Region& r) {
  using K = FeatureKind;
  if (a.kind == K::Face && b.kind == K::Face) {
    r.kind = K::Face;
    r.poly = a.poly;
    clipPolygon(r.poly, b.poly);
    return r.poly.n >= 3;
  }
  if (a.kind == K::Face || b.kind == K::Face) {
    const Feature2& face = a.kind == K::Face ? a : b;
    const Feature2& seg = a.kind == K::Face ? b : a;
    r.kind = K::Segment;
    r.poly.n = 2;
    r.poly.p[0] = seg.poly.p[0];
    r.poly.p[1] = seg.poly.p[1];
    return clipSegment(r.poly.p[0], r.poly.p[1], face.poly);
  }
  // Two segments: crossing (edge on edge), or parallel and overlapping (edge along edge).
  const Vec2 a0 = a.poly.p[0], da = a.poly.p[1] - a0;
  const Vec2 b0 = b.poly.p[0], db = b.poly.p[1] - b0;
  const double la = da.norm(), lb = db.norm();
  const double den = cross(da, db);
  const double sinTol = angleBounds(featureAngle).sin;
  if (std::abs(den) <= sinTol * la * lb) {
    if (std::abs(cross(da, b0 - a0)) > sinTol * (la + lb) * la) return false;
    const double tb0 = da.dot(b0 - a0) / (la * la), tb1 = da.dot(b0 + db - a0) / (la * la);
    const double t0 = std::max(0.0, std::min(tb0, tb1)), t1 = std::min(1.0, std::max(tb0, tb1));
    if (t0 > t1) return false;
    r.kind = K::Segment;
    r.poly.n = 2;
    r.poly.p[0] = a0 + t0 * da;
    r.poly.p[1] = a0 + t1 * da;
    return true;
  }
  // The features come from support planes within a small angle, so the crossing lies on both
  // segments up to that tolerance; beyond it the features disagree.
  const double s = cross(b0 - a0, db) / den, t = cross(b0 - a0, da) / den;
  const double slack = 0.05;
  if (s < -slack || s > 1 + slack || t < -slack || t > 1 + slack) return false;
  r.kind = K::Point;
  r.poly.n = 1;
  r.poly.p[0] = a0 + std::clamp(s, 0.0, 1.0) * da;
  return true;
}


AreaMoments areaMoments(const Polygon& poly) {
  // Fan of triangles: integral of x x^T over a triangle is A/12 [sum p p^T + (sum p)(sum p)^T].
  AreaMoments m;
  Vec2 moment = Vec2::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  const Vec2& p1 = poly.p[0];
  for (int i = 1; i + 1 < poly.n; ++i) {
    const Vec2& p2 = poly.p[i];
    const Vec2& p3 = poly.p[i + 1];
    const double A = 0.5 * cross(p2 - p1, p3 - p1);
    const Vec2 sp = p1 + p2 + p3;
    m.area += A;
    moment += A * sp / 3;
    second += A / 12 * (p1 * p1.transpose() + p2 * p2.transpose() + p3 * p3.transpose() + sp * sp.transpose());
  }
  if (!(m.area > 0)) return m;
  m.centroid = moment / m.area;
  const Eigen::Matrix2d j = second / m.area - m.centroid * m.centroid.transpose();
  m.juu = j(0, 0);
  m.jvv = j(1, 1);
  m.juv = j(0, 1);
  return m;
}

Mat3 rockingTensor(const Frame& fr, double juu, double jvv, double juv) {
  return jvv * fr.u * fr.u.transpose() + juu * fr.v * fr.v.transpose() -
         juv * (fr.u * fr.v.transpose() + fr.v * fr.u.transpose());
}

namespace {
// The unit disc as a regular polygon of the same area, computed once.
struct CapPolygon {
  double x[kCapPolygonSides], y[kCapPolygonSides];
  CapPolygon() {
    const double pi = 3.14159265358979323846;
    const int n = kCapPolygonSides;
    const double radius = std::sqrt(2 * pi / (n * std::sin(2 * pi / n)));
    for (int k = 0; k < n; ++k) {
      x[k] = radius * std::cos(2 * pi * k / n);
      y[k] = radius * std::sin(2 * pi * k / n);
    }
  }
};
}  // namespace

void setCap(SupportFeature& f, const Pose& body, double radius, double z) {
  static const CapPolygon cap;  // thread-safe initialisation
  f.kind = FeatureKind::Face;
  f.count = kCapPolygonSides;
  for (int k = 0; k < kCapPolygonSides; ++k)
    f.points[k] = body.position + body.orientation * Vec3(radius * cap.x[k], radius * cap.y[k], z);
  f.normal = body.orientation * Vec3(0, 0, z > 0 ? 1.0 : -1.0);
  f.ordered = true;
}

bool cylinderCapOrSide(SupportFeature& f, const Pose& body, const Vec3& d, double cosTol, double sinTol,
                       double offset) {
  const geometry::Shape& s = *body.shape;
  const double H = s.coreHalfLength, R = s.coreRadius;
  if (std::abs(d.z()) >= cosTol) {
    // A cap: the flat disc, as an equal-area polygon fixed in the body.
    setCap(f, body, R, (d.z() > 0 ? 1.0 : -1.0) * (H + offset));
    return true;
  }
  const double dxy = planarLength(d.x(), d.y());
  if (std::abs(d.z()) <= sinTol && dxy > 0) {
    // The side's line in direction d.
    const Vec3 radial(d.x() / dxy * (R + offset), d.y() / dxy * (R + offset), 0);
    f.kind = FeatureKind::Segment;
    f.count = 2;
    f.points[0] = body.position + body.orientation * (radial + Vec3(0, 0, H));
    f.points[1] = body.position + body.orientation * (radial - Vec3(0, 0, H));
    return true;
  }
  return false;
}

bool faceFeature(SupportFeature& f, const Pose& body, int face, double offset) {
  const geometry::ConvexPolyhedron& core = body.shape->core;
  const geometry::Face& fc = core.faces()[static_cast<std::size_t>(face)];
  if (static_cast<int>(fc.vertices.size()) > SupportFeature::kMaxPoints) return false;
  f.kind = FeatureKind::Face;
  for (int v : fc.vertices)
    f.points[f.count++] = body.position + body.orientation * (core.vertices()[static_cast<std::size_t>(v)] + offset * fc.normal);
  f.normal = body.orientation * fc.normal;
  return true;
}

}  // namespace cdem::collision::plane
