// The world's interface: what it hands out of its state.
#include "cdem/world/world.h"

#include <cmath>
#include <algorithm>
#include <utility>

#include "cdem/dynamics/integrator.h"
#include "cdem/world/world_impl.h"

namespace cdem {

World::World(const SceneDef& scene) : impl_(std::make_unique<WorldImpl>(compileModel(scene), nullptr)) {}
World::World(Model model, std::shared_ptr<Communicator> processes)
    : impl_(std::make_unique<WorldImpl>(std::move(model), std::move(processes))) {
  share();
}
World::~World() = default;
void World::step() { impl_->step(); }
double World::time() const { return impl_->time; }
std::int64_t World::stepCount() const { return impl_->steps; }
double World::timeStep() const { return impl_->dt; }
double World::minCollisionTime() const { return impl_->tcMin; }
const Particles& World::particles() const { return impl_->particles; }
Particles& World::mutableParticles() {
  impl_->forgetClearances();  // the caller may move particles by hand
  return impl_->particles;
}
const std::vector<geometry::Shape>& World::shapes() const { return impl_->shapes; }
const std::vector<WallInfo>& World::walls() const { return impl_->walls; }
const SceneDef& World::scene() const { return impl_->scene; }
const StepProfile& World::profile() const { return impl_->profile; }
const NarrowPhaseStats& World::narrowPhaseStats() const { return impl_->stats; }
void World::setThreads(int n) { impl_->threads = n; }
double World::maxOverlapRatio() const { return impl_->maxOverlapRatio; }
const std::vector<std::string>& World::warnings() const { return impl_->warnings; }

void World::reinitialise() {
  impl_->forgetClearances();
  impl_->computeForces();
  initialiseHalfStep(impl_->particles, impl_->dt);
  // The ledger starts again from the edited state.
  impl_->ledger = WorldImpl::Ledger{impl_->ledger.step, {}, 0.0, 0.0, 0.0, 0.0};
  impl_->ledger.initial = impl_->ledgerBalance();
  impl_->sharedStep = -1;  // the same step, new contacts
  share();
}

void WorldImpl::forgetClearances() {
  for (StoreBlock& block : store.blocks())
    for (ContactExtras& x : block.extras) x.clearance = 0.0;
  for (ContactExtras& x : wallExtras) x.clearance = 0.0;
  meshNearUntil.assign(meshNearUntil.size(), 0.0);
}

const std::vector<ContactRecord>& World::contacts() const {
  if (impl_->allContactsStep != impl_->steps) {
    impl_->allContacts.clear();
    impl_->records().forEach([&](const StoredContact& c, const ContactExtras* x) {
      if (c.touching) impl_->allContacts.push_back(toRecord(c, x));
    });
    for (std::size_t slot = 0; slot < impl_->wallSlots.size(); ++slot)
      if (impl_->wallSlots[slot].touching) impl_->allContacts.push_back(impl_->wallRecord(slot));
    for (const StoreBlock& block : impl_->meshStore)
      for (const StoredContact& c : block.contacts)
        if (c.touching) impl_->allContacts.push_back(toRecord(c, &block.extras[static_cast<std::size_t>(c.extras)]));
    std::sort(impl_->allContacts.begin(), impl_->allContacts.end(),
              [](const ContactRecord& x, const ContactRecord& y) { return x.key < y.key; });
    impl_->allContactsStep = impl_->steps;
  }
  return impl_->allContacts;
}

std::vector<int> World::coordinationNumbers() const {
  std::vector<int> z(impl_->particles.size(), 0);
  impl_->records().forEach([&](const StoredContact& c, const ContactExtras*) {
    if (!c.touching) return;
    ++z[static_cast<std::size_t>(c.a)];
    ++z[static_cast<std::size_t>(c.b)];
  });
  return z;
}

double World::kineticEnergy() const {
  const Particles& p = impl_->particles;
  double e = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.velocity[i].squaredNorm() +
         0.5 * p.omegaBody[i].dot(p.inertiaBody[i].cwiseProduct(p.omegaBody[i]));
  return e;
}

double World::potentialEnergy() const {
  const Particles& p = impl_->particles;
  double e = 0;
  const Vec3 g = impl_->scene.gravityAt(impl_->time);
  for (std::size_t i = 0; i < p.size(); ++i) e -= p.mass[i] * g.dot(p.position[i]);
  return e;
}

std::size_t World::storedPairs() const { return impl_->records().size(); }
std::size_t World::broadPhasePairs() const {
  return impl_->sphereList ? impl_->sphereList->size() : impl_->broad->cachedPairs();
}

std::size_t World::pendingInsertions() const {
  std::size_t n = 0;
  for (const WorldImpl::Feed& f : impl_->feeds) n += f.queue.size() - f.placed;
  return n;
}

bool World::settled() const {
  const SceneDef& s = impl_->scene;
  if (s.settleEnergyRatio <= 0 && s.settleSpeedRatio <= 0) return false;
  if (impl_->time < s.settleMinTime) return false;
  // A bed still being filled is not at rest, however still its first particles are.
  for (const WorldImpl::Feed& f : impl_->feeds)
    if (!f.done()) return false;
  const Rest r = rest();
  const bool energyOk = s.settleEnergyRatio <= 0 || r.energyRatio < s.settleEnergyRatio;
  const bool speedOk = s.settleSpeedRatio <= 0 || r.speedRatio < s.settleSpeedRatio;
  return energyOk && speedOk;
}

World::Rest World::rest() const {
  const SceneDef& s = impl_->scene;
  const Particles& p = impl_->particles;
  // Without gravity, speeds and energies are measured against a unit acceleration.
  const double g = s.gravity.norm() > 0 ? s.gravity.norm() : 1.0;
  double scale = 0, vmax2Ratio = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = impl_->size(static_cast<ParticleId>(i));
    scale += p.mass[i] * g * d;
    vmax2Ratio = std::max(vmax2Ratio, p.velocity[i].squaredNorm() / (g * d));
  }
  Rest r;
  r.energyRatio = scale > 0 ? kineticEnergy() / scale : 0.0;
  r.speedRatio = std::sqrt(vmax2Ratio);
  return r;
}

}  // namespace cdem
