// The world's state for checkpoints, as bytes. The broad phase is not saved: its pairs are
// those whose tight boxes overlap, whatever its tree's history, so a fresh one finds the
// same pairs.
#include <array>
#include <string>

#include "cdem/hash.h"
#include "cdem/world/byte_codec.h"
#include "cdem/world/world_impl.h"

namespace cdem {

namespace {

// Bytes per record as putRecord writes it (the smallest a count may claim).
std::size_t recordBytes() {
  std::string bytes;
  ByteWriter w(bytes);
  putRecord(w, ContactRecord{});
  return bytes.size();
}

// The energy ledger's running terms, in the checkpoint's order: a restart continues its sums.
constexpr std::size_t kLedgerFields = 18;
std::array<double*, kLedgerFields> ledgerFields(WorldImpl::Ledger& l) {
  ContactEnergy& s = l.step;
  ContactEnergy& d = l.dissipated;
  return {&s.normalElastic, &s.tangentialElastic, &s.rollingElastic, &s.normalDashpot, &s.tangentialDashpot,
          &s.friction, &s.rocking, &s.rolling, &d.normalDashpot, &d.tangentialDashpot,
          &d.friction, &d.rocking, &d.rolling, &l.localDamping, &l.external, &l.inserted,
          &l.initial, &d.normalElastic};
}
std::array<double, kLedgerFields> ledgerNumbers(const WorldImpl::Ledger& l) {
  WorldImpl::Ledger copy = l;
  std::array<double, kLedgerFields> out{};
  const std::array<double*, kLedgerFields> f = ledgerFields(copy);
  for (std::size_t k = 0; k < f.size(); ++k) out[k] = *f[k];
  return out;
}

// position, velocity, velocityHalf, orientation, omegaBody, omegaBodyHalf, force, torque,
// shape, material, mass, inertiaBody, boundingRadius, fixed, travel.
constexpr std::size_t kParticleBytes = 24 * 3 + 32 + 24 * 4 + 4 + 4 + 8 + 24 + 8 + 1 + 8;

}  // namespace

namespace {
// A shape's geometry as bits: a restart from a checkpoint whose shapes were built from other
// files (a mesh edited since) would continue a different run, so it is refused.
std::uint64_t shapeFingerprint(const geometry::Shape& s) {
  Fnv1a h;
  const int kind = static_cast<int>(s.kind);
  h.add(&kind, sizeof kind);
  const double numbers[] = {s.radius, s.semiAxes.x(), s.semiAxes.y(), s.semiAxes.z(), s.coreRadius,
                            s.coreHalfLength, s.rounding, s.volume};
  h.add(numbers, sizeof numbers);
  for (const Vec3& v : s.core.vertices()) h.add(v.data(), 3 * sizeof(double));
  return h.value();
}
}  // namespace

std::string World::saveState() const {
  const WorldImpl& m = *impl_;
  std::string out;
  ByteWriter w(out);
  w.put(m.time);
  w.put(m.steps);
  w.put(static_cast<std::uint64_t>(m.walls.size() + m.meshWalls.size()));
  w.put(static_cast<std::uint64_t>(m.shapes.size()));
  for (const geometry::Shape& shape : m.shapes) w.put(shapeFingerprint(shape));
  const Particles& p = m.particles;
  w.put(static_cast<std::uint64_t>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    w.put(p.position[i]);
    w.put(p.velocity[i]);
    w.put(p.velocityHalf[i]);
    w.put(p.orientation[i]);
    w.put(p.omegaBody[i]);
    w.put(p.omegaBodyHalf[i]);
    w.put(p.force[i]);
    w.put(p.torque[i]);
    w.put(p.shape[i]);
    w.put(p.material[i]);
    w.put(p.mass[i]);
    w.put(p.inertiaBody[i]);
    w.put(p.boundingRadius[i]);
    w.put(p.fixed[i]);
    w.put(i < m.travel.size() ? m.travel[i] : 0.0);
  }
  const ContactStore& store = m.records();
  w.put(static_cast<std::uint64_t>(store.size()));
  store.forEach([&](const StoredContact& c, const ContactExtras* x) { putRecord(w, toRecord(c, x)); });
  w.put(static_cast<std::uint64_t>(m.wallSlots.size()));
  for (std::size_t slot = 0; slot < m.wallSlots.size(); ++slot) putRecord(w, m.wallRecord(slot));
  // The mesh walls' contacts, when the scene has such walls: in (particle, feature) order.
  if (!m.meshWalls.empty()) {
    std::uint64_t meshContacts = 0;
    for (const StoreBlock& block : m.meshStore) meshContacts += block.contacts.size();
    w.put(meshContacts);
    for (const StoreBlock& block : m.meshStore)
      for (const StoredContact& c : block.contacts) putRecord(w, toRecord(c, &block.extras[static_cast<std::size_t>(c.extras)]));
    w.put(m.meshReleasing);
  }
  w.put(static_cast<std::uint64_t>(m.feeds.size()));
  for (const WorldImpl::Feed& f : m.feeds) {
    w.put(static_cast<std::uint64_t>(f.queue.size()));
    for (ShapeId s : f.queue) w.put(s);
    w.put(static_cast<std::uint64_t>(f.placed));
    w.put(f.placements);
    w.put(f.rng.state());
  }
  const WorldImpl::Ledger& l = m.ledger;
  for (double v : ledgerNumbers(l)) w.put(v);
  const NarrowPhaseStats& st = m.stats;
  forEachCounter(st, [&](std::int64_t v) { w.put(v); });
  return out;
}

namespace {

// A checkpoint's state, read whole and checked before any of it replaces the world's.
struct SavedState {
  double time = 0;
  std::int64_t steps = 0;
  Particles particles;
  std::vector<double> travel;
  std::vector<ContactRecord> contacts, wallSlots, meshContacts;
  double meshReleasing = 0;
  std::vector<WorldImpl::Feed> feeds;
  WorldImpl::Ledger ledger;
  NarrowPhaseStats stats;
};

// The counts of walls and shapes, and each shape's fingerprint: a checkpoint of this scene.
void checkScene(const WorldImpl& m, ByteReader& r) {
  const auto walls = r.get<std::uint64_t>();
  const auto shapes = r.get<std::uint64_t>();
  if (walls != m.walls.size() + m.meshWalls.size() || shapes != m.shapes.size())
    throw Error("checkpoint: it was written for a scene with " + std::to_string(walls) +
                " walls and " + std::to_string(shapes) + " shapes, this one has " +
                std::to_string(m.walls.size() + m.meshWalls.size()) + " and " + std::to_string(m.shapes.size()));
  for (const geometry::Shape& shape : m.shapes)
    if (r.get<std::uint64_t>() != shapeFingerprint(shape))
      throw Error("checkpoint: shape '" + shape.name + "' is not the one the checkpoint was written "
                  "with (was its mesh file or its table in the scene changed?); restart with the "
                  "files of the original run, or start a new run from its packing.toml");
}

void readParticles(const WorldImpl& m, ByteReader& r, SavedState& s) {
  Particles& p = s.particles;
  std::vector<double>& travel = s.travel;
  const std::size_t n = r.count(kParticleBytes);
  if (n > m.particleRoom)
    throw Error("checkpoint: it holds " + std::to_string(n) + " particles, more than the " +
                std::to_string(m.particleRoom) + " this scene places");
  for (std::size_t i = 0; i < n; ++i) {
    p.position.push_back(r.vec3());
    p.velocity.push_back(r.vec3());
    p.velocityHalf.push_back(r.vec3());
    p.orientation.push_back(r.quat());
    p.omegaBody.push_back(r.vec3());
    p.omegaBodyHalf.push_back(r.vec3());
    p.force.push_back(r.vec3());
    p.torque.push_back(r.vec3());
    p.shape.push_back(r.get<ShapeId>());
    p.material.push_back(r.get<MaterialId>());
    p.mass.push_back(r.get<double>());
    p.inertiaBody.push_back(r.vec3());
    p.boundingRadius.push_back(r.get<double>());
    p.fixed.push_back(r.get<std::uint8_t>());
    travel.push_back(r.get<double>());
    if (p.shape.back() < 0 || static_cast<std::size_t>(p.shape.back()) >= m.shapes.size() ||
        p.material.back() < 0 || static_cast<std::size_t>(p.material.back()) >= m.materialCount)
      throw Error("checkpoint: particle " + std::to_string(i) + " has a shape or material this scene lacks");
  }
}

// The pairs' records in key order, and the wall slots, a record each.
void readContacts(const WorldImpl& m, ByteReader& r, SavedState& s) {
  const std::size_t n = s.particles.size();
  std::vector<ContactRecord>& contacts = s.contacts;
  contacts.resize(r.count(recordBytes()));
  for (ContactRecord& c : contacts) c = getRecord(r);
  std::vector<ContactRecord>& wallSlots = s.wallSlots;
  wallSlots.resize(r.count(recordBytes()));
  for (ContactRecord& c : wallSlots) c = getRecord(r);
  if (wallSlots.size() != n * m.walls.size()) throw Error("checkpoint: wall contacts do not match the particles");
  if (!m.meshWalls.empty()) {
    s.meshContacts.resize(r.count(recordBytes()));
    for (ContactRecord& c : s.meshContacts) c = getRecord(r);
    std::int32_t features = 0;
    for (const auto& wall : m.meshWalls) features += wall->mesh.featureCount();
    for (std::size_t k = 0; k < s.meshContacts.size(); ++k) {
      const ContactRecord& c = s.meshContacts[k];
      if (c.a < 0 || static_cast<std::size_t>(c.a) >= n || !isMeshFeature(c.b) || c.b - kMeshFeatureBase >= features)
        throw Error("checkpoint: a contact with a mesh wall names a particle or a feature that does not exist");
      if (c.key != contactKey(c.a, c.b) || (k > 0 && s.meshContacts[k - 1].key >= c.key))
        throw Error("checkpoint: the mesh walls' contacts are not in order");
    }
    s.meshReleasing = r.get<double>();
  }
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const ContactRecord& c = contacts[k];
    if (c.a < 0 || static_cast<std::size_t>(c.a) >= n || c.b <= c.a || static_cast<std::size_t>(c.b) >= n)
      throw Error("checkpoint: a contact names a particle that does not exist");
    // The step finds each pair's history by walking the store in key order.
    if (c.key != contactKey(c.a, c.b) || (k > 0 && contacts[k - 1].key >= c.key))
      throw Error("checkpoint: the contact store is not in pair order");
  }
}

void readFeeds(const WorldImpl& m, ByteReader& r, SavedState& saved) {
  const std::size_t feeds = r.count(8);
  if (feeds != m.feeds.size())
    throw Error("checkpoint: it has " + std::to_string(feeds) + " insertions, the scene " +
                std::to_string(m.feeds.size()));
  saved.feeds = m.feeds;
  for (WorldImpl::Feed& f : saved.feeds) {
    f.queue.assign(r.count(4), 0);
    for (ShapeId& s : f.queue) s = r.get<ShapeId>();
    f.placed = static_cast<std::size_t>(r.get<std::uint64_t>());
    f.placements = r.get<int>();
    f.rng = Random(r.get<std::uint64_t>());
    if (f.placed > f.queue.size()) throw Error("checkpoint: an insertion placed more than it holds");
  }
}

// The state read replaces the world's.
void adopt(WorldImpl& m, SavedState s) {
  // All read and checked: now replace.
  m.time = s.time;
  m.steps = s.steps;
  m.particles.copyFrom(s.particles);
  // Several processes: each keeps the pairs it owns, and all of them for the queries.
  StoreBlock store, all;
  for (const ContactRecord& c : s.contacts) {
    if (m.owns(c.a)) store.append(c);
    if (m.distributed()) all.append(c);
  }
  m.store.assign(std::move(store));
  m.shared.assign(std::move(all));
  m.sharedStep = s.steps;
  m.wallSlots.assign(s.wallSlots.size(), StoredContact{});
  m.wallExtras.assign(s.wallSlots.size(), ContactExtras{});
  for (std::size_t slot = 0; slot < s.wallSlots.size(); ++slot)
    fromRecord(s.wallSlots[slot], m.wallSlots[slot], m.wallExtras[slot]);
  m.meshStore.assign((s.particles.size() + kGroup - 1) / kGroup, StoreBlock{});
  for (const ContactRecord& c : s.meshContacts) m.meshStore[static_cast<std::size_t>(c.a) / kGroup].append(c, true);
  m.travel = std::move(s.travel);
  m.meshNearUntil.clear();
  m.meshReleasing = s.meshReleasing;
  // A slot is live exactly when its last look found it within reach; before the first step
  // every slot is looked at.
  m.wallLive.clear();
  if (s.steps > 0)
    for (const StoredContact& c : m.wallSlots) m.wallLive.push_back(c.active ? 1 : 0);
  m.feeds = std::move(s.feeds);
  m.stats = s.stats;
  m.ledger = s.ledger;
  m.allContactsStep = -1;
  // A fresh broad phase: the old one may hold proxies of particles the state does not have.
  m.broad = std::make_unique<collision::BroadPhase>(m.lengthScale);
  if (m.sphereList) m.sphereList = std::make_unique<collision::SphereList>();
}

}  // namespace

void World::restoreState(const std::string& state) {
  WorldImpl& m = *impl_;
  ByteReader r(state, "checkpoint");
  SavedState s;
  s.time = r.get<double>();
  s.steps = r.get<std::int64_t>();
  checkScene(m, r);
  readParticles(m, r, s);
  readContacts(m, r, s);
  readFeeds(m, r, s);
  for (double* v : ledgerFields(s.ledger)) *v = r.get<double>();
  forEachCounter(s.stats, [&](std::int64_t& v) { v = r.get<std::int64_t>(); });
  if (!r.atEnd()) throw Error("checkpoint: unexpected bytes after the state");
  adopt(m, std::move(s));
}

}  // namespace cdem
