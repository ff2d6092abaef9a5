#pragma once
// Contact coherence for two polytope cores apart: the distance from the pair of features
// that were closest last step, with a certificate that they still are. Pure geometry: no
// Bullet here.
//
// Two convex bodies are apart by d along the unit axis n (A -> B) exactly when a point pA
// of A and a point pB of B have pB - pA = d n, pA being a support point of A along n and
// pB one of B along -n: no other axis separates them farther, and no other pair of points
// lies closer. The kept features name the candidates. A face of B: n is its normal turned
// inwards, pA the support vertex of A, pB its foot on the face, which must lie inside the
// face. A face of A: the same the other way. An edge of each: n is square to both, pA and
// pB the closest points of their lines, which must lie within both edges. The two support
// queries then certify the answer, which is exact, not an estimate: the features either
// still hold, and the distance is theirs, or the pair goes to GJK.
#include <cstdint>
#include <vector>

#include "cdem/collision/pose.h"
#include "cdem/contact/contact.h"
#include "cdem/geometry/convex_polyhedron.h"

namespace cdem::collision {

/// A polytope core's faces as the checks need them, in its body frame: each face's rim as
/// half-planes of the face. Empty for other shapes.
class CoherentHull {
 public:
  CoherentHull() = default;
  explicit CoherentHull(const geometry::ConvexPolyhedron& core);
  bool empty() const { return rimStart_.empty(); }
  /// Whether `local` (body frame), taken on face `face`'s plane, lies inside the face or
  /// within `tol` (m) of its rim.
  bool insideFace(int face, const Vec3& local, double tol) const;

 private:
  /// Face f's rim: sides rimStart_[f] .. rimStart_[f + 1] - 1, each a unit inward normal m
  /// in the face's plane and an offset c, inside where m . x >= c.
  std::vector<int> rimStart_;
  std::vector<Vec3> rimNormal_;
  std::vector<double> rimOffset_;
};

/// The cores' distance and closest points, as a certified kept axis gives them.
struct CoreDistance {
  double distance = 0;  ///< m, > 0
  Vec3 normal = Vec3::Zero();  ///< unit, A -> B
  Vec3 pointA = Vec3::Zero();  ///< on A's core (m)
  Vec3 pointB = Vec3::Zero();  ///< on B's core (m)
};

/// Checks the kept axis `kept` of polytope cores A and B (ha, hb their shapes' hulls) at their present
/// poses: true, with the distance and closest points in `out`, when its features are still
/// the closest and the cores are apart. `tol` (m): the rounding allowance of the support
/// and rim tests, far below any overlap the force law sees. A face check's vertex in `kept`
/// is where its search starts, and becomes the vertex found (the answer does not depend on
/// it).
bool checkKeptAxis(const Pose& a, const CoherentHull& ha, const Pose& b, const CoherentHull& hb,
                   KeptAxis& kept, double tol, CoreDistance& out);

/// The kept axis that certifies the cores' distance, proposed from an answer's normal n
/// (A -> B, from GJK): a face of B, a face of A or an edge of each, each checked as
/// checkKeptAxis would check it next step. Kind None if none holds (the closest features
/// are a vertex and a vertex or an edge): that pair keeps going to GJK.
KeptAxis findKeptAxis(const Pose& a, const CoherentHull& ha, const Pose& b, const CoherentHull& hb,
                      const Vec3& n, double tol, CoreDistance& out);

}  // namespace cdem::collision
