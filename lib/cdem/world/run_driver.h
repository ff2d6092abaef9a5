#pragma once
// The loop every run shares (`cdem run`, `cdem bench`, the stability suites): step the world
// to its end time, or until it has settled or reached a step limit, with hooks around each
// step for what the caller writes or watches.
#include <cstdint>
#include <functional>

namespace cdem {

class World;

/// Why a run ended.
enum class RunEnd { EndTime, Settled, StepLimit, Interrupted };

struct RunLimits {
  double endTime = 0.0;         ///< s: the run ends at the first step that reaches it
  std::int64_t maxSteps = 0;    ///< stop once World::stepCount reaches it; 0: no limit
  bool stopWhenSettled = true;  ///< end early once World::settled (the scene's [settle])
};

struct RunHooks {
  std::function<bool()> beforeStep;  ///< false ends the run before the step (an interrupt)
  std::function<void()> afterStep;
};

/// Settling is tested every this many steps, since the test walks every particle.
inline constexpr std::int64_t kSettleCheckEvery = 50;

/// Steps `world` until `limits` or `hooks.beforeStep` end the run. What a step throws
/// passes through, with the world at the state the step left.
RunEnd runWorld(World& world, const RunLimits& limits, const RunHooks& hooks = {});

}  // namespace cdem
