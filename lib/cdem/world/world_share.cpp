// What the processes of one run share in each step, and how every one of them sums it as
// one process would (WorldImpl::comm). Each process owns one range of particle ids; the
// ranges follow each other, and so do the pairs whose first particle each owns: the ranks'
// shares, one after the other, are in key order and in wall-slot order.
#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "cdem/world/byte_codec.h"
#include "cdem/world/world_impl.h"

namespace cdem {

namespace {

// A contact's results as the process that tested it shares them: the force stage's
// outputs. Plain arrays: the shares are copied as bytes. The ledger's terms go as the sums
// of whole blocks and chunks, which each process sums as one process does (kGroup).
struct PairShare {
  ParticleId a;
  std::int32_t b;
  double force[3], torqueA[3], torqueB[3];
  double overlap;
  std::uint8_t touching;
};

struct WallShare {
  std::uint64_t slot;
  double force[3], torqueA[3];
  double overlap;
  std::uint8_t touching;
};

static_assert(std::is_trivially_copyable_v<PairShare> && std::is_trivially_copyable_v<WallShare> &&
              std::is_trivially_copyable_v<ContactEnergy>);

void put3(double* to, const Vec3& v) {
  for (int k = 0; k < 3; ++k) to[k] = v[k];
}
Vec3 get3(const double* from) { return Vec3(from[0], from[1], from[2]); }

template <class T>
void append(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// A rank's share, read in order.
class ShareReader {
 public:
  explicit ShareReader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  T next() {
    if (at_ + sizeof(T) > bytes_.size()) throw std::logic_error("a rank's share ends early");
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  std::size_t at_ = 0;
};

template <class T>
void appendAll(std::string& out, const std::vector<T>& items) {
  append(out, static_cast<std::uint64_t>(items.size()));
  for (const T& v : items) append(out, v);
}

}  // namespace

namespace {

// This process's share, written straight into one buffer that keeps its room from step to
// step: the counts of what it found; the ledger's sums of its blocks and of its chunks of
// walls, each in order; its contacts' and its wall contacts' results. A count of items is
// written as 0 and set once they are in.
void writeShare(const WorldImpl& w, std::string& mine) {
  mine.clear();
  auto count = [&](std::size_t at, std::uint64_t n) { std::memcpy(mine.data() + at, &n, sizeof n); };
  forEachCounter(w.stepFound, [&](std::int64_t v) { append(mine, v); });
  appendAll(mine, w.blockEnergy);
  std::size_t at = mine.size();
  std::uint64_t n = 0;
  append(mine, n);
  for (const StoreBlock& block : w.store.blocks())
    for (const StoredContact& c : block.contacts) {
      if (!c.active) continue;
      PairShare s{};
      s.a = c.a;
      s.b = c.b;
      put3(s.force, c.force);
      put3(s.torqueA, c.torqueA);
      put3(s.torqueB, c.torqueB);
      s.overlap = c.overlap;
      s.touching = c.touching ? 1 : 0;
      append(mine, s);
      ++n;
    }
  count(at, n);
  appendAll(mine, w.wallEnergy);
  at = mine.size();
  n = 0;
  append(mine, n);
  const std::size_t nw = w.walls.size();
  const auto [begin, end] = w.ownedParticles();
  for (std::size_t slot = begin * nw; slot < end * nw; ++slot) {
    const StoredContact& c = w.wallSlots[slot];
    if (!c.active) continue;
    WallShare s{};
    s.slot = slot;
    put3(s.force, c.force);
    put3(s.torqueA, c.torqueA);
    s.overlap = c.overlap;
    s.touching = c.touching ? 1 : 0;
    append(mine, s);
    ++n;
  }
  count(at, n);
}

// The counts, then the ledger's sums of the blocks, of every share.
void sumSharedCounts(WorldImpl& w, std::vector<ShareReader>& readers) {
  for (ShareReader& r : readers) {
    NarrowPhaseStats found;
    forEachCounter(found, [&](std::int64_t& v) { v = r.next<std::int64_t>(); });
    w.stats += found;
  }
  w.ledger.step = ContactEnergy{};
  for (ShareReader& r : readers)
    for (auto k = r.next<std::uint64_t>(); k > 0; --k) w.ledger.step += r.next<ContactEnergy>();
}

// Every active contact into its two bodies' sums, in key order.
void sumSharedPairs(WorldImpl& w, std::vector<ShareReader>& readers) {
  w.touchingCount = 0;
  w.activeInGroup.assign(w.ownedGroups.back(), 0);
  for (ShareReader& r : readers)
    for (auto k = r.next<std::uint64_t>(); k > 0; --k) {
      const auto s = r.next<PairShare>();
      w.sumContact(s.a, s.b, get3(s.force), get3(s.torqueA), get3(s.torqueB), s.overlap);
      w.touchingCount += s.touching;
      ++w.activeInGroup[static_cast<std::size_t>(s.a) / kGroup];
    }
}

// The ledger's sums of the chunks of walls, then every wall contact into its particle's
// sums and slot, in slot order.
void sumSharedWalls(WorldImpl& w, std::vector<ShareReader>& readers) {
  for (ShareReader& r : readers)
    for (auto k = r.next<std::uint64_t>(); k > 0; --k) w.ledger.step += r.next<ContactEnergy>();
  const std::size_t nw = w.walls.size();
  std::size_t lastParticle = w.particles.size();
  double deepest = 0;
  for (ShareReader& r : readers)
    for (auto k = r.next<std::uint64_t>(); k > 0; --k) {
      const auto s = r.next<WallShare>();
      const std::size_t i = s.slot / nw;
      w.particles.force[i] -= get3(s.force);
      w.particles.torque[i] += get3(s.torqueA);
      w.touchingCount += s.touching;
      StoredContact& c = w.wallSlots[s.slot];
      c.overlap = s.overlap;
      c.touching = s.touching != 0;
      if (!w.owns(static_cast<ParticleId>(i))) {
        c.a = static_cast<ParticleId>(i);
        c.b = kWallBase + static_cast<std::int32_t>(s.slot % nw);
      }
      // Its deepest wall contact, as one process finds it: the first of the deepest.
      if (i != lastParticle) deepest = 0;
      lastParticle = i;
      if (c.touching && c.overlap > deepest) {
        deepest = c.overlap;
        w.wallDeepest[i] = static_cast<std::int64_t>(s.slot);
      }
    }
  if (nw > 0) w.noteDeepestWallContact();
}

}  // namespace

// Every share read once, in rank order, in passes that sum each part as one process does:
// the counts, the blocks' sums, the contacts in key order, the chunks' sums, then the walls
// in slot order. Each share is laid out in that order.
void WorldImpl::stageShare() {
  ScopedStageTimer t(profile, Stage::Share);
  writeShare(*this, shareBuffer);
  const std::vector<std::string> parts = comm->allGather(shareBuffer);
  for (const std::string& part : parts) profile.sharedBytes += static_cast<std::int64_t>(part.size());
  std::vector<ShareReader> readers(parts.begin(), parts.end());
  sumSharedCounts(*this, readers);
  sumSharedPairs(*this, readers);
  sumSharedWalls(*this, readers);
  for ([[maybe_unused]] const ShareReader& r : readers) CDEM_ASSERT(r.done());  // each share read whole
}

namespace {

// The rank that owns `particle` under the cut `bounds` (WorldImpl::ownedGroups).
std::size_t ownerIn(const std::vector<std::size_t>& bounds, std::size_t particle) {
  const std::size_t g = particle / kGroup;
  return static_cast<std::size_t>(std::upper_bound(bounds.begin(), bounds.end(), g) - bounds.begin()) - 1;
}

// Each group's work, the busiest rank's over the mean (into the profile), and when that is
// more than 1.1, the runs of groups cut again at equal work; else none.
std::vector<std::size_t> recut(WorldImpl& w, const std::vector<collision::ParticlePair>& candidates) {
  const std::size_t groups = w.ownedGroups.back(), ranks = w.ownedGroups.size() - 1;
  // A candidate apart costs a test or a skip; one in contact its law and its point, several
  // times more (the settled 2 000-cube pour: about 400 ns against 50).
  constexpr std::int64_t kContactWork = 8;
  std::vector<std::int64_t> work(groups, 0);
  for (const collision::ParticlePair& p : candidates) ++work[static_cast<std::size_t>(p.first) / kGroup];
  for (std::size_t g = 0; g < std::min(groups, w.activeInGroup.size()); ++g) work[g] += kContactWork * w.activeInGroup[g];
  for (std::size_t i = 0; i < w.particles.size(); ++i) work[i / kGroup] += static_cast<std::int64_t>(w.walls.size());
  std::int64_t total = 0, busiest = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    std::int64_t mine = 0;
    for (std::size_t g = w.ownedGroups[r]; g < w.ownedGroups[r + 1]; ++g) mine += work[g];
    total += mine;
    busiest = std::max(busiest, mine);
  }
  if (total > 0) w.profile.workImbalance = static_cast<double>(busiest) * static_cast<double>(ranks) / static_cast<double>(total);
  if (10 * busiest * static_cast<std::int64_t>(ranks) <= 11 * total) return {};
  // Rank r starts at the first group whose work before it reaches r / ranks of the total.
  std::vector<std::size_t> next(ranks + 1, groups);
  next[0] = 0;
  std::int64_t before = 0;
  std::size_t rank = 1;
  for (std::size_t g = 0; g < groups && rank < ranks; ++g) {
    while (rank < ranks && before * static_cast<std::int64_t>(ranks) >= static_cast<std::int64_t>(rank) * total)
      next[rank++] = g;
    before += work[g];
  }
  return next;
}

// The records of the pairs and the wall slots that change owner, to their new owners: what
// this rank gives away, and from every rank what it owns next.
void moveRecords(WorldImpl& w, const std::vector<std::size_t>& next) {
  // What this rank gives away: the records of its pairs and wall slots that others own next.
  const auto me = static_cast<std::size_t>(w.comm->rank());
  const std::size_t nw = w.walls.size();
  std::string mine;
  ByteWriter out(mine);
  std::vector<std::pair<ContactRecord, bool>> staying, leaving;  // a record, and whether it has extras
  w.store.forEach([&](const StoredContact& c, const ContactExtras* x) {
    (ownerIn(next, static_cast<std::size_t>(c.a)) == me ? staying : leaving).emplace_back(toRecord(c, x), x != nullptr);
  });
  out.put(static_cast<std::uint64_t>(leaving.size()));
  for (const auto& [record, extras] : leaving) {
    out.put(extras);
    putRecord(out, record);
  }
  const bool liveKnown = w.wallLive.size() == w.wallSlots.size();
  const auto [begin, end] = w.ownedParticles();
  std::vector<std::size_t> given;
  for (std::size_t i = begin; i < end; ++i)
    if (ownerIn(next, i) != me) given.push_back(i);
  out.put(static_cast<std::uint64_t>(given.size()));
  for (const std::size_t i : given) {
    out.put(static_cast<std::uint64_t>(i));
    for (std::size_t slot = i * nw; slot < (i + 1) * nw; ++slot) {
      putRecord(out, w.wallRecord(slot));
      out.put(static_cast<std::uint8_t>(liveKnown ? w.wallLive[slot] : 1));
    }
  }
  // What it takes: from every rank, what it owns next.
  std::vector<std::pair<ContactRecord, bool>> arriving;
  for (const std::string& part : w.comm->allGather(mine)) {
    ByteReader r(part, "rebalance");
    for (auto n = r.get<std::uint64_t>(); n > 0; --n) {
      const bool extras = r.get<std::uint8_t>() != 0;
      ContactRecord record = getRecord(r);
      if (ownerIn(next, static_cast<std::size_t>(record.a)) == me) arriving.emplace_back(std::move(record), extras);
    }
    for (auto n = r.get<std::uint64_t>(); n > 0; --n) {
      const auto i = static_cast<std::size_t>(r.get<std::uint64_t>());
      for (std::size_t slot = i * nw; slot < (i + 1) * nw; ++slot) {
        const ContactRecord record = getRecord(r);
        const auto live = r.get<std::uint8_t>();
        if (ownerIn(next, i) != me) continue;
        fromRecord(record, w.wallSlots[slot], w.wallExtras[slot]);
        if (liveKnown) w.wallLive[slot] = live;
      }
    }
  }
  // The store in key order again: what stays, and what came, one block.
  staying.insert(staying.end(), arriving.begin(), arriving.end());
  std::sort(staying.begin(), staying.end(), [](const auto& x, const auto& y) { return x.first.key < y.first.key; });
  StoreBlock merged;
  for (const auto& [record, extras] : staying) merged.append(record, extras);
  w.store.assign(std::move(merged));
}

}  // namespace

void WorldImpl::rebalance(const std::vector<collision::ParticlePair>& candidates) {
  std::vector<std::size_t> next = recut(*this, candidates);
  if (next.empty() || next == ownedGroups) return;  // no better share of these groups
  ++profile.rebalances;
  moveRecords(*this, next);
  ownedGroups = std::move(next);
  CDEM_ASSERT(ownedGroups.front() == 0 && std::is_sorted(ownedGroups.begin(), ownedGroups.end()));
}

void WorldImpl::shareRecords() {
  std::string mine;
  ByteWriter w(mine);
  w.put(static_cast<std::uint64_t>(store.size()));
  store.forEach([&](const StoredContact& c, const ContactExtras* x) {
    w.put(x != nullptr);
    putRecord(w, toRecord(c, x));
  });
  const std::size_t nw = walls.size();
  const auto [begin, end] = ownedParticles();
  w.put(static_cast<std::uint64_t>((end - begin) * nw));
  for (std::size_t slot = begin * nw; slot < end * nw; ++slot) putRecord(w, wallRecord(slot));
  StoreBlock all;
  const std::vector<std::string> parts = comm->allGather(mine);
  for (std::size_t rank = 0; rank < parts.size(); ++rank) {
    ByteReader r(parts[rank], "shared records");
    const auto pairs = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < pairs; ++k) {
      const bool extras = r.get<std::uint8_t>() != 0;
      all.append(getRecord(r), extras);
    }
    const auto slots = r.get<std::uint64_t>();
    const std::size_t first = std::min(firstOwned(static_cast<int>(rank)), particles.size()) * nw;
    for (std::uint64_t k = 0; k < slots; ++k) {
      const ContactRecord record = getRecord(r);
      if (static_cast<int>(rank) != comm->rank())
        fromRecord(record, wallSlots[first + k], wallExtras[first + k]);
    }
  }
  shared.assign(std::move(all));
  sharedStep = steps;
  allContactsStep = -1;
}

const ContactStore& WorldImpl::records() const {
  if (!distributed()) return store;
  if (sharedStep != steps)
    throw std::logic_error("the contacts of step " + std::to_string(steps) +
                           " are spread over the processes: call World::share() on every one first");
  return shared;
}

void World::share() {
  // Once a step: a second call (the files of a run that stops where it has just written)
  // finds the records shared already, as every process does.
  if (impl_->distributed() && impl_->sharedStep != impl_->steps) impl_->shareRecords();
}

std::size_t World::touchingContacts() const {
  const WorldImpl& m = *impl_;
  if (m.distributed()) return m.touchingCount;
  std::size_t n = 0;
  m.store.forEach([&](const StoredContact& c, const ContactExtras*) { n += c.touching ? 1 : 0; });
  for (const StoredContact& c : m.wallSlots) n += c.touching ? 1 : 0;
  for (const StoreBlock& block : m.meshStore)
    for (const StoredContact& c : block.contacts) n += c.touching ? 1 : 0;
  return n;
}

}  // namespace cdem
