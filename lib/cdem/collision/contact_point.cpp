#include "cdem/collision/contact_point.h"

#include "cdem/collision/contact_plane.h"

#include <algorithm>
#include <cmath>

namespace cdem::collision {

namespace {

using plane::Vec2;
using plane::Feature2;
using plane::Frame;
using plane::Height;
using plane::Region;

Vec3 toWorld(const Pose& p, const Vec3& local) { return p.position + p.orientation * local; }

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
  for (int i = 1; i + 1 < r.poly.n; ++i) fullArea += 0.5 * plane::cross(r.poly.p[i] - r.poly.p[0], r.poly.p[i + 1] - r.poly.p[0]);
  if (byDepth) plane::clipHalfPlane(r.poly, c, g);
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
    const double A = 0.5 * plane::cross(p2 - p1, p3 - p1);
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
  g.rocking = plane::rockingTensor(fr, x.juu, x.jvv, x.juv);
  if (x.meanDepth > 0) g.springDepth = x.meanDepth;
  return true;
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
  const plane::AngleBounds bounds = plane::angleBounds(featureAngle);
  const double cosTol = bounds.cos, sinTol = bounds.sin;
  switch (s.kind) {
    case geometry::ShapeKind::Sphere:
    case geometry::ShapeKind::Ellipsoid:
      break;  // above
    case geometry::ShapeKind::Cylinder:
      if (!plane::cylinderCapOrSide(f, body, d, cosTol, sinTol, s.rounding)) point();
      return f;
    case geometry::ShapeKind::Polyhedron:
      break;
  }
  const geometry::ConvexPolyhedron& core = s.core;
  const double r = s.rounding;
  // A face within the angle of the direction; the best aligned one.
  const int best = core.alignedFace(d, cosTol);
  if (best >= 0 && plane::faceFeature(f, body, best, r)) return f;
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
  const Feature2 pa = plane::projectFeature(fr, fa), pb = plane::projectFeature(fr, fb);
  Region r;
  return plane::intersect(pa, pb, options.featureAngle, r) &&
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
  const Feature2 a = plane::projectFeature(fr, fa);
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
    case ContactPointMethod::Crowned:
      g.centroidFallback = !crownedPointOnWall(body, wallPoint, options, g);
      break;
  }
}

}  // namespace cdem::collision
