#pragma once
// The stability suite: small scenes where contact-point methods fail (stacks of flat faces,
// partial face contact, inclines, sliding), each with the answer statics or Coulomb friction
// gives. Run by the scenario tests and by `cdem stability`, which charts the methods.
#include <string>
#include <vector>

#include "cdem/contact/contact.h"

namespace cdem {
class World;
}

namespace cdem::analysis {

/// What the watched particle (the scene's last) must do.
enum class Expectation {
  Rest,   ///< stay put: drift < 1% of its size, tilt < 0.5 degrees, forces balanced
  Slide,  ///< slide down the incline by g (sin t - mu cos t) T^2 / 2 within 2%, tilt < 0.5 deg
  Stop,   ///< stop after v0^2 / (2 mu g) within 2%, tilt (pitch) < 0.5 degrees
  Tip     ///< tip over: tilt > 30 degrees
};

struct StabilityCase {
  std::string name;  ///< scene file data/scenes/stability/<name>.toml
  Expectation expectation;
};

/// The cases, in the order the issue lists them.
std::vector<StabilityCase> stabilitySuite();

struct StabilityResult {
  std::string caseName;
  ContactPointOptions options;
  Expectation expectation = Expectation::Rest;
  bool passed = false;
  std::string failure;       ///< why it failed, empty if it passed
  double drift = 0;          ///< |displacement| / size at the end (size = volume^(1/3))
  double tiltDegrees = 0;    ///< largest rotation from the start over the run
  double motionError = 0;    ///< Slide, Stop: |travel / expected - 1|
  double forceError = 0;     ///< Rest: |net contact force + m g| / (m g) at the end
  double lineOffset = 0;     ///< Rest: distance of the contact force's line of action from
                             ///< the centre of mass, / size (statics: 0)
  double largestOverlap = 0;  ///< over the run, / size of the smaller particle
  double microsPerContact = 0;  ///< narrow phase and walls, per touching contact per step
  double wallSeconds = 0;
  std::int64_t centroidFallbacks = 0;
};

/// The statics of one particle: how far its net contact force is from balancing its weight
/// m g, relative to m g, and how far the force's line of action passes from its centre of
/// mass, relative to `size` (m). Both are zero for a body at rest on its contacts.
struct Statics {
  double forceError = 0.0;
  double lineOffset = 0.0;
};
Statics staticsOf(const World& world, ParticleId particle, const Vec3& gravity, double size);

/// Runs one case with the given contact-point options. `sceneDir` holds the scene files.
/// Throws cdem::Error if the scene cannot be read.
StabilityResult runStabilityCase(const StabilityCase& c, const std::string& sceneDir,
                                 const ContactPointOptions& options);

/// "face_centroid", "face_centroid_area", "epa", "bullet_manifold".
std::string methodName(const ContactPointOptions& options);

/// The methods the suites compare: the crowned point (the default), the face centroid
/// (depth and area weighted), EPA's witness, and Bullet's manifold.
std::vector<ContactPointOptions> comparedMethods();

}  // namespace cdem::analysis
