// Bullet adapter, broad phase. Only the bullet_*.cpp files include Bullet headers.
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>

#include <algorithm>
#include <cstdint>

#include "cdem/collision/broad_phase.h"

static_assert(sizeof(btScalar) == 8,
              "Bullet must be used in double precision: link bullet-float64 and define "
              "BT_USE_DOUBLE_PRECISION (float headers with float64 libraries crash)");

namespace cdem::collision {

struct BroadPhase::Impl {
  explicit Impl(double lengthScale) : inverseScale(1.0 / lengthScale) {
    // We grow the boxes ourselves (the skin), so the tree must not add its own absolute
    // margin (default 0.05 of whatever unit) nor a velocity prediction.
    gDbvtMargin = 0;
    tree.m_prediction = 0;
    // Keep the incremental clean-up of stale pairs cheap; the re-test in pairs() is exact.
    tree.m_cupdates = 10;
  }
  btVector3 toBullet(const Vec3& v) const {
    return btVector3(v.x() * inverseScale, v.y() * inverseScale, v.z() * inverseScale);
  }
  double inverseScale;
  btDbvtBroadphase tree;
  std::vector<btBroadphaseProxy*> proxies;
};

BroadPhase::BroadPhase(double lengthScale) : impl_(std::make_unique<Impl>(lengthScale)) {}
BroadPhase::~BroadPhase() {
  for (btBroadphaseProxy* p : impl_->proxies)
    if (p) impl_->tree.destroyProxy(p, nullptr);
}

void BroadPhase::update(ParticleId i, const Aabb& tight, double skin) {
  const auto n = static_cast<std::size_t>(i) + 1;
  if (tight_.size() < n) {
    tight_.resize(n);
    fat_.resize(n);
    impl_->proxies.resize(n, nullptr);
  }
  tight_[i] = tight;
  btBroadphaseProxy*& proxy = impl_->proxies[i];
  if (proxy && fat_[i].contains(tight)) return;
  const Vec3 grow = Vec3::Constant(skin);
  fat_[i] = Aabb{tight.lo - grow, tight.hi + grow};
  const btVector3 lo = impl_->toBullet(fat_[i].lo), hi = impl_->toBullet(fat_[i].hi);
  if (!proxy) {
    // The client object carries the particle id; Bullet never dereferences it.
    void* client = reinterpret_cast<void*>(static_cast<std::uintptr_t>(i));
    proxy = impl_->tree.createProxy(lo, hi, 0, client, btBroadphaseProxy::DefaultFilter,
                                    btBroadphaseProxy::AllFilter, nullptr);
  } else {
    impl_->tree.setAabb(proxy, lo, hi, nullptr);
  }
  ++proxyUpdates_;
}

void BroadPhase::pairs(std::vector<ParticlePair>& out) {
  if (fatPairsAt_ != proxyUpdates_) {
    impl_->tree.calculateOverlappingPairs(nullptr);
    const btBroadphasePairArray& cache =
        impl_->tree.getOverlappingPairCache()->getOverlappingPairArray();
    fatPairs_.clear();
    for (int k = 0; k < cache.size(); ++k) {
      auto a = static_cast<ParticleId>(reinterpret_cast<std::uintptr_t>(cache[k].m_pProxy0->m_clientObject));
      auto b = static_cast<ParticleId>(reinterpret_cast<std::uintptr_t>(cache[k].m_pProxy1->m_clientObject));
      if (a > b) std::swap(a, b);
      // The cache also holds stale pairs whose fat boxes no longer meet.
      if (fat_[a].overlaps(fat_[b])) fatPairs_.emplace_back(a, b);
    }
    std::sort(fatPairs_.begin(), fatPairs_.end());
    fatPairsAt_ = proxyUpdates_;
  }
  out.clear();
  for (const ParticlePair& p : fatPairs_)
    if (tight_[p.first].overlaps(tight_[p.second])) out.push_back(p);
}

std::size_t BroadPhase::cachedPairs() const {
  return static_cast<std::size_t>(impl_->tree.getOverlappingPairCache()->getNumOverlappingPairs());
}

}  // namespace cdem::collision
