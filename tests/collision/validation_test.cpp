// `cdem validate-detection` in small: the narrow phase against exact answers and Bullet.
#include <gtest/gtest.h>

#include "cdem/collision/validation.h"

namespace cdem {
namespace {

TEST(Validation, NarrowPhaseAgreesWithExactAnswersAndWithBulletWhereBulletIsRight) {
  collision::ValidationOptions options;
  options.samples = 12;
  const auto rows = collision::validateDetection(collision::validationShapes(0.005), options);
  int exactRows = 0;
  for (const auto& r : rows) {
    if (r.compared == 0) continue;
    if (r.reference == "exact") {
      ++exactRows;
      // The exact references are first-principles distances and SAT depths: agreement is
      // to rounding (GJK's accuracy is 1e-12 of the scaled size), and normals to GJK's
      // normal accuracy at the smallest gaps (~1e-5 rad).
      EXPECT_EQ(r.overlapDisagree, 0) << r.pair;
      EXPECT_LT(r.depthErrorMax, 1e-9) << r.pair;
      EXPECT_LT(r.angleMaxDeg, 0.01) << r.pair;
      EXPECT_EQ(r.failures, 0) << r.pair;
    } else if (r.pair.find("sphere") != std::string::npos || r.pair.find("plane") != std::string::npos) {
      // Bullet handles margins correctly for spheres and planes: it must agree with us.
      // (Hull-hull pairs with polyhedral features ignore the margin; docs/validation.md.)
      if (r.pair.find("ellipsoid") != std::string::npos || r.pair.find("cylinder") != std::string::npos) continue;
      EXPECT_EQ(r.overlapDisagree, 0) << r.pair << " vs bullet";
      EXPECT_LT(r.depthErrorMax, 1e-9) << r.pair << " vs bullet";
    }
  }
  // Exact references exist for the pairs of sphere, cuboid, tetrahedron and hull (10) and
  // for those four on the plane and the vessel wall (8).
  EXPECT_EQ(exactRows, 18);
}

}  // namespace
}  // namespace cdem
