#pragma once
// Candidate pairs for a scene of spheres only: a Verlet neighbour list, as LIGGGHTS keeps one.
#include <cstdint>
#include <vector>

#include "cdem/collision/broad_phase.h"
#include "cdem/common.h"

namespace cdem::collision {

/// The pairs of spheres whose gap was below `skin` when the list was built, found on a
/// uniform grid and kept sorted. The list stands until some sphere has moved half of
/// (skin - reach) from where it was then: until that, no pair left out can have come within
/// `reach`. So every pair whose gap is below `reach` is a candidate, as with BroadPhase's
/// tight boxes, and the narrow phase's distance test picks the same contacts from either;
/// but a bed at rest costs one pass over the positions a step, not a test per fat pair.
class SphereList {
 public:
  /// Brings the list up to date for spheres at `x` with radii `r` (m): rebuilt only when it
  /// is stale. `skin` and `reach` in m, reach < skin.
  void update(const std::vector<Vec3>& x, const std::vector<double>& r, double skin, double reach);
  /// Sorted (a < b) candidates as of the last update; read in place, not copied each step.
  const std::vector<ParticlePair>& pairs() const { return list_; }

  std::size_t size() const { return list_.size(); }
  std::int64_t rebuilds() const { return rebuilds_; }

 private:
  bool stale(const std::vector<Vec3>& x, double skin, double reach) const;
  void rebuild(const std::vector<Vec3>& x, const std::vector<double>& r, double skin);

  std::vector<Vec3> anchor_;  // positions when the list was built
  std::vector<ParticlePair> list_;
  double skin_ = -1;  // the skin it was built with
  std::int64_t rebuilds_ = 0;
  // Scratch for the grid, kept to avoid reallocation.
  std::vector<std::int64_t> cellOf_;
  std::vector<std::int32_t> cellStart_;
  std::vector<ParticleId> byCell_;
};

}  // namespace cdem::collision
