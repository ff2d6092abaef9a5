#pragma once
// The simulation: particles, shapes, walls, contacts, and the time step.
#include <memory>
#include <string>
#include <vector>

#include "cdem/collision/narrow_phase_stats.h"
#include "cdem/common.h"
#include "cdem/contact/contact.h"
#include "cdem/dynamics/particles.h"
#include "cdem/geometry/shape.h"
#include "cdem/world/communicator.h"
#include "cdem/world/energy_ledger.h"
#include "cdem/world/model.h"
#include "cdem/world/profile.h"
#include "cdem/world/scene_def.h"

namespace cdem {

class WorldImpl;

class World {
 public:
  /// Compiles the scene (compileModel) and inserts the particles. Throws cdem::Error
  /// (InputError for bad scene values) with a message naming what to change.
  explicit World(const SceneDef& scene);
  /// A world from a scene compiled already. With `processes` (several of them), each
  /// process of the run makes its world from the same model at once, and they step together:
  /// every one holds every particle's state, the same bits as one process would.
  explicit World(Model model, std::shared_ptr<Communicator> processes = nullptr);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Advances by one time step. Throws cdem::Error on NaN, escape or excessive overlap.
  void step();

  double time() const;
  std::int64_t stepCount() const;
  double timeStep() const;
  /// Smallest binary collision time in the scene (s).
  double minCollisionTime() const;

  /// Its arrays have room for every particle the scene places (by hand and by insertion)
  /// from the start: their storage stays where it is while the world lives, through
  /// insertions and restoreState (the Python module's arrays are views of it).
  const Particles& particles() const;
  const std::vector<geometry::Shape>& shapes() const;
  const std::vector<WallInfo>& walls() const;
  /// The [[wall]]s of triangles, numbered after walls() (shared by every copy of the scene).
  const std::vector<std::shared_ptr<const MeshWallInfo>>& meshWalls() const;
  /// A wall contact's wall by its number (walls(), then meshWalls()), and for a mesh wall the
  /// feature it touches (MeshWall::patchFeature...), else -1.
  struct WallFeature {
    int wall = -1;
    int feature = -1;
  };
  WallFeature wallFeature(std::int32_t b) const;
  /// Particles whose centre lies outside the box of the [[wall]]s standing now: those that
  /// have left a vessel of triangles (a hopper's discharge); 0 without such walls.
  std::size_t outsideMeshWalls() const;
  const SceneDef& scene() const;
  /// Touching contacts of the last step, sorted by key.
  const std::vector<ContactRecord>& contacts() const;
  /// Number of touching particle-particle contacts per particle.
  std::vector<int> coordinationNumbers() const;
  /// Touching contacts of the last step, pairs and walls: contacts().size(), without them.
  std::size_t touchingContacts() const;
  /// Several processes: gathers every process's contacts, so that contacts(),
  /// coordinationNumbers(), storedPairs() and saveState() can answer for this step.
  /// Collective: every process calls it at the same step; again at that step it does
  /// nothing, on every process. Nothing to do for one process.
  void share();

  /// Particles of the insertions that are not yet placed (batches and streams).
  std::size_t pendingInsertions() const;
  double kineticEnergy() const;  ///< translational + rotational (J)
  /// Gravitational potential energy -sum m g . x (J), zero at the origin; g as it is now
  /// (SceneDef::gravityAt).
  double potentialEnergy() const;
  /// The terms of the energy balance now, and its residual (EnergyLedger).
  EnergyLedger energy() const;
  /// The contact-work diagnostic: from now on, each contact's work, held energy and loss are
  /// summed over windows of `seconds` (0: off); contactWork() gives the last whole window's,
  /// the contacts that put energy in first. It costs a pass over the contacts a step.
  void watchContactWork(double seconds);
  /// The last whole window of the diagnostic: its start and end (s), and every contact that
  /// lived through it, by injected energy, largest first.
  struct ContactWorkWindow {
    double start = 0.0, end = 0.0;
    std::vector<ContactWork> contacts;
  };
  const ContactWorkWindow& contactWork() const;
  /// The contact store's size: every candidate pair of the last step, touching or not (each
  /// keeps its warm-start normal). Bounded by the particles' neighbourhoods; growth in a bed
  /// at rest would be a leak.
  std::size_t storedPairs() const;
  /// Pairs in the broad phase's cache (overlapping fat boxes); bounded the same way.
  std::size_t broadPhasePairs() const;
  /// True when the scene's settling criterion holds now.
  bool settled() const;
  /// What the settling criterion measures, now: the kinetic energy over sum(m g d) and the
  /// largest speed over sqrt(g d), d each particle's size (g = 1 m/s^2 without gravity).
  struct Rest {
    double energyRatio = 0, speedRatio = 0;
  };
  Rest rest() const;
  /// Largest overlap of the last step relative to the smaller equivalent diameter.
  double maxOverlapRatio() const;

  /// Warnings from setting up the scene (for example a time step above t_c / 10).
  const std::vector<std::string>& warnings() const;

  const StepProfile& profile() const;
  /// Counters of the narrow phase (GJK calls, EPA fallbacks, failures).
  const NarrowPhaseStats& narrowPhaseStats() const;

  /// Threads for the parallel stages (results do not depend on it).
  void setThreads(int n);

  /// The full dynamic state (particles with their leapfrog half-steps, forces, the contact
  /// store with every spring and warm-start normal, wall contacts, insertion progress,
  /// time, step count, counters) as bytes. A World built from the same scene and given
  /// these bytes by restoreState continues bit for bit as this one would.
  std::string saveState() const;
  /// Throws cdem::Error if `state` does not belong to a world of this scene (counts of
  /// walls, shapes or insertions differ, or it holds more particles than the scene places)
  /// or is truncated; the world is then unchanged.
  void restoreState(const std::string& state);

  /// For tests: direct access to the state (e.g. to set up initial conditions).
  Particles& mutableParticles();
  /// Recomputes the initial forces after the state was edited by hand.
  void reinitialise();

 private:
  std::unique_ptr<WorldImpl> impl_;
};

}  // namespace cdem
