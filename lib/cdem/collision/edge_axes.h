#pragma once
// The edge-against-edge axes that the depth check of a deep polytope contact must try.
// Pure geometry: no Bullet here.
//
// The penetration depth of two convex polytopes is the least overlap over the normals of
// the faces of their Minkowski difference: the face normals of each, and the cross
// products of an edge of A and an edge of B, but only of the edge pairs that make a face
// of the difference. Those are the pairs whose arcs on the Gauss map cross: the arc of an
// edge joins the normals of its two faces (A's as they are, B's negated). Every other
// axis only overlaps more, so testing the arcs, four dot products per pair, spares the
// support queries of all the others. For grains of a few dozen edges that is nearly all
// of them.
#include <vector>

#include "cdem/common.h"
#include "cdem/geometry/convex_polyhedron.h"

namespace cdem::collision {

/// One edge of a polytope in its body frame.
struct EdgeArc {
  Vec3 direction;  ///< unit, from vertex a to vertex b
  Vec3 left;       ///< outward normal of faceLeft
  Vec3 right;      ///< outward normal of faceRight
  Vec3 arcNormal;  ///< right x left: square to the great circle of the arc
};

/// Every edge of `hull` with its two faces' normals.
std::vector<EdgeArc> edgeArcs(const geometry::ConvexPolyhedron& hull);

/// Calls f(n) for each edge pair of A and B whose arcs cross, given the bodies'
/// orientations: n is the unit normal (world frame) of the face of the Minkowski difference
/// that the pair makes, turned outwards from A's edge, which is the direction in which B
/// would have to move to come free of A across that face (overlapAlongAxis(a, b, n) is the
/// overlap there). Pairs of (nearly) parallel edges, whose cross product has no direction,
/// are left out, as the brute-force check leaves them out.
template <class F>
void forMinkowskiEdgeAxes(const std::vector<EdgeArc>& edgesA, const Quat& orientationA,
                          const std::vector<EdgeArc>& edgesB, const Quat& orientationB, F&& f);

// ---------------------------------------------------------------------------------------

template <class F>
void forMinkowskiEdgeAxes(const std::vector<EdgeArc>& edgesA, const Quat& orientationA,
                          const std::vector<EdgeArc>& edgesB, const Quat& orientationB, F&& f) {
  // In A's frame, so that only B's edges turn. B's normals are negated for the difference.
  const Quat bInA = orientationA.conjugate() * orientationB;
  thread_local std::vector<EdgeArc> turned;  // B's arcs in A's frame, negated
  turned.clear();
  for (const EdgeArc& e : edgesB) {
    EdgeArc& t = turned.emplace_back();
    t.direction = bInA * e.direction;
    t.left = -(bInA * e.left);
    t.right = -(bInA * e.right);
    t.arcNormal = t.right.cross(t.left);
  }
  for (const EdgeArc& ea : edgesA) {
    for (const EdgeArc& eb : turned) {
      // B's arc ends on both sides of A's great circle, A's on both sides of B's, and the
      // two arcs in the same hemisphere (not opposite each other).
      const double cba = eb.left.dot(ea.arcNormal), dba = eb.right.dot(ea.arcNormal);
      const double adc = ea.left.dot(eb.arcNormal), bdc = ea.right.dot(eb.arcNormal);
      if (!(cba * dba < 0 && adc * bdc < 0 && cba * bdc > 0)) continue;
      Vec3 c = ea.direction.cross(eb.direction);
      if (!(c.squaredNorm() > 1e-12)) continue;
      // The face's normal is the crossing point, which lies on A's arc, between its ends.
      if (c.dot(ea.left + ea.right) < 0) c = -c;
      f(Vec3(orientationA * c.normalized()));
    }
  }
}

}  // namespace cdem::collision
