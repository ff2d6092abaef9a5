// A pour deep enough for a core (data/scenes/tests/core_pour.toml: 400 spheres, vessel 8 d
// wide, inserted in two batches): it settles, its core solid fraction is that of a random
// sphere packing, its radial profile oscillates as packed beds do, and the saved packing
// reads back as the same state.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "cdem/analysis/packing.h"
#include "cdem/io/packing_file.h"
#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

const std::string kScene = std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/core_pour.toml";

/// Largest (sign +1) or smallest (-1) profile value with x in [lo, hi], and its x.
std::pair<double, double> extreme(const analysis::Profile& p, double lo, double hi, int sign) {
  std::pair<double, double> best{0.0, sign > 0 ? -1.0 : 2.0};
  for (std::size_t i = 0; i < p.x.size(); ++i)
    if (p.x[i] >= lo && p.x[i] <= hi && sign * p.solidFraction[i] > sign * best.second)
      best = {p.x[i], p.solidFraction[i]};
  return best;
}

void expectRandomCoreAndWallOscillation(const World& world) {
  const analysis::PackingAnalysis a = analysis::analyzePacking(world);
  ASSERT_FALSE(std::isnan(a.coreSolidFraction)) << "the bed is too small for a core";
  // Poured frictional spheres lie between random loose packing (0.55, Onoda & Liniger 1990)
  // and random close packing (0.64); the sampling error is 0.0016.
  EXPECT_GT(a.coreSolidFraction, 0.55);
  EXPECT_LT(a.coreSolidFraction, 0.64);
  EXPECT_LT(a.coreStandardError, 0.002);
  // The wall and the free surface are looser than the core.
  EXPECT_LT(a.overallSolidFraction, a.coreSolidFraction - 0.03);
  // A stable frictional packing needs between 4 (mu -> infinity) and 6 (mu = 0) contacts
  // per sphere in the bulk; the free surface and the wall, where spheres have fewer
  // sphere neighbours, pull the mean below the bulk value.
  EXPECT_GT(a.meanCoordination, 3.5);
  EXPECT_LT(a.meanCoordination, 6.0);
  EXPECT_GT(a.wallContactsPerParticle, 0.2);
  EXPECT_EQ(a.contactTypes.faceFace + a.contactTypes.edgeFace + a.contactTypes.edgeEdge, 0)
      << "spheres touch at points only";

  // The wall orders the first layers (Benenati & Brosilow 1962, Mueller 1992): the solid
  // fraction is near 0 at the wall, peaks at half a diameter (the layer of centres against
  // it), dips near one diameter and peaks again near 1.5 d, with a period of about 1 d.
  EXPECT_LT(a.radial.solidFraction.front(), 0.25);
  const auto [x1, peak1] = extreme(a.radial, 0.3, 0.8, +1);
  const auto [xMin, dip] = extreme(a.radial, 0.7, 1.3, -1);
  const auto [x2, peak2] = extreme(a.radial, 1.2, 1.8, +1);
  EXPECT_NEAR(x1, 0.5, 0.15);
  EXPECT_NEAR(xMin, 1.0, 0.2);
  EXPECT_NEAR(x2 - x1, 0.95, 0.2) << "period of the oscillation, in diameters";
  EXPECT_GT(peak1, a.coreSolidFraction + 0.05);
  EXPECT_LT(dip, a.coreSolidFraction - 0.1);
  EXPECT_LT(peak2, peak1) << "the oscillation is damped away from the wall";
}

void expectSavedPackingReadsBack(const World& world) {
  const std::string dir = ::testing::TempDir() + "/cdem_core_pour";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/packing.toml";
  io::writePacking(world, kScene, path, io::PackingMeta{"settled"});
  const SceneDef again = io::loadScene(path);
  EXPECT_TRUE(again.packing.present);
  EXPECT_TRUE(again.insertions.empty());
  EXPECT_DOUBLE_EQ(again.packing.time, world.time());
  const World w(again);
  const Particles& p = world.particles();
  const Particles& q = w.particles();
  ASSERT_EQ(q.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Written in shortest round-trip form: the same bits.
    ASSERT_EQ(q.position[i], p.position[i]) << "particle " << i;
    // Read back as a unit quaternion: the integrator's drift from unit length (up to ~1e-12
    // after 1e5 steps) is normalised away, to within rounding.
    ASSERT_LT((q.orientation[i].coeffs() - p.orientation[i].normalized().coeffs()).norm(), 1e-15)
        << "particle " << i;
    ASSERT_EQ(q.velocity[i], p.velocity[i]) << "particle " << i;
    ASSERT_EQ(q.shape[i], p.shape[i]);
    ASSERT_EQ(q.mass[i], p.mass[i]);
  }
  // The same contacts, and the file holds each one's force and springs bit for bit (the
  // world's use of them is tested on a single contact in packing_file_test).
  const auto& c0 = world.contacts();
  const auto& c1 = w.contacts();
  ASSERT_EQ(c1.size(), c0.size());
  ASSERT_EQ(again.packing.contacts.size(), c0.size());
  for (std::size_t k = 0; k < c0.size(); ++k) {
    ASSERT_EQ(c1[k].key, c0[k].key);
    const ContactRecord& saved = again.packing.contacts[k];
    ASSERT_EQ(contactKey(saved.a, saved.b), c0[k].key);
    ASSERT_EQ(saved.force, c0[k].force);
    ASSERT_EQ(saved.tangentialSpring, c0[k].tangentialSpring);
    ASSERT_EQ(saved.rollingSpring, c0[k].rollingSpring);
    ASSERT_EQ(saved.geometry.overlap, c0[k].geometry.overlap);
  }
  // The packing file's analysis is the run's.
  const analysis::PackingAnalysis a0 = analysis::analyzePacking(world);
  const analysis::PackingAnalysis a1 = analysis::analyzePacking(w);
  EXPECT_EQ(a1.coordination, a0.coordination);
  EXPECT_EQ(a1.coreSolidFraction, a0.coreSolidFraction);
}

// One test, so that the pour (20 s) runs once for both checks.
TEST(CorePour, SettlesToARandomCoreWithWallLayersAndSavesThePacking) {
  const SceneDef scene = io::loadScene(kScene);
  World world(scene);
  while (!world.settled() && world.time() < scene.endTime) world.step();
  ASSERT_TRUE(world.settled()) << "not settled by t = " << world.time() << " s";
  EXPECT_EQ(world.particles().size(), 400u);
  EXPECT_EQ(world.pendingInsertions(), 0u);
  {
    SCOPED_TRACE("the packing");
    expectRandomCoreAndWallOscillation(world);
  }
  {
    SCOPED_TRACE("the saved packing");
    expectSavedPackingReadsBack(world);
  }
}

}  // namespace
}  // namespace cdem
