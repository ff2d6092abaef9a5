// The energy ledger: the terms the step notes as it goes, and the balance they close.
#include <algorithm>
#include <cmath>

#include "cdem/world/world_impl.h"

namespace cdem {

double WorldImpl::leapfrogKinetic(std::size_t i) const {
  const Particles& p = particles;
  // v(t + dt/2) = 2 v(t) - v(t - dt/2), and the same for the body-frame angular velocity.
  const Vec3& vh = p.velocityHalf[i];
  const Vec3& wh = p.omegaBodyHalf[i];
  return 0.5 * p.mass[i] * vh.dot(2.0 * p.velocity[i] - vh) +
         0.5 * wh.dot(p.inertiaBody[i].cwiseProduct(2.0 * p.omegaBody[i] - wh));
}

double WorldImpl::potentialOf(std::size_t i) const {
  return -particles.mass[i] * scene.gravityAt(time).dot(particles.position[i]);
}

double WorldImpl::ledgerBalance() const {
  double bodies = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.fixed[i]) continue;  // held: nothing to gain or lose
    bodies += leapfrogKinetic(i) + potentialOf(i);
  }
  return bodies + ledger.step.elastic() + ledger.dissipated.dissipated() + ledger.localDamping -
         ledger.external - ledger.inserted;
}

void WorldImpl::noteGravityWork(const Vec3& before, const Vec3& after) {
  if (before == after) return;
  // Gravity's work on the step's path less the change of its potential: -m dg . (x0 + x1) / 2.
  const Vec3 change = after - before;
  double work = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.fixed[i]) continue;
    const Vec3 mid = particles.position[i] - 0.5 * dt * particles.velocityHalf[i];
    work -= particles.mass[i] * change.dot(mid);
  }
  ledger.external += work;
}

void WorldImpl::noteLocalDamping() {
  // Each component loses alpha |F_k| against its velocity (dynamics/integrator.h): its power.
  double loss = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.fixed[i]) continue;
    const Vec3 omega = particles.omegaWorld(static_cast<ParticleId>(i));
    loss += particles.force[i].cwiseAbs().dot(particles.velocity[i].cwiseAbs()) +
            particles.torque[i].cwiseAbs().dot(omega.cwiseAbs());
  }
  ledger.localDamping += scene.localDamping * loss * dt;
}

void WorldImpl::noteContactWork() {
  // The step's displacement and turn of each body: dt v(t - dt/2) and dt omega(t - dt/2),
  // the latter in the world frame (a turn about its own axis, the same before and after it).
  auto moved = [&](std::int32_t i, Vec3& dx, Vec3& dtheta) {
    if (isWall(i) || particles.fixed[static_cast<std::size_t>(i)]) {
      dx = dtheta = Vec3::Zero();
      return;
    }
    const auto k = static_cast<std::size_t>(i);
    dx = dt * particles.velocityHalf[k];
    dtheta = dt * (particles.orientation[k] * particles.omegaBodyHalf[k]);
  };
  auto note = [&](const StoredContact& c, const ContactEnergy& e) {
    WorkTrack& t = workTracks[c.key()];
    if (t.seen != steps - 1) {  // new, or back after a gap: nothing acted before this step
      t.force = t.torqueA = t.torqueB = Vec3::Zero();
      t.held = t.loss = 0.0;
    }
    Vec3 dxa, dta, dxb, dtb;
    moved(c.a, dxa, dta);
    moved(c.b, dxb, dtb);
    t.sum.a = c.a;
    t.sum.b = c.b;
    t.sum.work += 0.5 * ((t.force + c.force).dot(dxb - dxa) + (t.torqueA + c.torqueA).dot(dta) +
                         (t.torqueB + c.torqueB).dot(dtb));
    t.sum.held += e.elastic() - t.held;
    t.sum.dissipated += 0.5 * (t.loss + e.dissipated());
    t.force = c.force;
    t.torqueA = c.torqueA;
    t.torqueB = c.torqueB;
    t.held = e.elastic();
    t.loss = e.dissipated();
    t.seen = steps;
  };
  const std::vector<StoreBlock>& blocks = store.blocks();
  for (std::size_t k = 0; k < blocks.size(); ++k)
    for (std::size_t i = 0; i < blocks[k].contacts.size(); ++i)
      if (blocks[k].contacts[i].active) note(blocks[k].contacts[i], pairStepEnergy[k][i]);
  for (std::size_t slot = 0; slot < wallSlots.size(); ++slot)
    if (wallSlots[slot].active) note(wallSlots[slot], wallStepEnergy[slot]);
  // `steps` counts this step from here on.
  if (time + dt < workWindowStart + workWindow - 0.5 * dt) return;
  lastWorkWindow.start = workWindowStart;
  lastWorkWindow.end = time + dt;
  lastWorkWindow.contacts.clear();
  for (auto it = workTracks.begin(); it != workTracks.end();) {
    lastWorkWindow.contacts.push_back(it->second.sum);
    it->second.sum = ContactWork{};
    it = it->second.seen == steps ? std::next(it) : workTracks.erase(it);
  }
  std::stable_sort(lastWorkWindow.contacts.begin(), lastWorkWindow.contacts.end(),
                   [](const ContactWork& x, const ContactWork& y) { return x.injected() > y.injected(); });
  workWindowStart = time + dt;
}

void World::watchContactWork(double seconds) {
  WorldImpl& m = *impl_;
  if (m.distributed() && seconds > 0)
    throw Error("the contact-work diagnostic runs on one process: run without mpirun");
  if (!m.meshWalls.empty() && seconds > 0)
    throw Error("the contact-work diagnostic does not follow the contacts of [[wall]]s of triangles yet: run it on "
                "a scene without them");
  m.workWindow = seconds > 0 ? seconds : 0.0;
  m.workWindowStart = m.time;
  m.workTracks.clear();
  m.lastWorkWindow = ContactWorkWindow{};
}

const World::ContactWorkWindow& World::contactWork() const { return impl_->lastWorkWindow; }

EnergyLedger World::energy() const {
  const WorldImpl& m = *impl_;
  EnergyLedger e;
  e.kinetic = kineticEnergy();
  e.potential = potentialEnergy();
  e.contacts = m.ledger.dissipated;
  e.contacts.normalElastic = m.ledger.step.normalElastic;
  e.contacts.tangentialElastic = m.ledger.step.tangentialElastic;
  e.contacts.rollingElastic = m.ledger.step.rollingElastic;
  e.localDamping = m.ledger.localDamping;
  e.externalWork = m.ledger.external;
  e.inserted = m.ledger.inserted;
  e.residual = m.ledgerBalance() - m.ledger.initial;
  return e;
}

}  // namespace cdem
