// Bullet adapter, narrow phase. Only the bullet_*.cpp files include Bullet headers.
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btConvexPolyhedron.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletCollision/NarrowPhaseCollision/btPolyhedralContactClipping.h>

#include <algorithm>
#include <cmath>

#include "cdem/collision/bullet_cores.h"
#include "cdem/collision/contact_point.h"
#include "cdem/collision/core_probe.h"
#include "cdem/collision/edge_axes.h"
#include "cdem/collision/narrow_phase.h"

static_assert(sizeof(btScalar) == 8, "Bullet must be used in double precision (bullet-float64)");

namespace cdem::collision {

namespace {
// Relative to the length scale; see the GJK check in collideCores.
constexpr double kGjkCheckTolerance = 1e-3;
// Up to this many pairs of distinct edge directions, the depth check tries every cross
// product: cubes (3 x 3) and tetrahedra (6 x 6) keep that plain scan. Beyond it the Gauss-map
// test of every edge pair (edge_axes.h) is cheaper: for the default sand grain it cut a deep
// pair's check from milliseconds to tens of microseconds.
constexpr std::size_t kScannedEdgePairs = 64;

btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
btTransform btPose(const Pose& p, double inverseScale) {
  const Quat& q = p.orientation;
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(p.position * inverseScale));
}

// Ellipsoid and cylinder cores: curved, so EPA's polytope only approximates them.
bool curved(const Pose& p) {
  return p.shape->kind == geometry::ShapeKind::Ellipsoid ||
         p.shape->kind == geometry::ShapeKind::Cylinder;
}

}  // namespace

// The least overlap over candidate axes, each pointing the way B would move to come free of
// A: turned towards B's side of A (tryAxis), or so already (tryOrientedAxis).
struct AxisSearch {
  const Pose& a;
  const Pose& b;
  double best;  ///< least overlap so far (m)
  Vec3 axis;    ///< its axis
  void tryAxis(Vec3 candidate) {
    if (candidate.dot(b.position - a.position) < 0) candidate = -candidate;
    tryOrientedAxis(candidate);
  }
  /// An axis already pointing the way B would move to come free of A.
  void tryOrientedAxis(const Vec3& candidate) {
    const double d = overlapAlongAxis(a, b, candidate);
    if (d < best) {
      best = d;
      axis = candidate;
    }
  }
};

namespace {
// Lowers the overlap along the unit axis n (A -> B), f = overlapAlongAxis(a, b, n), by
// gradient descent on the sphere. That overlap is the support function of the Minkowski
// difference, whose gradient is the difference of the support points, w = s_A(n) - s_B(-n);
// its part square to n points uphill. Steps with backtracking (the step doubles after a
// success, halves after a failure) until the step turns n by less than 1e-10. Every value is
// the overlap along some axis, so the result stays an upper bound on the penetration depth.
void descendOverlapAxis(const Pose& a, const Pose& b, Vec3& n, double& f) {
  double t = -1;
  for (int it = 0; it < 200; ++it) {
    const Vec3 w = supportWorld(a, n) - supportWorld(b, -n);
    const Vec3 g = w - w.dot(n) * n;
    const double gn = g.norm();
    if (!(gn > 1e-14 * w.norm())) return;
    if (t < 0) t = 0.1 / gn;  // first trial: turn n by about 0.1 rad
    bool moved = false;
    while (t * gn > 1e-10) {
      const Vec3 trial = (n - t * g).normalized();
      const double ft = overlapAlongAxis(a, b, trial);
      if (ft < f) {
        n = trial;
        f = ft;
        t *= 2;
        moved = true;
        break;
      }
      t *= 0.5;
    }
    if (!moved) return;
  }
}
}  // namespace

/// The cores as Bullet convex shapes (makeBulletCore), scaled by 1/lengthScale. Their
/// margins (Shape::margin) matter only to EPA; GJK's distance is taken between the bare cores.
class BulletShapes {
 public:
  BulletShapes(const std::vector<geometry::Shape>& shapes, double lengthScale, bool withPolyhedra) {
    const double s = 1.0 / lengthScale;
    for (const geometry::Shape& shape : shapes) {
      convex_.push_back(makeBulletCore(shape, s));
      // Bullet's polyhedral features (faces for its clipping) on a separate copy of the
      // core, so that GJK sees the same shape whichever contact-point method runs.
      std::unique_ptr<btConvexHullShape> hull;
      if (withPolyhedra && shape.kind == geometry::ShapeKind::Polyhedron) {
        hull.reset(static_cast<btConvexHullShape*>(makeBulletCore(shape, s).release()));
        hull->initializePolyhedralFeatures();
      }
      polyhedral_.push_back(std::move(hull));
    }
  }
  const btConvexShape* shape(ShapeId id) const { return convex_[id].get(); }
  /// Bullet's polyhedron of a polytope core, or null.
  const btConvexPolyhedron* polyhedron(ShapeId id) const {
    return polyhedral_[id] ? polyhedral_[id]->getConvexPolyhedron() : nullptr;
  }

 private:
  std::vector<std::unique_ptr<btConvexShape>> convex_;
  std::vector<std::unique_ptr<btConvexHullShape>> polyhedral_;
};

namespace {
// Distinct edge directions of a core (unit, up to sign): a cube has 3, not 12.
std::vector<Vec3> distinctEdgeDirections(const geometry::Shape& shape) {
  std::vector<Vec3> dirs;
  if (shape.kind != geometry::ShapeKind::Polyhedron) return dirs;
  const auto& v = shape.core.vertices();
  for (const auto& e : shape.core.edges()) {
    const Vec3 d = (v[static_cast<std::size_t>(e.b)] - v[static_cast<std::size_t>(e.a)]).normalized();
    const bool known = std::any_of(dirs.begin(), dirs.end(), [&](const Vec3& k) {
      return k.cross(d).squaredNorm() < 1e-16;
    });
    if (!known) dirs.push_back(d);
  }
  return dirs;
}

// Collects the points of Bullet's clipping into a persistent manifold, which keeps 4 of them
// (the deepest and those spanning the largest area) the way Bullet's rigid solver sees them.
struct ManifoldCollector final : btDiscreteCollisionDetectorInterface::Result {
  btPersistentManifold manifold{nullptr, nullptr, 0, BT_LARGE_FLOAT, BT_LARGE_FLOAT};
  void setShapeIdentifiersA(int, int) override {}
  void setShapeIdentifiersB(int, int) override {}
  void addContactPoint(const btVector3& normalOnB, const btVector3& point, btScalar depth) override {
    manifold.addManifoldPoint(btManifoldPoint(point, point, normalOnB, depth));
  }
};

// The manifold's points as one force. With the stiffness split equally between the N points,
// point i pushes with (k / N) d_i: together k * mean(d_i), acting at the depth-weighted mean
// of the points. `depthOf(i)` is point i's overlap (m), `pointOf(i)` its mid-depth point.
template <class Depth, class Point>
void applyManifold(const btPersistentManifold& m, Depth depthOf, Point pointOf, ContactGeometry& g) {
  double sum = 0;
  Vec3 moment = Vec3::Zero();
  int n = 0;
  for (int i = 0; i < m.getNumContacts(); ++i) {
    const double d = depthOf(m.getContactPoint(i));
    if (!(d > 0)) continue;
    sum += d;
    moment += d * pointOf(m.getContactPoint(i), d);
    ++n;
  }
  if (n == 0) return;  // nothing clipped inside: keep the witness
  g.overlap = sum / n;
  g.point = moment / sum;
}
}  // namespace

NarrowPhase::NarrowPhase(const std::vector<geometry::Shape>& shapes, double lengthScale,
                         const ContactPointOptions& options)
    : bullet_(std::make_unique<BulletShapes>(
          shapes, lengthScale, options.method == ContactPointMethod::BulletManifold)),
      options_(options),
      lengthScale_(lengthScale) {
  for (const geometry::Shape& shape : shapes) {
    edgeDirections_.push_back(distinctEdgeDirections(shape));
    const bool polytope = shape.kind == geometry::ShapeKind::Polyhedron;
    edgeArcs_.push_back(polytope ? edgeArcs(shape.core) : std::vector<EdgeArc>{});
    hulls_.push_back(polytope ? CoherentHull(shape.core) : CoherentHull());
  }
}
NarrowPhase::~NarrowPhase() = default;

void NarrowPhase::placePoint(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                             ContactGeometry& out) const {
  switch (options_.method) {
    case ContactPointMethod::FaceCentroid:
      out.centroidFallback = !faceCentroidPoint(a, b, options_, out);
      return;
    case ContactPointMethod::Crowned:
      out.centroidFallback = !crownedPoint(a, b, options_, out);
      return;
    case ContactPointMethod::Epa:
      return;
    case ContactPointMethod::BulletManifold:
      break;
  }
  const btConvexPolyhedron* pa = bullet_->polyhedron(shapeA);
  const btConvexPolyhedron* pb = bullet_->polyhedron(shapeB);
  if (!pa || !pb) return;  // Bullet clips polytope pairs only; others keep the witness
  const double inv = 1.0 / lengthScale_;
  const double ra = a.shape->margin(), rb = b.shape->margin();
  ManifoldCollector collector;
  // Bullet's clipping buffers grow on the heap; one pair per thread, reused across calls.
  thread_local btVertexArray work1, work2;
  // Bullet's separating normal points from B to A. Its points lie on B's core, with depth the
  // signed distance of the cores there.
  const Vec3 n = out.normal;
  btPolyhedralContactClipping::clipHullAgainstHull(bt(-n), *pa, *pb, btPose(a, inv), btPose(b, inv),
                                                   -BT_LARGE_FLOAT, (ra + rb) * inv, work1, work2,
                                                   collector);
  applyManifold(
      collector.manifold,
      [&](const btManifoldPoint& p) { return ra + rb - p.getDistance() * lengthScale_; },
      [&](const btManifoldPoint& p, double d) {
        return Vec3(eig(p.m_localPointB) * lengthScale_ - (rb - 0.5 * d) * n);
      },
      out);
}

void manifoldPointOnWall(const Pose& body, const Vec3& wallPoint, double featureAngle,
                         ContactGeometry& g) {
  const Vec3 n = g.normal;  // from the body into the wall
  const SupportFeature f = supportFeature(body, n, featureAngle);
  if (f.kind == FeatureKind::Point) return;
  ManifoldCollector collector;
  for (int i = 0; i < f.count; ++i) {
    const double depth = n.dot(f.points[i] - wallPoint);
    if (depth > 0) collector.addContactPoint(bt(-n), bt(f.points[i]), -depth);
  }
  applyManifold(
      collector.manifold, [](const btManifoldPoint& p) { return -p.getDistance(); },
      [&](const btManifoldPoint& p, double d) { return Vec3(eig(p.m_localPointB) - 0.5 * d * n); },
      g);
}

bool NarrowPhase::collideCores(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                               const Vec3& guess, double reach, ContactGeometry& out,
                               NarrowPhaseStats& stats) const {
  const double inv = 1.0 / lengthScale_;
  const btTransform ta = btPose(a, inv), tb = btPose(b, inv);
  const double ra = a.shape->margin(), rb = b.shape->margin();
  // GJK works in A's local frame: its search direction points from B to A.
  Vec3 dir = guess.squaredNorm() > 0 ? Vec3(-guess) : Vec3(a.position - b.position);
  if (dir.squaredNorm() == 0) dir = Vec3::UnitX();
  const btVector3 localGuess = bt(a.orientation.conjugate() * dir);

  btGjkEpaSolver2::sResults r;
  ++stats.gjkCalls;
  if (btGjkEpaSolver2::Distance(bullet_->shape(shapeA), ta, bullet_->shape(shapeB), tb,
                                localGuess, r)) {
    const double distance = r.distance * lengthScale_;
    const double overlap = ra + rb - distance;
    // Bullet returns the normal in A's local frame, pointing from B to A.
    const Vec3 n = -(a.orientation * eig(r.normal));
    // Check GJK with two support queries: along its normal the bodies must overlap by just
    // its answer. It is rarely wrong (2 in 1e5 random overlapping box pairs without margin
    // come back "separated", with normals far off); such answers go to EPA. Over polytopes
    // the overlap along a direction varies linearly with its angle, so the tolerance
    // (1e-3 of the size) admits GJK's own normal error and catches only gross failures.
    const bool consistent = n.squaredNorm() > 0.5 &&
                            overlapAlongAxis(a, b, n) <= overlap + kGjkCheckTolerance * lengthScale_;
    if (consistent) {
      // Cores apart: the features that certify the distance, kept for the next step, and
      // their exact answer in place of GJK's.
      if (distance > 0 && keepsAxes(shapeA, shapeB)) {
        CoreDistance d;
        out.kept = findKeptAxis(a, hulls_[static_cast<std::size_t>(shapeA)], b,
                                hulls_[static_cast<std::size_t>(shapeB)], n, keptAxisTolerance(), d);
        if (out.kept.kind != KeptAxisKind::None) return answerApart(shapeA, a, shapeB, b, d, reach, out);
      }
      const CoreDistance d{distance, n, eig(r.witnesses[0]) * lengthScale_, eig(r.witnesses[1]) * lengthScale_};
      return answerApart(shapeA, a, shapeB, b, d, reach, out);
    }
    ++stats.gjkRejected;
  }

  // The cores overlap: a deep contact, beyond the rounding. EPA on the rounded bodies.
  ++stats.epaFallbacks;
  btGjkEpaSolver2::sResults p;
  const bool ok = btGjkEpaSolver2::Penetration(bullet_->shape(shapeA), ta, bullet_->shape(shapeB),
                                               tb, localGuess, p, true);
  if (!ok && p.status == btGjkEpaSolver2::sResults::Separated) {
    // EPA's own GJK finds the rounded bodies apart: no contact.
    return false;
  }
  Vec3 n = Vec3::Zero();
  if (ok) n = -(a.orientation * eig(p.normal));
  if (!(n.squaredNorm() > 0.5) || !std::isfinite(n.x())) {
    n = (b.position - a.position).normalized();
    if (!ok) ++stats.failures;
  }
  n.normalize();
  // Check EPA's answer: the overlap along its normal from two support queries, and the
  // candidate separating axes (EPA is known to return a diagonal for aligned faces). Keep the
  // axis of least overlap: that is the penetration depth.
  AxisSearch search{a, b, overlapAlongAxis(a, b, n), n};
  checkPolytopeAxes(shapeA, shapeB, search);
  if (curved(a) || curved(b)) {
    // EPA on curved cores stops on a polytope of at most 64 support points and now and then
    // (~1% of deep ellipsoid pairs) returns a normal far from the answer. More candidates: a
    // cylinder's caps (its flat faces, normal along its axis), last step's normal and the
    // line of centres; then a descent from the best of them.
    for (const Pose* body : {&a, &b})
      if (body->shape->kind == geometry::ShapeKind::Cylinder)
        search.tryAxis(body->orientation * Vec3::UnitZ());
    if (guess.squaredNorm() > 0.5) search.tryAxis(guess.normalized());
    const Vec3 ab = b.position - a.position;
    if (ab.squaredNorm() > 0) search.tryAxis(ab.normalized());
    descendOverlapAxis(a, b, search.axis, search.best);
  }
  const double best = search.best;
  const Vec3 bestAxis = search.axis;
  if (bestAxis != n) ++stats.epaCorrected;
  if (best <= -reach) return false;
  out.normal = bestAxis;
  out.overlap = best;
  out.point = 0.5 * (supportWorld(a, bestAxis) + supportWorld(b, -bestAxis));
  if (best > 0 || placesPointBeforeTouch(options_.method)) placePoint(shapeA, a, shapeB, b, out);
  return true;
}

void NarrowPhase::checkPolytopeAxes(ShapeId shapeA, ShapeId shapeB, AxisSearch& search) const {
  const Pose& a = search.a;
  const Pose& b = search.b;
  for (const Pose* body : {&a, &b})
    if (body->shape->kind == geometry::ShapeKind::Polyhedron)
      for (const geometry::Face& f : body->shape->core.faces()) search.tryAxis(body->orientation * f.normal);
  // Edge against edge: the axes square to an edge of each (needed when two edges cross,
  // where no face normal separates). Only when both are polytopes.
  const auto& ea = edgeDirections_[static_cast<std::size_t>(shapeA)];
  const auto& eb = edgeDirections_[static_cast<std::size_t>(shapeB)];
  if (ea.empty() || eb.empty()) return;
  if (ea.size() * eb.size() > kScannedEdgePairs) {
    forMinkowskiEdgeAxes(edgeArcs_[static_cast<std::size_t>(shapeA)], a.orientation,
                         edgeArcs_[static_cast<std::size_t>(shapeB)], b.orientation,
                         [&](const Vec3& axis) { search.tryOrientedAxis(axis); });
    return;
  }
  for (const Vec3& da : ea) {
    const Vec3 wa = a.orientation * da;
    for (const Vec3& db : eb) {
      const Vec3 c = wa.cross(b.orientation * db);
      if (c.squaredNorm() > 1e-12) search.tryAxis(c.normalized());
    }
  }
}

CoreProbe probeBulletCore(const geometry::Shape& shape, double lengthScale, const Vec3& direction) {
  const BulletShapes shapes({shape}, lengthScale, false);
  const btConvexShape* core = shapes.shape(0);
  CoreProbe p;
  p.support = eig(core->localGetSupportVertexWithoutMarginNonVirtual(bt(direction))) * lengthScale;
  p.supportWithMargin = eig(core->localGetSupportVertexNonVirtual(bt(direction))) * lengthScale;
  p.margin = core->getMarginNonVirtual() * lengthScale;
  p.coreRadius = shape.margin();
  p.customType = core->getShapeType() == CUSTOM_CONVEX_SHAPE_TYPE;
  return p;
}

}  // namespace cdem::collision
