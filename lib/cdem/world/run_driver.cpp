#include "cdem/world/run_driver.h"

#include "cdem/world/world.h"

namespace cdem {

RunEnd runWorld(World& world, const RunLimits& limits, const RunHooks& hooks) {
  while (world.time() < limits.endTime - 0.5 * world.timeStep()) {
    if (hooks.beforeStep && !hooks.beforeStep()) return RunEnd::Interrupted;
    world.step();
    if (hooks.afterStep) hooks.afterStep();
    if (limits.stopWhenSettled && world.stepCount() % kSettleCheckEvery == 0 && world.settled())
      return RunEnd::Settled;
    if (limits.maxSteps > 0 && world.stepCount() >= limits.maxSteps) return RunEnd::StepLimit;
  }
  return RunEnd::EndTime;
}

}  // namespace cdem
