#pragma once
// The statics suite: small scenes where contact-point methods fail, each with the answer rigid
// statics or Coulomb friction gives. One table holds the comfortable cases (the scene files of
// data/scenes/stability: stacks of flat faces, partial face contact, inclines, a pushed cube)
// and the near-limit ones (built at a small margin on either side of a threshold: tipping,
// sliding, overhangs, towers, a face settling from an edge, undamped bodies that must keep
// their energy). One run and one verdict judge every case. Run by the scenario tests (the
// default method) and by `cdem stability` (every method, the near-limit cases at three
// stiffnesses), which docs/stability.md and docs/speed_accuracy chart.
#include <cstdint>
#include <string>
#include <vector>

#include "cdem/contact/contact.h"

namespace cdem {
class World;
}

namespace cdem::validation {

/// What the watched particle (the scene's last) must do, and the bound it is judged by.
enum class Outcome {
  Stand,     ///< stay put: drift < 1% of its size, tilt < 0.5 deg, and at the end its contact
             ///< forces balance its weight to 1% on a line within 1% of its size of its centre
  Tip,       ///< tip over: tilt > 30 deg
  Slide,     ///< slide as Coulomb says: from the start (a ramped gravity: 0.05 s after it
             ///< is full), a travel within the case's `tolerance` of v0 T + a T^2 / 2 at
             ///< a = g (sin t - mu cos t), tilt < 0.5 deg
  Stop,      ///< pushed, stop after v0^2 / (2 mu g) within `tolerance`, pitch < 0.5 deg
  Settle,    ///< come to rest face down, tilt from face-down < 0.05 deg, forces balanced,
             ///< its kinetic energy never above the potential energy released (1% of the drop)
  Conserve,  ///< undamped and frictionless: the mechanical energy within 1e-3 (rocking: of
             ///< the energy above rest, whenever the springs hold under 1% of it; impact: of
             ///< the initial energy, in flight)
  Rest       ///< a structure: every body's drift below 1% of its size over the run, and the
             ///< kinetic energy over its last 0.5 s below 1e-9 of the structure's m g L
};

/// "stand", "tip", "slide", "stop", "settle", "conserve", "rest".
const char* outcomeName(Outcome o);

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

struct StaticsCase {
  std::string name;    ///< e.g. "cube_on_plane", "block_0.25_below", "overhang2_1.03"
  /// "scene" (a file of the comfortable suite), "block", "overhang", "edge_to_face",
  /// "tilted_face", "rocking", "impact" or "tower".
  std::string family;
  std::string sceneFile;  ///< family "scene": the scene file; it sets its own stiffness
  /// block: base / height; overhang: the number of cubes; rocking, impact: 0 cube, 1 tetrahedron.
  double parameter = 0.0;
  Outcome outcome = Outcome::Stand;
  double tolerance = 0.0;  ///< Slide, Stop: the relative error of the motion allowed
  /// The case's control value against its threshold: the incline angle, the overhang, the
  /// starting tilt, the least margin (see `quantity`), and the threshold itself.
  double value = 0.0;
  double threshold = 0.0;
  std::string quantity;  ///< "deg", "of the critical overhang", ..., for the table
  TowerSpec tower;       ///< family "tower": the blocks
};

/// The comfortable cases, one a scene file `<sceneDir>/<name>.toml`, in the order of the issue
/// that set them: towers, partial face contact, inclines and a pushed cube.
std::vector<StaticsCase> comfortableCases(const std::string& sceneDir);

/// The near-limit cases: 10 mm glass grains, e = 0.3 (rocking: 1, frictionless), time step
/// t_c / 50: blocks on inclines, overhangs, edge to face, a face on a tilted face, rocking.
std::vector<StaticsCase> limitCases();

/// Towers (family "tower"), run at the scene's automatic step: spirals, seeded random offsets
/// with and without turns, with and without friction, bricks and discs, and harmonic stacks
/// of 3 to 8 cubes at 0.9 to 0.97 of the critical overhang (Rest) and at 1.03 (Tip). Each
/// case's value is its least static margin: over every block, the distance of the centre of
/// mass of the blocks above it from the edge of the flat area they rest on, over the size.
std::vector<StaticsCase> towerCases();

/// The least static margin of a tower (m): see towerCases.
double towerMargin(const TowerSpec& t);

/// Beyond the suite, a stress test of the undamped bodies: dropped face down, tilted by two
/// feature angles, to land at 1 m/s at t_c 5e-4 s (1.6% of the size in overlap) and turn
/// onto the face within the impact, five times in 1e5 steps. Charted beside the suite.
std::vector<StaticsCase> impactCases();

/// The collision times the built cases are run at by `cdem stability` (s): 5e-4, 1e-4, 2e-5.
std::vector<double> limitStiffnesses();

/// How a case is run.
struct StaticsRun {
  ContactPointOptions options;  ///< the contact-point method
  /// s: the built cases' collision time; a scene file keeps its own
  double collisionTime = 5e-4;
  /// The built cases' step is t_c / this; 0: each case's own, t_c / 50 but for the towers,
  /// which take the scene's automatic step. A scene file keeps its own step.
  int stepsPerCollision = 0;
};

struct StaticsResult {
  StaticsCase statics;
  ContactPointOptions options;
  double collisionTime = 0.0;  ///< s, as run (a scene file's own)
  bool passed = false;
  std::string failure;         ///< why it failed, empty if it passed
  double drift = 0.0;          ///< |displacement| / size at the end (Rest: the largest body's)
  double tiltDegrees = 0.0;    ///< largest rotation from the start (Settle: final, from face-down)
  double motionError = 0.0;    ///< Slide, Stop: |motion / expected - 1|
  double forceError = 0.0;     ///< |net contact force + m g| / (m g) at the end
  double lineOffset = 0.0;     ///< line of action from the centre of mass at the end / size
  double energyError = 0.0;    ///< Conserve: largest drift (see Outcome); Settle: largest
                               ///< (kinetic - released) / the drop's; Rest: the largest
                               ///< kinetic energy over the last 0.5 s / the structure's m g L
  double largestOverlap = 0.0;  ///< over the run, / size of the smaller particle
  double microsPerContact = 0.0;  ///< narrow phase and walls per touching contact per step
  std::int64_t steps = 0;
  double wallSeconds = 0.0;
  std::int64_t centroidFallbacks = 0;
};

/// Runs one case. Throws cdem::Error if a scene file cannot be read; a run that stops on an
/// error is a failure ("run stopped: ...").
StaticsResult runStaticsCase(const StaticsCase& c, const StaticsRun& run);

/// The statics of one particle: how far its net contact force is from balancing its weight
/// m g, relative to m g, and how far the force's line of action passes from its centre of
/// mass, relative to `size` (m). Both are zero for a body at rest on its contacts.
struct Statics {
  double forceError = 0.0;
  double lineOffset = 0.0;
};
Statics staticsOf(const World& world, ParticleId particle, const Vec3& gravity, double size);

/// "crowned", "face_centroid", "face_centroid_area", "epa", "bullet_manifold".
std::string methodName(const ContactPointOptions& options);

/// The methods the suite compares: the crowned point (the default), the face centroid
/// (depth and area weighted), EPA's witness, and Bullet's manifold.
std::vector<ContactPointOptions> comparedMethods();

}  // namespace cdem::validation
