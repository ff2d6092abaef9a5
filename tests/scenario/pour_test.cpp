// A small pour into the vessel, from the scene file that the app runs too.
#include <gtest/gtest.h>

#include <cmath>

#include "cdem/collision/narrow_phase.h"
#include "cdem/io/scene_file.h"
#include "cdem/random.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

const std::string kScene = std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/small_pour.toml";

TEST(Pour, SettlesAtRestInsideTheVesselWithSmallOverlaps) {
  const SceneDef scene = io::loadScene(kScene);
  ASSERT_TRUE(scene.vessel.present);
  World w(scene);
  ASSERT_GE(w.particles().size(), 90u);
  double worstOverlap = 0;
  while (!w.settled() && w.time() < scene.endTime) {
    w.step();
    // Overlaps once the grains have landed (after settle.min_time).
    if (w.time() >= scene.settleMinTime) worstOverlap = std::max(worstOverlap, w.maxOverlapRatio());
  }
  ASSERT_TRUE(w.settled()) << "not settled by t = " << w.time() << " s";

  // Kinetic energy below the threshold: the settling criterion, restated independently.
  const Particles& p = w.particles();
  const double g = scene.gravity.norm();
  double mgd = 0, vmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = w.shapes()[p.shape[i]].equivalentDiameter;
    mgd += p.mass[i] * g * d;
    vmax = std::max(vmax, p.velocity[i].norm() / std::sqrt(g * d));
  }
  EXPECT_LT(w.kineticEnergy(), scene.settleEnergyRatio * mgd);
  EXPECT_LT(vmax, scene.settleSpeedRatio);

  // Every particle inside the vessel: the surface points in 500 directions stay within the
  // bottom and the side, up to 1% of the particle size (the contact overlap).
  Random rng(1);
  std::vector<Vec3> dirs;
  for (int k = 0; k < 500; ++k) dirs.push_back(rng.rotation() * Vec3::UnitX());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& shape = w.shapes()[p.shape[i]];
    const collision::Pose pose{&shape, p.position[i], p.orientation[i]};
    const double tol = 0.01 * shape.equivalentDiameter;
    for (const Vec3& d : dirs) {
      const Vec3 s = collision::supportWorld(pose, d);
      ASSERT_GT(s.z(), -tol) << "particle " << i << " is below the bottom";
      ASSERT_LT(std::hypot(s.x(), s.y()), scene.vessel.radius + tol) << "particle " << i << " is through the wall";
    }
  }
  EXPECT_LT(worstOverlap, 0.01) << "largest overlap relative to the particle size, after landing";
}

}  // namespace
}  // namespace cdem
