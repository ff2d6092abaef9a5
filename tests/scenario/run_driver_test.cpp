// The run loop that `cdem run`, `cdem bench` and the stability suites share: each way a
// run ends, and the step it ends at.
#include <gtest/gtest.h>

#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

// A sphere of 2 mm resting on a plane (just touching), so that it settles at once; with
// `settle`, the scene's settle test is on from 1 ms.
SceneDef restingSphere(bool settle) {
  SceneDef s;
  s.timeStep = 1e-5;
  s.endTime = 0.02;
  if (settle) {
    s.settleEnergyRatio = 1e-3;
    s.settleSpeedRatio = 0.05;
    s.settleMinTime = 0.001;
  }
  s.materials.push_back({"glass", 2500.0});
  InteractionDef law;
  law.materialA = law.materialB = "glass";
  law.restitution = 0.3;
  s.interactions.push_back(law);
  ShapeDef ball;
  ball.name = "ball";
  ball.type = ShapeType::Sphere;
  ball.radius = 0.002;
  s.shapes.push_back(ball);
  PlaneDef floor;
  floor.material = "glass";
  s.planes.push_back(floor);
  ParticleDef p;
  p.shape = "ball";
  p.material = "glass";
  p.position = Vec3(0, 0, 0.002);
  s.particles.push_back(p);
  return s;
}

TEST(RunDriver, EndsAtTheEndTime) {
  World w(restingSphere(false));
  int after = 0;
  RunHooks hooks;
  hooks.afterStep = [&] { ++after; };
  EXPECT_EQ(runWorld(w, {0.01, 0, true}, hooks), RunEnd::EndTime);
  EXPECT_EQ(w.stepCount(), 1000);
  EXPECT_EQ(after, 1000);
  EXPECT_NEAR(w.time(), 0.01, 1e-12);
}

// Probing a configuration's contacts takes one step: end_time equal to the step is a run of
// one step, and an end_time short of one step is refused at time_step.
TEST(RunDriver, RunsOneStepWhenTheEndTimeIsOneStep) {
  SceneDef s = restingSphere(false);
  s.endTime = s.timeStep;
  World w(s);
  EXPECT_EQ(runWorld(w, {s.endTime, 0, true}), RunEnd::EndTime);
  EXPECT_EQ(w.stepCount(), 1);
  EXPECT_EQ(w.contacts().size(), 1u);  // the sphere on the plane
  s.endTime = 0.9 * s.timeStep;
  try {
    World refused(s);
    FAIL() << "an end_time of 0.9 steps was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.path(), "simulation.time_step");
  }
}

TEST(RunDriver, EndsAtAStepLimit) {
  World w(restingSphere(false));
  EXPECT_EQ(runWorld(w, {0.01, 37, true}), RunEnd::StepLimit);
  EXPECT_EQ(w.stepCount(), 37);
}

TEST(RunDriver, AHookInterruptsBeforeAStep) {
  World w(restingSphere(false));
  RunHooks hooks;
  hooks.beforeStep = [&] { return w.stepCount() < 5; };
  EXPECT_EQ(runWorld(w, {0.01, 0, true}, hooks), RunEnd::Interrupted);
  EXPECT_EQ(w.stepCount(), 5);
}

// Settling is tested every kSettleCheckEvery steps, after min_time, and only when asked.
TEST(RunDriver, EndsWhenSettledOnACheckStep) {
  World w(restingSphere(true));
  EXPECT_EQ(runWorld(w, {0.02, 0, true}), RunEnd::Settled);
  EXPECT_EQ(w.stepCount() % kSettleCheckEvery, 0);
  EXPECT_GE(w.time(), 0.001);
  EXPECT_LT(w.stepCount(), 2000);
  World whole(restingSphere(true));
  EXPECT_EQ(runWorld(whole, {0.02, 0, false}), RunEnd::EndTime);
  EXPECT_EQ(whole.stepCount(), 2000);
}

}  // namespace
}  // namespace cdem
