#pragma once
// `cdem validate-detection`: the narrow phase against exact answers and against Bullet's
// own pipeline, over seeded random poses near contact, per pair type.
#include <cstdint>
#include <string>
#include <vector>

#include "cdem/geometry/shape.h"

namespace cdem::collision {

struct ValidationOptions {
  int samples = 200;          ///< poses per pair type
  std::uint64_t seed = 1;
  /// Target overlaps are drawn uniformly in [overlapMin, overlapMax] x particle size, so
  /// that both touching and separated poses, and with the default 1% rounding both
  /// separated and overlapping cores, are sampled.
  double overlapMin = -0.01;
  double overlapMax = 0.03;
};

/// Agreement of the narrow phase with one reference, for one pair type.
struct ValidationRow {
  std::string pair;       ///< e.g. "cuboid-tetrahedron", "sphere-plane"
  std::string reference;  ///< "exact" or "bullet"
  int samples = 0;        ///< poses drawn
  int compared = 0;       ///< poses where the reference had an answer
  int overlapDisagree = 0;  ///< touching according to one side only
  int touchingBoth = 0;
  /// |depth - reference depth| / particle size, and the normal's angle (degrees), over
  /// the poses where both sides report a contact.
  double depthErrorMedian = 0, depthErrorP99 = 0, depthErrorMax = 0;
  double angleMedianDeg = 0, angleP99Deg = 0, angleMaxDeg = 0;
  /// |contact point - reference point| / particle size, where the reference defines a
  /// point: the midpoint of the two surfaces' closest points when the cores are apart
  /// (exact), the deepest manifold point (Bullet). Face contacts have no unique point, so
  /// large values there are expected until the face-centroid point is in.
  int pointsCompared = 0;
  double pointErrorMedian = 0, pointErrorP99 = 0;
  // The narrow phase's own counters over these poses.
  std::int64_t gjkRejected = 0, epaFallbacks = 0, epaCorrected = 0, failures = 0;
};

/// Every pair of `shapes` (each with each, including itself) and each shape against a
/// plane and the inside of a cylinder of radius 5 sizes. Shapes must be centred and
/// principal (as geometry::make* builds them).
std::vector<ValidationRow> validateDetection(const std::vector<geometry::Shape>& shapes,
                                             const ValidationOptions& options);

/// The rows as CSV, with a header line.
std::string validationCsv(const std::vector<ValidationRow>& rows);

/// The shape set of the validation: one of each kind the library offers.
std::vector<geometry::Shape> validationShapes(double size);

}  // namespace cdem::collision
