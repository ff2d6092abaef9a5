#include "cdem/analysis/limit_suite.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "cdem/analysis/limit_scenes.h"
#include "cdem/analysis/stability.h"
#include "cdem/geometry/generators.h"
#include "cdem/geometry/shape.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"

namespace cdem::analysis {

namespace detail {

SceneDef baseScene(double collisionTime, double friction, double restitution) {
  SceneDef s;
  s.materials.push_back({"glass", 2500.0});
  InteractionDef law;
  law.materialA = law.materialB = "glass";
  law.collisionTime = collisionTime;
  law.restitution = restitution;
  law.friction = friction;
  s.interactions.push_back(law);
  // A given step, not the automatic one: the suite's cases are set in steps of t_c.
  s.timeStepFraction = kStepFraction;
  s.timeStep = kStepFraction * collisionTime;
  s.outputInterval = 0;
  return s;
}

void addFloor(SceneDef& s) {
  PlaneDef floor;
  floor.material = "glass";
  s.planes.push_back(floor);
}

void addCuboid(SceneDef& s, const std::string& name, const Vec3& edges) {
  ShapeDef d;
  d.name = name;
  d.type = ShapeType::Cuboid;
  d.edges = edges;
  s.shapes.push_back(d);
}

Quat uprightShape(const geometry::Shape& shape) { return Quat(shape.rotationFromInput.transpose()); }

double restingHeight(const geometry::Shape& shape, const Quat& q, double floor) {
  const Vec3 low = q * shape.support(q.conjugate() * Vec3(0, 0, -1));
  return floor - low.z();
}

ParticleDef particle(const std::string& shape, const Vec3& x, const Quat& q, bool fixed) {
  ParticleDef p;
  p.shape = shape;
  p.material = "glass";
  p.position = x;
  p.orientation = q;
  p.fixed = fixed;
  return p;
}

}  // namespace detail

namespace {
using namespace detail;
constexpr double kMargin = 0.5;        // deg on either side of an angle threshold
constexpr double kDriftLimit = 0.01;   // of the size
constexpr double kTiltLimitDeg = 0.5;
constexpr double kTipDeg = 30.0;
constexpr double kSlideLimit = 0.05;   // relative error of a slide's travel
constexpr double kForceLimit = 0.01;   // at rest: the statics within 1% of m g and of the size
constexpr double kLineLimit = 0.01;
constexpr double kSettleTiltDeg = 0.05;
constexpr double kSettleEnergyLimit = 0.01;  // of the potential energy released
constexpr double kEnergyLimit = 1e-3;        // of the initial energy (rocking: above rest)
constexpr double kBlockFriction = 0.8;       // blocks: high enough that the tall ones tip
constexpr double kFaceFriction = 0.5;
constexpr std::int64_t kEnergySteps = 100000;
constexpr double kRestWindow = 0.5;        // s: a structure's last, where it must be at rest
constexpr double kRestEnergyLimit = 1e-9;  // of its m g L

double deg(double rad) { return rad * 180.0 / kPi; }
double rad(double deg) { return deg * kPi / 180.0; }

// Block edges (base b = ratio h, height h = 10 mm).
Vec3 blockEdges(double ratio) { return Vec3(ratio * kEdge, ratio * kEdge, kEdge); }
double cubeRounding() { return geometry::makeCuboid("cube", Vec3::Constant(kEdge)).rounding; }

// The incline angle (deg) at which a block of base/height `ratio` tips over (statics: the
// centre of mass over the edge of the flat part of its base, b - 2r wide) or slides.
double tipAngle(double ratio) {
  const Vec3 e = blockEdges(ratio);
  const double r = geometry::makeCuboid("block", e).rounding;
  return deg(std::atan((e.x() - 2 * r) / e.z()));
}
double slideAngle(double mu) { return deg(std::atan(mu)); }

// The orientation that lines up a cuboid's given edges with the world axes.
Quat uprightCuboid(const Vec3& edges) { return uprightShape(geometry::makeCuboid("c", edges)); }

Vec3 inclinedGravity(double angleDeg) {
  const double a = rad(angleDeg);
  return Vec3(kG * std::sin(a), 0, -kG * std::cos(a));
}

LimitCase makeCase(std::string name, std::string family, double parameter, LimitExpectation e,
                   double value, double threshold, std::string quantity) {
  LimitCase c;
  c.name = std::move(name);
  c.family = std::move(family);
  c.parameter = parameter;
  c.expectation = e;
  c.value = value;
  c.threshold = threshold;
  c.quantity = std::move(quantity);
  return c;
}

// Scenes of the families; each puts the watched particle last.
SceneDef blockScene(double ratio, double angleDeg, double tc) {
  SceneDef s = baseScene(tc, kBlockFriction, 0.3);
  s.gravity = inclinedGravity(angleDeg);
  s.gravityRamp = kRamp;
  s.endTime = 1.0;
  addFloor(s);
  const Vec3 e = blockEdges(ratio);
  addCuboid(s, "block", e);
  s.particles.push_back(particle("block", Vec3(0, 0, 0.5 * e.z()), uprightCuboid(e)));
  return s;
}

// Two cubes with the top one offset by `fraction` of the critical overhang, or three in a
// harmonic stack (each cube's share of the overhang at `fraction` of its limit at once).
SceneDef overhangScene(int cubes, double fraction, double tc) {
  SceneDef s = baseScene(tc, kFaceFriction, 0.3);
  s.gravityRamp = kRamp;
  s.endTime = 2.0;
  addFloor(s);
  addCuboid(s, "cube", Vec3::Constant(kEdge));
  const double limit = 0.5 * kEdge - cubeRounding();  // the flat face's half width
  std::vector<double> offsets;
  if (cubes == 2) offsets = {0.0, fraction * limit};
  else offsets = {0.0, 0.5 * fraction * limit, 1.5 * fraction * limit};
  for (int k = 0; k < cubes; ++k)
    s.particles.push_back(
        particle("cube", Vec3(offsets[static_cast<std::size_t>(k)], 0, (k + 0.5) * kEdge), Quat::Identity()));
  return s;
}

// A cube tilted by `tiltRad` about y, resting on its lowest edge on a fixed slab.
SceneDef edgeToFaceScene(double tiltRad, double tc) {
  SceneDef s = baseScene(tc, kFaceFriction, 0.3);
  s.endTime = 0.5;
  const Vec3 slab(0.03, 0.03, kEdge);
  addCuboid(s, "slab", slab);
  addCuboid(s, "cube", Vec3::Constant(kEdge));
  s.particles.push_back(particle("slab", Vec3(0, 0, 0.5 * kEdge), uprightCuboid(slab), true));
  const Quat q(Eigen::AngleAxisd(tiltRad, Vec3::UnitY()));
  const geometry::Shape cube = geometry::makeCuboid("cube", Vec3::Constant(kEdge));
  s.particles.push_back(particle("cube", Vec3(0, 0, restingHeight(cube, q, kEdge)), q));
  return s;
}

// A cube on a fixed slab inclined by `angleDeg` (gravity turned), a pair contact of two faces.
SceneDef tiltedFaceScene(double angleDeg, double tc, double endTime) {
  SceneDef s = baseScene(tc, kFaceFriction, 0.3);
  s.gravity = inclinedGravity(angleDeg);
  s.gravityRamp = kRamp;
  s.endTime = endTime;
  const Vec3 slab(0.06, 0.06, kEdge);
  addCuboid(s, "slab", slab);
  addCuboid(s, "cube", Vec3::Constant(kEdge));
  s.particles.push_back(particle("slab", Vec3(0, 0, 0.5 * kEdge), uprightCuboid(slab), true));
  s.particles.push_back(particle("cube", Vec3(-0.02, 0, 1.5 * kEdge), Quat::Identity()));
  return s;
}

// A frictionless, undamped cube or tetrahedron, face down and tilted by twice the feature
// angle about an axis along no edge, its lowest corner `drop` above the plane, for
// kEnergySteps steps of t_c / 50 (a finer step runs the same scene for the same time).
// Whether it lands or rocks, the contact goes from vertex to edge to face and back.
SceneDef faceDownBody(bool tetrahedron, double tc, double featureAngle, double drop) {
  SceneDef s = baseScene(tc, 0.0, 1.0);
  addFloor(s);
  ShapeDef d;
  d.name = "body";
  if (tetrahedron) {
    d.type = ShapeType::Tetrahedron;
    d.edge = kEdge;
  } else {
    d.type = ShapeType::Cuboid;
    d.edges = Vec3::Constant(kEdge);
  }
  s.shapes.push_back(d);
  s.timeStep = s.timeStepFraction * tc;
  s.endTime = static_cast<double>(kEnergySteps) * kStepFraction * tc + 0.5 * s.timeStep;
  const geometry::Shape shape =
      tetrahedron ? geometry::makePolyhedron("body", geometry::tetrahedronVertices(kEdge, 1.0, 0.0))
                  : geometry::makeCuboid("body", Vec3::Constant(kEdge));
  const Quat faceDown(shape.rotationFromInput.transpose());  // the input frame's -z face
  const Quat q = Quat(Eigen::AngleAxisd(2.0 * featureAngle, Vec3(1, 0.4, 0).normalized())) * faceDown;
  s.particles.push_back(particle("body", Vec3(0, 0, restingHeight(shape, q, drop)), q));
  return s;
}

// Released on its lowest corner, the body rocks: it falls onto the face and hops from edge to
// corner to face every few milliseconds for the whole run, off the plane most of the time.
SceneDef rockingScene(bool tetrahedron, double tc, double featureAngle) {
  return faceDownBody(tetrahedron, tc, featureAngle, 0.0);
}

// Dropped so that it lands about five times in the run whatever the stiffness: the impact
// speed, and so the overlap, falls with t_c (1 m/s and 1.6% of the size at 5e-4 s, 0.04 m/s
// at 2e-5 s).
SceneDef impactScene(bool tetrahedron, double tc, double featureAngle) {
  const double span = static_cast<double>(kEnergySteps) * kStepFraction * tc;
  const double speed = 0.5 * kG * span / 5;
  return faceDownBody(tetrahedron, tc, featureAngle, 0.5 * speed * speed / kG);
}
}  // namespace

std::vector<double> limitStiffnesses() { return {5e-4, 1e-4, 2e-5}; }

std::vector<LimitCase> limitSuite() {
  using E = LimitExpectation;
  std::vector<LimitCase> cases;
  for (double ratio : {0.25, 0.5, 0.7, 1.0}) {
    const double tip = tipAngle(ratio), slide = slideAngle(kBlockFriction);
    const double threshold = std::min(tip, slide);
    const E above = tip < slide ? E::Tip : E::Slide;
    const std::string base = fmt::format("block_{}", ratio);
    cases.push_back(makeCase(base + "_below", "block", ratio, E::Stand, threshold - kMargin, threshold, "deg"));
    cases.push_back(makeCase(base + "_above", "block", ratio, above, threshold + kMargin, threshold, "deg"));
  }
  for (int cubes : {2, 3})
    for (double f : {0.97, 1.03})
      cases.push_back(makeCase(fmt::format("overhang{}_{}", cubes, f), "overhang", cubes,
                               f < 1 ? E::Stand : E::Tip, f, 1.0, "of the critical overhang"));
  for (double f : {0.8, 1.25})
    cases.push_back(makeCase(fmt::format("edge_to_face_{}", f), "edge_to_face", 0, E::Settle, f, 1.0,
                             "of the feature angle"));
  const double face = slideAngle(kFaceFriction);
  cases.push_back(makeCase("tilted_face_below", "tilted_face", 0, E::Stand, face - kMargin, face, "deg"));
  cases.push_back(makeCase("tilted_face_above", "tilted_face", 0, E::Slide, face + kMargin, face, "deg"));
  cases.push_back(makeCase("rocking_cube", "rocking", 0, E::Conserve, 0, 0, ""));
  cases.push_back(makeCase("rocking_tetrahedron", "rocking", 1, E::Conserve, 0, 0, ""));
  return cases;
}

std::vector<LimitCase> impactCases() {
  using E = LimitExpectation;
  return {makeCase("impact_cube", "impact", 0, E::Conserve, 0, 0, ""),
          makeCase("impact_tetrahedron", "impact", 1, E::Conserve, 0, 0, "")};
}

namespace {

SceneDef sceneOf(const LimitCase& c, const ContactPointOptions& options, double tc, int stepsPerCollision) {
  SceneDef scene;
  if (c.family == "block") {
    scene = blockScene(c.parameter, c.value, tc);
  } else if (c.family == "overhang") {
    scene = overhangScene(static_cast<int>(c.parameter), c.value, tc);
  } else if (c.family == "edge_to_face") {
    scene = edgeToFaceScene(c.value * options.featureAngle, tc);
  } else if (c.family == "tilted_face") {
    scene = tiltedFaceScene(c.value, tc, c.expectation == LimitExpectation::Slide ? 0.6 : 1.0);
  } else if (c.family == "rocking") {
    scene = rockingScene(c.parameter > 0, tc, options.featureAngle);
  } else if (c.family == "tower") {
    scene = towerScene(c.tower, tc);
  } else {
    scene = impactScene(c.parameter > 0, tc, options.featureAngle);
  }
  scene.contactPoint = options;
  // A finer step for the same scene (the undamped bodies' drop and duration are set in time);
  // the towers keep the automatic step unless one is asked for.
  if (stepsPerCollision == 0) {
    if (c.family == "tower") return scene;
    stepsPerCollision = 50;
  }
  scene.timeStepFraction = 1.0 / stepsPerCollision;
  if (scene.timeStep > 0 || c.family == "tower") scene.timeStep = tc / stepsPerCollision;
  return scene;
}

// What a run is judged by, gathered step by step: the watched particle (the scene's last)
// from its start, the energies, and the slide's velocity once gravity is full.
struct Watch {
  const World& world;
  const LimitCase& c;
  ParticleId id;
  const geometry::Shape& shape;
  Vec3 x0;
  Quat q0;
  double e0, pe0;
  // What the drift is measured against: the initial energy above the body's rest face down
  // for a rocking body (only this is there to be gained or lost), the initial energy for an
  // impact (the suite's first measure, kept so that its values compare).
  double energyScale;
  // Slide: the acceleration once gravity is full and the body has settled into the contact
  // (the friction limit swings with the normal force while it does).
  double slideStart, slideStartTime = -1, slideStartVelocity = 0;
  double tiltDegrees = 0, energyError = 0;
  std::int64_t contactSteps = 0;
  // Rest: every body's start, and the structure's m g L.
  std::vector<Vec3> starts;
  double mgL = 0;

  Watch(const World& w, const LimitCase& lc)
      : world(w),
        c(lc),
        id(static_cast<ParticleId>(w.particles().size() - 1)),
        shape(w.shapes()[w.particles().shape[id]]),
        x0(w.particles().position[id]),
        q0(w.particles().orientation[id]),
        e0(w.kineticEnergy() + w.potentialEnergy()),
        pe0(w.potentialEnergy()),
        energyScale(c.family == "rocking" ? e0 - w.particles().mass[id] * kG *
                                                     restingHeight(shape, Quat(shape.rotationFromInput.transpose()), 0.0)
                                          : e0),
        slideStart(w.scene().gravityRamp + 0.05),
        starts(w.particles().position.begin(), w.particles().position.end()) {
    const Particles& p = w.particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      mgL += p.mass[i] * kG * std::cbrt(w.shapes()[static_cast<std::size_t>(p.shape[i])].volume);
  }

  void observe() {
    const Particles& p = world.particles();
    if (slideStartTime < 0 && world.time() >= slideStart) {
      slideStartTime = world.time();
      slideStartVelocity = p.velocity[id].x();
    }
    tiltDegrees = std::max(tiltDegrees, deg(p.orientation[id].angularDistance(q0)));
    const std::size_t touching = world.contacts().size();
    contactSteps += static_cast<std::int64_t>(touching);
    if (c.expectation == LimitExpectation::Conserve && touching == 0 && inFlight())
      energyError = std::max(energyError, std::abs(world.kineticEnergy() + world.potentialEnergy() - e0) / energyScale);
    if (c.expectation == LimitExpectation::Rest && world.time() >= world.scene().endTime - kRestWindow)
      energyError = std::max(energyError, world.kineticEnergy() / mgL);
    if (c.expectation == LimitExpectation::Settle) {
      const double released = pe0 - world.potentialEnergy();
      const double full = p.mass[id] * kG * (x0.z() - (0.5 * kEdge + kEdge));
      energyError = std::max(energyError, (world.kineticEnergy() - std::max(released, 0.0)) / full);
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

// Why the run fails its expectation; empty if it passes. Fills r's measures.
std::string verdict(const Watch& w, LimitResult& r) {
  const World& world = w.world;
  const Particles& p = world.particles();
  const double size = std::cbrt(w.shape.volume);
  const Vec3 travel = p.position[w.id] - w.x0;
  r.drift = travel.norm() / size;
  r.tiltDegrees = w.tiltDegrees;
  r.energyError = w.energyError;
  const Statics atRest = staticsOf(world, w.id, world.scene().gravity, size);
  r.forceError = atRest.forceError;
  r.lineOffset = atRest.lineOffset;
  auto statics = [&]() -> std::string {
    if (r.forceError >= kForceLimit) return fmt::format("force error {:.3g}", r.forceError);
    if (r.lineOffset >= kLineLimit) return fmt::format("line of action {:.3g} off", r.lineOffset);
    return "";
  };
  switch (w.c.expectation) {
    case LimitExpectation::Stand:
      if (r.drift >= kDriftLimit) return fmt::format("drift {:.3g} of the size", r.drift);
      if (r.tiltDegrees >= kTiltLimitDeg) return fmt::format("tilt {:.3g} deg", r.tiltDegrees);
      return statics();
    case LimitExpectation::Tip:
      if (r.tiltDegrees <= kTipDeg) return fmt::format("did not tip (tilt {:.3g} deg)", r.tiltDegrees);
      return "";
    case LimitExpectation::Slide: {
      const double mu = world.scene().interactions.front().friction;
      const double theta = rad(w.c.value);
      const double expected = kG * (std::sin(theta) - mu * std::cos(theta));
      const double measured = (p.velocity[w.id].x() - w.slideStartVelocity) / (world.time() - w.slideStartTime);
      r.motionError = std::abs(measured / expected - 1);
      if (r.motionError >= kSlideLimit) return fmt::format("acceleration off by {:.3g}", r.motionError);
      if (r.tiltDegrees >= kTiltLimitDeg) return fmt::format("tilt {:.3g} deg", r.tiltDegrees);
      return "";
    }
    case LimitExpectation::Settle:
      r.tiltDegrees = deg(p.orientation[w.id].angularDistance(Quat::Identity()));
      if (r.tiltDegrees >= kSettleTiltDeg) return fmt::format("rests tilted by {:.3g} deg", r.tiltDegrees);
      if (r.energyError >= kSettleEnergyLimit)
        return fmt::format("kinetic energy {:.3g} of the drop's above what was released", r.energyError);
      return statics();
    case LimitExpectation::Conserve:
      if (r.energyError >= kEnergyLimit) return fmt::format("energy drift {:.3g}", r.energyError);
      return "";
    case LimitExpectation::Rest: {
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
  }
  return "";
}

}  // namespace

LimitResult runLimitCase(const LimitCase& c, const ContactPointOptions& options, double tc,
                         int stepsPerCollision) {
  const SceneDef scene = sceneOf(c, options, tc, stepsPerCollision);
  LimitResult r;
  r.limitCase = c;
  r.options = options;
  r.collisionTime = tc;
  const auto t0 = std::chrono::steady_clock::now();
  World world(scene);
  world.setThreads(1);
  Watch watch(world, c);
  RunHooks hooks;
  hooks.afterStep = [&] { watch.observe(); };
  try {
    runWorld(world, {scene.endTime, 0, false}, hooks);
  } catch (const Error& e) {
    r.failure = std::string("run stopped: ") + e.what();
  }
  r.steps = world.stepCount();
  r.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const StepProfile& prof = world.profile();
  if (watch.contactSteps > 0)
    r.microsPerContact =
        1e6 * (prof[Stage::NarrowPhase] + prof[Stage::Walls]) / static_cast<double>(watch.contactSteps);
  const std::string why = verdict(watch, r);
  if (r.failure.empty()) r.failure = why;
  r.passed = r.failure.empty();
  return r;
}

}  // namespace cdem::analysis
