// `cdem validate-detection` in small: the narrow phase against exact answers and Bullet.
#include <gtest/gtest.h>

#include "cdem/validation/validation.h"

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
      // With the cores apart the witness midpoint is the unique contact point.
      EXPECT_LT(r.pointErrorP99, 1e-6) << r.pair;
    } else {
      const bool curved = r.pair.find("ellipsoid") != std::string::npos ||
                          r.pair.find("cylinder") != std::string::npos;
      const bool sphereOrPlane = r.pair.find("sphere") != std::string::npos ||
                                 r.pair.find("plane") != std::string::npos;
      if (curved && r.pair.find("plane") == std::string::npos) {
        // Bullet's pair detector on curved cores stops at a relative tolerance (its GJK
        // accepts a distance once it improves by less than 1e-6 relative, squared): it
        // agrees on touching, and on depth to 1e-3 of the size.
        EXPECT_EQ(r.overlapDisagree, 0) << r.pair << " vs bullet";
        EXPECT_LT(r.depthErrorMax, 1e-3) << r.pair << " vs bullet";
      } else if (sphereOrPlane) {
        // Bullet handles margins correctly for spheres and planes: it agrees to rounding.
        // (Hull-hull pairs with polyhedral features ignore the margin: docs/validation.md.)
        EXPECT_EQ(r.overlapDisagree, 0) << r.pair << " vs bullet";
        EXPECT_LT(r.depthErrorMax, 1e-9) << r.pair << " vs bullet";
      }
    }
  }
  // Exact references exist for the pairs of sphere, cuboid, tetrahedron and hull (10), for
  // those four on the plane and the vessel wall (8), and for ellipsoid and cylinder on the
  // plane (2).
  EXPECT_EQ(exactRows, 20);
}

}  // namespace
}  // namespace cdem
