// The run loop that `cdem run`, `cdem bench` and the stability suites share: each way a
// run ends, and the step it ends at.
#include <gtest/gtest.h>

#include <string>

#include "cdem/io/scene_file.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

// A sphere of 2 mm resting on a plane (just touching), so that it settles at once.
SceneDef restingSphere(const std::string& settle) {
  return io::parseScene(R"(
[simulation]
time_step = 1e-5
end_time = 0.02
)" + settle + R"(
[[material]]
name = "glass"
density = 2500.0
[[interaction]]
materials = ["glass", "glass"]
collision_time = 1e-4
restitution = 0.3
[[shape]]
name = "ball"
type = "sphere"
radius = 0.002
[[plane]]
normal = [0.0, 0.0, 1.0]
point = [0.0, 0.0, 0.0]
material = "glass"
[[particle]]
shape = "ball"
material = "glass"
position = [0.0, 0.0, 0.002]
)",
                         "resting_sphere.toml");
}

TEST(RunDriver, EndsAtTheEndTime) {
  World w(restingSphere(""));
  int after = 0;
  RunHooks hooks;
  hooks.afterStep = [&] { ++after; };
  EXPECT_EQ(runWorld(w, {0.01, 0, true}, hooks), RunEnd::EndTime);
  EXPECT_EQ(w.stepCount(), 1000);
  EXPECT_EQ(after, 1000);
  EXPECT_NEAR(w.time(), 0.01, 1e-12);
}

TEST(RunDriver, EndsAtAStepLimit) {
  World w(restingSphere(""));
  EXPECT_EQ(runWorld(w, {0.01, 37, true}), RunEnd::StepLimit);
  EXPECT_EQ(w.stepCount(), 37);
}

TEST(RunDriver, AHookInterruptsBeforeAStep) {
  World w(restingSphere(""));
  RunHooks hooks;
  hooks.beforeStep = [&] { return w.stepCount() < 5; };
  EXPECT_EQ(runWorld(w, {0.01, 0, true}, hooks), RunEnd::Interrupted);
  EXPECT_EQ(w.stepCount(), 5);
}

// Settling is tested every kSettleCheckEvery steps, after min_time, and only when asked.
TEST(RunDriver, EndsWhenSettledOnACheckStep) {
  const std::string settle = "[settle]\nenergy_ratio = 1e-3\nspeed_ratio = 0.05\nmin_time = 0.001\n";
  World w(restingSphere(settle));
  EXPECT_EQ(runWorld(w, {0.02, 0, true}), RunEnd::Settled);
  EXPECT_EQ(w.stepCount() % kSettleCheckEvery, 0);
  EXPECT_GE(w.time(), 0.001);
  EXPECT_LT(w.stepCount(), 2000);
  World whole(restingSphere(settle));
  EXPECT_EQ(runWorld(whole, {0.02, 0, false}), RunEnd::EndTime);
  EXPECT_EQ(whole.stepCount(), 2000);
}

}  // namespace
}  // namespace cdem
