// One step and its stages.
#include <algorithm>
#include <limits>

#include "cdem/dynamics/integrator.h"
#include "cdem/world/world_impl.h"

namespace cdem {

collision::Aabb WorldImpl::tightBox(ParticleId i) const { return tightBox(poseOf(i)); }

collision::Aabb WorldImpl::tightBox(const Pose& p) {
  const geometry::Shape& s = *p.shape;
  const Vec3& x = p.position;
  if (s.kind == geometry::ShapeKind::Sphere) {
    const Vec3 r = Vec3::Constant(s.radius);
    return collision::Aabb{x - r, x + r};
  }
  if (s.kind != geometry::ShapeKind::Polyhedron) {
    // Curved cores: six analytic support queries give the exact box.
    collision::Aabb box;
    for (int k = 0; k < 3; ++k) {
      box.hi[k] = collision::supportWorld(p, Vec3::Unit(k))[k];
      box.lo[k] = collision::supportWorld(p, -Vec3::Unit(k))[k];
    }
    return box;
  }
  // The core's vertices turned into the world once: cheaper than six support queries, and
  // than six climbs over a sand grain's 76 vertices (a scan vectorises, a climb branches).
  const Mat3 R = p.orientation.toRotationMatrix();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : s.core.vertices()) {
    const Vec3 w = R * v;
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  const Vec3 r = Vec3::Constant(s.rounding);
  return collision::Aabb{x + lo - r, x + hi + r};
}

// The forces at the current positions: contacts, walls, then the optional local damping.
void WorldImpl::computeForces() {
  stageBroadPhase();
  stageNarrowPhase();
  stageForces();
  stageWalls();
  if (distributed()) stageShare();
  stageMeshWalls();
  stageLocalDamping();
}

// One time step: a table of contents. Each stage is timed into `profile`.
void WorldImpl::step() {
  insertDue();
  stageKickDrift();
  stepping = true;
  computeForces();
  stepping = false;
  stageKick();
  ledger.dissipated += ledger.step;  // the step's losses into the energy ledger
  if (workWindow > 0) noteContactWork();
  ++steps;
  time = static_cast<double>(steps) * dt;  // no drift from summing dt
  ++profile.steps;
  checkState();
}

void WorldImpl::stageKickDrift() {
  ScopedStageTimer t(profile, Stage::KickDrift);
  forParticleBlocks([&](std::size_t begin, std::size_t end) { kickDrift(particles, dt, begin, end); });
}

void WorldImpl::stageBroadPhase() {
  ScopedStageTimer t(profile, Stage::BroadPhase);
  // The dashpot needs the pairs that come within one step's travel: the fastest surface
  // point moves at most |v| + |omega| r_bound.
  double fastest = 0;
  travel.resize(particles.size(), 0.0);
  const bool counts = countsTravel();
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const double r = particles.boundingRadius[i];
    fastest = std::max(fastest, particles.velocity[i].norm() + particles.omegaBody[i].norm() * r);
    // The drift just taken moved the centre by dt vh and turned the body by dt |wh|.
    if (counts && !particles.fixed[i])
      travel[i] += dt * (particles.velocityHalf[i].norm() + particles.omegaBodyHalf[i].norm() * r);
  }
  reach = fastest * dt;
  // Spheres only: the boxes and the tree are not needed. The list holds every pair within
  // the skin and is rebuilt when a sphere has moved half of it, so a bed at rest costs a
  // pass over the positions; its candidates lead the narrow phase to the same contacts.
  if (sphereList) {
    sphereList->update(particles.position, particles.boundingRadius, skin, reach);
    return;
  }
  // The boxes on every thread; the tree updates stay serial: Debian's Bullet is not
  // thread-safe.
  const Vec3 grow = Vec3::Constant(0.5 * reach);
  boxes.resize(particles.size());
  forParticleBlocks([&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      boxes[i] = tightBox(static_cast<ParticleId>(i));
      boxes[i].lo -= grow;
      boxes[i].hi += grow;
    }
  });
  for (std::size_t i = 0; i < particles.size(); ++i) broad->update(static_cast<ParticleId>(i), boxes[i], skin);
  broad->pairs(boxPairs);
}

void WorldImpl::stageNarrowPhase() {
  ScopedStageTimer t(profile, Stage::NarrowPhase);
  const std::vector<collision::ParticlePair>& all = sphereList ? sphereList->pairs() : boxPairs;
  // This process's pairs: those whose first particle it owns, one run of the sorted list.
  std::size_t first = 0, n = all.size();
  if (distributed() && steps % kRebalanceEvery == 0) rebalance(all);
  if (distributed()) {
    const auto [begin, end] = ownedParticles();
    auto firstAt = [&](std::size_t id) {
      return static_cast<std::size_t>(
          std::lower_bound(all.begin(), all.end(), id,
                           [](const collision::ParticlePair& p, std::size_t i) { return static_cast<std::size_t>(p.first) < i; }) -
          all.begin());
    };
    first = firstAt(begin);
    n = firstAt(end) - first;
  }
  const collision::ParticlePair* candidates = all.data() + first;
  // The blocks, the finders' walk of the store and the owners' runs need (a, b), a < b, in
  // increasing order.
  CDEM_ASSERT(std::adjacent_find(all.begin(), all.end(), [](const collision::ParticlePair& p,
                                                              const collision::ParticlePair& q) {
                return contactKey(p.first, p.second) >= contactKey(q.first, q.second);
              }) == all.end());
  CDEM_ASSERT(std::all_of(all.begin(), all.end(), [](const collision::ParticlePair& p) { return p.first < p.second; }));
  // Only the pairs worth a record get one (within reach, or apart with an axis to try
  // first next step, which the narrow phase leaves in the normal): most candidates of a
  // loose bed are apart, and writing a whole record for each of them cost more than
  // testing it. Each block of candidates appends its records to its own array, in order, and
  // finds its pairs' history from last step in one walk of the store: both are in key order.
  blockStarts.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (k == 0 || static_cast<std::size_t>(candidates[k].first) / kGroup !=
                      static_cast<std::size_t>(candidates[k - 1].first) / kGroup)
      blockStarts.push_back(k);
  const std::size_t blockCount = blockStarts.size();
  blockStarts.push_back(n);
  std::vector<StoreBlock>& nextBlocks = nextStore.blocks();
  nextBlocks.resize(blockCount);
  NarrowPhaseStats sum;
  const auto nb = static_cast<std::int64_t>(blockCount);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threadCount()) \
    if (static_cast<std::int64_t>(n) > kParallelMinPairs) reduction(+ : sum)
  for (std::int64_t blockIndex = 0; blockIndex < nb; ++blockIndex) {
    const auto b = static_cast<std::size_t>(blockIndex);
    narrowPhaseBlock(candidates, blockStarts[b], blockStarts[b + 1],
                     nextBlocks[static_cast<std::size_t>(blockIndex)], sum);
  }
  if (distributed())
    stepFound = sum;  // shared with the forces
  else
    stats += sum;
  // The new store. Touching pairs carry their tangential spring, and all keep their last
  // normal as next step's separating axis. A pair that leaves the broad phase's list, or
  // parts with no axis to keep, loses both.
  nextStore.index();
  std::swap(store, nextStore);
}

void WorldImpl::narrowPhaseBlock(const collision::ParticlePair* candidates, std::size_t begin,
                                 std::size_t end, StoreBlock& out, NarrowPhaseStats& sum) const {
  out.clear();
  ContactGeometry general;  // collide sets every field
  ContactStore::Finder history(store, contactKey(candidates[begin].first, candidates[begin].second));
  for (std::size_t k = begin; k < end; ++k) {
    const auto [a, b] = candidates[k];
    narrowPhasePair(a, b, history.find(contactKey(a, b)), general, out, sum);
  }
}

void WorldImpl::narrowPhasePair(ParticleId a, ParticleId b, const StoredRef& old, ContactGeometry& general,
                                StoreBlock& out, NarrowPhaseStats& sum) const {
  const geometry::Shape& sa = shapes[static_cast<std::size_t>(particles.shape[a])];
  const geometry::Shape& sb = shapes[static_cast<std::size_t>(particles.shape[b])];
  bool active = true;
  const ContactGeometry* g = nullptr;  // the general answer; null for two spheres
  StoredContact* rec = nullptr;
  if (sa.kind == geometry::ShapeKind::Sphere && sb.kind == geometry::ShapeKind::Sphere) {
    // Two spheres are one distance test, answered here: through collide, the call, the two
    // poses and the reset of a whole geometry cost a sphere bed a quarter of its narrow
    // phase. Apart, they keep no axis and get no record.
    ++sum.pairsTested;
    collision::PointTouch touch;
    if (!collision::collideSpheres(particles.position[a], sa.radius, particles.position[b], sb.radius, reach,
                                   touch))
      return;
    rec = &out.contacts.emplace_back(a, b, touch.normal, touch.point, touch.overlap, true);
  } else {
    // Apart by a gap that the two bodies cannot have closed since: the test would answer
    // as it did, and the record stays as it is.
    if (skipsApart() && old.extras && old.extras->clearance > travel[a] + travel[b] + reach + travelSlack()) {
      ++sum.pairsSkipped;
      out.contacts.push_back(*old.contact);
      out.contacts.back().extras = static_cast<std::int32_t>(out.extras.size());
      out.extras.push_back(*old.extras);
      return;
    }
    collision::PairHistory last;
    if (old.contact) {
      last.normal = old.contact->normal;
      last.apart = !old.contact->active;
    }
    if (old.extras) {
      last.kept = old.extras->kept;
      last.support = old.extras->support;
    }
    active = narrow->collide(particles.shape[a], poseOf(a), particles.shape[b], poseOf(b), last, reach, general, sum);
    if (!active && !(general.normal.squaredNorm() > 0.5)) return;
    rec = &out.contacts.emplace_back(a, b, general.normal, general.point, general.overlap, active);
    g = &general;
  }
  // A sphere pair's geometry has no extras of its own: it needs them only for rolling.
  const bool rolling = active && rollingLaw(a, b);
  ContactExtras* x = nullptr;
  if (g ? needsExtras(*g, rolling) : rolling) {
    rec->extras = static_cast<std::int32_t>(out.extras.size());
    x = &out.extras.emplace_back();
    if (g) setGeometry(*g, *rec, x);
    if (g && g->apartBy > 0) x->clearance = g->apartBy + travel[a] + travel[b];
  }
  // Springs live while the pair is within reach.
  if (active && old.contact) {
    rec->tangentialSpring = old.contact->tangentialSpring;
    if (x && old.extras) {
      x->rollingSpring = old.extras->rollingSpring;
      x->twistingSpring = old.extras->twistingSpring;
    }
  }
  if (rec->touching && g && g->centroidFallback) ++sum.centroidFallbacks;
}

void WorldImpl::stageForces() {
  ScopedStageTimer t(profile, Stage::Forces);
  const int nt = threadCount();
  omegaWorld.resize(particles.size());
  forParticleBlocks([&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) omegaWorld[i] = particles.omegaWorld(static_cast<ParticleId>(i));
  });
  const auto np = static_cast<std::int64_t>(particles.size());
  // The forces act at the positions of the step's end.
  const Vec3 gravity = scene.gravityAt(static_cast<double>(steps + 1) * dt);
  if (stepping) noteGravityWork(scene.gravityAt(static_cast<double>(steps) * dt), gravity);
#pragma omp parallel for schedule(static) num_threads(nt) if (np > kParallelMin)
  for (std::int64_t i = 0; i < np; ++i) {
    particles.force[i] = particles.mass[i] * gravity;
    particles.torque[i] = Vec3::Zero();
  }
  maxOverlapRatio = 0;
  // The sums are taken in key order on one thread, so that they do not depend on the
  // thread count.
  auto add = [&](const StoredContact& c) { sumContact(c.a, c.b, c.force, c.torqueA, c.torqueB, c.overlap); };
  // On one thread each contact is summed as soon as its law is applied, in the same order
  // as the second pass below: the same bits, without reading every record twice. Several
  // processes sum when all have shared their contacts.
  const bool serial = !distributed() && (nt == 1 || store.size() <= static_cast<std::size_t>(kParallelMinPairs));
  std::vector<StoreBlock>& blocks = store.blocks();
  const auto nb = static_cast<std::int64_t>(blocks.size());
  blockEnergy.assign(blocks.size(), ContactEnergy{});
  const bool perContact = workWindow > 0;
  if (perContact) {
    pairStepEnergy.resize(blocks.size());
    for (std::size_t k = 0; k < blocks.size(); ++k) pairStepEnergy[k].assign(blocks[k].contacts.size(), ContactEnergy{});
  }
#pragma omp parallel for schedule(static) num_threads(nt) if (!serial)
  for (std::int64_t blockIndex = 0; blockIndex < nb; ++blockIndex) {
    StoreBlock& block = blocks[static_cast<std::size_t>(blockIndex)];
    ContactEnergy& blockSum = blockEnergy[static_cast<std::size_t>(blockIndex)];
    for (StoredContact& c : block.contacts) {
      if (!c.active) continue;
      const ParticleId a = c.a, b = c.b;
      const Vec3& point = c.point;
      const ContactLaw& pairLaw = law(particles.material[a], particles.material[b]);
      ContactKinematics kin{contactVelocity(b, point) - contactVelocity(a, point),
                            contactMass(a, b, point, c.normal)};
      // Only Hertz and rolling resistance use the Hertz radius: a linear sphere bed skips
      // its quotient.
      if (pairLaw.model == ContactModel::HertzMindlin || pairLaw.muRolling > 0) {
        const double ra = contactRadius(a), rb = contactRadius(b);
        kin.effectiveRadius = ra * rb / (ra + rb);
      }
      // The diagnostic keeps each contact's terms; the ledger only their sum.
      ContactEnergy* own = perContact ? &pairStepEnergy[static_cast<std::size_t>(blockIndex)]
                                                       [static_cast<std::size_t>(&c - block.contacts.data())]
                                      : nullptr;
      applyLaw(pairLaw, kin, particles.position[a], omegaWorld[a], particles.position[b],
               omegaWorld[b], c, ContactStore::extrasOf(block, c), own ? *own : blockSum);
      if (own) blockSum += *own;
      if (serial) add(c);
    }
  }
  if (distributed()) return;  // summed when shared
  ledger.step = ContactEnergy{};
  for (const ContactEnergy& e : blockEnergy) ledger.step += e;
  if (serial) return;
  forEachStored([&](const StoredContact& c, const ContactExtras*) {
    if (c.active) add(c);
  });
}

// The contact law on one contact: its force on B, and the torques on A and B about their
// centres (friction's lever arm, the dashpot against rocking, rolling resistance). A contact
// without extras is a point contact under a law without rolling resistance: both of those
// torques are zero for it.
void WorldImpl::applyLaw(const ContactLaw& pairLaw, const ContactKinematics& kin, const Vec3& xa,
                         const Vec3& omegaA, const Vec3& xb, const Vec3& omegaB, StoredContact& c,
                         ContactExtras* x, ContactEnergy& energy) const {
  const Vec3& point = c.point;
  const double springDepth = x ? x->springDepth : -1.0;
  double spring = 0;
  c.force = contactForce(pairLaw, c.normal, c.overlap, springDepth, x ? x->springScale : 1.0,
                         x ? x->springTilt : Vec3(Vec3::Zero()), kin, dt, c.tangentialSpring, &energy, &spring);
  c.torqueA = (point - xa).cross(-c.force);
  c.torqueB = (point - xb).cross(c.force);
  if (!x) return;
  if (x->springArm != 0.0) {  // the spring's line of action (ContactGeometry::springArm)
    const Vec3 moment = x->springArm * spring * c.normal.cross(x->springTilt);
    c.torqueA -= moment;
    c.torqueB += moment;
  }
  const RockingInertia inertia =
      x->rockingRadius > 0 ? rockingInertia(c.a, c.b, point, c.normal) : RockingInertia{};
  const Vec3 rocking = rockingTorque(pairLaw, x->rocking, x->rockingRadius, inertia.point, spring, c.overlap,
                                     springDepth, kin, omegaB - omegaA, 0.1 * inertia.centres / dt);
  energy.rocking -= rocking.dot(omegaB - omegaA) * dt;
  const Vec3 rolling = rollingTorque(pairLaw, c.normal, c.overlap, springDepth, kin, omegaA - omegaB,
                                     c.force.dot(c.normal), dt, x->rollingSpring, &energy);
  const Vec3 twisting = twistingTorque(pairLaw, c.normal, c.overlap, springDepth, x->rocking.trace(), kin,
                                       omegaA - omegaB, c.force.dot(c.normal), dt, x->twistingSpring, &energy);
  c.torqueA = c.torqueA - rocking + rolling + twisting;  // in the order of the terms above: the same bits
  c.torqueB = c.torqueB + rocking - rolling - twisting;
}

void WorldImpl::stageWalls() {
  ScopedStageTimer t(profile, Stage::Walls);
  const std::size_t nw = walls.size();
  wallEnergy.clear();
  if (nw == 0) return;
  CDEM_ASSERT(wallSlots.size() == particles.size() * nw);
  // This process's particles: all of them, or with several processes those it owns.
  const auto [ownBegin, ownEnd] = ownedParticles();
  const auto np = static_cast<std::int64_t>(ownEnd), start = static_cast<std::int64_t>(ownBegin);
  wallDeepest.assign(particles.size(), -1);
  // After an insertion or a restore, every record is looked at once.
  if (wallLive.size() != wallSlots.size()) wallLive.assign(wallSlots.size(), 1);
  std::int64_t fallbacks = 0, skipped = 0;
  const bool skip = skipsApart();
  const double slack = travelSlack();
  // Each particle adds its own wall forces, in wall order, and each chunk of particles its
  // ledger terms: deterministic for any thread count.
  constexpr auto kChunk = static_cast<std::int64_t>(kGroup);
  const std::int64_t chunks = (np - start + kChunk - 1) / kChunk;
  wallEnergy.assign(static_cast<std::size_t>(chunks), ContactEnergy{});
  if (workWindow > 0) wallStepEnergy.assign(wallSlots.size(), ContactEnergy{});
#pragma omp parallel for schedule(static) num_threads(threadCount()) if (np - start > kParallelMin) \
    reduction(+ : fallbacks, skipped)
  for (std::int64_t chunk = 0; chunk < chunks; ++chunk) {
    ContactEnergy& energy = wallEnergy[static_cast<std::size_t>(chunk)];
    for (std::int64_t i = start + chunk * kChunk; i < std::min(np, start + (chunk + 1) * kChunk); ++i) {
      double deepest = 0;
      for (std::size_t w = 0; w < nw; ++w) {
        // Most particles are far from most walls: their records, reset when they last left,
        // are not touched, which spares writing a whole record per wall per step.
        const std::size_t slot = static_cast<std::size_t>(i) * nw + w;
        if (!wallLive[slot] && farFromWall(static_cast<ParticleId>(i), walls[w])) continue;
        // Apart by a gap the particle cannot have closed since (walls stand still): reset,
        // and stays so.
        if (skip && wallExtras[slot].clearance > travel[static_cast<std::size_t>(i)] + reach + slack) {
          ++skipped;
          continue;
        }
        wallLive[slot] = 1;
        fallbacks += wallContact(static_cast<ParticleId>(i), w, deepest, energy);
      }
    }
  }
  NarrowPhaseStats found;
  found.centroidFallbacks = fallbacks;
  found.wallsSkipped = skipped;
  if (distributed()) {
    stepFound += found;  // summed when shared
    return;
  }
  for (const ContactEnergy& e : wallEnergy) ledger.step += e;
  stats += found;
  noteDeepestWallContact();
}

int WorldImpl::wallContact(ParticleId p, std::size_t w, double& deepest, ContactEnergy& energy) {
  const auto i = static_cast<std::size_t>(p);
  const std::size_t slot = i * walls.size() + w;
  StoredContact& c = wallSlots[slot];
  ContactExtras& x = wallExtras[slot];
  const WallInfo& wall = walls[w];
  const Vec3& position = particles.position[i];
  c.a = p;
  c.b = kWallBase + static_cast<std::int32_t>(w);
  const ContactLaw& wallLaw = law(particles.material[i], wall.material);
  double apartBy = 0;
  ContactExtras* extras = wallGeometry(p, wall, wallLaw, c, x, apartBy);
  x.clearance = apartBy > 0 ? apartBy + travel[i] : 0.0;
  c.touching = c.active && c.overlap > 0;
  if (!c.active) {
    c.tangentialSpring = x.rollingSpring = Vec3::Zero();
    x.twistingSpring = 0.0;
    c.force = c.torqueA = c.torqueB = Vec3::Zero();
    wallLive[slot] = 0;
    return 0;
  }
  const Vec3& point = c.point;
  ContactKinematics kin{-contactVelocity(p, point), contactMass(p, c.b, point, c.normal), contactRadius(p)};
  // The wall stands still; its torque is not kept.
  if (workWindow > 0) {
    ContactEnergy& own = wallStepEnergy[slot];
    applyLaw(wallLaw, kin, position, omegaWorld[p], point, Vec3::Zero(), c, extras, own);
    energy += own;
  } else {
    applyLaw(wallLaw, kin, position, omegaWorld[p], point, Vec3::Zero(), c, extras, energy);
  }
  c.torqueB = Vec3::Zero();
  // Several processes add it when all have shared their pairs' forces, which come first.
  if (!distributed()) {
    particles.force[i] -= c.force;
    particles.torque[i] += c.torqueA;
  }
  if (!c.touching) return 0;
  if (c.overlap > deepest) {
    deepest = c.overlap;
    wallDeepest[i] = static_cast<std::int64_t>(slot);
  }
  return x.centroidFallback ? 1 : 0;
}

ContactExtras* WorldImpl::wallGeometry(ParticleId p, const WallInfo& wall, const ContactLaw& wallLaw,
                                       StoredContact& c, ContactExtras& x, double& apartBy) const {
  const collision::PlaneWall plane{wall.normal, wall.offset};
  const collision::CylinderWall cylinder{wall.radius};
  // A sphere against the vessel's side is answered here, as collideCylinder would answer it
  // (its core point is its centre; a smooth body's face-centroid point is the witness point,
  // on the wall's face), and with no rocking tensor or rolling spring to carry: the pose,
  // the geometry and those torques were most of this stage for a sphere bed.
  const geometry::Shape& shape = shapes[particles.shape[p]];
  if (shape.kind == geometry::ShapeKind::Sphere && wall.kind == WallInfo::Kind::CylinderInside &&
      scene.contactPoint.method != ContactPointMethod::BulletManifold &&
      !(anyRollingLaw && wallLaw.muRolling > 0)) {
    collision::PointTouch touch;
    c.active = collision::roundedPointOnCylinder(particles.position[p], shape.radius, cylinder, reach, touch);
    if (!c.active) {
      apartBy = -touch.overlap;
      touch = collision::PointTouch{};
    }
    c.normal = touch.normal;
    c.overlap = touch.overlap;
    c.point = touch.point;
    x.featureB = c.active && touch.overlap > 0 && usesFeatures(scene.contactPoint.method) ? FeatureKind::Face
                                                                                           : FeatureKind::Point;
    return nullptr;
  }
  ContactGeometry geometry;
  geometry.support = x.support;
  const Pose pose = poseOf(p);
  c.active = wall.kind == WallInfo::Kind::Plane
                 ? collision::collidePlane(pose, plane, reach, geometry, scene.contactPoint)
                 : collision::collideCylinder(pose, cylinder, reach, geometry, scene.contactPoint);
  apartBy = geometry.apartBy;
  setGeometry(geometry, c, &x);
  return &x;
}

// The deepest wall contact relative to its particle's size, found in particle order: the
// same on any thread count.
void WorldImpl::noteDeepestWallContact() {
  double worst = 0;
  std::int64_t worstSlot = -1;
  for (std::size_t i = 0; i < wallDeepest.size(); ++i) {
    if (wallDeepest[i] < 0) continue;
    const double ratio = wallSlots[static_cast<std::size_t>(wallDeepest[i])].overlap /
                         size(static_cast<ParticleId>(i));
    if (ratio > worst) {
      worst = ratio;
      worstSlot = wallDeepest[i];
    }
  }
  if (worst > maxOverlapRatio) {
    maxOverlapRatio = worst;
    maxOverlapA = wallSlots[static_cast<std::size_t>(worstSlot)].a;
    maxOverlapB = wallSlots[static_cast<std::size_t>(worstSlot)].b;
  }
}

void WorldImpl::stageLocalDamping() {
  if (!(scene.localDamping > 0)) return;
  ScopedStageTimer t(profile, Stage::Forces);
  if (stepping) noteLocalDamping();
  forParticleBlocks([&](std::size_t begin, std::size_t end) {
    localDamping(particles, scene.localDamping, begin, end);
  });
}

void WorldImpl::stageKick() {
  ScopedStageTimer t(profile, Stage::Kick);
  forParticleBlocks([&](std::size_t begin, std::size_t end) { kick(particles, dt, begin, end); });
}

void WorldImpl::checkState() const {
  const std::string advice = " (dt = " + formatNumber(dt, 4) + " s, smallest collision time " + formatNumber(tcMin, 4) +
                             " s): reduce time_step or time_step_fraction, or raise the stiffness";
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const bool finite = particles.position[i].allFinite() && particles.velocity[i].allFinite() &&
                        particles.omegaBody[i].allFinite();
    if (!finite)
      throw Error("step " + std::to_string(steps) + ": particle " + std::to_string(i) +
                  " has a non-finite position or velocity" + advice);
  }
  if (maxOverlapRatio > scene.maxOverlapFraction) {
    const World::WallFeature wall = wallFeatureOf(maxOverlapB);
    const std::string other = isWall(maxOverlapB) ? "wall " + std::to_string(wall.wall) +
                                                        (wall.feature >= 0 ? " (feature " + std::to_string(wall.feature) + ")" : "")
                                                   : "particle " + std::to_string(maxOverlapB);
    throw Error("step " + std::to_string(steps) + ": overlap of particle " +
                std::to_string(maxOverlapA) + " with " + other + " is " +
                formatNumber(100 * maxOverlapRatio, 4) + "% of the particle size, above max_overlap_fraction " +
                formatNumber(100 * scene.maxOverlapFraction, 4) + "%" + advice);
  }
  if (scene.vessel.present) {
    const double margin = 2 * lengthScale;
    const double outside = (scene.vessel.radius + margin) * (scene.vessel.radius + margin);
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const Vec3& x = particles.position[i];
      if (x.x() * x.x() + x.y() * x.y() > outside || x.z() < -margin)
        throw Error("step " + std::to_string(steps) + ": particle " + std::to_string(i) +
                    " left the vessel at (" + formatNumber(x.x(), 4) + ", " + formatNumber(x.y(), 4) + ", " + formatNumber(x.z(), 4) +
                    ") m" + advice);
    }
  }
}

}  // namespace cdem
