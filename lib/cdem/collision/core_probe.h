#pragma once
// A window onto the cores the narrow phase hands to Bullet, for tests: the Bullet shape is built
// by the same code as the narrow phase's and queried through the paths GJK and EPA use.
#include "cdem/common.h"
#include "cdem/geometry/shape.h"

namespace cdem::collision {

struct CoreProbe {
  Vec3 support = Vec3::Zero();            ///< support without margin (GJK's path), m
  Vec3 supportWithMargin = Vec3::Zero();  ///< support with margin (EPA's path), m
  double margin = 0.0;                    ///< Bullet's margin, m
  double coreRadius = 0.0;                ///< the radius the narrow phase adds to GJK's distance, m
  bool customType = false;                ///< Bullet sees CUSTOM_CONVEX_SHAPE_TYPE
};

/// Builds the Bullet core of `shape` at `lengthScale` (m) and queries it in `direction`
/// (principal frame, nonzero); lengths are converted back to metres.
CoreProbe probeBulletCore(const geometry::Shape& shape, double lengthScale, const Vec3& direction);

}  // namespace cdem::collision
