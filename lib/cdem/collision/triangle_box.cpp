#include "cdem/collision/triangle_box.h"

#include <algorithm>

namespace cdem::collision {

bool triangleMeetsBox(const Vec3& a, const Vec3& b, const Vec3& c, const Aabb& box) {
  const Vec3 centre = 0.5 * (box.lo + box.hi), half = 0.5 * (box.hi - box.lo);
  const Vec3 p[3] = {a - centre, b - centre, c - centre};
  // Separated along `axis` when the triangle's projection lies beyond the box's on either side.
  auto apart = [&](const Vec3& axis) {
    const double s0 = axis.dot(p[0]), s1 = axis.dot(p[1]), s2 = axis.dot(p[2]);
    const double r = half.dot(axis.cwiseAbs());
    return std::min({s0, s1, s2}) > r || std::max({s0, s1, s2}) < -r;
  };
  for (int k = 0; k < 3; ++k)
    if (apart(Vec3::Unit(k))) return false;
  const Vec3 edges[3] = {p[1] - p[0], p[2] - p[1], p[0] - p[2]};
  if (apart(edges[0].cross(edges[1]))) return false;
  for (const Vec3& e : edges)
    for (int k = 0; k < 3; ++k)
      if (apart(Vec3::Unit(k).cross(e))) return false;
  return true;
}

}  // namespace cdem::collision
