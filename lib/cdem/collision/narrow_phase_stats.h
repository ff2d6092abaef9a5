#pragma once
// What the narrow phase did, counted per pair: the run summary and the reports print it.
#include <cstdint>

namespace cdem {

struct NarrowPhaseStats {
  std::int64_t pairsTested = 0;   ///< candidate pairs after the AABB re-test
  /// Candidate pairs not tested: apart by a gap their bodies cannot have closed since.
  std::int64_t pairsSkipped = 0;
  /// Particle-wall pairs within their bounding sphere's reach not evaluated, for the same reason.
  std::int64_t wallsSkipped = 0;
  std::int64_t axisRejections = 0;  ///< pairs proven apart by last step's separating axis
  std::int64_t keptAxisAnswers = 0;  ///< pairs answered by their kept axis, without GJK
  std::int64_t gjkCalls = 0;
  std::int64_t gjkRejected = 0;   ///< GJK said "apart" but the support check disagreed
  std::int64_t epaFallbacks = 0;  ///< cores overlapped: deep contact
  std::int64_t epaCorrected = 0;  ///< EPA answer replaced by a shallower face axis
  std::int64_t failures = 0;      ///< GJK and EPA both failed; pair skipped this step
  /// Touching contacts (pairs and walls) whose face-centroid point fell back to the witness.
  std::int64_t centroidFallbacks = 0;
  NarrowPhaseStats& operator+=(const NarrowPhaseStats& o) {
    pairsTested += o.pairsTested;
    pairsSkipped += o.pairsSkipped;
    wallsSkipped += o.wallsSkipped;
    axisRejections += o.axisRejections;
    keptAxisAnswers += o.keptAxisAnswers;
    gjkCalls += o.gjkCalls;
    gjkRejected += o.gjkRejected;
    epaFallbacks += o.epaFallbacks;
    epaCorrected += o.epaCorrected;
    failures += o.failures;
    centroidFallbacks += o.centroidFallbacks;
    return *this;
  }
};

/// Every counter of `s`, once, in the checkpoint's order: f(counter).
template <class Stats, class F>
void forEachCounter(Stats& s, F&& f) {
  for (auto* v : {&s.pairsTested, &s.pairsSkipped, &s.wallsSkipped, &s.axisRejections, &s.keptAxisAnswers,
                  &s.gjkCalls, &s.gjkRejected, &s.epaFallbacks, &s.epaCorrected, &s.failures, &s.centroidFallbacks})
    f(*v);
}

}  // namespace cdem
