// The crowned contact point (ContactPointMethod::Crowned); the model is in docs/method.md.
//
// Every flat face of a polyhedron or a cylinder is crowned by a body-fixed sag, so that the
// body is strictly convex on its faces. The contact is then the deepest point of the
// crowned surfaces along the normal, over the touching area of the two support features:
// one concave quadratic maximised over a polygon, a segment or a point. Its depth is the
// spring's, so the force derives from the potential kn D^2 / 2 of the crowned shapes, and
// because the crown is a function of the body's surface alone, the depth and the point are
// continuous when a support feature turns from face to edge to vertex.
#include <algorithm>
#include <cmath>

#include "cdem/collision/contact_plane.h"
#include "cdem/collision/contact_point.h"

namespace cdem::collision {

namespace {

// Rims crossing at less than this sine (about 6 degrees) count as one rim (springTilt).
constexpr double kRimCrossing = 0.1;
// The largest tilt of the spring's direction from the narrow phase's normal (springTilt).
constexpr double kMaxTilt = 0.05;

using plane::Feature2;
using plane::Frame;
using plane::Height;
using plane::Polygon;
using plane::Region;
using plane::Vec2;
using Mat2 = Eigen::Matrix2d;

Vec3 toWorld(const Pose& p, const Vec3& local) { return p.position + p.orientation * local; }

void setPoint(SupportFeature& f, const Pose& body, const Vec3& local) {
  f.kind = FeatureKind::Point;
  f.count = 1;
  f.points[0] = toWorld(body, local);
}

void setSegment(SupportFeature& f, const Pose& body, const Vec3& p0, const Vec3& p1) {
  f.kind = FeatureKind::Segment;
  f.count = 2;
  f.points[0] = toWorld(body, p0);
  f.points[1] = toWorld(body, p1);
}

// A cylinder core's feature along body-frame direction d: a cap, the side's line, or the
// rim's point.
void cylinderFeature(SupportFeature& f, const Pose& body, const Vec3& d, double cosTol, double sinTol) {
  if (!plane::cylinderCapOrSide(f, body, d, cosTol, sinTol, 0.0)) setPoint(f, body, body.shape->coreSupport(d));
}

// A polyhedron core's feature along body-frame direction d: the best-aligned face within the
// feature angle; otherwise, from the support vertex, the edge closest to the support plane
// if it is within the angle; otherwise that vertex. `top` is last step's support vertex
// (or -1), and becomes this step's: the search climbs from it to the same answer.
void polyhedronFeature(SupportFeature& f, const Pose& body, const Vec3& d, double cosTol, double sinTol,
                       int& top) {
  const geometry::ConvexPolyhedron& core = body.shape->core;
  const std::vector<Vec3>& verts = core.vertices();
  // A few vertices and faces: scanning them is cheaper than the climb and its face list.
  const bool climbs = verts.size() > geometry::ConvexPolyhedron::kScannedFromVertices;
  if (climbs)
    top = top >= 0 && static_cast<std::size_t>(top) < verts.size() ? core.supportIndexFrom(d, top)
                                                                    : core.supportIndex(d);
  const int best = climbs ? core.alignedFaceAt(d, cosTol, top) : core.alignedFace(d, cosTol);
  if (best >= 0 && plane::faceFeature(f, body, best, 0.0)) return;
  if (!climbs) top = core.supportIndex(d);
  const Vec3& vTop = verts[static_cast<std::size_t>(top)];
  int other = -1;
  double bestSlope = sinTol;
  for (int k : core.edgesAt(top)) {
    const geometry::ConvexPolyhedron::Edge& e = core.edges()[static_cast<std::size_t>(k)];
    const Vec3& v = verts[static_cast<std::size_t>(e.a == top ? e.b : e.a)];
    const double slope = (vTop - v).dot(d) / (v - vTop).norm();
    if (slope <= bestSlope) {
      bestSlope = slope;
      other = e.a == top ? e.b : e.a;
    }
  }
  if (other < 0) setPoint(f, body, vTop);
  else setSegment(f, body, vTop, verts[static_cast<std::size_t>(other)]);
}

// The support feature of a body's core (no rounding) in world direction `direction`. Unlike
// supportFeature, several faces meeting at shallow angles never make one patch: the feature
// is always part of the body's surface, which the crown's continuity needs.
SupportFeature coreFeature(const Pose& body, const Vec3& direction, double featureAngle, int& top) {
  SupportFeature f;
  const geometry::Shape& s = *body.shape;
  const Vec3 d = body.orientation.conjugate() * direction;
  const plane::AngleBounds bounds = plane::angleBounds(featureAngle);
  const double cosTol = bounds.cos, sinTol = bounds.sin;
  switch (s.kind) {
    case geometry::ShapeKind::Sphere: setPoint(f, body, Vec3::Zero()); break;
    case geometry::ShapeKind::Ellipsoid: setPoint(f, body, s.coreSupport(d)); break;
    case geometry::ShapeKind::Cylinder: cylinderFeature(f, body, d, cosTol, sinTol); break;
    case geometry::ShapeKind::Polyhedron: polyhedronFeature(f, body, d, cosTol, sinTol, top); break;
  }
  return f;
}

// A body's crown over the contact plane: the sag c (|y - centre|^2 - h^2) of the core surface
// point y above x, with c = crownAngle / (2 rho). Smooth bodies have none (c = 0).
struct Crown {
  double c = 0.0;               // 1/m
  Vec2 centre = Vec2::Zero();   // the body's centre, projected (m)
  double z = 0.0;               // and its height (m)
  double h2 = 0.0;              // m^2
  double rho = 0.0;             // the core's circumradius (m); 0 without a crown
};

// The crowned core's circumradius (m): polyhedra and cylinders have flat faces to crown;
// smooth bodies have none (0).
double crownRho(const geometry::Shape& s) {
  const bool flat = s.kind == geometry::ShapeKind::Polyhedron || s.kind == geometry::ShapeKind::Cylinder;
  return flat ? s.boundingRadius - s.rounding : 0.0;
}

// A pair's rho for the deep crown: the smaller of the crowned sides' (0: neither is).
double pairRho(double rhoA, double rhoB) {
  return rhoA > 0 && rhoB > 0 ? std::min(rhoA, rhoB) : std::max(rhoA, rhoB);
}

Crown crownOf(const Frame& fr, const Pose& p, double crownAngle) {
  Crown k;
  const geometry::Shape& s = *p.shape;
  k.rho = crownRho(s);
  if (k.rho > 0) {
    k.c = crownAngle / (2.0 * k.rho);
    k.h2 = s.coreInradius * s.coreInradius;
  }
  k.centre = fr.project(p.position);
  k.z = fr.height(p.position);
  return k;
}

// One side of a contact: its core feature in the contact plane, the rounding around the core,
// and its crown. `unbounded`: a wall's plane, smooth everywhere.
struct Side {
  Feature2 feature;
  double rounding = 0.0;
  Crown crown;
  bool unbounded = false;
};

// The gradient over the contact plane of a side's crown at x (1: a slope).
Vec2 crownGradient(const Side& s, const Vec2& x) {
  const Height& h = s.feature.h;
  const Crown& k = s.crown;
  if (!(k.c > 0)) return Vec2::Zero();
  return 2.0 * k.c * ((x - k.centre) + (h.at(x) - k.z) * h.g);
}

// The slope (the gradient of the height along n over the contact plane) of a side's crowned
// surface at x: its feature's plane or line, less (A, `sign` -1) or plus (B, +1) its crown
// lambda kappa.
Vec2 crownedSlope(const Side& s, const Vec2& x, double lambda, double sign) {
  return s.feature.h.g + sign * lambda * crownGradient(s, x);
}

// Whether a side's surface is smooth at x: x lies on its face away from the face's rim (an
// edge or a vertex, and a face's rim, are rounded there: the other surface's normal is the
// contact's). Within 1e-9 of the face's size of the rim counts as on it.
bool smoothAt(const Side& s, const Vec2& x) {
  if (s.unbounded) return true;
  if (s.feature.kind != FeatureKind::Face) return false;
  const plane::Polygon& poly = s.feature.poly;
  double size = 0;
  for (int i = 0; i < poly.n; ++i) size = std::max(size, (poly.p[i] - poly.p[0]).cwiseAbs().maxCoeff());
  for (int i = 0; i < poly.n; ++i) {
    const Vec2& a = poly.p[i];
    const Vec2 e = poly.p[i + 1 == poly.n ? 0 : i + 1] - a;
    if (plane::cross(e, x - a) <= 1e-9 * size * e.norm()) return false;
  }
  return true;
}

Side sideOf(const Frame& fr, const Pose& body, const Vec3& direction, const ContactPointOptions& o,
            int& top) {
  Side s;
  s.feature = plane::projectFeature(fr, coreFeature(body, direction, o.featureAngle, top));
  const geometry::Shape& shape = *body.shape;
  s.rounding = shape.margin();
  s.crown = crownOf(fr, body, o.crownAngle);
  return s;
}

// q(x) = k + b . x - x^T H x / 2, concave (H positive semi-definite).
struct Quadratic {
  double k = 0.0;
  Vec2 b = Vec2::Zero();
  Mat2 H = Mat2::Zero();
  double at(const Vec2& x) const { return k + b.dot(x) - 0.5 * x.dot(H * x); }
  Vec2 gradient(const Vec2& x) const { return b - H * x; }
};

// Subtracts a crown from q, over the surface of height h(x): |y - centre|^2 there is
// |x - a|^2 + (h(x) - z)^2, with h linear.
void subtractCrown(Quadratic& q, const Crown& crown, const Height& h) {
  if (!(crown.c > 0)) return;
  const double w = h.c - crown.z;
  q.H += 2.0 * crown.c * (Mat2::Identity() + h.g * h.g.transpose());
  q.b -= crown.c * (2.0 * w * h.g - 2.0 * crown.centre);
  q.k -= crown.c * (crown.centre.squaredNorm() + w * w - crown.h2);
}


// Beyond a reference depth the crown deepens with the depth D, as lambda(D) times itself:
// lambda = 1 + phi(D / ref - 1), phi(u) = 0, u^2 / 2, u - 1/2 for u below 0, in [0, 1] and
// above. The point then rolls across a face at rho / (crownAngle lambda) per radian of
// tilt, so that the rocking stiffness F_n rho / (crownAngle lambda) stops growing with the
// normal force: the step resolves it at any overlap. ref = kDeepCrownDepth rho keeps resting
// contacts (1e-5 of the size deep) far below it.
double crownScale(double depth, double ref) {
  const double u = depth / ref - 1.0;
  return 1.0 + (u <= 0 ? 0.0 : u < 1 ? 0.5 * u * u : u - 0.5);
}
double crownScaleSlope(double depth, double ref) {  // d lambda / dD
  const double u = depth / ref - 1.0;
  return (u <= 0 ? 0.0 : u < 1 ? u : 1.0) / ref;
}

// The depth of the two sides' surfaces over the contact plane (linear in x) and minus the
// sum of their crowns (a concave quadratic); the crowned depth is depth + lambda crown.
struct DepthAndCrown {
  Quadratic depth, crown;
  double ref = 0.0;  // m: the crown's reference depth (0: neither side is crowned)
  Quadratic at(double lambda) const {
    Quadratic q;
    q.k = depth.k + lambda * crown.k;
    q.b = depth.b + lambda * crown.b;
    q.H = lambda * crown.H;
    return q;
  }
};

// A: its surface below, reaching up along n; B above.
DepthAndCrown crownedDepth(const Side& a, const Side& b) {
  DepthAndCrown dc;
  dc.depth.k = a.feature.h.c - b.feature.h.c + a.rounding + b.rounding;
  dc.depth.b = a.feature.h.g - b.feature.h.g;
  subtractCrown(dc.crown, a.crown, a.feature.h);
  subtractCrown(dc.crown, b.crown, b.feature.h);
  dc.ref = kDeepCrownDepth * pairRho(a.crown.rho, b.crown.rho);
  return dc;
}

// Where on a region its maximum lies: inside it, inside one of its edges (edge, from point
// p0 to p1), or at a corner.
struct Maximum {
  Vec2 x = Vec2::Zero();
  enum class On { Inside, Edge, Corner } on = On::Corner;
  Vec2 p0 = Vec2::Zero(), p1 = Vec2::Zero();
};

Maximum maxOnSegment(const Quadratic& q, const Vec2& p0, const Vec2& p1) {
  const Vec2 e = p1 - p0;
  const double slope = q.gradient(p0).dot(e);
  const double curvature = e.dot(q.H * e);
  const double t = curvature > 0 ? std::clamp(slope / curvature, 0.0, 1.0) : (slope > 0 ? 1.0 : 0.0);
  Maximum m;
  m.x = p0 + t * e;
  m.on = t > 0 && t < 1 ? Maximum::On::Edge : Maximum::On::Corner;
  m.p0 = p0;
  m.p1 = p1;
  return m;
}

bool inside(const Polygon& poly, const Vec2& x) {
  for (int i = 0; i < poly.n; ++i) {
    const Vec2& a = poly.p[i];
    const Vec2& b = poly.p[i + 1 == poly.n ? 0 : i + 1];
    if (plane::cross(b - a, x - a) < 0) return false;
  }
  return true;
}

// The maximum of q over a convex counter-clockwise polygon: the free maximum if it lies
// inside, else the best of the edges' maxima (q is concave, so it is on the boundary).
Maximum maxOnPolygon(const Quadratic& q, const Polygon& poly) {
  if (q.H.determinant() > 0) {
    Maximum free;
    free.x = q.H.ldlt().solve(q.b);
    free.on = Maximum::On::Inside;
    if (inside(poly, free.x)) return free;
  }
  Maximum best;
  best.x = poly.p[0];
  double bestValue = q.at(best.x);
  for (int i = 0; i < poly.n; ++i) {
    const Maximum m = maxOnSegment(q, poly.p[i], poly.p[i + 1 == poly.n ? 0 : i + 1]);
    const double value = q.at(m.x);
    if (value > bestValue) {
      bestValue = value;
      best = m;
    }
  }
  return best;
}

// The rocking dashpot of ContactGeometry::rocking, for the touching area that the crown
// engages: the whole area while the point is inside it, the edge it has reached while it
// rests on one (the body rocks about the edge, and the area beyond has lifted off), and
// nothing at a corner. A body that tips over an edge is then not held back by the damping
// of an area that no longer touches.
Mat3 rockingOf(const Frame& fr, const Region& r, const Maximum& m) {
  if (m.on == Maximum::On::Corner) return Mat3::Zero();
  if (m.on == Maximum::On::Inside && r.kind == FeatureKind::Face) {
    const plane::AreaMoments a = plane::areaMoments(r.poly);
    return plane::rockingTensor(fr, a.juu, a.jvv, a.juv);
  }
  const Vec2 e = m.p1 - m.p0;  // a uniform segment: mean of r r^T is e e^T / 12
  return plane::rockingTensor(fr, e.x() * e.x() / 12, e.y() * e.y() / 12, e.x() * e.y() / 12);
}

// Whether x lies over a face or a segment (in the contact plane): inside the polygon, or
// within the segment's ends.
bool over(const Feature2& f, const Vec2& x) {
  if (f.kind == FeatureKind::Face) return inside(f.poly, x);
  const Vec2 e = f.poly.p[1] - f.poly.p[0];
  const double t = (x - f.poly.p[0]).dot(e);
  return t >= 0 && t <= e.squaredNorm();
}

// Places g on the deepest point of the crowned surfaces over region r (in the contact plane):
// the point at mid-depth, the crowned depth as the overlap, and the rocking tensor of r.
Maximum maxOnRegion(const Quadratic& q, const Region& r) {
  if (r.kind == FeatureKind::Segment) return maxOnSegment(q, r.poly.p[0], r.poly.p[1]);
  if (r.kind == FeatureKind::Face) return maxOnPolygon(q, r.poly);
  Maximum m;
  m.x = r.poly.p[0];
  return m;
}

// The crowned depth's maximum over region r, with the crown deepened where the depth
// exceeds the reference (crownScale): the fixed point lambda = crownScale(D(lambda)), by
// Newton's method (D(lambda) falls with lambda at the rate of the crown at the maximum).
// Returns the maximum; sets the depth and dD/dd, the spring's scale.
Maximum crownedMaximum(const DepthAndCrown& dc, const Region& r, double& depth,
                       double& springScale, double& lambda) {
  lambda = 1.0;
  Maximum m = maxOnRegion(dc.at(lambda), r);
  depth = dc.at(lambda).at(m.x);
  springScale = 1.0;
  const double ref = dc.ref;
  if (!(ref > 0) || depth <= ref) return m;
  for (int it = 0; it < 10; ++it) {
    const double crown = -dc.crown.at(m.x);
    const double next = std::max(1.0, lambda - (lambda - crownScale(depth, ref)) /
                                                   (1.0 + crownScaleSlope(depth, ref) * crown));
    // Newton's steps double the digits each time; at the last it can step to and fro by an
    // ulp for ever, so it stops at 1e-14 (asked for to the bit, it took all ten steps).
    if (std::abs(next - lambda) <= 1e-14 * lambda) break;
    lambda = next;
    m = maxOnRegion(dc.at(lambda), r);
    depth = dc.at(lambda).at(m.x);
  }
  // D = d(x*) - lambda(D) kappa(x*): dD (1 + lambda'(D) kappa) = dd.
  springScale = 1.0 / (1.0 + crownScaleSlope(depth, ref) * -dc.crown.at(m.x));
  return m;
}

// Places g on the deepest point of the crowned surfaces over region r (in the contact plane):
// the point at mid-depth, the crowned depth as the overlap, and the rocking tensor of r.
// The direction in the contact plane along which a side's surface has its rim at x: a
// segment's (an edge's), or that of the edge of its face's polygon that x lies on. False where
// it has none: x inside its face, or at a corner of its polygon, or on a point.
bool rimDirection(const Side& s, const Vec2& x, Vec2& e) {
  if (s.unbounded || s.feature.kind == FeatureKind::Point) return false;
  const plane::Polygon& poly = s.feature.poly;
  if (s.feature.kind == FeatureKind::Segment) {
    e = (poly.p[1] - poly.p[0]).normalized();
    return true;
  }
  double size = 0;
  for (int i = 0; i < poly.n; ++i) size = std::max(size, (poly.p[i] - poly.p[0]).cwiseAbs().maxCoeff());
  const double near = 1e-9 * size;
  for (int i = 0; i < poly.n; ++i) {
    const Vec2& p0 = poly.p[i];
    const Vec2& p1 = poly.p[i + 1 == poly.n ? 0 : i + 1];
    if ((x - p0).norm() <= near || (x - p1).norm() <= near) return false;  // a corner of the polygon
    const Vec2 d = p1 - p0;
    if (std::abs(plane::cross(d, x - p0)) <= near * d.norm() && (x - p0).dot(d) > 0 && (x - p1).dot(d) < 0) {
      e = d.normalized();
      return true;
    }
  }
  return false;
}

// The spring's direction as n + tilt, the gradient of the crowned depth over the poses: the
// normal of the surface that is smooth at the point (either's, where both are: there they
// touch); where neither is, the common normal of the two rims through it (a rim of each,
// crossing), or the normal square to the one rim there (a corner of the other on it); where
// neither has a rim there (corner on corner), the narrow phase's normal.
Vec3 springTilt(const Frame& fr, const Side& a, const Side& b, const Maximum& m, double lambda) {
  auto inPlane = [&](const Vec2& slope) -> Vec3 { return -(slope.x() * fr.u + slope.y() * fr.v); };
  const Vec2& x = m.x;
  if (b.unbounded) return inPlane(b.feature.h.g);  // a wall's plane: its normal is n
  if (m.on == Maximum::On::Inside || smoothAt(a, x)) return inPlane(crownedSlope(a, x, lambda, -1.0));
  if (smoothAt(b, x)) return inPlane(crownedSlope(b, x, lambda, 1.0));
  // A rim's tangent, lifted onto its crowned surface.
  auto tangent = [&](const Side& s, const Vec2& e, double sign) {
    const Vec2 slope = crownedSlope(s, x, lambda, sign);
    return Vec3(e.x() * fr.u + e.y() * fr.v + slope.dot(e) * fr.n);
  };
  Vec2 ea, eb;
  const bool rimA = rimDirection(a, x, ea), rimB = rimDirection(b, x, eb);
  // Rims that cross at a small angle have a common normal that turns by the slopes over the
  // angle's sine: nearly parallel, it lies nearly in the plane, and the spring would push
  // sideways (rims crossing at 1e-5 rad gave tilts of 17, pumping energy into frictionless
  // tetrahedra). Below kRimCrossing they are taken as one rim.
  Vec3 normal = fr.n;
  if (rimA && rimB && std::abs(plane::cross(ea, eb)) > kRimCrossing) {
    normal = tangent(a, ea, -1.0).cross(tangent(b, eb, 1.0));
  } else if (rimA || rimB) {
    const Vec3 t = (rimA ? tangent(a, ea, -1.0) : tangent(b, eb, 1.0)).normalized();
    normal = fr.n - fr.n.dot(t) * t;
  }
  if (normal.dot(fr.n) < 0) normal = -normal;
  const Vec3 tilt = normal / normal.dot(fr.n) - fr.n;
  // The crowns' slopes are of the order of crown_angle: a tilt beyond kMaxTilt is no gradient
  // of theirs but an ill-conditioned rim geometry, where the narrow phase's normal stands.
  return tilt.squaredNorm() <= kMaxTilt * kMaxTilt ? tilt : Vec3(Vec3::Zero());
}

// The spring's direction is the gradient of the crowned depth: the normal of the surface that
// is smooth at the point (either, where both are: there they touch), n + springTilt. Where
// neither is (an edge across an edge, a vertex on a rim) the narrow phase's normal stands.
void placeCrowned(const Frame& fr, const Side& a, const Side& b, const Region& r, ContactGeometry& g) {
  double lambda = 1.0;
  const DepthAndCrown dc = crownedDepth(a, b);
  const Maximum m = crownedMaximum(dc, r, g.overlap, g.springScale, lambda);
  const Vec2& x = m.x;
  g.rocking = rockingOf(fr, r, m);
  g.springDepth = -1.0;
  g.point = fr.lift(x, 0.5 * (a.feature.h.at(x) + a.rounding + b.feature.h.at(x) - b.rounding));
  g.springTilt = springTilt(fr, a, b, m, lambda);
  // The crowns' mean curvature at lambda: the point rolls 1 / it per radian of tilt.
  const double curvature = 0.5 * lambda * dc.crown.H.trace();
  g.rockingRadius = curvature > 0 ? 1.0 / curvature : 0.0;
  // The spring's line passes through the core point of the body whose face n is not: the
  // depth is measured in the frame of the other, whose turns move n with them.
  const double mid = 0.5 * (a.feature.h.at(x) + a.rounding + b.feature.h.at(x) - b.rounding);
  const bool alongA = a.feature.kind == FeatureKind::Face && a.feature.h.g.squaredNorm() < 1e-24;
  const bool alongB = b.feature.kind == FeatureKind::Face && b.feature.h.g.squaredNorm() < 1e-24 && !b.unbounded;
  g.springArm = alongA ? b.feature.h.at(x) - mid : alongB ? a.feature.h.at(x) - mid : 0.0;
}

// Two point features (vertex on vertex, or a smooth body on a rim): the witness stands, its
// depth less both crowns at the core points under it.
void placeOnWitness(const Frame& fr, const Side& a, const Side& b, ContactGeometry& g) {
  Side wa = a, wb = b;
  // Both surfaces as flat at the witness's core points, A's reaching half the overlap above
  // the witness and B's half below it: the narrow phase's depth there.
  wa.feature.h = Height{fr.height(g.point) + 0.5 * g.overlap - a.rounding, Vec2::Zero()};
  wb.feature.h = Height{fr.height(g.point) - 0.5 * g.overlap + b.rounding, Vec2::Zero()};
  Region r;
  r.kind = FeatureKind::Point;
  r.poly.n = 1;
  r.poly.p[0] = fr.project(g.point);
  const Vec3 point = g.point;
  wa.feature.kind = wb.feature.kind = FeatureKind::Point;  // neither is smooth: n stands
  placeCrowned(fr, wa, wb, r, g);
  g.point = point;
}

// The features' angle for a contact of narrow-phase depth `depth`: a deepened crown slopes
// by up to lambda crownAngle at a face's rim, so faces tilted by that much may hold the
// deepest point of the crowned surface; they must be among the features searched, or the
// depth would step when the search changes features.
ContactPointOptions forDepth(const ContactPointOptions& o, double depth, double rho) {
  ContactPointOptions out = o;
  if (rho > 0)
    out.featureAngle = std::max(o.featureAngle,
                                2.0 * crownScale(depth, kDeepCrownDepth * rho) * o.crownAngle);
  return out;
}

}  // namespace

bool crownedPoint(const Pose& a, const Pose& b, const ContactPointOptions& given, ContactGeometry& g) {
  const ContactPointOptions options = forDepth(given, g.overlap, pairRho(crownRho(*a.shape), crownRho(*b.shape)));
  const Frame fr(g.point, g.normal);
  const Side sa = sideOf(fr, a, g.normal, options, g.support.a);
  const Side sb = sideOf(fr, b, -g.normal, options, g.support.b);
  g.featureA = sa.feature.kind;
  g.featureB = sb.feature.kind;
  const bool pointA = sa.feature.kind == FeatureKind::Point;
  const bool pointB = sb.feature.kind == FeatureKind::Point;
  if (pointA && pointB) {
    placeOnWitness(fr, sa, sb, g);
    return true;
  }
  Region r;
  if (pointA || pointB) {
    // A vertex (or a curved body's point) on a face or an edge: the point itself, with the
    // other's surface under it, where the other feature reaches under it; beyond its rim,
    // where the feature's plane or line would rise above the body, the narrow phase's depth.
    const Feature2& point = (pointA ? sa : sb).feature;
    if (!over(pointA ? sb.feature : sa.feature, point.poly.p[0])) {
      placeOnWitness(fr, sa, sb, g);
      return true;
    }
    r.kind = FeatureKind::Point;
    r.poly.n = 1;
    r.poly.p[0] = point.poly.p[0];
  } else if (!plane::intersect(sa.feature, sb.feature, options.featureAngle, r)) {
    placeOnWitness(fr, sa, sb, g);
    return false;
  }
  placeCrowned(fr, sa, sb, r, g);
  return true;
}

bool crownedPointOnWall(const Pose& body, const Vec3& wallPoint, const ContactPointOptions& given,
                        ContactGeometry& g) {
  const ContactPointOptions options = forDepth(given, g.overlap, crownRho(*body.shape));
  g.featureB = FeatureKind::Face;
  const geometry::ShapeKind kind = body.shape->kind;
  if (kind == geometry::ShapeKind::Sphere || kind == geometry::ShapeKind::Ellipsoid) {
    g.featureA = FeatureKind::Point;  // smooth, uncrowned: the witness point and depth stand
    return true;
  }
  const Frame fr(g.point, g.normal);
  const Side sa = sideOf(fr, body, g.normal, options, g.support.a);
  g.featureA = sa.feature.kind;
  // The wall: the plane through wallPoint, uncrowned and unbounded, so the touching region
  // is the body's feature itself.
  Side wall;
  wall.feature.kind = FeatureKind::Face;
  wall.feature.h = fr.plane(-g.normal, wallPoint);
  wall.unbounded = true;
  Region r;
  r.kind = sa.feature.kind;
  r.poly = sa.feature.poly;
  placeCrowned(fr, sa, wall, r, g);
  return true;
}

}  // namespace cdem::collision
