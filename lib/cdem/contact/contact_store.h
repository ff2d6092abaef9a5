#pragma once
// The contact store as the step keeps it: a slim record that every contact has, and, apart
// from it, the state that only face, edge and rolling contacts need. Internal to the world;
// ContactRecord (contact/contact.h) is what the world hands out.
#include <algorithm>
#include <cstdint>
#include <iterator>
#include <utility>
#include <vector>

#include "cdem/contact/contact.h"

namespace cdem {

/// What a contact needs beyond a point contact's state: the face contact's rocking tensor,
/// spring depth, spring scale and features, a polytope pair's kept axis, and the rolling
/// spring. A sphere bed's contacts have none, so
/// that its step reads and writes a 168-byte record per contact instead of ContactRecord's
/// 312: the narrow phase and the force stage of a sphere bed were bound by the record's size.
struct ContactExtras {
  Mat3 rocking = Mat3::Zero();        ///< ContactGeometry::rocking (m^2)
  double springDepth = -1.0;          ///< ContactGeometry::springDepth (m)
  double springScale = 1.0;           ///< ContactGeometry::springScale
  Vec3 springTilt = Vec3::Zero();     ///< ContactGeometry::springTilt
  double springArm = 0.0;             ///< ContactGeometry::springArm (m)
  double rockingRadius = 0.0;         ///< ContactGeometry::rockingRadius (m)
  Vec3 rollingSpring = Vec3::Zero();  ///< ContactRecord::rollingSpring (N m)
  double twistingSpring = 0.0;        ///< ContactRecord::twistingSpring (N m)
  FeatureKind featureA = FeatureKind::Point;
  FeatureKind featureB = FeatureKind::Point;
  bool centroidFallback = false;
  KeptAxis kept;                      ///< ContactGeometry::kept
  SupportHint support;                ///< ContactGeometry::support
  /// A pair apart beyond reach is not tested again while its two bodies' travel counters
  /// (WorldImpl::travel) sum to less than this, less the reach (m); 0: test it.
  double clearance = 0.0;
};

/// One pair of the store: the fields of ContactRecord that every contact uses each step.
/// `normal` is also the next narrow phase's first axis (ContactRecord::lastNormal).
struct StoredContact {
  ParticleId a = 0;
  std::int32_t b = 0;
  Vec3 normal = Vec3::Zero();
  Vec3 point = Vec3::Zero();
  double overlap = 0.0;
  Vec3 tangentialSpring = Vec3::Zero();
  Vec3 force = Vec3::Zero();
  Vec3 torqueA = Vec3::Zero();
  Vec3 torqueB = Vec3::Zero();
  std::int32_t extras = -1;  ///< index of its ContactExtras in its block, or -1: none
  bool active = false;
  bool touching = false;

  StoredContact() = default;
  /// A pair as the narrow phase finds it, with no spring, force or extras yet. Every member
  /// is named, so that the record is written once: from the defaults, GCC zeroed the whole
  /// record with `rep stos` before the fields were set, an eighth of a sphere bed's narrow
  /// phase.
  StoredContact(ParticleId first, std::int32_t second, const Vec3& n, const Vec3& at, double depth,
                bool isActive)
      : a(first),
        b(second),
        normal(n),
        point(at),
        overlap(depth),
        tangentialSpring(Vec3::Zero()),
        force(Vec3::Zero()),
        torqueA(Vec3::Zero()),
        torqueB(Vec3::Zero()),
        extras(-1),
        active(isActive),
        touching(isActive && depth > 0) {}
  std::int64_t key() const { return contactKey(a, b); }
};

/// A contact with extras to keep: a face or edge contact, one whose centroid fell back, or
/// (`rolling`) one whose law has rolling resistance.
inline bool needsExtras(const ContactGeometry& g, bool rolling) {
  return rolling || g.featureA != FeatureKind::Point || g.featureB != FeatureKind::Point ||
         g.springDepth >= 0 || g.springScale != 1.0 || g.springTilt != Vec3::Zero() || g.centroidFallback ||
         g.kept.kind != KeptAxisKind::None || g.apartBy > 0;
}

/// Sets c's geometry and, when it has some, x's part of it.
inline void setGeometry(const ContactGeometry& g, StoredContact& c, ContactExtras* x) {
  c.normal = g.normal;
  c.point = g.point;
  c.overlap = g.overlap;
  if (!x) return;
  x->rocking = g.rocking;
  x->springDepth = g.springDepth;
  x->springScale = g.springScale;
  x->springTilt = g.springTilt;
  x->springArm = g.springArm;
  x->rockingRadius = g.rockingRadius;
  x->featureA = g.featureA;
  x->featureB = g.featureB;
  x->centroidFallback = g.centroidFallback;
  x->kept = g.kept;
  x->support = g.support;
}

/// The record the world hands out; `x` may be null.
inline ContactRecord toRecord(const StoredContact& c, const ContactExtras* x) {
  ContactRecord r;
  r.key = c.key();
  r.a = c.a;
  r.b = c.b;
  r.geometry.normal = c.normal;
  r.geometry.point = c.point;
  r.geometry.overlap = c.overlap;
  if (x) {
    r.geometry.rocking = x->rocking;
    r.geometry.springDepth = x->springDepth;
    r.geometry.springScale = x->springScale;
    r.geometry.springTilt = x->springTilt;
    r.geometry.springArm = x->springArm;
    r.geometry.rockingRadius = x->rockingRadius;
    r.geometry.featureA = x->featureA;
    r.geometry.featureB = x->featureB;
    r.geometry.centroidFallback = x->centroidFallback;
    r.geometry.kept = x->kept;
    r.geometry.support = x->support;
    r.rollingSpring = x->rollingSpring;
    r.twistingSpring = x->twistingSpring;
    r.clearance = x->clearance;
  }
  r.tangentialSpring = c.tangentialSpring;
  r.lastNormal = c.normal;
  r.force = c.force;
  r.torqueA = c.torqueA;
  r.torqueB = c.torqueB;
  r.active = c.active;
  r.touching = c.touching;
  return r;
}

/// The inverse of toRecord. A record's lastNormal is the stored normal: the two are equal
/// for every record the narrow phase writes, and a restored spring has only the former.
inline void fromRecord(const ContactRecord& r, StoredContact& c, ContactExtras& x) {
  c.a = r.a;
  c.b = r.b;
  setGeometry(r.geometry, c, &x);
  c.normal = r.lastNormal;
  c.tangentialSpring = r.tangentialSpring;
  x.rollingSpring = r.rollingSpring;
  x.twistingSpring = r.twistingSpring;
  x.clearance = r.clearance;
  c.force = r.force;
  c.torqueA = r.torqueA;
  c.torqueB = r.torqueB;
  c.active = r.active;
  c.touching = r.touching;
}

/// One block of the store: its contacts in key order, and the extras they point to.
// A cache line of its own: threads fill neighbouring blocks at once, and every append
// writes the vectors' ends.
struct alignas(64) StoreBlock {
  std::vector<StoredContact> contacts;
  std::vector<ContactExtras> extras;
  void clear() {
    contacts.clear();
    extras.clear();
  }
  /// Appends a copy of record r, with extras when it needs them or when told (`withExtras`:
  /// a copy of a stored contact that had them, kept to the bit, a spring of -0 included).
  void append(const ContactRecord& r, bool withExtras = false) {
    StoredContact& c = contacts.emplace_back();
    ContactExtras x;
    fromRecord(r, c, x);
    if (withExtras || needsExtras(r.geometry, r.rollingSpring.squaredNorm() > 0 || r.twistingSpring != 0) ||
        r.clearance > 0) {
      c.extras = static_cast<std::int32_t>(extras.size());
      extras.push_back(x);
    }
  }
};

/// A stored contact and its extras (null when it has none, or when the contact is absent).
struct StoredRef {
  const StoredContact* contact = nullptr;
  const ContactExtras* extras = nullptr;
};

/// The store: consecutive blocks whose contacts, one block after the other, are in key order.
/// The narrow phase fills one block per block of candidates, in parallel, and reads last
/// step's store through a Finder; nothing lists the contacts flat, which cost a sphere bed a
/// pass and 24 bytes per contact and step.
class ContactStore {
 public:
  std::vector<StoreBlock>& blocks() { return blocks_; }
  const std::vector<StoreBlock>& blocks() const { return blocks_; }
  /// After the blocks are written: counts the contacts and notes each block's first key.
  void index() {
    size_ = 0;
    starts_.clear();
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
      const std::vector<StoredContact>& c = blocks_[k].contacts;
      if (!c.empty()) starts_.emplace_back(c.front().key(), k);
      size_ += c.size();
    }
#ifdef CDEM_CHECKS
    // The finders walk the store in key order, each key once, and each record's extras
    // are in its block.
    bool first = true;
    std::int64_t last = 0;
    for (const StoreBlock& b : blocks_)
      for (const StoredContact& c : b.contacts) {
        CDEM_ASSERT(first || c.key() > last);
        CDEM_ASSERT(c.extras < static_cast<std::int32_t>(b.extras.size()));
        first = false;
        last = c.key();
      }
#endif
  }
  /// A store of one block, already in key order (a restore).
  void assign(StoreBlock packed) {
    blocks_.assign(1, std::move(packed));
    index();
  }
  std::size_t size() const { return size_; }
  /// Calls f(contact, extras or null) on every contact, in key order.
  template <class F>
  void forEach(F&& f) const {
    for (const StoreBlock& b : blocks_)
      for (const StoredContact& c : b.contacts) f(c, extrasOf(b, c));
  }
  static const ContactExtras* extrasOf(const StoreBlock& b, const StoredContact& c) {
    return c.extras >= 0 ? &b.extras[static_cast<std::size_t>(c.extras)] : nullptr;
  }
  static ContactExtras* extrasOf(StoreBlock& b, const StoredContact& c) {
    return c.extras >= 0 ? &b.extras[static_cast<std::size_t>(c.extras)] : nullptr;
  }

  /// Looks pairs up in key order: one walk from the first key asked for, so that a block of
  /// candidates, sorted as the store is, finds all its histories in one pass.
  class Finder {
   public:
    Finder(const ContactStore& store, std::int64_t firstKey) : blocks_(store.blocks_) {
      // The last block that starts at or before the key, then the first contact not below it.
      const auto& starts = store.starts_;
      auto it = std::upper_bound(starts.begin(), starts.end(), firstKey,
                                 [](std::int64_t key, const auto& s) { return key < s.first; });
      if (it == starts.begin()) {
        block_ = starts.empty() ? blocks_.size() : starts.front().second;
        return;
      }
      block_ = std::prev(it)->second;
      const std::vector<StoredContact>& c = blocks_[block_].contacts;
      index_ = static_cast<std::size_t>(
          std::lower_bound(c.begin(), c.end(), firstKey,
                           [](const StoredContact& x, std::int64_t key) { return x.key() < key; }) -
          c.begin());
      settle();
    }
    /// The stored pair with this key, or none; keys must not decrease from call to call.
    StoredRef find(std::int64_t key) {
      while (block_ < blocks_.size()) {
        const StoreBlock& b = blocks_[block_];
        const StoredContact& c = b.contacts[index_];
        const std::int64_t k = c.key();
        if (k == key) return StoredRef{&c, extrasOf(b, c)};
        if (k > key) break;
        ++index_;
        settle();
      }
      return StoredRef{};
    }

   private:
    // Past a block's end: on to the next block that has contacts.
    void settle() {
      while (block_ < blocks_.size() && index_ >= blocks_[block_].contacts.size()) {
        ++block_;
        index_ = 0;
      }
    }
    const std::vector<StoreBlock>& blocks_;
    std::size_t block_ = 0;
    std::size_t index_ = 0;
  };

 private:
  std::vector<StoreBlock> blocks_;
  std::vector<std::pair<std::int64_t, std::size_t>> starts_;  // first key, block
  std::size_t size_ = 0;
};

}  // namespace cdem
