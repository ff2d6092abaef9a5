// Insertion all at once, in batches and as a stream: counts over time, no overlaps at
// placement, exact number fractions, free flight of a late particle, reproducibility.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <vector>

#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"

#include "support/helpers.h"

namespace cdem {
namespace {

using namespace cdem::test;

std::string scene(const std::string& timing, int count = 60) {
  return R"(
[simulation]
time_step_fraction = 0.025
end_time = 1.0
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "glass"]
collision_time = 1e-4
restitution = 0.3
[[interaction]]
materials = ["glass", "steel"]
collision_time = 1e-4
restitution = 0.3
[[shape]]
name = "ball"
type = "sphere"
radius = 0.002
[[shape]]
name = "cube"
type = "cuboid"
edges = [0.003, 0.003, 0.003]
[vessel]
radius = 0.02
height = 0.2
material = "steel"
[[insertion]]
count = )" + std::to_string(count) + R"(
shapes = { ball = 0.5, cube = 0.5 }
material = "glass"
region = { radius = 0.018, z_min = 0.1, z_max = 0.16 }
seed = 7
)" + timing;
}

/// Smallest gap between bounding spheres of particles [from, n) and all others.
double smallestGap(const Particles& p, std::size_t from) {
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = from; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j)
      if (j != i)
        gap = std::min(gap, (p.position[i] - p.position[j]).norm() - p.boundingRadius[i] -
                                p.boundingRadius[j]);
  return gap;
}

TEST(Insertion, BatchesArriveOnScheduleWithoutOverlap) {
  World w(io::parseScene(scene("mode = \"batches\"\nbatches = 3\ninterval = 0.05\n"), "batches"));
  // The first batch is placed at the start; the others at 0.05 s and 0.10 s.
  EXPECT_EQ(w.particles().size(), 20u);
  EXPECT_EQ(w.pendingInsertions(), 40u);
  EXPECT_GT(smallestGap(w.particles(), 0), 0.0);
  std::map<double, std::size_t> seen;
  std::size_t before = w.particles().size();
  while (w.time() < 0.12) {
    w.step();
    if (w.particles().size() != before) {
      seen[std::round(w.time() / 0.01) * 0.01] = w.particles().size();
      EXPECT_GT(smallestGap(w.particles(), before), 0.0) << "a new particle overlaps at t = " << w.time();
      before = w.particles().size();
    }
  }
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen.begin()->second, 40u);
  EXPECT_NEAR(seen.begin()->first, 0.05, 1e-9);
  EXPECT_EQ(seen.rbegin()->second, 60u);
  EXPECT_NEAR(seen.rbegin()->first, 0.10, 1e-9);
  EXPECT_EQ(w.pendingInsertions(), 0u);
  // Number fractions are exact over the whole insertion.
  std::map<ShapeId, int> byShape;
  for (ShapeId s : w.particles().shape) ++byShape[s];
  EXPECT_EQ(byShape[0], 30);
  EXPECT_EQ(byShape[1], 30);
}

TEST(Insertion, StreamFollowsItsRate) {
  // 400 particles/s in groups every 0.01 s: 4 per placement, the first at t = 0.
  World w(io::parseScene(scene("mode = \"stream\"\nrate = 400.0\ninterval = 0.01\n"), "stream"));
  while (w.time() < 0.1 - 0.5 * w.timeStep()) w.step();
  // Placements ran at 0, 0.01, ..., 0.09 (ten of them), and the one at 0.10 comes with the
  // next step.
  EXPECT_EQ(w.particles().size(), 40u);
  w.step();
  EXPECT_EQ(w.particles().size(), 44u);
  while (w.pendingInsertions() > 0 && w.time() < 0.5) w.step();
  EXPECT_EQ(w.particles().size(), 60u);
  EXPECT_NEAR(w.time(), 0.14, 2 * w.timeStep()) << "the last group of a 60-particle stream";
}

TEST(Insertion, LateParticleIsInExactFreeFlight) {
  World w(io::parseScene(
      scene("mode = \"batches\"\nbatches = 2\ninterval = 0.05\nstart_time = 0.02\n", 2), "late"));
  EXPECT_EQ(w.particles().size(), 0u);
  while (w.particles().size() < 2) w.step();
  const double t0 = w.time() - w.timeStep();  // placed at the start of the last step
  const std::size_t i = 1;
  const double z0 = w.particles().position[i].z();
  // z0 is after one step of fall from the placed height zp: z0 = zp - g dt^2 / 2 exactly for
  // a leapfrog started from rest at its weight; so zp = z0 + g dt^2 / 2.
  const double g = 9.81, dt = w.timeStep();
  const double zp = z0 + 0.5 * g * dt * dt;
  for (int k = 0; k < 2000; ++k) w.step();
  const double t = w.time() - t0;
  EXPECT_NEAR(w.particles().position[i].z(), zp - 0.5 * g * t * t, 1e-12);
  EXPECT_NEAR(w.particles().velocity[i].z(), -g * t, 1e-12);
}

TEST(Insertion, NotSettledWhileParticlesAreStillToCome) {
  const std::string timing = "mode = \"batches\"\nbatches = 2\ninterval = 0.3\n";
  World w(io::parseScene(scene(timing, 2) + "[settle]\nenergy_ratio = 1e3\nspeed_ratio = 1e3\n",
                         "settle"));
  // The criterion holds trivially (huge ratios), but half the particles are still to come.
  w.step();
  EXPECT_FALSE(w.settled());
  while (w.time() < 0.31) w.step();
  EXPECT_TRUE(w.settled());
}

TEST(Insertion, SameSeedSamePlacementsAndAFullRegionDefers) {
  const std::string timing = "mode = \"batches\"\nbatches = 3\ninterval = 0.02\n";
  World a(io::parseScene(scene(timing), "a")), b(io::parseScene(scene(timing), "b"));
  while (a.time() < 0.05) {
    a.step();
    b.step();
  }
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    ASSERT_EQ(a.particles().position[i], b.particles().position[i]);
  // Two batches of 300, each filling 20% of the region with bounding spheres: 1 ms after the
  // first the region still holds it, so the second is due but cannot all fit (40% together,
  // beyond the 38% at which random placement jams). It places what fits and leaves the rest
  // for later instead of stopping the run (by the schedule alone all 600 would be in), and
  // all arrive in the end.
  World c(io::parseScene(scene("mode = \"batches\"\nbatches = 2\ninterval = 0.001\n", 600), "c"));
  const std::size_t first = c.particles().size();
  while (c.time() < 0.002) c.step();
  std::printf("first %zu, at 2 ms %zu placed, %zu pending\n", first, c.particles().size(), c.pendingInsertions());
  EXPECT_GT(c.pendingInsertions(), 0u);
  EXPECT_GT(c.particles().size(), first) << "the second batch places what fits";
  while (c.pendingInsertions() > 0 && c.time() < 1.0) c.step();
  EXPECT_EQ(c.particles().size(), 600u);
}

TEST(Insertion, TimingKeysAreChecked) {
  auto expectInputError = [](const std::function<void()>& f, const std::vector<std::string>& texts) {
    for (const std::string& t : texts) test::expectThrowsWith(f, t);
  };
  expectInputError([&] { io::parseScene(scene("mode = \"batches\"\ninterval = 0.1\n"), "s.toml"); },
                   {"insertion[0]", "missing required key 'batches'"});
  expectInputError([&] { io::parseScene(scene("rate = 10.0\n"), "s.toml"); },
                   {"insertion[0].rate", "only mode = \"stream\" uses rate"});
  expectInputError([&] { io::parseScene(scene("interval = 0.1\n"), "s.toml"); },
                   {"insertion[0].interval", "mode = \"batches\" or \"stream\""});
  expectInputError([&] { io::parseScene(scene("mode = \"trickle\"\n"), "s.toml"); },
                   {"insertion[0].mode", "valid: all, batches, stream"});
  expectInputError([&] { io::parseScene(scene("mode = \"stream\"\nrate = -1.0\n"), "s.toml"); },
                   {"insertion[0].rate", "> 0"});
  // The fill check applies per placement: 600 at once is too many for this region, in
  // batches of 100 it is not.
  expectInputError([&] { io::parseScene(scene("", 600), "s.toml"); },
                   {"insertion[0].count", "region larger"});
  EXPECT_NO_THROW(io::parseScene(scene("mode = \"batches\"\nbatches = 6\ninterval = 0.1\n", 600), "s.toml"));
}

}  // namespace
}  // namespace cdem
