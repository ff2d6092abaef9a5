#pragma once
// Exact overlap of two rounded convex bodies: analytic where possible, then kept features
// (coherent_axis.h), otherwise Bullet's GJK on the cores (core_detector.h) with EPA as a
// checked fallback (depth_check.h).
#include <vector>

#include "cdem/collision/coherent_axis.h"
#include "cdem/collision/core_detector.h"
#include "cdem/collision/depth_check.h"
#include "cdem/collision/narrow_phase_stats.h"
#include "cdem/collision/pose.h"
#include "cdem/common.h"
#include "cdem/contact/contact.h"
#include "cdem/geometry/shape.h"

namespace cdem::collision {

/// What a pair kept from its last narrow phase, or nothing for a pair met for the first time.
struct PairHistory {
  /// Last step's normal A->B, or zero: tried first as a separating axis, then warm-starts GJK.
  Vec3 normal = Vec3::Zero();
  /// Last step's closest features of two polytope cores apart (ContactGeometry::kept).
  KeptAxis kept;
  /// Where the contact point's feature search starts (ContactGeometry::support).
  SupportHint support;
  /// Last step answered "apart beyond reach": `normal` separated the bodies, and is tried
  /// before the kept features, so that the answer stays the same while it still does.
  bool apart = false;
};

class NarrowPhase {
 public:
  /// Builds one Bullet core per shape (core_detector.h), in units of `lengthScale` (m). Touching pairs get
  /// their contact point by `options` (contact_point.h).
  NarrowPhase(const std::vector<geometry::Shape>& shapes, double lengthScale,
              const ContactPointOptions& options = {});
  ~NarrowPhase();
  NarrowPhase(const NarrowPhase&) = delete;
  NarrowPhase& operator=(const NarrowPhase&) = delete;

  /// Overlap of the rounded bodies A and B. Returns false when they are farther apart than
  /// `reach` (m); a returned overlap may be negative down to -reach (a gap), so that the
  /// force stage sees pairs about to touch. `last` is what the pair kept (PairHistory).
  /// When the pair is apart, out.normal holds the axis to try first next step: the
  /// separating direction found, else last.normal carried on; zero for two spheres, whose
  /// test needs none. out.kept is the kept axis to pass next step, out.support the support
  /// hint. A pair rejected by its bounding spheres or by last.normal carries all three
  /// unchanged, and out.apartBy says how far the bodies must move before that can change.
  /// Thread-safe: the counters go to the caller's `stats`.
  bool collide(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const PairHistory& last,
               double reach, ContactGeometry& out, NarrowPhaseStats& stats) const;
  /// A pair with nothing kept but a guess at its normal (or zero).
  bool collide(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const Vec3& guess,
               double reach, ContactGeometry& out, NarrowPhaseStats& stats) const {
    return collide(shapeA, a, shapeB, b, PairHistory{guess, {}, {}, false}, reach, out, stats);
  }

 private:
  bool collideCores(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                    const Vec3& guess, double reach, ContactGeometry& out,
                    NarrowPhaseStats& stats) const;
  /// Whether both shapes are polytopes whose axes are kept (ContactPointOptions::coherence).
  bool keepsAxes(ShapeId shapeA, ShapeId shapeB) const {
    return options_.coherence && !hulls_[static_cast<std::size_t>(shapeA)].empty() &&
           !hulls_[static_cast<std::size_t>(shapeB)].empty();
  }
  /// The kept-axis check's rounding allowance (m).
  double keptAxisTolerance() const { return 1e-9 * lengthScale_; }
  /// The answer for cores apart by d: false beyond `reach`; else the overlap of the rounded
  /// bodies, the witness midpoint and the contact point by the options.
  bool answerApart(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const CoreDistance& d,
                   double reach, ContactGeometry& out) const;
  /// The cores overlap: EPA's normal, checked against the candidate axes (depth_check.h).
  bool collideDeep(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b, const Vec3& guess,
                   const Vec3& search, double reach, ContactGeometry& out, NarrowPhaseStats& stats) const;
  void placePoint(ShapeId shapeA, const Pose& a, ShapeId shapeB, const Pose& b,
                  ContactGeometry& out) const;
  CoreDetector detector_;
  ContactPointOptions options_;
  /// Per shape, what its core offers the depth check; empty unless a polytope.
  std::vector<PolytopeAxes> axes_;
  /// Per shape, its core for the kept-axis checks; empty unless a polytope.
  std::vector<CoherentHull> hulls_;
  double lengthScale_;
};

/// Sphere-sphere, exact; false beyond a gap of `reach` (m). Inline, as the world's sphere
/// pairs call it directly: through a call, its answer went by the stack, and reading it back
/// missed store forwarding.
inline bool collideSpheres(const Vec3& xa, double ra, const Vec3& xb, double rb, double reach,
                           PointTouch& t) {
  const Vec3 d = xb - xa;
  const double dist2 = d.squaredNorm();
  const double far = ra + rb + reach;
  if (dist2 >= far * far) return false;
  const double dist = std::sqrt(dist2);
  // Concentric spheres have no defined normal; any axis is as good as another.
  t.normal = dist > 0 ? Vec3(d / dist) : Vec3(Vec3::UnitZ());
  t.overlap = ra + rb - dist;
  // Midway between the two surface points along the line of centres.
  t.point = xa + t.normal * (ra - 0.5 * t.overlap);
  return true;
}
bool collideSpheres(const Vec3& xa, double ra, const Vec3& xb, double rb, double reach,
                    ContactGeometry& out);

}  // namespace cdem::collision
