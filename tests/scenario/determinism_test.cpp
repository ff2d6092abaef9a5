// The same scene gives the same bits, run after run and with 1 or 2 threads.
#include <gtest/gtest.h>

#include <cstring>

#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

/// FNV-1a over the raw bytes of the hot state.
std::uint64_t stateHash(const Particles& p) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    mix(p.position[i].data(), sizeof(double) * 3);
    mix(p.velocity[i].data(), sizeof(double) * 3);
    mix(p.orientation[i].coeffs().data(), sizeof(double) * 4);
    mix(p.omegaBody[i].data(), sizeof(double) * 3);
  }
  return h;
}

std::uint64_t runHash(int threads) {
  SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/small_pour.toml");
  World w(scene);
  w.setThreads(threads);
  // Long enough for the grains to land and pile up (about 0.1 s).
  while (w.time() < 0.12) w.step();
  EXPECT_GT(w.contacts().size(), 50u) << "the sample should have many contacts";
  return stateHash(w.particles());
}

TEST(Determinism, SameBitsForOneAndTwoThreadsAndRepeatedRuns) {
  const std::uint64_t one = runHash(1);
  EXPECT_EQ(one, runHash(2));
  EXPECT_EQ(one, runHash(1));
}

}  // namespace
}  // namespace cdem
