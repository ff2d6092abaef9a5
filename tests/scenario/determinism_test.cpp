// The same scene gives the same bits, run after run and with 1 or 2 threads.
#include <gtest/gtest.h>

#include <cstring>

#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

std::uint64_t runHash(int threads) {
  SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/small_pour.toml");
  World w(scene);
  w.setThreads(threads);
  // Long enough for the grains to land and pile up (about 0.1 s).
  while (w.time() < 0.12) w.step();
  EXPECT_GT(w.contacts().size(), 50u) << "the sample should have many contacts";
  return w.particles().stateHash();
}

TEST(Determinism, SameBitsForOneAndTwoThreadsAndRepeatedRuns) {
  const std::uint64_t one = runHash(1);
  EXPECT_EQ(one, runHash(2));
  EXPECT_EQ(one, runHash(1));
}

}  // namespace
}  // namespace cdem
