#pragma once
// The check of a deep answer: the penetration depth as the least overlap over candidate
// separating axes. EPA proposes a normal; these searches confirm or correct it. Pure
// geometry: no Bullet here.
#include <vector>

#include "cdem/collision/edge_axes.h"
#include "cdem/collision/pose.h"
#include "cdem/common.h"
#include "cdem/geometry/shape.h"

namespace cdem::collision {

/// The least overlap over candidate axes, each the way B would move to come free of A:
/// either way along a line (tryAxis), or one way only (tryOrientedAxis).
struct AxisSearch {
  const Pose& a;
  const Pose& b;
  double best;  ///< least overlap so far (m)
  Vec3 axis;    ///< its axis (unit, A -> B)
  /// Both ways: in a deep overlap the way away from B's centre can be the shorter one.
  void tryAxis(const Vec3& candidate) {
    tryOrientedAxis(candidate);
    tryOrientedAxis(-candidate);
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

/// What a polytope core offers the edge-against-edge check, built once per shape; empty
/// for other cores.
struct PolytopeAxes {
  std::vector<Vec3> edgeDirections;  ///< distinct edge directions (body frame, unit, up to sign)
  std::vector<EdgeArc> edgeArcs;     ///< every edge with its faces' normals
  explicit PolytopeAxes(const geometry::Shape& shape);
  bool empty() const { return edgeDirections.empty(); }
};

/// Tries the face normals of each polytope core (A's outward, B's inward: the way B would
/// cross that face of the Minkowski difference) and, when both are polytopes, the cross
/// products of an edge of each: both ways for every pair of distinct directions while there
/// are at most kScannedEdgePairs of them, else only the pairs that make a face of the
/// Minkowski difference, each the one way it faces (edge_axes.h).
void checkPolytopeAxes(const PolytopeAxes& axesA, const PolytopeAxes& axesB, AxisSearch& search);

/// Pairs of distinct edge directions up to which checkPolytopeAxes tries every cross product:
/// cubes (3 x 3) and tetrahedra (6 x 6) keep that plain scan. Beyond it the Gauss-map test of
/// every edge pair is cheaper: for the default sand grain it cut a deep pair's check from
/// milliseconds to tens of microseconds.
inline constexpr std::size_t kScannedEdgePairs = 64;

/// For a pair with a curved core (ellipsoid or cylinder), where EPA's polytope only
/// approximates the answer: tries a cylinder's axis, `guess` (last step's normal, if any) and
/// the line of centres, then descends from the best (descendOverlapAxis).
void checkCurvedAxes(const Vec3& guess, AxisSearch& search);

/// Lowers the overlap f = overlapAlongAxis(a, b, n) along the unit axis n (A -> B) by gradient
/// descent on the sphere. Every value is the overlap along some axis, so the result stays an
/// upper bound on the penetration depth.
void descendOverlapAxis(const Pose& a, const Pose& b, Vec3& n, double& f);

/// Whether a core is curved (ellipsoid, cylinder): EPA's polytope only approximates it.
inline bool curvedCore(const geometry::Shape& shape) {
  return shape.kind == geometry::ShapeKind::Ellipsoid || shape.kind == geometry::ShapeKind::Cylinder;
}

}  // namespace cdem::collision
