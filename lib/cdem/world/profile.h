#pragma once
// Per-stage wall-clock time, accumulated over the run. The narrow phase's counters are its
// own (cdem/collision/narrow_phase_stats.h).
#include <array>
#include <chrono>
#include <cstdint>

namespace cdem {

/// Share: what the processes of one run exchange in a step, waiting for each other included.
enum class Stage { KickDrift, BroadPhase, NarrowPhase, Forces, Walls, Kick, Share, Count };
inline constexpr const char* stageName(Stage s) {
  constexpr const char* names[] = {"kick_drift", "broad_phase", "narrow_phase", "forces",
                                   "walls",      "kick",        "share"};
  return names[static_cast<int>(s)];
}

struct StepProfile {
  std::array<double, static_cast<int>(Stage::Count)> seconds{};
  std::int64_t steps = 0;
  // Several processes: the processes, the bytes of the step shares this one received (its
  // own included), the times the particle groups were shared out again, and the busiest
  // process's estimated work over the mean at the last check (WorldImpl::rebalance).
  int processes = 1;
  std::int64_t sharedBytes = 0;
  std::int64_t rebalances = 0;
  double workImbalance = 1.0;
  double& operator[](Stage s) { return seconds[static_cast<int>(s)]; }
  double operator[](Stage s) const { return seconds[static_cast<int>(s)]; }
  double total() const {
    double t = 0;
    for (double s : seconds) t += s;
    return t;
  }
};

/// Adds the elapsed time of its scope to one stage.
class ScopedStageTimer {
 public:
  ScopedStageTimer(StepProfile& p, Stage s) : p_(p), s_(s), t0_(std::chrono::steady_clock::now()) {}
  ~ScopedStageTimer() {
    p_[s_] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  ScopedStageTimer(const ScopedStageTimer&) = delete;
  ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;

 private:
  StepProfile& p_;
  Stage s_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace cdem
