#pragma once
// Per-stage wall-clock time, accumulated over the run.
#include <array>
#include <chrono>
#include <cstdint>

namespace cdem {

enum class Stage { KickDrift, BroadPhase, NarrowPhase, Forces, Walls, Kick, Count };
inline constexpr const char* stageName(Stage s) {
  constexpr const char* names[] = {"kick_drift", "broad_phase", "narrow_phase",
                                   "forces",     "walls",       "kick"};
  return names[static_cast<int>(s)];
}

struct StepProfile {
  std::array<double, static_cast<int>(Stage::Count)> seconds{};
  std::int64_t steps = 0;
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

struct NarrowPhaseStats {
  std::int64_t pairsTested = 0;   ///< candidate pairs after the AABB re-test
  std::int64_t axisRejections = 0;  ///< pairs proven apart by last step's separating axis
  std::int64_t gjkCalls = 0;
  std::int64_t gjkRejected = 0;   ///< GJK said "apart" but the support check disagreed
  std::int64_t epaFallbacks = 0;  ///< cores overlapped: deep contact
  std::int64_t epaCorrected = 0;  ///< EPA answer replaced by a shallower face axis
  std::int64_t failures = 0;      ///< GJK and EPA both failed; pair skipped this step
  /// Touching contacts (pairs and walls) whose face-centroid point fell back to the witness.
  std::int64_t centroidFallbacks = 0;
  NarrowPhaseStats& operator+=(const NarrowPhaseStats& o) {
    pairsTested += o.pairsTested;
    axisRejections += o.axisRejections;
    gjkCalls += o.gjkCalls;
    gjkRejected += o.gjkRejected;
    epaFallbacks += o.epaFallbacks;
    epaCorrected += o.epaCorrected;
    failures += o.failures;
    centroidFallbacks += o.centroidFallbacks;
    return *this;
  }
};

}  // namespace cdem
