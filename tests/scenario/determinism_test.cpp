// The same scene gives the same bits, run after run and with 1 or 2 threads, and the bits
// of a pinned commit: a change that moves the physics shows here and is made on purpose.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>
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

// The state hash of the small pour at t = 0.12 s (about 100 grains, spheres and polyhedra
// with the crowned point, 64 776 steps). When the physics changes on purpose, the commit
// that changes it updates this value and says so; a refactoring must leave it as it is.
// The hash is of the IEEE bits, so it holds for any build that does not contract or
// reorder floating-point operations (the project builds with -ffp-contract=off).
constexpr std::uint64_t kPinnedSmallPourHash = 0xb5faad728e79f530;

TEST(Determinism, TheSmallPourKeepsItsPinnedBits) {
  const std::uint64_t hash = runHash(1);
  std::printf("small pour state hash at t = 0.12 s: 0x%016" PRIx64 "\n", hash);
  EXPECT_EQ(hash, kPinnedSmallPourHash) << "the physics changed: if on purpose, update the pinned value";
}

}  // namespace
}  // namespace cdem
