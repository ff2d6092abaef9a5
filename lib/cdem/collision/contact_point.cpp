#include "cdem/collision/contact_point.h"

#include <algorithm>
#include <cmath>

namespace cdem::collision {

namespace {

using Vec2 = Eigen::Vector2d;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

Vec3 toWorld(const Pose& p, const Vec3& local) { return p.position + p.orientation * local; }

// Polygons in the contact plane. A clip of an m-gon by an n-gon has at most m + n vertices.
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

double signedArea(const Polygon& poly) {
  double a = 0;
  for (int i = 0; i < poly.n; ++i) a += cross(poly.p[i], poly.p[(i + 1) % poly.n]);
  return 0.5 * a;
}

// Andrew's monotone chain: the convex hull, counter-clockwise, of an unordered point set.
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

Feature2 projectFeature(const Frame& fr, const SupportFeature& f) {
  Feature2 out;
  out.kind = f.kind;
  for (int i = 0; i < f.count; ++i) out.poly.push(fr.project(f.points[i]));
  if (f.kind == FeatureKind::Segment) {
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

// The intersection of the two projected features: a polygon, a segment or a point.
struct Region {
  FeatureKind kind = FeatureKind::Point;
  Polygon poly;
};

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
  const double sinTol = std::sin(featureAngle);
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

// Where the force acts, and the second moments of the touching area about its centroid
// (for the dashpot's resistance to rocking, see ContactGeometry::rocking).
struct Centroid {
  Vec2 point = Vec2::Zero();
  double meanDepth = -1;  // m: mean overlap depth over the touching part; -1 if not known
  double juu = 0, jvv = 0, juv = 0;  // m^2: mean of r_u^2, r_v^2, r_u r_v over the area
};

// Centroid of the region weighted by depth d(x) = c + g . x over its part with d >= 0 (or
// the plain centroid, for CentroidWeight::Area). False if nothing of it overlaps.
bool weightedCentroid(Region r, double c, const Vec2& g, CentroidWeight weight, Centroid& out) {
  const bool byDepth = weight == CentroidWeight::Depth;
  auto depth = [&](const Vec2& x) { return byDepth ? c + g.dot(x) : 1.0; };
  if (r.kind == FeatureKind::Point) {
    out.point = r.poly.p[0];
    return true;
  }
  if (r.kind == FeatureKind::Segment) {
    Vec2 p0 = r.poly.p[0], p1 = r.poly.p[1];
    const double fullLength = (p1 - p0).norm();
    double d0 = depth(p0), d1 = depth(p1);
    if (d0 < 0 && d1 < 0) return false;
    if (d0 < 0 || d1 < 0) {  // keep the overlapping part
      const Vec2 cut = p0 + (d0 / (d0 - d1)) * (p1 - p0);
      (d0 < 0 ? p0 : p1) = cut;
      (d0 < 0 ? d0 : d1) = 0;
    }
    // Integral of x d over the segment, over the integral of d, for d linear along it.
    const double w = d0 + d1;
    if (byDepth && fullLength > 0) out.meanDepth = 0.5 * w * (p1 - p0).norm() / fullLength;
    out.point = w > 0 ? Vec2((p0 * (2 * d0 + d1) + p1 * (d0 + 2 * d1)) / (3 * w)) : Vec2(0.5 * (p0 + p1));
    const Vec2 e = p1 - p0;  // a uniform segment: mean of r r^T is e e^T / 12
    out.juu = e.x() * e.x() / 12;
    out.jvv = e.y() * e.y() / 12;
    out.juv = e.x() * e.y() / 12;
    return true;
  }
  double fullArea = 0;
  for (int i = 1; i + 1 < r.poly.n; ++i) fullArea += 0.5 * cross(r.poly.p[i] - r.poly.p[0], r.poly.p[i + 1] - r.poly.p[0]);
  if (byDepth) clipHalfPlane(r.poly, c, g);
  if (r.poly.n < 3) return false;
  // Fan of triangles; for d linear over a triangle of area A,
  // integral d = A (d1 + d2 + d3) / 3 and integral x d = A/12 [(sum p)(sum d) + sum p d];
  // integral x x^T = A/12 [sum p p^T + (sum p)(sum p)^T].
  double W = 0, area = 0;
  Vec2 M = Vec2::Zero(), areaMoment = Vec2::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  const Vec2& p1 = r.poly.p[0];
  const double d1 = depth(p1);
  for (int i = 1; i + 1 < r.poly.n; ++i) {
    const Vec2& p2 = r.poly.p[i];
    const Vec2& p3 = r.poly.p[i + 1];
    const double d2 = depth(p2), d3 = depth(p3);
    const double A = 0.5 * cross(p2 - p1, p3 - p1);
    const double sd = d1 + d2 + d3;
    const Vec2 sp = p1 + p2 + p3;
    W += A * sd / 3;
    M += A / 12 * (sp * sd + p1 * d1 + p2 * d2 + p3 * d3);
    area += A;
    areaMoment += A * sp / 3;
    second += A / 12 * (p1 * p1.transpose() + p2 * p2.transpose() + p3 * p3.transpose() + sp * sp.transpose());
  }
  if (!(area > 0)) return false;
  const Vec2 areaCentroid = areaMoment / area;
  out.point = W > 0 ? Vec2(M / W) : areaCentroid;  // W = 0: a sliver at zero depth
  if (byDepth && fullArea > 0) out.meanDepth = W / fullArea;
  const Eigen::Matrix2d j = second / area - areaCentroid * areaCentroid.transpose();
  out.juu = j(0, 0);
  out.jvv = j(1, 1);
  out.juv = j(0, 1);
  return true;
}

// The tensor K of ContactGeometry::rocking from the area's second moments: for r in the
// plane, s = r x n = r_v u - r_u v, and K = mean of s s^T.
Mat3 rockingTensor(const Frame& fr, const Centroid& c) {
  return c.jvv * fr.u * fr.u.transpose() + c.juu * fr.v * fr.v.transpose() -
         c.juv * (fr.u * fr.v.transpose() + fr.v * fr.u.transpose());
}

// Places g's point of action on region r (in the contact plane), where A's surface reaches
// up to height ha and B's comes down to hb; sets the rocking tensor and the spring's depth.
// False if no part of r overlaps.
bool placeOnRegion(const Frame& fr, const Region& r, const Height& ha, const Height& hb,
                   const ContactPointOptions& options, double size, ContactGeometry& g) {
  Centroid x;
  if (!weightedCentroid(r, ha.c - hb.c, ha.g - hb.g, options.weight, x)) {
    // The depth field of the two planes can miss an overlap of rounding size (1e-18 m at
    // first touch): the witness stands for it, and only larger misses count as fallbacks.
    return g.overlap <= 1e-9 * size;
  }
  g.point = fr.lift(x.point, 0.5 * (ha.at(x.point) + hb.at(x.point)));
  g.rocking = rockingTensor(fr, x);
  if (x.meanDepth > 0) g.springDepth = x.meanDepth;
  return true;
}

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
const CapPolygon& capPolygon() {
  static const CapPolygon cap;  // thread-safe initialisation
  return cap;
}

}  // namespace

SupportFeature supportFeature(const Pose& body, const Vec3& direction, double featureAngle) {
  SupportFeature f;
  const geometry::Shape& s = *body.shape;
  auto point = [&] {
    f.kind = FeatureKind::Point;
    f.count = 1;
    f.points[0] = supportWorld(body, direction);
  };
  // Smooth bodies first: a sphere touching a wall comes here every step, and needs neither
  // the body-frame direction nor the tolerances' cosine and sine.
  if (s.kind == geometry::ShapeKind::Sphere || s.kind == geometry::ShapeKind::Ellipsoid) {
    point();
    return f;
  }
  const Vec3 d = body.orientation.conjugate() * direction;
  const double cosTol = std::cos(featureAngle), sinTol = std::sin(featureAngle);
  switch (s.kind) {
    case geometry::ShapeKind::Sphere:
    case geometry::ShapeKind::Ellipsoid:
      break;  // above
    case geometry::ShapeKind::Cylinder: {
      const double H = s.coreHalfLength, R = s.coreRadius, r = s.rounding;
      if (std::abs(d.z()) >= cosTol) {
        // A cap: the rounded body's flat disc, as an equal-area polygon fixed in the body.
        const double side = d.z() > 0 ? 1.0 : -1.0;
        const CapPolygon& cap = capPolygon();
        f.kind = FeatureKind::Face;
        f.count = kCapPolygonSides;
        for (int k = 0; k < kCapPolygonSides; ++k)
          f.points[k] = toWorld(body, Vec3(R * cap.x[k], R * cap.y[k], side * (H + r)));
        f.normal = body.orientation * Vec3(0, 0, side);
        return f;
      }
      const double dxy = planarLength(d.x(), d.y());
      if (std::abs(d.z()) <= sinTol && dxy > 0) {
        // The side's line in direction d, on the rounded surface.
        const Vec3 radial(d.x() / dxy * (R + r), d.y() / dxy * (R + r), 0);
        f.kind = FeatureKind::Segment;
        f.count = 2;
        f.points[0] = toWorld(body, radial + Vec3(0, 0, H));
        f.points[1] = toWorld(body, radial - Vec3(0, 0, H));
        return f;
      }
      point();
      return f;
    }
    case geometry::ShapeKind::Polyhedron:
      break;
  }
  const geometry::ConvexPolyhedron& core = s.core;
  const double r = s.rounding;
  // A face within the angle of the direction; the best aligned one.
  int best = -1;
  double bestDot = cosTol;
  for (std::size_t k = 0; k < core.faces().size(); ++k) {
    const double c = core.faces()[k].normal.dot(d);
    if (c >= bestDot) {
      bestDot = c;
      best = static_cast<int>(k);
    }
  }
  if (best >= 0) {
    const geometry::Face& face = core.faces()[static_cast<std::size_t>(best)];
    if (static_cast<int>(face.vertices.size()) <= SupportFeature::kMaxPoints) {
      f.kind = FeatureKind::Face;
      for (int v : face.vertices)
        f.points[f.count++] = toWorld(body, core.vertices()[static_cast<std::size_t>(v)] + r * face.normal);
      f.normal = body.orientation * face.normal;
      return f;
    }
  }
  // Otherwise the vertices whose direction from the support vertex lies within the angle of
  // the support plane: one is a vertex, two an edge; more (faces meeting at shallow angles)
  // make a near-flat patch, treated as a face square to the direction.
  const std::vector<Vec3>& verts = core.vertices();
  std::size_t top = 0;
  for (std::size_t k = 1; k < verts.size(); ++k)
    if (verts[k].dot(d) > verts[top].dot(d)) top = k;
  const double hTop = verts[top].dot(d);
  const double tiny = 1e-12 * s.boundingRadius;
  const Vec3 shift = r * d;
  f.points[f.count++] = toWorld(body, verts[top] + shift);
  for (std::size_t k = 0; k < verts.size(); ++k) {
    if (k == top) continue;
    if (hTop - verts[k].dot(d) <= sinTol * (verts[k] - verts[top]).norm() + tiny) {
      if (f.count == SupportFeature::kMaxPoints) {
        point();
        return f;
      }
      f.points[f.count++] = toWorld(body, verts[k] + shift);
    }
  }
  f.kind = f.count == 1 ? FeatureKind::Point : f.count == 2 ? FeatureKind::Segment : FeatureKind::Face;
  f.normal = direction;
  f.ordered = false;
  if (f.count == 1) f.points[0] = supportWorld(body, direction);
  return f;
}

bool faceCentroidPoint(const Pose& a, const Pose& b, const ContactPointOptions& options,
                       ContactGeometry& g) {
  const Vec3 n = g.normal;
  const SupportFeature fa = supportFeature(a, n, options.featureAngle);
  const SupportFeature fb = supportFeature(b, -n, options.featureAngle);
  g.featureA = fa.kind;
  g.featureB = fb.kind;
  // Against a vertex (or a curved surface) the touching area is a point: the witness.
  if (fa.kind == FeatureKind::Point || fb.kind == FeatureKind::Point) return true;
  const Frame fr(g.point, n);
  const Feature2 pa = projectFeature(fr, fa), pb = projectFeature(fr, fb);
  Region r;
  return intersect(pa, pb, options.featureAngle, r) &&
         placeOnRegion(fr, r, pa.h, pb.h, options,
                       a.shape->boundingRadius + b.shape->boundingRadius, g);
}

bool faceCentroidPointOnWall(const Pose& body, const Vec3& wallPoint,
                             const ContactPointOptions& options, ContactGeometry& g) {
  const Vec3 n = g.normal;
  g.featureB = FeatureKind::Face;
  // A smooth body touches at a point: the witness point stands, and no feature is needed
  // (for the spheres along a vessel's wall this was most of the wall stage).
  const geometry::ShapeKind kind = body.shape->kind;
  if (kind == geometry::ShapeKind::Sphere || kind == geometry::ShapeKind::Ellipsoid) {
    g.featureA = FeatureKind::Point;
    return true;
  }
  const SupportFeature fa = supportFeature(body, n, options.featureAngle);
  g.featureA = fa.kind;
  if (fa.kind == FeatureKind::Point) return true;
  const Frame fr(g.point, n);
  const Feature2 a = projectFeature(fr, fa);
  // The wall is unbounded: the touching region is the body's feature itself.
  Region r;
  r.kind = a.kind;
  r.poly = a.poly;
  return placeOnRegion(fr, r, a.h, fr.plane(-n, wallPoint), options, body.shape->boundingRadius, g);
}

void placeWallContactPoint(const Pose& body, const Vec3& wallPoint,
                           const ContactPointOptions& options, ContactGeometry& g) {
  switch (options.method) {
    case ContactPointMethod::FaceCentroid:
      g.centroidFallback = !faceCentroidPointOnWall(body, wallPoint, options, g);
      break;
    case ContactPointMethod::Epa:
      break;
    case ContactPointMethod::BulletManifold:
      manifoldPointOnWall(body, wallPoint, options.featureAngle, g);
      break;
  }
}

}  // namespace cdem::collision
