// A small pour into the vessel, from the scene file that the app runs too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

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

  // At rest means it stays at rest. Over 10 000 more steps (18 ms) the kinetic energy never
  // rises above its settling threshold and ends below where it was, no grain's centre moves
  // by a tenth of its size, and the contacts do no work on the bed: the energy ledger's
  // residual moves by less than 1 % of what the contacts dissipate meanwhile (measured
  // 3e-4 of it; the energy lost is 1e-8 J against a potential energy of 2e-4 J).
  const Particles& p = w.particles();
  const double g = scene.gravity.norm();
  double mgd = 0;
  for (std::size_t i = 0; i < p.size(); ++i) mgd += p.mass[i] * g * w.shapes()[p.shape[i]].equivalentDiameter;
  const double settledEnergy = w.kineticEnergy();
  const EnergyLedger before = w.energy();
  const std::vector<Vec3> settledAt = p.position;
  double highest = 0;
  for (int k = 0; k < 10000; ++k) {
    w.step();
    highest = std::max(highest, w.kineticEnergy());
  }
  EXPECT_LT(highest, scene.settleEnergyRatio * mgd);
  EXPECT_LT(w.kineticEnergy(), settledEnergy) << "the kinetic energy of a bed at rest decays";
  for (std::size_t i = 0; i < p.size(); ++i)
    EXPECT_LT((p.position[i] - settledAt[i]).norm(), 0.1 * w.shapes()[p.shape[i]].equivalentDiameter) << i;
  const EnergyLedger after = w.energy();
  const double lost = after.dissipated() - before.dissipated();
  EXPECT_GT(lost, 0.0);
  EXPECT_LT(std::abs(after.residual - before.residual), 0.01 * lost);
  EXPECT_LE(after.potential, before.potential + 0.01 * lost) << "nothing is lifted";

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
