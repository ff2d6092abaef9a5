#include "cdem/analysis/stability.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "cdem/io/scene_file.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"

namespace cdem::analysis {

namespace {
// The bounds.
constexpr double kDriftLimit = 0.01;     // of the size
constexpr double kTiltLimitDeg = 0.5;
constexpr double kMotionLimit = 0.02;    // relative error of a travel
constexpr double kTipDeg = 30.0;
// Statics at the end of a rest case: residual vibrations of a 1e-3 s contact decay within
// a few hundredths of a second, so 1% is generous for a body truly at rest.
constexpr double kForceLimit = 0.01;
constexpr double kLineLimit = 0.01;      // of the size

double angleDegrees(const Quat& a, const Quat& b) {
  return 180.0 / kPi * a.angularDistance(b);
}
}  // namespace

std::vector<StabilityCase> stabilitySuite() {
  using E = Expectation;
  return {{"tower_cubes", E::Rest},    {"offset_cube", E::Rest},    {"cylinder_stack", E::Rest},
          {"cylinder_side", E::Rest},  {"tet_on_plane", E::Rest},   {"tet_on_tet", E::Rest},
          {"incline_rest", E::Rest},   {"incline_slide", E::Slide}, {"incline_narrow", E::Rest},
          {"incline_tip", E::Tip},     {"push_cube", E::Stop},      {"cube_on_plane", E::Rest}};
}

std::vector<ContactPointOptions> comparedMethods() {
  ContactPointOptions crowned, depth, area, epa, manifold;
  crowned.method = ContactPointMethod::Crowned;
  depth.method = area.method = ContactPointMethod::FaceCentroid;
  area.weight = CentroidWeight::Area;
  epa.method = ContactPointMethod::Epa;
  manifold.method = ContactPointMethod::BulletManifold;
  return {crowned, depth, area, epa, manifold};
}

std::string methodName(const ContactPointOptions& o) {
  switch (o.method) {
    case ContactPointMethod::FaceCentroid:
      return o.weight == CentroidWeight::Depth ? "face_centroid" : "face_centroid_area";
    case ContactPointMethod::Epa:
      return "epa";
    case ContactPointMethod::BulletManifold:
      return "bullet_manifold";
    case ContactPointMethod::Crowned:
      return "crowned";
  }
  return "?";
}

Statics staticsOf(const World& world, ParticleId particle, const Vec3& gravity, double size) {
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
  for (const ContactRecord& k : world.contacts()) {
    if (k.a == particle) {
      force -= k.force;
      torque += k.torqueA;
    } else if (k.b == particle) {
      force += k.force;
      torque += k.torqueB;
    }
  }
  const double weight = world.particles().mass[particle] * gravity.norm();
  Statics s;
  s.forceError = (force + world.particles().mass[particle] * gravity).norm() / weight;
  s.lineOffset = force.norm() > 0 ? torque.norm() / force.norm() / size : 0.0;
  return s;
}

StabilityResult runStabilityCase(const StabilityCase& c, const std::string& sceneDir,
                                 const ContactPointOptions& options) {
  Model model = io::loadModel(sceneDir + "/" + c.name + ".toml");
  model.scene.contactPoint = options;
  StabilityResult r;
  r.caseName = c.name;
  r.options = options;
  r.expectation = c.expectation;

  const auto t0 = std::chrono::steady_clock::now();
  World world(std::move(model));
  const SceneDef& scene = world.scene();
  world.setThreads(1);
  const ParticleId watched = static_cast<ParticleId>(world.particles().size() - 1);
  const geometry::Shape& shape = world.shapes()[world.particles().shape[watched]];
  const double size = std::cbrt(shape.volume);
  const Vec3 x0 = world.particles().position[watched];
  const Quat q0 = world.particles().orientation[watched];
  std::int64_t contactSteps = 0;
  RunHooks hooks;
  hooks.afterStep = [&] {
    r.tiltDegrees = std::max(r.tiltDegrees, angleDegrees(world.particles().orientation[watched], q0));
    r.largestOverlap = std::max(r.largestOverlap, world.maxOverlapRatio());
    contactSteps += static_cast<std::int64_t>(world.contacts().size());
  };
  try {
    runWorld(world, {scene.endTime, 0, false}, hooks);  // the whole run: statics is judged at its end
  } catch (const Error& e) {
    r.failure = std::string("run stopped: ") + e.what();
  }
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const StepProfile& prof = world.profile();
  if (contactSteps > 0)
    r.microsPerContact = 1e6 * (prof[Stage::NarrowPhase] + prof[Stage::Walls]) / static_cast<double>(contactSteps);
  r.centroidFallbacks = world.narrowPhaseStats().centroidFallbacks;

  const Particles& p = world.particles();
  const Vec3 travel = p.position[watched] - x0;
  r.drift = travel.norm() / size;
  const Vec3 g = scene.gravity;
  const double mu = scene.interactions.front().friction;

  const Statics statics = staticsOf(world, watched, g, size);
  r.forceError = statics.forceError;
  r.lineOffset = statics.lineOffset;

  // The incline is the plane z = 0 under gravity tilted by theta from -z.
  const double theta = std::atan2(std::hypot(g.x(), g.y()), -g.z());
  const Vec3 downhill = Vec3(g.x(), g.y(), 0).normalized();
  std::string why;
  switch (c.expectation) {
    case Expectation::Rest:
      if (r.drift >= kDriftLimit) why = fmt::format("drift {:.3g} of the size", r.drift);
      else if (r.tiltDegrees >= kTiltLimitDeg) why = fmt::format("tilt {:.3g} deg", r.tiltDegrees);
      else if (r.forceError >= kForceLimit) why = fmt::format("force error {:.3g}", r.forceError);
      else if (r.lineOffset >= kLineLimit) why = fmt::format("line of action {:.3g} off", r.lineOffset);
      break;
    case Expectation::Slide: {
      const double T = world.time();
      const double expected = 0.5 * g.norm() * (std::sin(theta) - mu * std::cos(theta)) * T * T;
      r.motionError = std::abs(travel.dot(downhill) / expected - 1);
      if (r.motionError >= kMotionLimit) why = fmt::format("travel off by {:.3g}", r.motionError);
      else if (r.tiltDegrees >= kTiltLimitDeg) why = fmt::format("tilt {:.3g} deg", r.tiltDegrees);
      break;
    }
    case Expectation::Stop: {
      const Vec3 v0 = scene.particles.back().velocity;
      const double expected = v0.squaredNorm() / (2 * mu * g.norm());
      r.motionError = std::abs(travel.dot(v0.normalized()) / expected - 1);
      if (r.motionError >= kMotionLimit) why = fmt::format("travel off by {:.3g}", r.motionError);
      else if (r.tiltDegrees >= kTiltLimitDeg) why = fmt::format("pitch {:.3g} deg", r.tiltDegrees);
      break;
    }
    case Expectation::Tip:
      if (r.tiltDegrees <= kTipDeg) why = fmt::format("did not tip (tilt {:.3g} deg)", r.tiltDegrees);
      break;
  }
  if (r.failure.empty()) r.failure = why;
  r.passed = r.failure.empty();
  return r;
}

}  // namespace cdem::analysis
