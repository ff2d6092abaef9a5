// The brute-force twin of skipping pairs apart (ContactPointOptions::skipApart): the same
// beds run with every candidate pair and every wall near a grain tested every step give the
// same bits, step for step, and the pairs skipped are exactly the tests the twin made and
// the skipping run did not.
#include <gtest/gtest.h>

#include <string>

#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

struct Bed {
  const char* scene;     // in data/scenes/tests
  std::uint64_t seed;    // each insertion's seed, for a bed of its own
  double endTime;        // s: landing and the first collisions of the pile
  double minSkipped;     // the share of pair tests skipped, at least: the twin is not vacuous
};

SceneDef bedScene(const Bed& bed, bool skip) {
  SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/" + bed.scene);
  for (InsertionDef& in : scene.insertions) in.seed = bed.seed;
  scene.contactPoint.skipApart = skip;
  return scene;
}

class SkipApartTwin : public ::testing::TestWithParam<Bed> {};

TEST_P(SkipApartTwin, SameBitsAsTestingEveryPairEveryStep) {
  const Bed& bed = GetParam();
  World skipping(bedScene(bed, true)), twin(bedScene(bed, false));
  // Compared every 100 steps: a pair skipped wrongly changes a force, and the hash at once.
  std::int64_t compared = 0;
  while (twin.time() < bed.endTime) {
    skipping.step();
    twin.step();
    if (twin.stepCount() % 100 != 0) continue;
    ASSERT_EQ(skipping.particles().stateHash(), twin.particles().stateHash())
        << bed.scene << " seed " << bed.seed << ": the bits part at step " << twin.stepCount();
    ++compared;
  }
  ASSERT_EQ(skipping.particles().stateHash(), twin.particles().stateHash());
  EXPECT_GT(compared, 100);
  const NarrowPhaseStats& s = skipping.narrowPhaseStats();
  const NarrowPhaseStats& t = twin.narrowPhaseStats();
  EXPECT_EQ(t.pairsSkipped, 0);
  EXPECT_EQ(t.wallsSkipped, 0);
  EXPECT_GT(s.wallsSkipped, 0) << "grains near the vessel, apart from it, are skipped too";
  // The same candidates each step: what one tested the other tested or skipped.
  EXPECT_EQ(s.pairsTested + s.pairsSkipped, t.pairsTested);
  EXPECT_EQ(s.gjkCalls, t.gjkCalls) << "a skipped pair is one the twin answers without GJK";
  EXPECT_EQ(s.epaFallbacks, t.epaFallbacks);
  const double share = static_cast<double>(s.pairsSkipped) / static_cast<double>(t.pairsTested);
  std::printf("%s seed %llu: %.1f %% of %lld pair tests skipped, %lld wall pairs\n", bed.scene,
              static_cast<unsigned long long>(bed.seed), 100 * share, static_cast<long long>(t.pairsTested),
              static_cast<long long>(s.wallsSkipped));
  EXPECT_GT(share, bed.minSkipped);
  // The twin answers a pair that would be skipped by its bounding spheres or its axis,
  // never by its kept features: those tests are the same in both.
  EXPECT_EQ(s.keptAxisAnswers, t.keptAxisAnswers);
  EXPECT_LT(s.axisRejections, t.axisRejections);
}

// Spheres with cubes and tetrahedra; polytopes with sand and prisms; every shape type with
// curved cores (ellipsoids, cylinders), meshes and woodchips. A sphere bed has nothing to
// skip: two spheres, and a sphere and a wall, are apart exactly when their bounding spheres
// are. The shares are about half of those measured (48 to 67 %), so that a bed of its own
// seed passes.
INSTANTIATE_TEST_SUITE_P(RandomBeds, SkipApartTwin,
                         ::testing::Values(Bed{"small_pour.toml", 7, 0.1, 0.25}, Bed{"small_pour.toml", 11, 0.1, 0.25},
                                           Bed{"coherent_pour.toml", 7, 0.2, 0.25},
                                           Bed{"coherent_pour.toml", 23, 0.2, 0.25},
                                           Bed{"all_shapes.toml", 5, 0.12, 0.25},
                                           Bed{"all_shapes.toml", 9, 0.12, 0.25}),
                         [](const ::testing::TestParamInfo<Bed>& p) {
                           std::string name = p.param.scene;
                           name = name.substr(0, name.find('.'));
                           std::string out;
                           for (char c : name)
                             if (c != '_') out += c;
                           return out + "Seed" + std::to_string(p.param.seed);
                         });

}  // namespace
}  // namespace cdem
