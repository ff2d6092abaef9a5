#pragma once
// One contact between two bodies, as the force stage sees it and the output reports it.
#include <cstdint>
#include <type_traits>

#include "cdem/common.h"

namespace cdem {

/// Where a contact's force acts; see collision/contact_point.h for the algorithms.
enum class ContactPointMethod : std::uint8_t {
  FaceCentroid,   ///< centroid of the touching area, weighted by depth (a Winkler layer)
  Epa,            ///< the raw midpoint of the narrow phase's witness points
  BulletManifold, ///< forces at the points of Bullet's clipped manifold (polytope pairs)
  /// The deepest point of the touching area of slightly crowned faces (default): a flat
  /// face rocks like a rocking chair of radius rho / crownAngle, so that the point crosses
  /// the face within a tilt of crownAngle, whatever the stiffness (docs/method.md).
  Crowned
};

/// Whether a method places the point, and sets the depth, of pairs within reach that do not
/// touch yet: the crowned depth is below the narrow phase's, and the spring's share of a
/// step around first touch (springShare) must see the same depth on both sides of it.
inline bool placesPointBeforeTouch(ContactPointMethod m) { return m == ContactPointMethod::Crowned; }

/// Whether a method looks for the touching features (faces, edges) of a contact.
inline bool usesFeatures(ContactPointMethod m) {
  return m == ContactPointMethod::FaceCentroid || m == ContactPointMethod::Crowned;
}

enum class CentroidWeight : std::uint8_t {
  /// Centroid of the touching area weighted by the local overlap depth, over the part where
  /// the surfaces overlap. For parallel faces the depth is uniform and this is the area
  /// centroid; for faces at a small angle it moves towards the deeper side, continuously, so
  /// that a tilted face feels a restoring torque and the normal force's point of action on an
  /// incline moves downhill as the statics requires.
  Depth,
  /// The plain area centroid of the projected intersection, as in the paper.
  Area
};

struct ContactPointOptions {
  ContactPointMethod method = ContactPointMethod::Crowned;
  CentroidWeight weight = CentroidWeight::Depth;
  /// A face is a body's support feature when its normal lies within this angle of the
  /// contact normal (rad); an edge when it lies within this angle of the contact plane.
  /// Scale-free, so it holds for any particle size.
  double featureAngle = 0.01;
  /// Crowned: the tilt (rad) over which the point of contact moves from a body's centre to
  /// the farthest point of its core, rho. Each flat face is crowned by the body-fixed
  /// height kappa(y) = crownAngle (|y|^2 - h^2) / (2 rho) (y a core surface point from the
  /// centre, h the core's inradius): a sag of at most rho crownAngle / 2 at the corners.
  /// At most featureAngle / 4, so that a face is left by its rim when it tilts beyond
  /// featureAngle (the condition for continuity across feature changes).
  double crownAngle = 0.0001;
  /// Two polytope cores apart keep their closest features from step to step, and a cheap
  /// check replaces GJK while they hold (collision/coherent_axis.h). Off: GJK every step.
  bool coherence = true;
  /// A pair apart by a gap its two bodies cannot have closed since it was proven (their
  /// points' travel, bounded each step by |v| dt + |omega| dt r_bound) is not tested: the
  /// test would answer the same, bit for bit. Off: every candidate pair every step (the
  /// brute-force twin of the tests).
  bool skipApart = true;
};

/// A body's support feature along a contact normal (see collision/contact_point.h).
enum class FeatureKind : std::uint8_t { Point, Segment, Face };

/// Which features of two polytope cores apart were closest, so that the next step can check
/// them instead of running GJK (collision/coherent_axis.h).
enum class KeptAxisKind : std::uint8_t {
  None,      ///< nothing kept: GJK next step
  FaceA,     ///< face `a` of A, and vertex `b` of B
  FaceB,     ///< face `b` of B, and vertex `a` of A
  EdgeEdge   ///< edge `a` of A across edge `b` of B
};
struct KeptAxis {
  KeptAxisKind kind = KeptAxisKind::None;
  std::int32_t a = -1;  ///< A's face, edge or vertex index in its core, or -1
  std::int32_t b = -1;  ///< B's face, edge or vertex index in its core, or -1
};

/// The support vertices of the two cores that the contact point's feature search found last
/// step: this step's searches climb from them (the answer does not depend on them).
struct SupportHint {
  std::int32_t a = -1;  ///< a vertex index of A's core, or -1: search from scratch
  std::int32_t b = -1;  ///< the same for B
};

/// Geometry of an overlap from the narrow phase.
struct ContactGeometry {
  Vec3 normal = Vec3::Zero();  ///< unit, from body A towards body B
  double overlap = 0.0;        ///< penetration depth (m), > 0 when touching
  Vec3 point = Vec3::Zero();   ///< contact point, world frame (m)
  /// The touching features, when the face-centroid point was computed (else points).
  FeatureKind featureA = FeatureKind::Point;
  FeatureKind featureB = FeatureKind::Point;
  /// The face-centroid point was asked for, but the features did not intersect: the point
  /// is the witness midpoint (counted in the run summary).
  bool centroidFallback = false;
  /// For a face or edge contact, K = mean over the touching area of s s^T, s = r x n, r
  /// from the area's centroid (m^2); zero for a point. The dashpot spread over the area
  /// resists rocking with the torque -gamma_n K (omega_B - omega_A) on B; a single point
  /// at the centroid would leave rocking about it undamped.
  Mat3 rocking = Mat3::Zero();
  /// For a face or edge contact with depth weighting: the mean depth over the projected
  /// intersection of the two features (m), which the normal spring uses, so that force and
  /// torque are those of a thin elastic layer (conservative). Negative: use `overlap`.
  double springDepth = -1.0;
  /// The crowned contact's dD/dd (<= 1): how much its depth D changes per unit of the
  /// surfaces' depth at its point. 1 but for overlaps beyond the crown's reference depth,
  /// where the crown deepens with D so that rocking stays as stiff as the step resolves
  /// (docs/method.md); the spring force is kn D times it, the gradient of kn D^2 / 2.
  double springScale = 1.0;
  /// The crowned contact's spring acts along n + springTilt, the normal of the crowned
  /// surfaces at its point (springTilt in the contact plane, of the size of the crown's
  /// slope there): the gradient of its depth, so that the spring derives from its potential
  /// (docs/method.md). Zero for the other methods.
  Vec3 springTilt = Vec3::Zero();
  /// Where the spring's line of action passes (m along the normal from `point`): through the
  /// core surface point of the body whose face the normal is not (the depth's gradient over
  /// that body's turns has its lever there). With springTilt it moves the spring's moment
  /// by springArm n x (its force); zero for the other methods and for walls.
  double springArm = 0.0;
  /// The crowned contact's rocking radius (m): its point rolls this far per radian of the
  /// bodies' relative tilt, so that its rocking stiffness is F_n rockingRadius; the rocking
  /// dashpot damps that mode at the normal one's damping ratio. Zero for the other methods,
  /// whose rocking dashpot is the normal dashpot spread over the area.
  double rockingRadius = 0.0;
  /// The closest features of the cores, when both are polytopes apart and a check holds.
  KeptAxis kept;
  /// Apart beyond reach: the gap (m) this step proved, along `normal` or between the
  /// bounding spheres. The answer cannot change before the bodies' points have moved this
  /// far in all (the world then skips the pair; ContactRecord::clearance); 0 for every
  /// other answer.
  double apartBy = 0.0;
  /// In: where the feature search starts; out: the support vertices it found.
  SupportHint support;
};

/// What touches, by the two support features: face on face, edge on face, edge across
/// edge, or a point (a vertex, or a curved surface) on anything.
enum class ContactType : std::uint8_t { FaceFace, EdgeFace, EdgeEdge, Point };

inline ContactType contactType(const ContactGeometry& g) {
  const int faces = (g.featureA == FeatureKind::Face) + (g.featureB == FeatureKind::Face);
  const int edges = (g.featureA == FeatureKind::Segment) + (g.featureB == FeatureKind::Segment);
  if (faces == 2) return ContactType::FaceFace;
  if (faces == 1 && edges == 1) return ContactType::EdgeFace;
  if (edges == 2) return ContactType::EdgeEdge;
  return ContactType::Point;
}

/// "face_face", "edge_face", "edge_edge", "point": the names in reports and packing files.
inline const char* contactTypeName(ContactType t) {
  switch (t) {
    case ContactType::FaceFace: return "face_face";
    case ContactType::EdgeFace: return "edge_face";
    case ContactType::EdgeEdge: return "edge_edge";
    case ContactType::Point: return "point";
  }
  return "point";
}

/// A pair in the contact store, keyed by (a, b) with a < b. Walls use b = kWallBase + wall,
/// a mesh wall's features kMeshFeatureBase + feature.
/// The store holds touching pairs and pairs within a step's travel of touching.
struct ContactRecord {
  std::int64_t key = 0;        ///< (a << 32) | b, sorts like (a, b)
  ParticleId a = 0;
  std::int32_t b = 0;
  ContactGeometry geometry;
  Vec3 tangentialSpring = Vec3::Zero();  ///< accumulated tangential displacement (m)
  Vec3 rollingSpring = Vec3::Zero();     ///< rolling-resistance torque on A (N m)
  /// A face or edge contact's twisting spring: its torque on A about the normal (N m).
  double twistingSpring = 0.0;
  Vec3 lastNormal = Vec3::Zero();        ///< warm start for the next narrow phase
  /// Apart: not tested again while its bodies' travel counters sum below this, less the
  /// reach (m); 0: tested next step (ContactExtras::clearance).
  double clearance = 0.0;
  Vec3 force = Vec3::Zero();             ///< force on B (on A it is -force), world (N)
  Vec3 torqueA = Vec3::Zero();           ///< torque on A about its centre (N m)
  Vec3 torqueB = Vec3::Zero();           ///< torque on B about its centre (N m)
  bool active = false;    ///< within reach: the force stage acts on it
  bool touching = false;  ///< overlap > 0; otherwise a pair within the dashpot's reach
};

/// Where a contact's field is written besides the checkpoint, which keeps every field.
enum ContactFieldUse : unsigned { kInCheckpoint = 1u, kInPacking = 2u, kInFrames = 4u };

/// A field's uses as a type, so that a walker can test them with `if constexpr`.
template <unsigned U>
using ContactFieldUses = std::integral_constant<unsigned, U>;

/// Every field of a ContactRecord, once, in the checkpoint's order: f(name, field, uses),
/// `name` being the packing file's key and the ParaView array's, `uses` a ContactFieldUses.
/// A field added here is saved by the checkpoint, and, as its uses say, written and read
/// back by the packing file and written to the contact frames.
template <class Record, class F>
void forEachContactField(Record& c, F&& f) {
  auto& g = c.geometry;
  constexpr ContactFieldUses<kInCheckpoint> kept;
  constexpr ContactFieldUses<kInCheckpoint | kInPacking> packed;
  constexpr ContactFieldUses<kInCheckpoint | kInPacking | kInFrames> shown;
  f("key", c.key, kept);
  f("a", c.a, kept);
  f("b", c.b, kept);
  f("normal", g.normal, packed);
  f("overlap", g.overlap, shown);
  f("point", g.point, packed);
  f("feature_a", g.featureA, kept);
  f("feature_b", g.featureB, kept);
  f("centroid_fallback", g.centroidFallback, kept);
  f("rocking", g.rocking, kept);
  f("spring_depth", g.springDepth, kept);
  f("spring_scale", g.springScale, kept);
  f("spring_tilt", g.springTilt, kept);
  f("spring_arm", g.springArm, kept);
  f("rocking_radius", g.rockingRadius, kept);
  f("kept_axis", g.kept.kind, kept);
  f("kept_a", g.kept.a, kept);
  f("kept_b", g.kept.b, kept);
  f("support_a", g.support.a, kept);
  f("support_b", g.support.b, kept);
  f("tangential_spring", c.tangentialSpring, packed);
  f("rolling_spring", c.rollingSpring, packed);
  f("twisting_spring", c.twistingSpring, packed);
  f("last_normal", c.lastNormal, kept);
  f("clearance", c.clearance, kept);
  f("force", c.force, shown);
  f("torque_a", c.torqueA, kept);
  f("torque_b", c.torqueB, kept);
  f("active", c.active, kept);
  f("touching", c.touching, kept);
}

inline constexpr std::int32_t kWallBase = 1 << 30;
inline bool isWall(std::int32_t b) { return b >= kWallBase; }
/// A mesh wall's feature (a patch, an edge, a vertex) is a body of its own: b =
/// kMeshFeatureBase + its number among the features of all the scene's mesh walls, in their
/// order. The analytic walls (the vessel's, the planes) number below 2^20.
inline constexpr std::int32_t kMeshFeatureBase = kWallBase + (1 << 20);
inline bool isMeshFeature(std::int32_t b) { return b >= kMeshFeatureBase; }

inline std::int64_t contactKey(std::int32_t a, std::int32_t b) {
  return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace cdem
