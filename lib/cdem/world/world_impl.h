#pragma once
// The world's inside, shared by the files that build it (world_setup.cpp), step it
// (world_step.cpp), save and restore it (world_state.cpp) and hand it out (world.cpp).
// Not part of the library's interface.
#include <omp.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cdem/collision/broad_phase.h"
#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/sphere_list.h"
#include "cdem/collision/walls.h"
#include "cdem/contact/contact_store.h"
#include "cdem/contact/force_law.h"
#include "cdem/random.h"
#include "cdem/world/communicator.h"
#include "cdem/world/world.h"

namespace cdem {

// Below these many items a parallel loop costs more in thread wake-ups than it saves:
// per-particle updates cost ~0.05 us, a narrow-phase pair ~1 us.
constexpr std::int64_t kParallelMin = 4096;
constexpr std::int64_t kParallelMinPairs = 128;
// Particles per group. The candidates whose first particle is in one group form one block of
// the narrow phase: each block's kept records go to its own array, in order, so the store is
// packed without a copy. A group's walls are one chunk of the wall stage. The ledger's terms
// are summed per block and per chunk, then in order. Small enough to share out pairs of very
// different cost; fixed, so that the blocks depend neither on the thread count nor on the
// processes, which own whole groups.
constexpr std::size_t kGroup = 64;

// Counters summed over threads; integer sums, so the order does not matter.
#pragma omp declare reduction(+ : NarrowPhaseStats : omp_out += omp_in)

class WorldImpl {
 public:
  using Pose = collision::Pose;
  WorldImpl(Model model, std::shared_ptr<Communicator> processes);
  void step();
  void computeForces();

  // The stages of one step, in order.
  void stageKickDrift();
  void stageBroadPhase();
  void stageNarrowPhase();
  /// Candidates [begin, end) into the block `out` of the next store, in order.
  void narrowPhaseBlock(const collision::ParticlePair* candidates, std::size_t begin,
                        std::size_t end, StoreBlock& out, NarrowPhaseStats& sum) const;
  /// One candidate pair, with its record of last step (`old`), appended to `out` if it is
  /// within reach or keeps an axis; `general` is the block's scratch geometry.
  void narrowPhasePair(ParticleId a, ParticleId b, const StoredRef& old, ContactGeometry& general,
                       StoreBlock& out, NarrowPhaseStats& sum) const;
  void stageForces();
  void stageWalls();
  bool farFromWall(ParticleId p, const WallInfo& wall) const {
    const Vec3& x = particles.position[p];
    const double r = particles.boundingRadius[p];
    return wall.kind == WallInfo::Kind::Plane
               ? collision::outOfReach(x, r, collision::PlaneWall{wall.normal, wall.offset}, reach)
               : collision::outOfReach(x, r, collision::CylinderWall{wall.radius}, reach);
  }
  /// Particle p against wall w, within reach or last step's contact: its record, force and
  /// torque; counts a face-centroid fallback (the return) and the particle's deepest wall
  /// contact; adds its ledger terms to `energy`.
  int wallContact(ParticleId p, std::size_t w, double& deepest, ContactEnergy& energy);
  /// The wall contact's geometry into c and x; the extras its law carries (none for the
  /// sphere's shortcut on the vessel's side). `apartBy`: ContactGeometry::apartBy.
  ContactExtras* wallGeometry(ParticleId p, const WallInfo& wall, const ContactLaw& wallLaw, StoredContact& c,
                              ContactExtras& x, double& apartBy) const;
  void noteDeepestWallContact();
  /// The [[wall]]s of triangles against every particle (world_mesh_walls.cpp), after the
  /// shared forces: every process does it all, alike.
  void stageMeshWalls();
  /// World::wallFeature.
  World::WallFeature wallFeatureOf(std::int32_t b) const;
  /// What one group of particles found against the mesh walls, summed in group order.
  struct MeshTally {
    ContactEnergy energy;
    std::int64_t fallbacks = 0, touching = 0;
    double releasing = 0.0;  // J: held by the contacts of walls taken away at the next step
    double wallWork = 0.0;   // J: done on the bodies by moving walls over this step
    double deepest = 0.0;  // overlap over the particle's size
    ParticleId deepestA = -1;
    std::int32_t deepestB = -1;
  };
  /// Group g's particles against the mesh walls: their contacts into nextMeshStore[g].
  void meshWallGroup(std::size_t g, MeshTally& tally);
  /// Particle p against every mesh wall near it, with its records [from, to) of last step's
  /// block `old`: its contacts, forces and torques, into `out`.
  void meshWallsOf(ParticleId p, const StoreBlock& old, std::size_t from, std::size_t to, StoreBlock& out,
                   MeshTally& tally);
  /// Particle i's triangles that meet `box` grown by the skin, into meshNear[i].
  void lookUpNearTriangles(std::size_t i, const collision::Aabb& box);
  /// One contact of particle p with mesh feature b, its springs from `before` (or none):
  /// its record into `out`, its force and torque into p's sums, its terms into `tally`;
  /// `touch`: the law, the wall's motion at the time of the forces, whether it is taken away
  /// at the next step.
  struct MeshWallTouch {
    const ContactLaw& law;
    const WallMotion& motion;
    double time;   // s: of the wall's pose and velocity
    bool leaving;  // taken away at the next step
  };
  void meshWallContact(ParticleId p, std::int32_t b, const ContactGeometry& geometry, const StoredRef& before,
                       const MeshWallTouch& touch, StoreBlock& out, MeshTally& tally);
  void stageLocalDamping();
  /// `energy` gets the contact's terms of the ledger.
  void applyLaw(const ContactLaw& pairLaw, const ContactKinematics& kin, const Vec3& xa,
                const Vec3& omegaA, const Vec3& xb, const Vec3& omegaB, StoredContact& c,
                ContactExtras* x, ContactEnergy& energy) const;
  /// The ledger's work by gravity while it changes over this step (before the forces).
  void noteGravityWork(const Vec3& before, const Vec3& after);
  /// The ledger's loss to local damping over this step (before it acts).
  void noteLocalDamping();
  /// The leapfrog's own kinetic energy of particle i (EnergyLedger::residual) and its
  /// gravitational potential now.
  double leapfrogKinetic(std::size_t i) const;
  double potentialOf(std::size_t i) const;
  /// The ledger's sum that the residual compares with its start.
  double ledgerBalance() const;
  void stageKick();

  /// The particles placed by hand, by the model's names.
  void placeParticles(const Model& model);
  /// Springs of a saved packing's contacts, for the first narrow phase to continue.
  void restoreContacts();
  /// A saved packing's contact with feature `feature` of mesh wall saved.b - kWallBase, as
  /// the mesh walls' store keeps it.
  ContactRecord meshWallRecord(const ContactRecord& saved, std::int32_t feature) const;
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
  static collision::Aabb tightBox(const Pose& p);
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
  /// The rocking inertia of a contact at `point` (kg m^2): 1 / sum over the bodies of 1 / I_i,
  /// I_i the body's moment about an axis in the contact plane through the point, averaged
  /// over the plane's directions: (tr I - n.I n) / 2 + m (|r|^2 + (r.n)^2) / 2, r from its
  /// centre to the point; a held body or a wall adds nothing. `centres`: the same about the
  /// bodies' centres (r = 0), which bounds what one step's dashpot may apply.
  struct RockingInertia {
    double point = 0, centres = 0;
  };
  RockingInertia rockingInertia(ParticleId a, std::int32_t b, const Vec3& point, const Vec3& n) const {
    double atPoint = 0, atCentres = 0;
    for (const std::int32_t i : {static_cast<std::int32_t>(a), b}) {
      if (isWall(i) || particles.fixed[static_cast<std::size_t>(i)]) continue;
      const auto k = static_cast<std::size_t>(i);
      const Vec3 nb = particles.orientation[k].conjugate() * n;
      const Vec3& m = particles.inertiaBody[k];
      const Vec3 r = point - particles.position[k];
      const double rn = r.dot(n);
      const double own = 0.5 * (m.sum() - nb.cwiseProduct(nb).dot(m));
      atPoint += 1.0 / (own + 0.5 * particles.mass[k] * (r.squaredNorm() + rn * rn));
      atCentres += 1.0 / own;
    }
    return {atPoint > 0 ? 1.0 / atPoint : 0.0, atCentres > 0 ? 1.0 / atCentres : 0.0};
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
  /// A contact's force and torques into its two bodies' sums, and its overlap into the
  /// step's largest; called in key order (the first of equal overlaps stays).
  void sumContact(ParticleId a, std::int32_t b, const Vec3& force, const Vec3& torqueA, const Vec3& torqueB,
                  double overlap) {
    particles.force[a] -= force;
    particles.force[b] += force;
    particles.torque[a] += torqueA;
    particles.torque[b] += torqueB;
    const double ratio = overlap / std::min(size(a), size(b));
    if (ratio > maxOverlapRatio) {
      maxOverlapRatio = ratio;
      maxOverlapA = a;
      maxOverlapB = b;
    }
  }

  // Several processes: each owns the particles of one range of ids and tests their pairs
  // (those whose first particle it owns) and walls; all hold every particle's state and step
  // it alike. After each stage the processes share what they found (world_share.cpp), and
  // every process sums it in the order one process would: the same bits on any count.
  std::shared_ptr<Communicator> comm;  // null: one process
  bool distributed() const { return comm != nullptr; }
  /// The first particle id rank r owns. Rank r owns the groups [ownedGroups[r],
  /// ownedGroups[r + 1]); a rank may own none.
  std::size_t firstOwned(int r) const { return ownedGroups[static_cast<std::size_t>(r)] * kGroup; }
  // Per rank, its first group, and the count of groups (of ids up to particleRoom) at the end.
  // Shared out evenly at first, then by the pairs each group tests (rebalance).
  std::vector<std::size_t> ownedGroups;
  /// Every kRebalanceEvery steps: when the busiest rank has more than 10 % above the mean of
  /// the pairs and walls to test, the groups are shared out again by their counts, and the
  /// records move to their new owners. The same decision on every rank: it reads the
  /// candidates, which every rank holds.
  void rebalance(const std::vector<collision::ParticlePair>& candidates);
  static constexpr std::int64_t kRebalanceEvery = 200;
  std::string shareBuffer;  // this process's share of the step (stageShare)
  // Per group: its pairs in contact at the last step, from the shares (rebalance's weights).
  std::vector<std::int64_t> activeInGroup;
  bool owns(ParticleId p) const {
    if (!comm) return true;
    const auto i = static_cast<std::size_t>(p);
    return i >= firstOwned(comm->rank()) && i < firstOwned(comm->rank() + 1);
  }
  /// This process's particles, [begin, end), of those that exist now.
  std::pair<std::size_t, std::size_t> ownedParticles() const {
    if (!comm) return {0, particles.size()};
    return {std::min(firstOwned(comm->rank()), particles.size()), std::min(firstOwned(comm->rank() + 1), particles.size())};
  }
  /// Several processes: what each found in its pairs and walls, shared, and summed into
  /// every particle's force as one process sums it.
  void stageShare();
  /// Every process's records, into `shared` and the wall slots (World::share).
  void shareRecords();
  /// The store as one process would hold it: this one's, or with several, the records all of
  /// them shared at this step. Throws if they have stepped since.
  const ContactStore& records() const;
  // The records of every process (several processes), and the step they are of.
  ContactStore shared;
  std::int64_t sharedStep = -1;
  // Touching contacts (pairs and walls) at the last step, counted as they are summed.
  std::size_t touchingCount = 0;
  // The counts of this step's narrow phase and wall stage, until they are shared.
  NarrowPhaseStats stepFound;
  // The narrow phase's blocks: where each starts in this process's candidates, and the end.
  std::vector<std::size_t> blockStarts;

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
  // Some law has rolling resistance: without one, no candidate looks its law up for it.
  bool anyRollingLaw = false;
  std::vector<WallInfo> walls;
  std::vector<std::shared_ptr<const MeshWallInfo>> meshWalls;
  bool anyMeshWallMoves = false;
  Particles particles;
  /// Every particle the scene places, by hand and by its insertions: the particle arrays
  /// have room for them from the start, so that their storage never moves.
  std::size_t particleRoom = 0;

  /// An insertion still placing particles: its plan, and how far it has come.
  struct Feed : FeedPlan {
    explicit Feed(FeedPlan plan) : FeedPlan(std::move(plan)) {}
    std::size_t placed = 0;
    int placements = 0;  // placements run so far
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
  // Per particle: how far any point of it has moved since the world was built, at most (m;
  // each step adds |v| dt + |omega| dt r_bound). A pair apart by a proven gap is not tested
  // until the two counters have grown by that gap (ContactExtras::clearance).
  std::vector<double> travel;
  /// The counters' rounding allowance (m): far above their error, far below any gap.
  double travelSlack() const { return 1e-6 * lengthScale; }
  /// Whether pairs apart are skipped. A sphere bed has none to skip (two spheres, and a
  /// sphere and a wall, are apart exactly when their bounding spheres are): it keeps no
  /// counters, which cost it 5 % of its step.
  bool skipsApart() const { return scene.contactPoint.skipApart && !sphereList; }
  /// Whether the travel counters are kept: for the pairs skipped, or for the mesh walls.
  bool countsTravel() const { return skipsApart() || (scene.contactPoint.skipApart && !meshWalls.empty()); }
  /// Every pair is tested at the next step, as after a restore (the state was edited).
  void forgetClearances();
  double dt = 0.0;
  double tcMin = 0.0;
  double time = 0.0;
  std::int64_t steps = 0;
  int threads = 0;
  bool setUp = false;  // the constructor is done: particles placed from now on are inserted
  bool stepping = false;  // the forces are those of a step (not of the setup or a reinitialise)

  std::unique_ptr<collision::BroadPhase> broad;
  // A scene of spheres only takes its candidates from a neighbour list instead.
  std::unique_ptr<collision::SphereList> sphereList;
  std::unique_ptr<collision::NarrowPhase> narrow;
  std::vector<collision::ParticlePair> boxPairs;  // the tree's candidates, when it has them
  std::vector<collision::Aabb> boxes;             // this step's, grown by half the reach
  // Each particle's angular velocity in the world frame, rotated once per step for all its
  // contacts (a contact used it four times, a quaternion rotation each).
  std::vector<Vec3> omegaWorld;
  // The contact store: last step's kept candidates, in key order, as consecutive blocks
  // (one per group of particles that has candidates; a restored store is one block). The narrow phase writes
  // the next store into `nextStore` while it reads this one, then the two swap: copying the
  // kept records into one array cost a quarter of a sphere bed's step.
  ContactStore store, nextStore;
  // Per particle * walls + wall: its record, and its extras (every slot has them: a wall
  // contact is a face contact for any flat-faced particle).
  std::vector<StoredContact> wallSlots;
  std::vector<ContactExtras> wallExtras;
  // The mesh walls' contacts: one block per group of kGroup particles, each in (particle,
  // feature) order, every contact with extras; the step writes the next while it reads these.
  std::vector<StoreBlock> meshStore, nextMeshStore;
  std::vector<MeshTally> meshTallies;
  double meshReleasing = 0.0;  // J: MeshTally::releasing of this step, summed
  // Per particle: the mesh walls' triangles within the skin of its box when last looked up,
  // by wall and triangle, and the travel counter's value (less the reach) up to which they
  // hold every triangle within its reach; 0: look up again. Forgotten with the clearances.
  struct NearTriangle {
    std::int32_t wall, triangle;
  };
  std::vector<std::vector<NearTriangle>> meshNear;
  std::vector<double> meshNearUntil;
  std::vector<std::int64_t> wallDeepest; // per particle: its deepest wall slot, or -1
  // Per wall slot: 0 once reset and out of reach. Apart from the records, so that a far
  // particle's check reads a byte, not a record's cache lines.
  std::vector<std::uint8_t> wallLive;
  mutable std::vector<ContactRecord> allContacts;
  mutable std::int64_t allContactsStep = -1;
  double maxOverlapRatio = 0.0;
  ParticleId maxOverlapA = -1;
  std::int32_t maxOverlapB = -1;

  // The energy ledger's running terms: this step's contact terms (per store block and per
  // chunk of particles against the walls, summed in order: the same bits on any thread
  // count), the dissipation and outside work since the start, and the balance at the start.
  struct Ledger {
    ContactEnergy step;        // this step's elastic energy and losses
    ContactEnergy dissipated;  // the losses since the start (elastic fields unused)
    double localDamping = 0.0, external = 0.0, inserted = 0.0, initial = 0.0;
  } ledger;
  std::vector<ContactEnergy> blockEnergy, wallEnergy;

  // The contact-work diagnostic (World::watchContactWork): this step's energy terms of each
  // contact, by block and index and by wall slot, and per key what it carries from step to
  // step and sums over the window.
  struct WorkTrack {
    Vec3 force = Vec3::Zero(), torqueA = Vec3::Zero(), torqueB = Vec3::Zero();
    double held = 0.0, loss = 0.0;  // the springs' energy and the step's loss, at the last step
    ContactWork sum;                // over the window so far
    std::int64_t seen = -1;         // the last step it was active
  };
  double workWindow = 0.0, workWindowStart = 0.0;
  std::vector<std::vector<ContactEnergy>> pairStepEnergy;
  std::vector<ContactEnergy> wallStepEnergy;
  std::map<std::int64_t, WorkTrack> workTracks;
  World::ContactWorkWindow lastWorkWindow;
  /// After a step: each active contact's work over it, into its track; closes the window.
  void noteContactWork();

  StepProfile profile;
  NarrowPhaseStats stats;
  std::vector<std::string> warnings;
};

}  // namespace cdem
