#pragma once
// The exact sign of orient(a, b, c, d) = ((b - a) x (c - a)) . (d - a), for the hull.
#include "cdem/common.h"

namespace cdem::geometry::detail {

/// Sign of orient(a, b, c, d): > 0 when d lies on the side the normal (b-a) x (c-a) points
/// to, 0 when the four points are coplanar, exactly.
int orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

}  // namespace cdem::geometry::detail
