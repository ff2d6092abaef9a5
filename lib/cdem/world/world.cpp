#include "cdem/world/world.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "cdem/collision/broad_phase.h"
#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/sphere_list.h"
#include "cdem/collision/walls.h"
#include "cdem/contact/contact_store.h"
#include "cdem/contact/force_law.h"
#include "cdem/dynamics/integrator.h"
#include "cdem/geometry/generators.h"
#include "cdem/hash.h"
#include "cdem/world/byte_codec.h"
#include "cdem/world/insertion.h"

namespace cdem {

namespace {

// Below these many items a parallel loop costs more in thread wake-ups than it saves:
// per-particle updates cost ~0.05 us, a narrow-phase pair ~1 us.
constexpr std::int64_t kParallelMin = 4096;
constexpr std::int64_t kParallelMinPairs = 128;
// Candidates per block of the narrow phase: each block's kept records go to its own array,
// in order, so the store is packed without a copy. Small enough to share out pairs of very
// different cost; fixed, so the blocks do not depend on the thread count.
constexpr std::size_t kPairBlock = 256;

std::string num(double x) { return formatNumber(x, 4); }

// Counters summed over threads; integer sums, so the order does not matter.
#pragma omp declare reduction(+ : NarrowPhaseStats : omp_out += omp_in)

geometry::PopulationParams populationParams(const PopulationDef& d) {
  geometry::PopulationParams p;
  p.count = d.count;
  p.sizeMean = d.size.mean;
  p.sizeSpread = d.size.spread;
  p.elongationMean = d.elongation.mean;
  p.elongationSpread = d.elongation.spread;
  p.flatnessMean = d.flatness.mean;
  p.flatnessSpread = d.flatness.spread;
  p.vertices = d.vertices;
  p.seed = d.seed;
  return p;
}

geometry::Shape buildShape(const ShapeDef& d, const std::string& file) {
  try {
    switch (d.type) {
      case ShapeType::Sphere: return geometry::makeSphere(d.name, d.radius);
      case ShapeType::Cuboid: return geometry::makeCuboid(d.name, d.edges, d.rounding);
      case ShapeType::Tetrahedron:
        return geometry::makePolyhedron(
            d.name, geometry::tetrahedronVertices(d.edge, d.heightRatio, d.eccentricity), d.rounding);
      case ShapeType::Polyhedron: return geometry::makePolyhedron(d.name, d.vertices, d.rounding);
      case ShapeType::Ellipsoid:
        if (d.facets > 0)
          return geometry::makePolyhedron(
              d.name, geometry::ellipsoidPolyhedronVertices(d.semiAxes, d.facets), d.rounding);
        return geometry::makeEllipsoid(d.name, d.semiAxes, d.rounding);
      case ShapeType::Cylinder:
        if (d.facets > 0)
          return geometry::makePolyhedron(
              d.name, geometry::cylinderPrismVertices(d.diameter, d.length, d.facets), d.rounding);
        return geometry::makeCylinder(d.name, d.diameter, d.length, d.rounding);
      case ShapeType::Sand:
      case ShapeType::Woodchips:
        // Populations are expanded into their members before any shape is built.
        throw Error("internal: a population reached buildShape");
    }
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(file, d.line, 0, "shape '" + d.name + "': " + e.what());
  }
  throw Error("unknown shape type");
}

}  // namespace

class WorldImpl {
 public:
  using Pose = collision::Pose;
  explicit WorldImpl(const SceneDef& scene);
  void step();
  void computeForces();

  // The stages of one step, in order.
  void stageKickDrift();
  void stageBroadPhase();
  void stageNarrowPhase();
  void stageForces();
  void stageWalls();
  void stageLocalDamping();
  void applyLaw(const ContactLaw& pairLaw, const ContactKinematics& kin, const Vec3& xa,
                const Vec3& omegaA, const Vec3& xb, const Vec3& omegaB, StoredContact& c,
                ContactExtras* x) const;
  void stageKick();
  /// Springs of a saved packing's contacts, for the first narrow phase to continue.
  void restoreContacts();
  void checkState() const;
  /// Appends a particle of shape s; `placed` is true for one inserted during the run,
  /// whose leapfrog state then starts from its weight alone (it touches nothing).
  ParticleId addParticle(ShapeId s, MaterialId m, const Vec3& x, const Quat& q, const Vec3& v,
                         const Vec3& omega, bool placed);

  Pose poseOf(ParticleId i) const {
    return collision::Pose{&shapes[static_cast<std::size_t>(particles.shape[i])],
                           particles.position[i], particles.orientation[i]};
  }
  collision::Aabb tightBox(ParticleId i) const;
  /// Valid from the start of the force stage to the end of the step's forces.
  Vec3 contactVelocity(ParticleId i, const Vec3& point) const {
    return particles.velocity[i] + omegaWorld[i].cross(point - particles.position[i]);
  }
  /// What particle i adds to the inverse of the mass a normal force at `point` along n meets:
  /// 1/m + (r x n)^T I^-1 (r x n), r from its centre; 0 when it is held. A sphere's force
  /// acts along its centre's line, so its share is 1/m alone.
  double inverseMassAt(ParticleId i, const Vec3& point, const Vec3& n) const {
    if (particles.fixed[i]) return 0.0;
    const double inverse = 1.0 / particles.mass[i];
    if (shapes[static_cast<std::size_t>(particles.shape[i])].kind == geometry::ShapeKind::Sphere) return inverse;
    const Vec3 arm = particles.orientation[i].conjugate() * (point - particles.position[i]).cross(n);
    return inverse + arm.cwiseQuotient(particles.inertiaBody[i]).dot(arm);
  }
  /// The mass of a contact as its normal dashpot sees it: the two bodies' inverse masses at
  /// the point, turning included (b may be a wall). A corner far from the centres meets a
  /// much lighter body than the reduced mass, and a dashpot set from the reduced mass then
  /// overdamps it beyond what the explicit step can integrate: a tetrahedron wedged by its
  /// corners between a wall, the floor and a neighbour swung its forces between zero and
  /// tens of newtons from step to step. Two spheres, or a sphere and a wall, keep the
  /// reduced mass to the bit.
  double contactMass(ParticleId a, std::int32_t b, const Vec3& point, const Vec3& n) const {
    const bool sphereA = shapes[static_cast<std::size_t>(particles.shape[a])].kind == geometry::ShapeKind::Sphere;
    // A held body against a wall or another held body moves nowhere: its own mass stands.
    if (isWall(b)) {
      if (sphereA || particles.fixed[a]) return particles.mass[a];
      return 1.0 / inverseMassAt(a, point, n);
    }
    const bool sphereB = shapes[static_cast<std::size_t>(particles.shape[b])].kind == geometry::ShapeKind::Sphere;
    const double inverse = inverseMassAt(a, point, n) + inverseMassAt(b, point, n);
    if ((sphereA && sphereB) || !(inverse > 0)) return particles.reducedMass(a, b);
    return 1.0 / inverse;
  }
  /// The radius Hertz's law sees: a sphere's, or that of the sphere of equal volume (m).
  double contactRadius(ParticleId i) const {
    return 0.5 * shapes[static_cast<std::size_t>(particles.shape[i])].equivalentDiameter;
  }
  const ContactLaw& law(MaterialId a, MaterialId b) const {
    return laws[static_cast<std::size_t>(a) * materialCount + static_cast<std::size_t>(b)];
  }
  int threadCount() const { return threads > 0 ? threads : omp_get_max_threads(); }
  /// Runs f(begin, end) over the particles in one contiguous block per thread: the
  /// integrator's loops then run inside one call, with its arrays' addresses held.
  template <class F>
  void forParticleBlocks(F&& f) const {
    const auto n = static_cast<std::int64_t>(particles.size());
#pragma omp parallel num_threads(threadCount()) if (n > kParallelMin)
    {
      const std::int64_t t = omp_get_thread_num(), nt = omp_get_num_threads();
      f(static_cast<std::size_t>(n * t / nt), static_cast<std::size_t>(n * (t + 1) / nt));
    }
  }
  double size(ParticleId i) const { return shapes[particles.shape[i]].equivalentDiameter; }
  /// Calls f(contact, extras or null) on every pair of the contact store, in key order.
  template <class F>
  void forEachStored(F&& f) const {
    store.forEach(f);
  }
  /// Whether the law of particles a and b has rolling resistance, whose spring the pair
  /// then keeps in its extras.
  bool rollingLaw(ParticleId a, ParticleId b) const {
    return anyRollingLaw && law(particles.material[a], particles.material[b]).muRolling > 0;
  }
  /// The record of a wall slot, as the world hands it out.
  ContactRecord wallRecord(std::size_t slot) const { return toRecord(wallSlots[slot], &wallExtras[slot]); }
  void resizeWallSlots() {
    wallSlots.resize(particles.size() * walls.size(), StoredContact{});
    wallExtras.resize(wallSlots.size(), ContactExtras{});
  }

  SceneDef scene;
  std::vector<geometry::Shape> shapes;
  std::size_t materialCount = 0;
  std::vector<ContactLaw> laws;
  std::vector<bool> lawDefined;
  // Some law has rolling resistance: without one, no candidate looks its law up for it.
  bool anyRollingLaw = false;
  std::vector<WallInfo> walls;
  Particles particles;

  /// An insertion still placing particles: its shapes in placement order, how many are
  /// placed, and its own random stream, so that each batch depends only on the scene.
  struct Feed {
    InsertionDef def;
    MaterialId material = 0;
    std::vector<std::vector<ShapeId>> groups;
    std::vector<ShapeId> queue;
    std::size_t placed = 0;
    int placements = 0;  // placements run so far
    Random rng{1};
    double nextTime() const { return def.startTime + placements * def.interval; }
    bool done() const { return placed == queue.size(); }
  };
  std::vector<Feed> feeds;
  std::vector<double> shapeRadii;
  std::vector<std::string> shapeNames;
  /// Runs the placements of every feed that are due at the current time.
  void insertDue();

  double lengthScale = 1.0;  // smallest equivalent diameter (m)
  double skin = 0.0;
  double reach = 0.0;  // gap (m) within which pairs enter the force stage
  double dt = 0.0;
  double tcMin = 0.0;
  double time = 0.0;
  std::int64_t steps = 0;
  int threads = 0;

  std::unique_ptr<collision::BroadPhase> broad;
  // A scene of spheres only takes its candidates from a neighbour list instead.
  std::unique_ptr<collision::SphereList> sphereList;
  std::unique_ptr<collision::NarrowPhase> narrow;
  std::vector<collision::ParticlePair> boxPairs;  // the tree's candidates, when it has them
  // Each particle's angular velocity in the world frame, rotated once per step for all its
  // contacts (a contact used it four times, a quaternion rotation each).
  std::vector<Vec3> omegaWorld;
  // The contact store: last step's kept candidates, in key order, as consecutive blocks
  // (one per kPairBlock candidates; a restored store is one block). The narrow phase writes
  // the next store into `nextStore` while it reads this one, then the two swap: copying the
  // kept records into one array cost a quarter of a sphere bed's step.
  ContactStore store, nextStore;
  // Per particle * walls + wall: its record, and its extras (every slot has them: a wall
  // contact is a face contact for any flat-faced particle).
  std::vector<StoredContact> wallSlots;
  std::vector<ContactExtras> wallExtras;
  std::vector<std::int64_t> wallDeepest; // per particle: its deepest wall slot, or -1
  // Per wall slot: 0 once reset and out of reach. Apart from the records, so that a far
  // particle's check reads a byte, not a record's cache lines.
  std::vector<std::uint8_t> wallLive;
  mutable std::vector<ContactRecord> allContacts;
  mutable std::int64_t allContactsStep = -1;
  double maxOverlapRatio = 0.0;
  ParticleId maxOverlapA = -1;
  std::int32_t maxOverlapB = -1;

  StepProfile profile;
  NarrowPhaseStats stats;
  std::vector<std::string> warnings;
};

WorldImpl::WorldImpl(const SceneDef& sceneDef) : scene(sceneDef) {
  const std::string& file = scene.sourceFile;
  // Materials and their laws.
  std::map<std::string, MaterialId> materialIds;
  for (const MaterialDef& m : scene.materials) {
    if (!(m.density > 0) || !std::isfinite(m.density))
      throw InputError(file, 0, 0, "material '" + m.name + "': density must be > 0 kg/m^3");
    materialIds[m.name] = static_cast<MaterialId>(materialIds.size());
  }
  auto materialId = [&](const std::string& name, const std::string& where) {
    auto it = materialIds.find(name);
    if (it == materialIds.end()) throw InputError(file, 0, 0, where + ": unknown material '" + name + "'");
    return it->second;
  };
  materialCount = materialIds.size();

  // Shapes. A population (sand, woodchips) is a group of unique shapes named name#k; an
  // insertion that asks for the population's name draws its members in equal numbers.
  std::map<std::string, ShapeId> shapeIds;
  std::map<std::string, std::vector<ShapeId>> shapeGroups;
  for (const ShapeDef& d : scene.shapes) {
    std::vector<ShapeId>& group = shapeGroups[d.name];
    if (d.type == ShapeType::Sand || d.type == ShapeType::Woodchips) {
      std::vector<std::vector<Vec3>> grains;
      try {
        grains = geometry::randomConvexPopulation(populationParams(d.population));
      } catch (const InputError&) {
        throw;
      } catch (const Error& e) {
        throw InputError(file, d.line, 0, "shape '" + d.name + "': " + e.what());
      }
      for (std::size_t k = 0; k < grains.size(); ++k) {
        ShapeDef member = d;
        member.name = d.name + "#" + std::to_string(k);
        member.type = ShapeType::Polyhedron;
        member.vertices = grains[k];
        shapeIds[member.name] = static_cast<ShapeId>(shapes.size());
        group.push_back(static_cast<ShapeId>(shapes.size()));
        shapes.push_back(buildShape(member, file));
      }
      continue;
    }
    shapeIds[d.name] = static_cast<ShapeId>(shapes.size());
    group.push_back(static_cast<ShapeId>(shapes.size()));
    shapes.push_back(buildShape(d, file));
  }

  // Walls.
  if (scene.vessel.present) {
    const MaterialId m = materialId(scene.vessel.material, "vessel");
    walls.push_back(WallInfo{WallInfo::Kind::Plane, Vec3::UnitZ(), 0.0, scene.vessel.radius,
                             scene.vessel.height, m});
    walls.push_back(WallInfo{WallInfo::Kind::CylinderInside, Vec3::UnitZ(), 0.0,
                             scene.vessel.radius, scene.vessel.height, m});
  }
  for (const PlaneDef& p : scene.planes) {
    const Vec3 n = p.normal.normalized();
    walls.push_back(WallInfo{WallInfo::Kind::Plane, n, n.dot(p.point), 0.0, 0.0,
                             materialId(p.material, "plane")});
  }

  // Particles: first those placed by hand, then the random insertions around them.
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    const ParticleDef& d = scene.particles[k];
    const std::string where = "particle " + std::to_string(k + 1);
    auto it = shapeIds.find(d.shape);
    if (it == shapeIds.end()) throw InputError(file, 0, 0, where + ": unknown shape '" + d.shape + "'");
    const ParticleId id = addParticle(it->second, materialId(d.material, where), d.position,
                                      d.orientation, d.fixed ? Vec3(Vec3::Zero()) : d.velocity,
                                      d.fixed ? Vec3(Vec3::Zero()) : d.angularVelocity, false);
    particles.fixed[static_cast<std::size_t>(id)] = d.fixed ? 1 : 0;
  }
  for (const geometry::Shape& s : shapes) {
    shapeRadii.push_back(s.boundingRadius);
    shapeNames.push_back(s.name);
  }
  for (std::size_t k = 0; k < scene.insertions.size(); ++k) {
    Feed f;
    f.def = scene.insertions[k];
    f.material = materialId(f.def.material, "insertion " + std::to_string(k + 1));
    for (const ShapeFraction& sf : f.def.shapes) {
      auto it = shapeGroups.find(sf.shape);
      if (it == shapeGroups.end())
        throw InputError(file, 0, 0, "insertion " + std::to_string(k + 1) + ": unknown shape '" + sf.shape + "'");
      f.groups.push_back(it->second);
    }
    f.rng = Random(f.def.seed);
    f.queue = insertionOrder(f.def, f.groups, f.rng);
    feeds.push_back(std::move(f));
  }
  insertDue();

  lengthScale = std::numeric_limits<double>::infinity();
  for (const geometry::Shape& s : shapes) lengthScale = std::min(lengthScale, s.equivalentDiameter);
  if (!std::isfinite(lengthScale)) lengthScale = 1.0;
  skin = scene.skinFraction * lengthScale;

  // Contact laws. collisionTime refers to the lightest pair that can meet: two of the
  // lightest particles of the two materials, or the lightest particle against a wall.
  std::vector<double> lightest(materialCount, std::numeric_limits<double>::infinity());
  std::vector<double> smallest(materialCount, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < particles.size(); ++i) {
    auto m = static_cast<std::size_t>(particles.material[i]);
    lightest[m] = std::min(lightest[m], particles.mass[i]);
    smallest[m] = std::min(smallest[m], contactRadius(static_cast<ParticleId>(i)));
  }
  // Particles still to come set the laws as well: the step must resolve their contacts.
  for (const Feed& f : feeds) {
    const auto m = static_cast<std::size_t>(f.material);
    for (std::size_t k = f.placed; k < f.queue.size(); ++k) {
      const geometry::Shape& sh = shapes[f.queue[k]];
      lightest[m] = std::min(lightest[m], scene.materials[m].density * sh.volume);
      smallest[m] = std::min(smallest[m], 0.5 * sh.equivalentDiameter);
    }
  }
  laws.assign(materialCount * materialCount, ContactLaw{});
  lawDefined.assign(materialCount * materialCount, false);
  std::vector<double> pairTc(materialCount * materialCount, 0.0);
  for (const InteractionDef& d : scene.interactions) {
    const auto a = static_cast<std::size_t>(materialId(d.materialA, "interaction"));
    const auto b = static_cast<std::size_t>(materialId(d.materialB, "interaction"));
    // The reference pair: two of the lightest (smallest) particles, or one on a wall.
    auto pairOf = [](double x, double y) {
      if (std::isfinite(x) && std::isfinite(y)) return x * y / (x + y);
      return std::isfinite(x) ? x : (std::isfinite(y) ? y : 1.0);
    };
    const double mRef = pairOf(lightest[a], lightest[b]);
    ContactLaw law;
    law.tangentialDampingRatio = d.tangentialDampingRatio;
    law.mu = d.friction;
    law.muRolling = d.rollingFriction;
    law.rollingDampingRatio = d.rollingDampingRatio;
    double tc;
    if (d.model == ContactModelDef::Linear) {
      law.beta = dampingRatioFromRestitution(d.restitution);
      law.kn = d.stiffness > 0 ? d.stiffness
                               : stiffnessFromCollisionTime(d.collisionTime, mRef, d.restitution);
      law.kt = d.tangentialStiffnessRatio * law.kn;
      tc = collisionTime(law.kn, mRef, law.beta);
    } else {
      const MaterialDef& ma = scene.materials[a];
      const MaterialDef& mb = scene.materials[b];
      for (const MaterialDef* m : {&ma, &mb})
        if (!(m->youngsModulus > 0))
          throw InputError(file, 0, 0, "material '" + m->name + "': a Hertz-Mindlin interaction "
                                       "needs youngs_modulus (Pa, > 0)");
      // 1/E* and 1/G*; an infinite modulus (a rigid wall) adds nothing.
      auto compliance = [](const MaterialDef& m, double factor) { return factor / m.youngsModulus; };
      const double nuA = ma.poissonRatio, nuB = mb.poissonRatio;
      law.model = ContactModel::HertzMindlin;
      law.eStar = 1.0 / (compliance(ma, 1 - nuA * nuA) + compliance(mb, 1 - nuB * nuB));
      law.gStar = 1.0 / (compliance(ma, 2 * (2 - nuA) * (1 + nuA)) +
                         compliance(mb, 2 * (2 - nuB) * (1 + nuB)));
      law.alpha = hertzDampingFromRestitution(d.restitution);
      tc = hertzCollisionTime(law.eStar, pairOf(smallest[a], smallest[b]), mRef, d.impactSpeed);
    }
    for (auto [i, j] : {std::pair{a, b}, std::pair{b, a}}) {
      laws[i * materialCount + j] = law;
      lawDefined[i * materialCount + j] = true;
    }
    pairTc[a * materialCount + b] = pairTc[b * materialCount + a] = tc;
    anyRollingLaw = anyRollingLaw || law.muRolling > 0;
  }
  // Every pair that can meet needs a law; its t_c bounds the time step.
  tcMin = std::numeric_limits<double>::infinity();
  auto require = [&](std::size_t a, std::size_t b, const std::string& what) {
    if (!lawDefined[a * materialCount + b])
      throw InputError(file, 0, 0, "no [[interaction]] for materials '" +
                                       scene.materials[a].name + "' and '" +
                                       scene.materials[b].name + "' (" + what + ")");
    tcMin = std::min(tcMin, pairTc[a * materialCount + b]);
  };
  for (std::size_t a = 0; a < materialCount; ++a) {
    if (!std::isfinite(lightest[a])) continue;
    for (std::size_t b = a; b < materialCount; ++b)
      if (std::isfinite(lightest[b])) require(a, b, "particle-particle");
    for (const WallInfo& w : walls) require(a, static_cast<std::size_t>(w.material), "particle-wall");
  }
  if (!std::isfinite(tcMin)) tcMin = 1.0;
  dt = scene.timeStep > 0 ? scene.timeStep : scene.timeStepFraction * tcMin;
  if (scene.timeStep > 0 && scene.timeStep > 0.1 * tcMin)
    warnings.push_back("time_step " + num(scene.timeStep) + " s is larger than a tenth of the " +
                       "smallest collision time " + num(tcMin) +
                       " s: contacts are resolved in fewer than 10 steps and restitution will be wrong");

  broad = std::make_unique<collision::BroadPhase>(lengthScale);
  if (std::all_of(shapes.begin(), shapes.end(),
                  [](const geometry::Shape& s) { return s.kind == geometry::ShapeKind::Sphere; }))
    sphereList = std::make_unique<collision::SphereList>();
  narrow = std::make_unique<collision::NarrowPhase>(shapes, lengthScale, scene.contactPoint);
  resizeWallSlots();
  restoreContacts();
  computeForces();
  initialiseHalfStep(particles, dt);
}

void WorldImpl::restoreContacts() {
  const std::size_t nw = walls.size();
  std::vector<ContactRecord> packed;
  for (const SavedContact& c : scene.packing.contacts) {
    if (isWall(c.b)) {
      const std::size_t slot =
          static_cast<std::size_t>(c.a) * nw + static_cast<std::size_t>(c.b - kWallBase);
      wallSlots[slot].tangentialSpring = c.tangentialSpring;
      wallExtras[slot].rollingSpring = c.rollingSpring;
      continue;
    }
    ContactRecord r;
    r.key = contactKey(c.a, c.b);
    r.a = c.a;
    r.b = c.b;
    r.tangentialSpring = c.tangentialSpring;
    r.rollingSpring = c.rollingSpring;
    r.lastNormal = c.normal;
    packed.push_back(r);
  }
  std::sort(packed.begin(), packed.end(),
            [](const ContactRecord& x, const ContactRecord& y) { return x.key < y.key; });
  StoreBlock restored;
  for (const ContactRecord& r : packed) restored.append(r);
  store.assign(std::move(restored));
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
  }
  return i;
}

void WorldImpl::insertDue() {
  for (Feed& f : feeds) {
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
      const std::vector<Placement> done =
          placeBatch(f.def, batch, shapeRadii, shapeNames, f.rng, existing, partial);
      std::copy(batch.begin(), batch.end(), f.queue.begin() + static_cast<std::ptrdiff_t>(f.placed));
      for (const Placement& pl : done)
        addParticle(pl.shape, f.material, pl.position, pl.orientation, f.def.velocity,
                    Vec3::Zero(), steps > 0 || dt > 0);
      f.placed += done.size();
      // Nothing more can come for this feed until the next placement time.
      if (done.size() < batch.size()) break;
    }
  }
}

collision::Aabb WorldImpl::tightBox(ParticleId i) const {
  const geometry::Shape& s = shapes[particles.shape[i]];
  const Vec3& x = particles.position[i];
  if (s.kind == geometry::ShapeKind::Sphere) {
    const Vec3 r = Vec3::Constant(s.radius);
    return collision::Aabb{x - r, x + r};
  }
  if (s.kind != geometry::ShapeKind::Polyhedron) {
    // Curved cores: six analytic support queries give the exact box.
    const Pose p = poseOf(i);
    collision::Aabb box;
    for (int k = 0; k < 3; ++k) {
      box.hi[k] = collision::supportWorld(p, Vec3::Unit(k))[k];
      box.lo[k] = collision::supportWorld(p, -Vec3::Unit(k))[k];
    }
    return box;
  }
  // The core's vertices turned into the world once: cheaper than six support queries.
  const Mat3 R = particles.orientation[i].toRotationMatrix();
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
  stageLocalDamping();
}

// One time step: a table of contents. Each stage is timed into `profile`.
void WorldImpl::step() {
  insertDue();
  stageKickDrift();
  computeForces();
  stageKick();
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
  for (std::size_t i = 0; i < particles.size(); ++i)
    fastest = std::max(fastest, particles.velocity[i].norm() +
                                    particles.omegaBody[i].norm() * particles.boundingRadius[i]);
  reach = fastest * dt;
  // Spheres only: the boxes and the tree are not needed. The list holds every pair within
  // the skin and is rebuilt when a sphere has moved half of it, so a bed at rest costs a
  // pass over the positions; its candidates lead the narrow phase to the same contacts.
  if (sphereList) {
    sphereList->update(particles.position, particles.boundingRadius, skin, reach);
    return;
  }
  // Tree updates stay serial: Debian's Bullet is not thread-safe.
  const Vec3 grow = Vec3::Constant(0.5 * reach);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    collision::Aabb box = tightBox(static_cast<ParticleId>(i));
    box.lo -= grow;
    box.hi += grow;
    broad->update(static_cast<ParticleId>(i), box, skin);
  }
  broad->pairs(boxPairs);
}

void WorldImpl::stageNarrowPhase() {
  ScopedStageTimer t(profile, Stage::NarrowPhase);
  const std::vector<collision::ParticlePair>& candidates = sphereList ? sphereList->pairs() : boxPairs;
  const std::size_t n = candidates.size();
  // Only the pairs worth a record get one (within reach, or apart with an axis to try
  // first next step, which the narrow phase leaves in the normal): most candidates of a
  // loose bed are apart, and writing a whole record for each of them cost more than
  // testing it. Each block of candidates appends its records to its own array, in order, and
  // finds its pairs' history from last step in one walk of the store: both are in key order.
  const std::size_t blockCount = (n + kPairBlock - 1) / kPairBlock;
  std::vector<StoreBlock>& nextBlocks = nextStore.blocks();
  nextBlocks.resize(blockCount);
  NarrowPhaseStats sum;
  const auto nb = static_cast<std::int64_t>(blockCount);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threadCount()) \
    if (static_cast<std::int64_t>(n) > kParallelMinPairs) reduction(+ : sum)
  for (std::int64_t blockIndex = 0; blockIndex < nb; ++blockIndex) {
    StoreBlock& out = nextBlocks[static_cast<std::size_t>(blockIndex)];
    out.clear();
    const std::size_t begin = static_cast<std::size_t>(blockIndex) * kPairBlock;
    const std::size_t end = std::min(n, begin + kPairBlock);
    ContactGeometry general;  // collide sets every field
    ContactStore::Finder history(store, contactKey(candidates[begin].first, candidates[begin].second));
    for (std::size_t k = begin; k < end; ++k) {
      const auto [a, b] = candidates[k];
      const StoredRef old = history.find(contactKey(a, b));
      const geometry::Shape& sa = shapes[static_cast<std::size_t>(particles.shape[a])];
      const geometry::Shape& sb = shapes[static_cast<std::size_t>(particles.shape[b])];
      bool active = true;
      const ContactGeometry* g = nullptr;  // the general answer; null for two spheres
      StoredContact* rec = nullptr;
      if (sa.kind == geometry::ShapeKind::Sphere && sb.kind == geometry::ShapeKind::Sphere) {
        // Two spheres are one distance test, answered here: through collide, the call, the
        // two poses and the reset of a whole geometry cost a sphere bed a quarter of its
        // narrow phase. Apart, they keep no axis and get no record.
        ++sum.pairsTested;
        collision::PointTouch touch;
        if (!collision::collideSpheres(particles.position[a], sa.radius, particles.position[b], sb.radius,
                                       reach, touch))
          continue;
        rec = &out.contacts.emplace_back(a, b, touch.normal, touch.point, touch.overlap, true);
      } else {
        const Vec3 guess = old.contact ? old.contact->normal : Vec3::Zero();
        active = narrow->collide(particles.shape[a], poseOf(a), particles.shape[b], poseOf(b), guess,
                                 reach, general, sum);
        if (!active && !(general.normal.squaredNorm() > 0.5)) continue;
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
      }
      // Springs live while the pair is within reach.
      if (active && old.contact) {
        rec->tangentialSpring = old.contact->tangentialSpring;
        if (x && old.extras) x->rollingSpring = old.extras->rollingSpring;
      }
      if (rec->touching && g && g->centroidFallback) ++sum.centroidFallbacks;
    }
  }
  stats += sum;
  // The new store. Touching pairs carry their tangential spring, and all keep their last
  // normal as next step's separating axis. A pair that leaves the broad phase's list, or
  // parts with no axis to keep, loses both.
  nextStore.index();
  std::swap(store, nextStore);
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
#pragma omp parallel for schedule(static) num_threads(nt) if (np > kParallelMin)
  for (std::int64_t i = 0; i < np; ++i) {
    particles.force[i] = particles.mass[i] * gravity;
    particles.torque[i] = Vec3::Zero();
  }
  maxOverlapRatio = 0;
  // The sums are taken in key order on one thread, so that they do not depend on the
  // thread count.
  auto add = [&](const StoredContact& c) {
    particles.force[c.a] -= c.force;
    particles.force[c.b] += c.force;
    particles.torque[c.a] += c.torqueA;
    particles.torque[c.b] += c.torqueB;
    const double ratio = c.overlap / std::min(size(c.a), size(c.b));
    if (ratio > maxOverlapRatio) {
      maxOverlapRatio = ratio;
      maxOverlapA = c.a;
      maxOverlapB = c.b;
    }
  };
  // On one thread each contact is summed as soon as its law is applied, in the same order
  // as the second pass below: the same bits, without reading every record twice.
  const bool serial = nt == 1 || store.size() <= static_cast<std::size_t>(kParallelMinPairs);
  std::vector<StoreBlock>& blocks = store.blocks();
  const auto nb = static_cast<std::int64_t>(blocks.size());
#pragma omp parallel for schedule(static) num_threads(nt) if (!serial)
  for (std::int64_t blockIndex = 0; blockIndex < nb; ++blockIndex) {
    StoreBlock& block = blocks[static_cast<std::size_t>(blockIndex)];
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
      applyLaw(pairLaw, kin, particles.position[a], omegaWorld[a], particles.position[b],
               omegaWorld[b], c, ContactStore::extrasOf(block, c));
      if (serial) add(c);
    }
  }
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
                         ContactExtras* x) const {
  const Vec3& point = c.point;
  const double springDepth = x ? x->springDepth : -1.0;
  c.force = contactForce(pairLaw, c.normal, c.overlap, springDepth, x ? x->springScale : 1.0, kin, dt,
                         c.tangentialSpring);
  c.torqueA = (point - xa).cross(-c.force);
  c.torqueB = (point - xb).cross(c.force);
  if (!x) return;
  const Vec3 rocking = rockingTorque(pairLaw, x->rocking, c.overlap, springDepth, kin, omegaB - omegaA);
  const Vec3 rolling = rollingTorque(pairLaw, c.normal, c.overlap, springDepth, kin, omegaA - omegaB,
                                     c.force.dot(c.normal), dt, x->rollingSpring);
  c.torqueA = c.torqueA - rocking + rolling;  // in the order of the terms above: the same bits
  c.torqueB = c.torqueB + rocking - rolling;
}

void WorldImpl::stageWalls() {
  ScopedStageTimer t(profile, Stage::Walls);
  const std::size_t nw = walls.size();
  if (nw == 0) return;
  const auto np = static_cast<std::int64_t>(particles.size());
  wallDeepest.assign(particles.size(), -1);
  // After an insertion or a restore, every record is looked at once.
  if (wallLive.size() != wallSlots.size()) wallLive.assign(wallSlots.size(), 1);
  std::int64_t fallbacks = 0;
  // Each particle adds its own wall forces, in wall order: deterministic for any thread count.
#pragma omp parallel for schedule(static) num_threads(threadCount()) if (np > kParallelMin) \
    reduction(+ : fallbacks)
  for (std::int64_t i = 0; i < np; ++i) {
    const auto p = static_cast<ParticleId>(i);
    const Vec3& position = particles.position[i];
    double deepest = 0;
    for (std::size_t w = 0; w < nw; ++w) {
      const std::size_t slot = static_cast<std::size_t>(i) * nw + w;
      StoredContact& c = wallSlots[slot];
      ContactExtras& x = wallExtras[slot];
      const WallInfo& wall = walls[w];
      const collision::PlaneWall plane{wall.normal, wall.offset};
      const collision::CylinderWall cylinder{wall.radius};
      // Most particles are far from most walls: their records, reset when they last left,
      // are not touched, which spares writing a whole record per wall per step.
      const double rBound = particles.boundingRadius[i];
      const bool far = wall.kind == WallInfo::Kind::Plane
                           ? collision::outOfReach(position, rBound, plane, reach)
                           : collision::outOfReach(position, rBound, cylinder, reach);
      if (far && !wallLive[slot]) continue;
      wallLive[slot] = 1;
      c.a = p;
      c.b = kWallBase + static_cast<std::int32_t>(w);
      const ContactLaw& wallLaw = law(particles.material[i], wall.material);
      // A sphere against the vessel's side is answered here, as collideCylinder would answer
      // it (its core point is its centre; a smooth body's face-centroid point is the witness
      // point, on the wall's face), and with no rocking tensor or rolling spring to carry:
      // the pose, the geometry and those torques were most of this stage for a sphere bed.
      const geometry::Shape& shape = shapes[particles.shape[i]];
      ContactExtras* extras = &x;
      if (shape.kind == geometry::ShapeKind::Sphere && wall.kind == WallInfo::Kind::CylinderInside &&
          scene.contactPoint.method != ContactPointMethod::BulletManifold &&
          !(anyRollingLaw && wallLaw.muRolling > 0)) {
        collision::PointTouch touch;
        c.active = collision::roundedPointOnCylinder(position, shape.radius, cylinder, reach, touch);
        if (!c.active) touch = collision::PointTouch{};
        c.normal = touch.normal;
        c.overlap = touch.overlap;
        c.point = touch.point;
        x.featureB = c.active && touch.overlap > 0 &&
                             usesFeatures(scene.contactPoint.method)
                         ? FeatureKind::Face
                         : FeatureKind::Point;
        extras = nullptr;
      } else {
        ContactGeometry geometry;
        const Pose pose = poseOf(p);
        c.active = wall.kind == WallInfo::Kind::Plane
                       ? collision::collidePlane(pose, plane, reach, geometry, scene.contactPoint)
                       : collision::collideCylinder(pose, cylinder, reach, geometry, scene.contactPoint);
        setGeometry(geometry, c, &x);
      }
      c.touching = c.active && c.overlap > 0;
      if (!c.active) {
        c.tangentialSpring = x.rollingSpring = Vec3::Zero();
        c.force = c.torqueA = c.torqueB = Vec3::Zero();
        wallLive[slot] = 0;
        continue;
      }
      const Vec3& point = c.point;
      ContactKinematics kin{-contactVelocity(p, point), contactMass(p, c.b, point, c.normal), contactRadius(p)};
      // The wall stands still; its torque is not kept.
      applyLaw(wallLaw, kin, particles.position[i], omegaWorld[p], point, Vec3::Zero(), c, extras);
      c.torqueB = Vec3::Zero();
      particles.force[i] -= c.force;
      particles.torque[i] += c.torqueA;
      if (!c.touching) continue;
      if (x.centroidFallback) ++fallbacks;
      if (c.overlap > deepest) {
        deepest = c.overlap;
        wallDeepest[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(slot);
      }
    }
  }
  stats.centroidFallbacks += static_cast<decltype(stats.centroidFallbacks)>(fallbacks);
  // The deepest wall contact relative to its particle's size, found in particle order: the
  // same on any thread count.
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
  forParticleBlocks([&](std::size_t begin, std::size_t end) {
    localDamping(particles, scene.localDamping, begin, end);
  });
}

void WorldImpl::stageKick() {
  ScopedStageTimer t(profile, Stage::Kick);
  forParticleBlocks([&](std::size_t begin, std::size_t end) { kick(particles, dt, begin, end); });
}

void WorldImpl::checkState() const {
  const std::string advice = " (dt = " + num(dt) + " s, smallest collision time " + num(tcMin) +
                             " s): reduce time_step or time_step_fraction, or raise the stiffness";
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const bool finite = particles.position[i].allFinite() && particles.velocity[i].allFinite() &&
                        particles.omegaBody[i].allFinite();
    if (!finite)
      throw Error("step " + std::to_string(steps) + ": particle " + std::to_string(i) +
                  " has a non-finite position or velocity" + advice);
  }
  if (maxOverlapRatio > scene.maxOverlapFraction) {
    const std::string other = isWall(maxOverlapB) ? "wall " + std::to_string(maxOverlapB - kWallBase)
                                                   : "particle " + std::to_string(maxOverlapB);
    throw Error("step " + std::to_string(steps) + ": overlap of particle " +
                std::to_string(maxOverlapA) + " with " + other + " is " +
                num(100 * maxOverlapRatio) + "% of the particle size, above max_overlap_fraction " +
                num(100 * scene.maxOverlapFraction) + "%" + advice);
  }
  if (scene.vessel.present) {
    const double margin = 2 * lengthScale;
    const double outside = (scene.vessel.radius + margin) * (scene.vessel.radius + margin);
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const Vec3& x = particles.position[i];
      if (x.x() * x.x() + x.y() * x.y() > outside || x.z() < -margin)
        throw Error("step " + std::to_string(steps) + ": particle " + std::to_string(i) +
                    " left the vessel at (" + num(x.x()) + ", " + num(x.y()) + ", " + num(x.z()) +
                    ") m" + advice);
    }
  }
}

// ---------------------------------------------------------------------------------------

World::World(const SceneDef& scene) : impl_(std::make_unique<WorldImpl>(scene)) {}
World::~World() = default;
void World::step() { impl_->step(); }
double World::time() const { return impl_->time; }
std::int64_t World::stepCount() const { return impl_->steps; }
double World::timeStep() const { return impl_->dt; }
double World::minCollisionTime() const { return impl_->tcMin; }
const Particles& World::particles() const { return impl_->particles; }
Particles& World::mutableParticles() { return impl_->particles; }
const std::vector<geometry::Shape>& World::shapes() const { return impl_->shapes; }
const std::vector<WallInfo>& World::walls() const { return impl_->walls; }
const SceneDef& World::scene() const { return impl_->scene; }
const StepProfile& World::profile() const { return impl_->profile; }
const NarrowPhaseStats& World::narrowPhaseStats() const { return impl_->stats; }
void World::setThreads(int n) { impl_->threads = n; }
double World::maxOverlapRatio() const { return impl_->maxOverlapRatio; }
const std::vector<std::string>& World::warnings() const { return impl_->warnings; }

void World::reinitialise() {
  impl_->computeForces();
  initialiseHalfStep(impl_->particles, impl_->dt);
}

const std::vector<ContactRecord>& World::contacts() const {
  if (impl_->allContactsStep != impl_->steps) {
    impl_->allContacts.clear();
    impl_->forEachStored([&](const StoredContact& c, const ContactExtras* x) {
      if (c.touching) impl_->allContacts.push_back(toRecord(c, x));
    });
    for (std::size_t slot = 0; slot < impl_->wallSlots.size(); ++slot)
      if (impl_->wallSlots[slot].touching) impl_->allContacts.push_back(impl_->wallRecord(slot));
    std::sort(impl_->allContacts.begin(), impl_->allContacts.end(),
              [](const ContactRecord& x, const ContactRecord& y) { return x.key < y.key; });
    impl_->allContactsStep = impl_->steps;
  }
  return impl_->allContacts;
}

std::vector<int> World::coordinationNumbers() const {
  std::vector<int> z(impl_->particles.size(), 0);
  impl_->forEachStored([&](const StoredContact& c, const ContactExtras*) {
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

std::size_t World::storedPairs() const { return impl_->store.size(); }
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
  const Particles& p = impl_->particles;
  // Without gravity, speeds and energies are measured against a unit acceleration.
  const double g = s.gravity.norm() > 0 ? s.gravity.norm() : 1.0;
  double scale = 0, vmax2Ratio = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = impl_->size(static_cast<ParticleId>(i));
    scale += p.mass[i] * g * d;
    vmax2Ratio = std::max(vmax2Ratio, p.velocity[i].squaredNorm() / (g * d));
  }
  const bool energyOk = s.settleEnergyRatio <= 0 || kineticEnergy() < s.settleEnergyRatio * scale;
  const bool speedOk = s.settleSpeedRatio <= 0 || vmax2Ratio < s.settleSpeedRatio * s.settleSpeedRatio;
  return energyOk && speedOk;
}

// ---------------------------------------------------------------------------------------
// State for checkpoints. The broad phase is not saved: its pairs are those whose tight boxes
// overlap, whatever its tree's history, so a fresh one finds the same pairs.

namespace {

void putRecord(ByteWriter& w, const ContactRecord& c) {
  w.put(c.key);
  w.put(c.a);
  w.put(c.b);
  const ContactGeometry& g = c.geometry;
  w.put(g.normal);
  w.put(g.overlap);
  w.put(g.point);
  w.put(static_cast<std::uint8_t>(g.featureA));
  w.put(static_cast<std::uint8_t>(g.featureB));
  w.put(static_cast<std::uint8_t>(g.centroidFallback));
  w.put(g.rocking);
  w.put(g.springDepth);
  w.put(g.springScale);
  w.put(c.tangentialSpring);
  w.put(c.rollingSpring);
  w.put(c.lastNormal);
  w.put(c.force);
  w.put(c.torqueA);
  w.put(c.torqueB);
  w.put(static_cast<std::uint8_t>(c.active));
  w.put(static_cast<std::uint8_t>(c.touching));
}

ContactRecord getRecord(ByteReader& r) {
  ContactRecord c;
  c.key = r.get<std::int64_t>();
  c.a = r.get<ParticleId>();
  c.b = r.get<std::int32_t>();
  ContactGeometry& g = c.geometry;
  g.normal = r.vec3();
  g.overlap = r.get<double>();
  g.point = r.vec3();
  g.featureA = static_cast<FeatureKind>(r.get<std::uint8_t>());
  g.featureB = static_cast<FeatureKind>(r.get<std::uint8_t>());
  g.centroidFallback = r.get<std::uint8_t>() != 0;
  g.rocking = r.mat3();
  g.springDepth = r.get<double>();
  g.springScale = r.get<double>();
  c.tangentialSpring = r.vec3();
  c.rollingSpring = r.vec3();
  c.lastNormal = r.vec3();
  c.force = r.vec3();
  c.torqueA = r.vec3();
  c.torqueB = r.vec3();
  c.active = r.get<std::uint8_t>() != 0;
  c.touching = r.get<std::uint8_t>() != 0;
  return c;
}

// Bytes per record as putRecord and saveState write them (the smallest a count may claim).
constexpr std::size_t kRecordBytes = 8 + 4 + 4 + 24 + 8 + 24 + 3 + 72 + 8 + 8 + 6 * 24 + 2;
// position, velocity, velocityHalf, orientation, omegaBody, omegaBodyHalf, force, torque,
// shape, material, mass, inertiaBody, boundingRadius, fixed.
constexpr std::size_t kParticleBytes = 24 * 3 + 32 + 24 * 4 + 4 + 4 + 8 + 24 + 8 + 1;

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
  w.put(static_cast<std::uint64_t>(m.walls.size()));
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
  }
  w.put(static_cast<std::uint64_t>(m.store.size()));
  m.forEachStored([&](const StoredContact& c, const ContactExtras* x) { putRecord(w, toRecord(c, x)); });
  w.put(static_cast<std::uint64_t>(m.wallSlots.size()));
  for (std::size_t slot = 0; slot < m.wallSlots.size(); ++slot) putRecord(w, m.wallRecord(slot));
  w.put(static_cast<std::uint64_t>(m.feeds.size()));
  for (const WorldImpl::Feed& f : m.feeds) {
    w.put(static_cast<std::uint64_t>(f.queue.size()));
    for (ShapeId s : f.queue) w.put(s);
    w.put(static_cast<std::uint64_t>(f.placed));
    w.put(f.placements);
    w.put(f.rng.state());
  }
  const NarrowPhaseStats& st = m.stats;
  for (std::int64_t v : {st.pairsTested, st.axisRejections, st.gjkCalls, st.gjkRejected,
                         st.epaFallbacks, st.epaCorrected, st.failures, st.centroidFallbacks})
    w.put(v);
  return out;
}

void World::restoreState(const std::string& state) {
  WorldImpl& m = *impl_;
  ByteReader r(state, "checkpoint");
  const auto time = r.get<double>();
  const auto steps = r.get<std::int64_t>();
  const auto walls = r.get<std::uint64_t>();
  const auto shapes = r.get<std::uint64_t>();
  if (walls != m.walls.size() || shapes != m.shapes.size())
    throw Error("checkpoint: it was written for a scene with " + std::to_string(walls) +
                " walls and " + std::to_string(shapes) + " shapes, this one has " +
                std::to_string(m.walls.size()) + " and " + std::to_string(m.shapes.size()));
  for (const geometry::Shape& shape : m.shapes)
    if (r.get<std::uint64_t>() != shapeFingerprint(shape))
      throw Error("checkpoint: shape '" + shape.name + "' is not the one the checkpoint was written "
                  "with (was its mesh file or its table in the scene changed?); restart with the "
                  "files of the original run, or start a new run from its packing.toml");
  Particles p;
  const std::size_t n = r.count(kParticleBytes);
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
    if (p.shape.back() < 0 || static_cast<std::size_t>(p.shape.back()) >= m.shapes.size() ||
        p.material.back() < 0 || static_cast<std::size_t>(p.material.back()) >= m.materialCount)
      throw Error("checkpoint: particle " + std::to_string(i) + " has a shape or material this scene lacks");
  }
  std::vector<ContactRecord> contacts(r.count(kRecordBytes));
  for (ContactRecord& c : contacts) c = getRecord(r);
  std::vector<ContactRecord> wallSlots(r.count(kRecordBytes));
  for (ContactRecord& c : wallSlots) c = getRecord(r);
  if (wallSlots.size() != n * m.walls.size()) throw Error("checkpoint: wall contacts do not match the particles");
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const ContactRecord& c = contacts[k];
    if (c.a < 0 || static_cast<std::size_t>(c.a) >= n || c.b <= c.a || static_cast<std::size_t>(c.b) >= n)
      throw Error("checkpoint: a contact names a particle that does not exist");
    // The step finds each pair's history by walking the store in key order.
    if (c.key != contactKey(c.a, c.b) || (k > 0 && contacts[k - 1].key >= c.key))
      throw Error("checkpoint: the contact store is not in pair order");
  }
  const std::size_t feeds = r.count(8);
  if (feeds != m.feeds.size())
    throw Error("checkpoint: it has " + std::to_string(feeds) + " insertions, the scene " +
                std::to_string(m.feeds.size()));
  std::vector<WorldImpl::Feed> restored = m.feeds;
  for (WorldImpl::Feed& f : restored) {
    f.queue.assign(r.count(4), 0);
    for (ShapeId& s : f.queue) s = r.get<ShapeId>();
    f.placed = static_cast<std::size_t>(r.get<std::uint64_t>());
    f.placements = r.get<int>();
    f.rng = Random(r.get<std::uint64_t>());
    if (f.placed > f.queue.size()) throw Error("checkpoint: an insertion placed more than it holds");
  }
  NarrowPhaseStats st;
  for (std::int64_t* v : {&st.pairsTested, &st.axisRejections, &st.gjkCalls, &st.gjkRejected,
                          &st.epaFallbacks, &st.epaCorrected, &st.failures, &st.centroidFallbacks})
    *v = r.get<std::int64_t>();
  if (!r.atEnd()) throw Error("checkpoint: unexpected bytes after the state");
  // All read and checked: now replace.
  m.time = time;
  m.steps = steps;
  m.particles = std::move(p);
  StoreBlock store;
  for (const ContactRecord& c : contacts) store.append(c);
  m.store.assign(std::move(store));
  m.wallSlots.assign(wallSlots.size(), StoredContact{});
  m.wallExtras.assign(wallSlots.size(), ContactExtras{});
  for (std::size_t slot = 0; slot < wallSlots.size(); ++slot)
    fromRecord(wallSlots[slot], m.wallSlots[slot], m.wallExtras[slot]);
  m.wallLive.clear();  // every wall record is looked at again
  m.feeds = std::move(restored);
  m.stats = st;
  m.allContactsStep = -1;
  // A fresh broad phase: the old one may hold proxies of particles the state does not have.
  m.broad = std::make_unique<collision::BroadPhase>(m.lengthScale);
  if (m.sphereList) m.sphereList = std::make_unique<collision::SphereList>();
}

}  // namespace cdem
