// One run shared by the processes of an mpirun against the same run on one process: every
// process steps each bed twice, alone and shared with the others, and the two must keep the
// same bits (particles every few hundred steps; at the end the whole state: contacts with
// their springs and kept features, wall contacts, ledger and counters). ctest runs this
// program on 1 to 4 processes; on more processes than a bed has groups of particles, some
// processes own none.
#include <gtest/gtest.h>

#include <string>

#include "cdem/io/scene_file.h"
#include "cdem/parallel/mpi_communicator.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

struct Bed {
  const char* scene;   // in data/scenes/tests
  std::uint64_t seed;  // each insertion's seed
  double inContact;    // s: the grains have landed and collide
};

Model bedModel(const Bed& bed) {
  SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/" + bed.scene);
  for (InsertionDef& in : scene.insertions) in.seed = bed.seed;
  return compileModel(scene);
}

std::string where(const Bed& bed, const World& w) {
  const auto processes = parallel::launchedProcesses();
  return std::string(bed.scene) + " seed " + std::to_string(bed.seed) + " on " +
         std::to_string(processes ? processes->size() : 1) + " processes, step " + std::to_string(w.stepCount());
}

// Steps both `steps` times; the particles' bits compared every 100 steps.
void stepAlike(const Bed& bed, World& alone, World& shared, int steps) {
  for (int k = 1; k <= steps; ++k) {
    alone.step();
    shared.step();
    if (k % 100 != 0) continue;
    ASSERT_EQ(shared.particles().stateHash(), alone.particles().stateHash()) << where(bed, alone);
  }
}

// Everything the run's files hold, from the shared world's processes as from one.
void expectTheSameState(const Bed& bed, World& alone, World& shared) {
  shared.share();
  ASSERT_EQ(shared.particles().stateHash(), alone.particles().stateHash()) << where(bed, alone);
  EXPECT_EQ(shared.contacts().size(), alone.contacts().size());
  EXPECT_EQ(shared.touchingContacts(), alone.contacts().size());
  EXPECT_EQ(shared.storedPairs(), alone.storedPairs());
  EXPECT_EQ(shared.coordinationNumbers(), alone.coordinationNumbers());
  EXPECT_EQ(shared.narrowPhaseStats().pairsTested, alone.narrowPhaseStats().pairsTested);
  EXPECT_EQ(shared.energy().residual, alone.energy().residual);
  EXPECT_EQ(shared.maxOverlapRatio(), alone.maxOverlapRatio());
  // Contacts with their springs and kept features, wall contacts, ledger and counters.
  EXPECT_TRUE(shared.saveState() == alone.saveState()) << "the whole state, byte for byte: " << where(bed, alone);
}

class SharedRun : public ::testing::TestWithParam<Bed> {};

TEST_P(SharedRun, KeepsTheBitsOfOneProcessFromTheStart) {
  const Bed& bed = GetParam();
  World alone(bedModel(bed));
  World shared(bedModel(bed), parallel::launchedProcesses());
  // Each process here has one thread; the bits do not depend on the count.
  shared.setThreads(2);
  stepAlike(bed, alone, shared, 300);
  expectTheSameState(bed, alone, shared);
}

// From a checkpoint of one process, in contact, continued by all of them; then theirs
// continued by one. Both sides start from the checkpoint: a sphere bed's neighbour list is
// made afresh at a restart, and the count of pairs it tests with it.
TEST_P(SharedRun, KeepsTheBitsInContactAndRestartsAcrossCounts) {
  const Bed& bed = GetParam();
  World before(bedModel(bed));
  while (before.time() < bed.inContact) before.step();
  ASSERT_GT(before.contacts().size(), 40u) << "the bed is in contact: its forces are shared";
  const std::string midway = before.saveState();
  World alone(bedModel(bed));
  World shared(bedModel(bed), parallel::launchedProcesses());
  alone.restoreState(midway);
  shared.restoreState(midway);
  stepAlike(bed, alone, shared, 1500);
  expectTheSameState(bed, alone, shared);
  World again(bedModel(bed));
  again.restoreState(shared.saveState());
  for (int k = 0; k < 500; ++k) {
    alone.step();
    again.step();
  }
  EXPECT_EQ(again.particles().stateHash(), alone.particles().stateHash()) << where(bed, alone);
  EXPECT_EQ(again.energy().residual, alone.energy().residual) << where(bed, alone);
}

// Polyhedra with spheres (the tree's candidates, kept features, certificates); every shape
// type (curved cores, meshes, woodchips); spheres alone (the neighbour list) with rolling
// resistance; a vessel of triangles (its contacts found by every process alike). Each lands
// and collides within its end time.
INSTANTIATE_TEST_SUITE_P(Beds, SharedRun,
                         ::testing::Values(Bed{"small_pour.toml", 7, 0.1}, Bed{"all_shapes.toml", 5, 0.2},
                                           Bed{"sphere_pour.toml", 3, 0.2}, Bed{"cone_pour.toml", 3, 0.15}),
                         [](const ::testing::TestParamInfo<Bed>& p) {
                           std::string name = p.param.scene;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace cdem
