#include "cdem/validation/statics.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "cdem/io/scene_file.h"
#include "cdem/validation/statics_scenes.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"

namespace cdem::validation {

namespace {
using namespace detail;

// The verdict's bounds (Outcome). Statics at the end of a run: residual vibrations of a
// contact decay within a few hundredths of a second, so 1% is generous for a body truly at
// rest.
constexpr double kDriftLimit = 0.01;   // of the size
constexpr double kTiltLimitDeg = 0.5;
constexpr double kTipDeg = 30.0;
constexpr double kForceLimit = 0.01;   // of m g
constexpr double kLineLimit = 0.01;    // of the size
constexpr double kSettleTiltDeg = 0.05;
constexpr double kSettleEnergyLimit = 0.01;  // of the drop's potential energy
constexpr double kEnergyLimit = 1e-3;        // of the initial energy (rocking: above rest)
constexpr double kRestWindow = 0.5;          // s: a structure's last, where it must be at rest
constexpr double kRestEnergyLimit = 1e-9;    // of its m g L
// s after gravity, ramped, is full: a slide is judged from then on, once the body has settled
// into the contact (the friction limit swings with the normal force while it does). Without
// a ramp it is judged from t = 0, its first transient included.
constexpr double kSlideSettle = 0.05;

// A scene file's model, with the run's contact point.
Model fileModel(const StaticsCase& c, const StaticsRun& run) {
  Model model = io::loadModel(c.sceneFile);
  model.scene.contactPoint = run.options;
  return model;
}

// What a run is judged by, gathered step by step: the watched particle (the scene's last)
// from its start, the energies, and where and how fast a slide was when it is first judged.
struct Watch {
  const World& world;
  const StaticsCase& c;
  ParticleId id;
  const geometry::Shape& shape;
  double size;  // m: the cube root of the watched body's volume
  Vec3 x0, v0;
  Quat q0;
  double e0, pe0;
  // What an undamped body's energy drift is measured against: the initial energy above the
  // body's rest face down for a rocking body (only this is there to be gained or lost), the
  // initial energy for an impact.
  double energyScale;
  Vec3 downhill;  // the horizontal direction of gravity: the incline's fall line
  // Slide: when it is judged from, and where the body was then, and how fast.
  double slideStart, slideStartTime = -1, slideStartVelocity = 0;
  Vec3 slideStartPosition = Vec3::Zero();
  double tiltDegrees = 0, energyError = 0, largestOverlap = 0;
  std::int64_t contactSteps = 0;
  // Rest: every body's start, and the structure's m g L.
  std::vector<Vec3> starts;
  double mgL = 0;

  Watch(const World& w, const StaticsCase& sc)
      : world(w),
        c(sc),
        id(static_cast<ParticleId>(w.particles().size() - 1)),
        shape(w.shapes()[w.particles().shape[id]]),
        size(std::cbrt(shape.volume)),
        x0(w.particles().position[id]),
        v0(w.particles().velocity[id]),
        q0(w.particles().orientation[id]),
        e0(w.kineticEnergy() + w.potentialEnergy()),
        pe0(w.potentialEnergy()),
        energyScale(c.family == "rocking" ? e0 - w.particles().mass[id] * kG *
                                                     restingHeight(shape, uprightShape(shape), 0.0)
                                          : e0),
        downhill(Vec3(w.scene().gravity.x(), w.scene().gravity.y(), 0).normalized()),
        slideStart(w.scene().gravityRamp > 0 ? w.scene().gravityRamp + kSlideSettle : 0.0),
        starts(w.particles().position.begin(), w.particles().position.end()) {
    const Particles& p = w.particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      mgL += p.mass[i] * kG * std::cbrt(w.shapes()[static_cast<std::size_t>(p.shape[i])].volume);
    if (c.outcome == Outcome::Slide && slideStart <= 0.0) startSlide();
  }

  void startSlide() {
    slideStartTime = world.time();
    slideStartPosition = world.particles().position[id];
    slideStartVelocity = world.particles().velocity[id].dot(downhill);
  }

  void observe() {
    const Particles& p = world.particles();
    if (c.outcome == Outcome::Slide && slideStartTime < 0 && world.time() >= slideStart) startSlide();
    tiltDegrees = std::max(tiltDegrees, deg(p.orientation[id].angularDistance(q0)));
    largestOverlap = std::max(largestOverlap, world.maxOverlapRatio());
    const std::size_t touching = world.contacts().size();
    contactSteps += static_cast<std::int64_t>(touching);
    if (c.outcome == Outcome::Conserve && touching == 0 && inFlight())
      energyError = std::max(energyError, std::abs(world.kineticEnergy() + world.potentialEnergy() - e0) / energyScale);
    if (c.outcome == Outcome::Rest && world.time() >= world.scene().endTime - kRestWindow)
      energyError = std::max(energyError, world.kineticEnergy() / mgL);
    if (c.outcome == Outcome::Settle) {
      const double released = pe0 - world.potentialEnergy();
      const double drop = p.mass[id] * kG * (x0.z() - (0.5 * kEdge + kEdge));
      energyError = std::max(energyError, (world.kineticEnergy() - std::max(released, 0.0)) / drop);
    }
  }
  // Clear of the plane by more than a step's travel, so that no spring holds energy (the
  // spring acts from half a step's travel before touching).
  bool inFlight() const {
    const Particles& p = world.particles();
    const Vec3 lowest = p.position[id] + p.orientation[id] * shape.support(p.orientation[id].conjugate() * Vec3(0, 0, -1));
    return lowest.z() > 2.0 * world.timeStep() *
                            (p.velocity[id].norm() + p.omegaBody[id].norm() * shape.boundingRadius);
  }
};

std::string staticsFailure(const StaticsResult& r) {
  if (r.forceError >= kForceLimit) return fmt::format("force error {:.3g}", r.forceError);
  if (r.lineOffset >= kLineLimit) return fmt::format("line of action {:.3g} off", r.lineOffset);
  return "";
}

std::string tiltFailure(const StaticsResult& r) {
  if (r.tiltDegrees >= kTiltLimitDeg) return fmt::format("tilt {:.3g} deg", r.tiltDegrees);
  return "";
}

// The motion Coulomb friction gives: a slide's travel down the fall line, at the acceleration
// g (sin t - mu cos t) from its speed when it is first judged; a pushed body's stopping
// distance. Fills r.motionError.
std::string motionFailure(const Watch& w, StaticsResult& r) {
  const World& world = w.world;
  const Vec3 g = world.scene().gravity;
  const double mu = world.scene().interactions.front().friction;
  if (w.c.outcome == Outcome::Slide) {
    const double theta = std::atan2(std::hypot(g.x(), g.y()), -g.z());
    const double a = g.norm() * (std::sin(theta) - mu * std::cos(theta));
    const double T = world.time() - w.slideStartTime;
    const double expected = w.slideStartVelocity * T + 0.5 * a * T * T;
    r.motionError =
        std::abs((world.particles().position[w.id] - w.slideStartPosition).dot(w.downhill) / expected - 1);
    if (r.motionError >= w.c.tolerance) return fmt::format("travel off by {:.3g}", r.motionError);
  } else {
    const double expected = w.v0.squaredNorm() / (2 * mu * g.norm());
    r.motionError = std::abs((world.particles().position[w.id] - w.x0).dot(w.v0.normalized()) / expected - 1);
    if (r.motionError >= w.c.tolerance) return fmt::format("travel off by {:.3g}", r.motionError);
  }
  return tiltFailure(r);
}

// A structure at rest: no body moved 1% of its size, and its kinetic energy stayed low.
std::string restFailure(const Watch& w, StaticsResult& r) {
  const World& world = w.world;
  const Particles& p = world.particles();
  r.drift = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double edge = std::cbrt(world.shapes()[static_cast<std::size_t>(p.shape[i])].volume);
    r.drift = std::max(r.drift, (p.position[i] - w.starts[i]).norm() / edge);
  }
  if (r.drift >= kDriftLimit) return fmt::format("a body drifted {:.3g} of its size", r.drift);
  if (r.energyError >= kRestEnergyLimit)
    return fmt::format("kinetic energy {:.3g} of m g L over the last {} s", r.energyError, kRestWindow);
  return "";
}

// Why the run fails its case's outcome; empty if it passes. Fills r's measures.
std::string verdict(const Watch& w, StaticsResult& r) {
  const World& world = w.world;
  const Particles& p = world.particles();
  r.drift = (p.position[w.id] - w.x0).norm() / w.size;
  r.tiltDegrees = w.tiltDegrees;
  r.energyError = w.energyError;
  r.largestOverlap = w.largestOverlap;
  const Statics atRest = staticsOf(world, w.id, world.scene().gravity, w.size);
  r.forceError = atRest.forceError;
  r.lineOffset = atRest.lineOffset;
  switch (w.c.outcome) {
    case Outcome::Stand:
      if (r.drift >= kDriftLimit) return fmt::format("drift {:.3g} of the size", r.drift);
      if (!tiltFailure(r).empty()) return tiltFailure(r);
      return staticsFailure(r);
    case Outcome::Tip:
      if (r.tiltDegrees <= kTipDeg) return fmt::format("did not tip (tilt {:.3g} deg)", r.tiltDegrees);
      return "";
    case Outcome::Slide:
    case Outcome::Stop:
      return motionFailure(w, r);
    case Outcome::Settle:
      r.tiltDegrees = deg(p.orientation[w.id].angularDistance(Quat::Identity()));
      if (r.tiltDegrees >= kSettleTiltDeg) return fmt::format("rests tilted by {:.3g} deg", r.tiltDegrees);
      if (r.energyError >= kSettleEnergyLimit)
        return fmt::format("kinetic energy {:.3g} of the drop's above what was released", r.energyError);
      return staticsFailure(r);
    case Outcome::Conserve:
      if (r.energyError >= kEnergyLimit) return fmt::format("energy drift {:.3g}", r.energyError);
      return "";
    case Outcome::Rest:
      return restFailure(w, r);
  }
  return "";
}

}  // namespace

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

StaticsResult runStaticsCase(const StaticsCase& c, const StaticsRun& run) {
  if ((c.outcome == Outcome::Slide || c.outcome == Outcome::Stop) && !(c.tolerance > 0.0))
    throw std::logic_error("statics case " + c.name + ": a slide or a stop needs a tolerance above 0");
  StaticsResult r;
  r.statics = c;
  r.options = run.options;
  const bool fromFile = c.family == "scene";
  Model model = fromFile ? fileModel(c, run) : Model{};
  const SceneDef built = fromFile ? SceneDef{} : builtScene(c, run);
  const auto t0 = std::chrono::steady_clock::now();  // the run, not the reading of its scene
  World world = fromFile ? World(std::move(model)) : World(built);
  r.collisionTime = world.scene().interactions.front().collisionTime;
  world.setThreads(1);
  Watch watch(world, c);
  RunHooks hooks;
  hooks.afterStep = [&] { watch.observe(); };
  try {
    runWorld(world, {world.scene().endTime, 0, false}, hooks);  // statics is judged at the end
  } catch (const Error& e) {
    r.failure = std::string("run stopped: ") + e.what();
  }
  r.steps = world.stepCount();
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const StepProfile& prof = world.profile();
  if (watch.contactSteps > 0)
    r.microsPerContact =
        1e6 * (prof[Stage::NarrowPhase] + prof[Stage::Walls]) / static_cast<double>(watch.contactSteps);
  r.centroidFallbacks = world.narrowPhaseStats().centroidFallbacks;
  const std::string why = verdict(watch, r);
  if (r.failure.empty()) r.failure = why;
  r.passed = r.failure.empty();
  return r;
}

}  // namespace cdem::validation
