// The triangle-box test against its brute-force twin: the triangle clipped by the box's six
// planes leaves something exactly when they meet; for random triangles and boxes of every
// size and place, and for triangles that just touch a box or just miss it.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "cdem/collision/triangle_box.h"

namespace cdem::collision {
namespace {

// Whether anything of the triangle is left after cutting it by each face's plane.
bool clippedLeavesSomething(const Vec3& a, const Vec3& b, const Vec3& c, const Aabb& box) {
  std::vector<Vec3> polygon = {a, b, c};
  for (int axis = 0; axis < 3; ++axis)
    for (const int side : {-1, 1}) {
      const double bound = side < 0 ? box.lo[axis] : box.hi[axis];
      auto inside = [&](const Vec3& p) { return side * (p[axis] - bound) <= 0; };
      std::vector<Vec3> kept;
      for (std::size_t k = 0; k < polygon.size(); ++k) {
        const Vec3& p = polygon[k];
        const Vec3& q = polygon[(k + 1) % polygon.size()];
        if (inside(p)) kept.push_back(p);
        if (inside(p) != inside(q)) kept.push_back(p + (bound - p[axis]) / (q[axis] - p[axis]) * (q - p));
      }
      polygon = kept;
      if (polygon.empty()) return false;
    }
  return true;
}

TEST(TriangleBox, MeetsExactlyWhenClippingLeavesSomething) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> at(-1.0, 1.0), size(0.01, 1.0);
  int met = 0, missed = 0;
  for (int k = 0; k < 200000; ++k) {
    Aabb box;
    box.lo = Vec3(at(rng), at(rng), at(rng));
    box.hi = box.lo + Vec3(size(rng), size(rng), size(rng));
    // Triangles of every size, long thin ones included: those pass corners by.
    const double scale = k % 3 == 0 ? 0.1 : k % 3 == 1 ? 1.0 : 3.0;
    const Vec3 a = scale * Vec3(at(rng), at(rng), at(rng));
    const Vec3 b = a + scale * Vec3(at(rng), at(rng), at(rng));
    const Vec3 c = k % 5 == 0 ? Vec3(b + 0.01 * (b - a)) + 0.01 * Vec3(at(rng), at(rng), at(rng))
                              : Vec3(a + scale * Vec3(at(rng), at(rng), at(rng)));
    const bool expected = clippedLeavesSomething(a, b, c, box);
    ASSERT_EQ(triangleMeetsBox(a, b, c, box), expected) << "case " << k;
    (expected ? met : missed) += 1;
  }
  EXPECT_GT(met, 5000);
  EXPECT_GT(missed, 20000);
}

TEST(TriangleBox, TouchingMeetsAndJustMissingDoesNot) {
  const Aabb box{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  // A corner on a face, an edge along an edge, a face on a face.
  EXPECT_TRUE(triangleMeetsBox(Vec3(0.5, 0.5, 1), Vec3(0.5, 2, 3), Vec3(2, 0.5, 3), box));
  EXPECT_TRUE(triangleMeetsBox(Vec3(-1, 0, 1), Vec3(2, 0, 1), Vec3(0, -1, 2), box));
  EXPECT_TRUE(triangleMeetsBox(Vec3(-1, -1, 0), Vec3(3, -1, 0), Vec3(-1, 3, 0), box));
  // The plane x + y + z = d cuts the corner (1, 1, 1) off for d < 3 and passes it by for
  // d > 3; the triangle's own box holds the whole box either way.
  for (const double d : {3 - 1e-9, 3 + 1e-9})
    EXPECT_EQ(triangleMeetsBox(Vec3(d, 0, 0), Vec3(0, d, 0), Vec3(0, 0, d), box), d < 3) << d;
}

}  // namespace
}  // namespace cdem::collision
