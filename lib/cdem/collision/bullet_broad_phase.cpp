// Bullet adapter, broad phase. Only the bullet_*.cpp files include Bullet headers.
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>

#include <algorithm>
#include <mutex>
#include <cstdint>

#include "cdem/collision/broad_phase.h"

static_assert(sizeof(btScalar) == 8,
              "Bullet must be used in double precision: link bullet-float64 and define "
              "BT_USE_DOUBLE_PRECISION (float headers with float64 libraries crash)");

namespace cdem::collision {

namespace {

ParticleId idOf(const btBroadphaseProxy* proxy) {
  return static_cast<ParticleId>(reinterpret_cast<std::uintptr_t>(proxy->m_clientObject));
}

// Takes the place of Bullet's hashed pair cache. The tree calls addOverlappingPair for every
// overlap of a proxy it has just created or moved (setAabbForceUpdate); we only note them.
// Keeping the list ourselves, sorted, replaces a hash insert per report and, after any
// proxy moved, a walk and a sort of the whole cache.
class PairRecorder : public btNullPairCache {
 public:
  btBroadphasePair* addOverlappingPair(btBroadphaseProxy* p0, btBroadphaseProxy* p1) override {
    ParticleId a = idOf(p0), b = idOf(p1);
    if (a > b) std::swap(a, b);
    reported.emplace_back(a, b);
    return nullptr;
  }
  std::vector<ParticlePair> reported;
};

}  // namespace

struct BroadPhase::Impl {
  explicit Impl(double lengthScale) : inverseScale(1.0 / lengthScale), tree(&recorder) {
    // We grow the boxes ourselves (the skin), so the tree must not add its own absolute
    // margin (default 0.05 of whatever unit) nor a velocity prediction. The margin is one of
    // Bullet's globals: set once, so that worlds built on several threads do not race on it.
    static std::once_flag noMargin;
    std::call_once(noMargin, [] { gDbvtMargin = 0; });
    tree.m_prediction = 0;
  }
  btVector3 toBullet(const Vec3& v) const {
    return btVector3(v.x() * inverseScale, v.y() * inverseScale, v.z() * inverseScale);
  }
  double inverseScale;
  PairRecorder recorder;  // before the tree, which holds a pointer to it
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
    moved_.resize(n, 0);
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
    // Forced, so the leaf is exactly our fat box and every overlap of it is reported.
    // setAabb skips the report when the new box fits in the old leaf. That cannot happen
    // here, since the box moves only when the tight box has left the old one, but the
    // merge in pairs() would then miss pairs that it had dropped.
    impl_->tree.setAabbForceUpdate(proxy, lo, hi, nullptr);
  }
  if (!moved_[i]) movedIds_.push_back(i);
  moved_[i] = 1;
  ++proxyUpdates_;
}

void BroadPhase::pairs(std::vector<ParticlePair>& out) {
  // Every pair looked at is written, and the count advanced only for those that touch: no
  // branch to mispredict. The fat list and the tree's reports bound the output.
  std::size_t touching = 0;
  const auto touch = [&](const ParticlePair& p) {
    out[touching] = p;
    touching += tight_[p.first].overlaps(tight_[p.second]) ? 1 : 0;
  };
  if (movedIds_.empty()) {
    out.resize(fatPairs_.size());
    for (const ParticlePair& p : fatPairs_) touch(p);
    out.resize(touching);
    return;
  }
  // Tree upkeep only (incremental optimisation, resting proxies to the static set): with
  // our recorder as the cache, it neither reports nor removes pairs.
  impl_->tree.calculateOverlappingPairs(nullptr);
  std::vector<ParticlePair>& fresh = impl_->recorder.reported;
  std::sort(fresh.begin(), fresh.end());
  fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
  out.resize(fatPairs_.size() + fresh.size());
  // One pass merges the reports into the list, drops the pairs whose fat boxes parted
  // (only a pair with a moved end can have), and picks the tight pairs. Both inputs are
  // sorted, so are the results.
  // The kept pairs are written the same way as the touching ones: each one looked at is
  // written, and the counts advance only for those kept, and of those, for those that touch.
  const auto meet = [&](const ParticlePair& p) { return fat_[p.first].overlaps(fat_[p.second]); };
  merged_.resize(out.size());
  std::size_t kept = 0;
  const auto keepIf = [&](const ParticlePair& p, bool keep) {
    merged_[kept] = p;
    out[touching] = p;
    kept += keep ? 1 : 0;
    touching += static_cast<std::size_t>(int{keep} & int{tight_[p.first].overlaps(tight_[p.second])});
  };
  auto f = fresh.begin();
  for (const ParticlePair& p : fatPairs_) {
    for (; f != fresh.end() && *f < p; ++f) keepIf(*f, meet(*f));
    if (f != fresh.end() && *f == p) ++f;
    keepIf(p, !(moved_[p.first] | moved_[p.second]) || meet(p));
  }
  for (; f != fresh.end(); ++f) keepIf(*f, meet(*f));
  merged_.resize(kept);
  out.resize(touching);
  fatPairs_.swap(merged_);
  fresh.clear();
  for (ParticleId i : movedIds_) moved_[i] = 0;
  movedIds_.clear();
}

std::size_t BroadPhase::cachedPairs() const { return fatPairs_.size(); }

}  // namespace cdem::collision
