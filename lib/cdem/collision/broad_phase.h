#pragma once
// Candidate pairs from Bullet's dynamic AABB tree, driven directly (no btCollisionWorld).
#include <memory>
#include <utility>
#include <vector>

#include "cdem/common.h"

namespace cdem::collision {

struct Aabb {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  /// Six comparisons counted, not chained with &&, so that there is no branch: in a bed
  /// about half of the fat pairs overlap, and a branch per axis was mispredicted half the time.
  bool overlaps(const Aabb& o) const {
    const int holds = int{lo.x() <= o.hi.x()} + int{lo.y() <= o.hi.y()} + int{lo.z() <= o.hi.z()} +
                      int{o.lo.x() <= hi.x()} + int{o.lo.y() <= hi.y()} + int{o.lo.z() <= hi.z()};
    return holds == 6;
  }
  bool contains(const Aabb& o) const {
    return (lo.array() <= o.lo.array()).all() && (o.hi.array() <= hi.array()).all();
  }
};

using ParticlePair = std::pair<ParticleId, ParticleId>;

/// A Verlet-list broad phase on btDbvtBroadphase. Each particle has a fat box (its tight box
/// grown by a skin); the tree is told only when the tight box leaves the fat box, so a
/// resting packing costs no tree updates. The list of fat pairs is ours, kept sorted: the
/// tree reports the overlaps of each proxy it moves, and `pairs` merges those in and drops
/// the pairs whose fat boxes parted, in one pass over the list, then re-tests the tight
/// boxes. It returns (a < b) pairs sorted, so the order never depends on the tree's.
class BroadPhase {
 public:
  /// `lengthScale` (m): Bullet sees coordinates divided by it, so that its absolute
  /// constants act on numbers of order one whatever the units of the scene.
  explicit BroadPhase(double lengthScale);
  ~BroadPhase();
  BroadPhase(const BroadPhase&) = delete;
  BroadPhase& operator=(const BroadPhase&) = delete;

  /// Sets particle i's tight box; creates its proxy on first use. `skin` in m.
  void update(ParticleId i, const Aabb& tight, double skin);
  /// Sorted candidate pairs whose tight boxes overlap.
  void pairs(std::vector<ParticlePair>& out);

  std::int64_t proxyUpdates() const { return proxyUpdates_; }
  /// Pairs whose fat boxes overlap: the list that `pairs` filters.
  std::size_t cachedPairs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Aabb> tight_;
  std::vector<Aabb> fat_;
  std::int64_t proxyUpdates_ = 0;
  // Pairs whose fat boxes overlap, sorted. They change only when a proxy moves.
  std::vector<ParticlePair> fatPairs_;
  std::vector<ParticlePair> merged_;  // scratch for the merge, kept to avoid reallocation
  // Proxies moved since the last `pairs`: a flag per particle and the list that resets it.
  std::vector<char> moved_;
  std::vector<ParticleId> movedIds_;
};

}  // namespace cdem::collision
