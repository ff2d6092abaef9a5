// Making a world from its compiled scene: the particles placed by hand, the insertions due at
// the start, the collision pipeline, the springs of a saved packing and the first forces.
#include <fmt/format.h>
#include <algorithm>

#include "cdem/dynamics/integrator.h"
#include "cdem/world/insertion.h"
#include "cdem/world/world_impl.h"

namespace cdem {

WorldImpl::WorldImpl(Model model, std::shared_ptr<Communicator> processes)
    : scene(std::move(model.scene)),
      shapes(std::move(model.shapes)),
      materialCount(model.materialCount),
      laws(std::move(model.laws)),
      anyRollingLaw(model.anyRollingLaw),
      walls(std::move(model.walls)),
      meshWalls(std::move(model.meshWalls)),
      lengthScale(model.lengthScale),
      skin(scene.skinFraction * model.lengthScale),
      dt(model.dt),
      tcMin(model.tcMin),
      warnings(std::move(model.warnings)) {
  if (processes && processes->size() > 1) comm = std::move(processes);
  for (const auto& wall : meshWalls) anyMeshWallMoves = anyMeshWallMoves || wall->motion.moving();
  profile.processes = comm ? comm->size() : 1;
  for (const geometry::Shape& s : shapes) {
    shapeRadii.push_back(s.boundingRadius);
    shapeNames.push_back(s.name);
  }
  placeParticles(model);
  for (FeedPlan& plan : model.feeds) feeds.emplace_back(std::move(plan));
  particleRoom = particles.size();
  for (const Feed& f : feeds) particleRoom += f.queue.size();
  particles.reserve(particleRoom);
  if (comm) {
    const auto n = static_cast<std::size_t>(comm->size());
    const std::size_t groups = (particleRoom + kGroup - 1) / kGroup;
    for (std::size_t r = 0; r <= n; ++r) ownedGroups.push_back((r * groups + n - 1) / n);
  }
  insertDue();
  broad = std::make_unique<collision::BroadPhase>(lengthScale);
  if (std::all_of(shapes.begin(), shapes.end(),
                  [](const geometry::Shape& s) { return s.kind == geometry::ShapeKind::Sphere; }))
    sphereList = std::make_unique<collision::SphereList>();
  narrow = std::make_unique<collision::NarrowPhase>(shapes, lengthScale, scene.contactPoint);
  resizeWallSlots();
  restoreContacts();
  computeForces();
  initialiseHalfStep(particles, dt);
  ledger.initial = ledgerBalance();
  setUp = true;
}

// The particles placed by hand; the random insertions come around them.
void WorldImpl::placeParticles(const Model& model) {
  for (const ParticleDef& d : scene.particles) {
    const ParticleId id = addParticle(model.shapeIds.at(d.shape), model.materialIds.at(d.material), d.position,
                                      d.orientation, d.fixed ? Vec3(Vec3::Zero()) : d.velocity,
                                      d.fixed ? Vec3(Vec3::Zero()) : d.angularVelocity, false);
    particles.fixed[static_cast<std::size_t>(id)] = d.fixed ? 1 : 0;
  }
}

void WorldImpl::restoreContacts() {
  const std::size_t nw = walls.size();
  std::vector<ContactRecord> packed;
  std::vector<ContactRecord> meshPacked;  // in the packing's order, which is key order
  for (std::size_t k = 0; k < scene.packing.contacts.size(); ++k) {
    const ContactRecord& c = scene.packing.contacts[k];
    const std::int32_t feature = k < scene.packing.contactFeatures.size() ? scene.packing.contactFeatures[k] : -1;
    if (feature >= 0) {
      meshPacked.push_back(meshWallRecord(c, feature));
      continue;
    }
    if (isWall(c.b)) {
      const std::size_t slot =
          static_cast<std::size_t>(c.a) * nw + static_cast<std::size_t>(c.b - kWallBase);
      wallSlots[slot].tangentialSpring = c.tangentialSpring;
      wallExtras[slot].rollingSpring = c.rollingSpring;
      wallExtras[slot].twistingSpring = c.twistingSpring;
      continue;
    }
    ContactRecord r;
    r.key = contactKey(c.a, c.b);
    r.a = c.a;
    r.b = c.b;
    r.tangentialSpring = c.tangentialSpring;
    r.rollingSpring = c.rollingSpring;
    r.twistingSpring = c.twistingSpring;
    r.lastNormal = c.geometry.normal;
    packed.push_back(r);
  }
  std::sort(packed.begin(), packed.end(),
            [](const ContactRecord& x, const ContactRecord& y) { return x.key < y.key; });
  StoreBlock restored;
  for (const ContactRecord& r : packed)
    if (owns(r.a)) restored.append(r);
  store.assign(std::move(restored));
  std::sort(meshPacked.begin(), meshPacked.end(),
            [](const ContactRecord& x, const ContactRecord& y) { return x.key < y.key; });
  meshStore.assign((particles.size() + kGroup - 1) / kGroup, StoreBlock{});
  for (const ContactRecord& r : meshPacked) meshStore[static_cast<std::size_t>(r.a) / kGroup].append(r, true);
}

ContactRecord WorldImpl::meshWallRecord(const ContactRecord& saved, std::int32_t feature) const {
  const std::size_t k = static_cast<std::size_t>(saved.b - kWallBase) - walls.size();
  const MeshWallInfo& wall = *meshWalls[k];
  if (feature >= wall.mesh.featureCount())
    throw SceneError(scene.sourceFile, "packing.contacts",
                     fmt::format("particle {}: feature {} of wall {} does not exist (it has {} features); the "
                                 "packing was written for another mesh",
                                 saved.a, feature, saved.b - kWallBase, wall.mesh.featureCount()));
  ContactRecord r;
  r.a = saved.a;
  r.b = kMeshFeatureBase + wall.firstFeature + feature;
  r.key = contactKey(r.a, r.b);
  r.tangentialSpring = saved.tangentialSpring;
  r.rollingSpring = saved.rollingSpring;
  r.twistingSpring = saved.twistingSpring;
  r.lastNormal = saved.geometry.normal;
  // Touching, so that the first step hands its springs on should the feature change.
  r.geometry.point = saved.geometry.point;
  r.touching = true;
  return r;
}

ParticleId WorldImpl::addParticle(ShapeId id, MaterialId m, const Vec3& x, const Quat& q,
                                 const Vec3& v, const Vec3& omega, bool placed) {
  const geometry::Shape& s = shapes[id];
  const double density = scene.materials[static_cast<std::size_t>(m)].density;
  const double mass = density * s.volume;
  const ParticleId i =
      particles.add(id, m, mass, density * s.principalMoments, s.boundingRadius, x, q, v, omega);
  if (placed) {
    // Free of contacts, it feels its weight only: the half-step state the integrator
    // would have set up, so that its first step is exact free flight.
    const Vec3 g = scene.gravityAt(time);
    particles.force[i] = mass * g;
    particles.velocityHalf[i] = v - 0.5 * dt * g;
    resizeWallSlots();
    ledger.inserted += leapfrogKinetic(static_cast<std::size_t>(i)) + potentialOf(static_cast<std::size_t>(i));
  }
  return i;
}

void WorldImpl::insertDue() {
  for (std::size_t k = 0; k < feeds.size(); ++k) {
    Feed& f = feeds[k];
    while (!f.done() && time >= f.nextTime() - 0.5 * dt) {
      const std::size_t due =
          std::min(f.queue.size(), static_cast<std::size_t>(f.def.dueAfter(f.placements)));
      ++f.placements;
      if (due <= f.placed) continue;
      // Only spheres that reach into the region's slab can meet a new particle.
      std::vector<std::pair<Vec3, double>> existing;
      for (std::size_t i = 0; i < particles.size(); ++i) {
        const double z = particles.position[i].z(), r = particles.boundingRadius[i];
        if (z + r > f.def.regionZMin && z - r < f.def.regionZMax)
          existing.emplace_back(particles.position[i], r);
      }
      std::vector<ShapeId> batch(f.queue.begin() + static_cast<std::ptrdiff_t>(f.placed),
                                 f.queue.begin() + static_cast<std::ptrdiff_t>(due));
      // All at once must fit; a batch or a stream that finds its region still full places
      // what fits and leaves the rest for the next placement.
      const bool partial = f.def.mode != InsertionMode::All;
      std::vector<Placement> done;
      try {
        done = placeBatch(f.def, batch, shapeRadii, shapeNames, f.rng, existing, partial);
      } catch (const Error& e) {
        // The insertion's key, which the io layer maps back to its line in the scene file.
        throw SceneError(scene.sourceFile, "insertion[" + std::to_string(k) + "].count",
                         fmt::format("at t = {:g} s: {}", time, e.what()));
      }
      std::copy(batch.begin(), batch.end(), f.queue.begin() + static_cast<std::ptrdiff_t>(f.placed));
      for (const Placement& pl : done)
        addParticle(pl.shape, f.material, pl.position, pl.orientation, f.def.velocity,
                    Vec3::Zero(), setUp);
      f.placed += done.size();
      // Nothing more can come for this feed until the next placement time.
      if (done.size() < batch.size()) break;
    }
  }
}

}  // namespace cdem
