#pragma once
// The near-limit statics suite: scenes built at a small margin on either side of a threshold
// that rigid-body statics or Coulomb friction gives exactly (tipping, sliding, overhang),
// feature changes near the feature angle, and an undamped frictionless body whose energy
// must be kept. A contact model is judged where statics is about to give way. Run by the
// scenario tests (the default method) and by `cdem stability` (every method, three
// stiffnesses), which docs/speed_accuracy charts.
#include <string>
#include <vector>

#include "cdem/contact/contact.h"

namespace cdem::analysis {

/// What the watched particle (the scene's last) must do.
enum class LimitExpectation {
  Stand,     ///< stay: drift < 1% of its size, tilt < 0.5 deg, forces balanced at the end
  Tip,       ///< tip over: tilt > 30 deg
  Slide,     ///< slide as Coulomb says: once gravity is full, an acceleration within 5% of
             ///< g (sin t - mu cos t)
  Settle,    ///< come to rest face down, tilt from face-down < 0.05 deg, forces balanced,
             ///< its kinetic energy never above the potential energy released
  Conserve,  ///< undamped and frictionless: the mechanical energy within 1e-3 (rocking: of
             ///< the energy above rest, whenever the springs hold under 1% of it; impact: of
             ///< the initial energy, in flight)
  Rest       ///< a structure: every body's drift below 1% of its size over the run, and the
             ///< kinetic energy over its last 0.5 s below 1e-9 of the structure's m g L
};

/// One block of a tower: where it sits over the block below, and how it is turned.
struct TowerBlock {
  Vec3 offset = Vec3::Zero();  ///< its centre from the centre of the block below, horizontal (m)
  double yaw = 0.0;            ///< its turn about the vertical (rad)
};

/// A tower of equal blocks on a plane, each resting on the one below.
struct TowerSpec {
  /// "cube" (10 mm), "cuboid" (a 20 x 10 x 10 mm brick lying flat) or "cylinder" (a disc
  /// 10 mm across and 5 mm thick, on its face).
  std::string shape = "cube";
  double friction = 0.5;
  std::vector<TowerBlock> blocks;  ///< from the bottom; the first's offset is from the origin
  double duration = 2.0;           ///< how long it is run (s); judged over the last 0.5 s
};

struct LimitCase {
  std::string name;   ///< e.g. "block_0.25_below", "overhang2_1.03", "rocking_cube"
  std::string family; ///< "block", "overhang", "edge_to_face", "tilted_face", "rocking", "impact"
  /// block: base / height; overhang: the number of cubes; rocking, impact: 0 cube, 1 tetrahedron.
  double parameter = 0.0;
  LimitExpectation expectation = LimitExpectation::Stand;
  /// The case's control value against its threshold: the incline angle, the overhang, the
  /// starting tilt (deg or fraction, see `quantity`), and the threshold itself.
  double value = 0.0;
  double threshold = 0.0;
  std::string quantity;  ///< "deg" or "of the critical overhang", for the table
  TowerSpec tower;       ///< family "tower": the blocks (value: the least margin, of the size)
};

/// The cases: 10 mm glass grains, e = 0.3 (rocking: 1, frictionless), time step t_c / 50.
std::vector<LimitCase> limitSuite();

/// Towers (family "tower"), run at the scene's automatic step: spirals, seeded random offsets
/// with and without turns, with and without friction, bricks and discs, and harmonic stacks
/// of 4 to 8 cubes at 0.9 to 0.97 of the critical overhang (Rest) and at 1.03 (Tip). Each
/// case's value is its least static margin: over every block, the distance of the centre of
/// mass of the blocks above it from the edge of the flat area they rest on, over the size.
std::vector<LimitCase> towerCases();

/// The least static margin of a tower (m): see towerCases.
double towerMargin(const TowerSpec& t);

/// Beyond the suite, a stress test of the undamped bodies: dropped face down, tilted by two
/// feature angles, to land at 1 m/s at t_c 5e-4 s (1.6% of the size in overlap) and turn
/// onto the face within the impact, five times in 1e5 steps. Charted beside the suite.
std::vector<LimitCase> impactCases();

/// The collision times the suite is run at (s): 5e-4, 1e-4 and 2e-5.
std::vector<double> limitStiffnesses();

struct LimitResult {
  LimitCase limitCase;
  ContactPointOptions options;
  double collisionTime = 0.0;
  bool passed = false;
  std::string failure;          ///< why it failed, empty if it passed
  double drift = 0.0;           ///< |displacement| / size at the end
  double tiltDegrees = 0.0;     ///< largest rotation from the start (Settle: final, from face-down)
  double motionError = 0.0;     ///< Slide: |acceleration / expected - 1|
  double forceError = 0.0;      ///< Stand, Settle: |net contact force + m g| / (m g) at the end
  double lineOffset = 0.0;      ///< Stand, Settle: line of action from the centre of mass / size
  double energyError = 0.0;     ///< Conserve: largest drift (see LimitExpectation); Settle:
                                ///< largest (kinetic - released) / released; Rest: the largest
                                ///< kinetic energy over the last 0.5 s / the structure's m g L
  double microsPerContact = 0.0;  ///< narrow phase and walls per touching contact per step
  std::int64_t steps = 0;
  double wallSeconds = 0.0;
};

/// Runs one case with the given contact-point options at collision time `collisionTime`,
/// with a time step of t_c / stepsPerCollision; 0: the case's own, t_c / 50 but for the
/// towers, which take the scene's automatic step.
LimitResult runLimitCase(const LimitCase& c, const ContactPointOptions& options,
                         double collisionTime, int stepsPerCollision = 0);

}  // namespace cdem::analysis
