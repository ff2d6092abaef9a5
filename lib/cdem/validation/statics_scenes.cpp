// The built cases' scenes: blocks on inclines, overhangs, a cube from its edge onto a face, a
// cube on a tilted face, and undamped bodies rocking and landing on a plane.
#include <algorithm>
#include <cmath>

#include "cdem/geometry/generators.h"
#include "cdem/geometry/shape.h"
#include "cdem/validation/statics_scenes.h"

namespace cdem::validation::detail {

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

namespace {

// Block edges (base b = ratio h, height h = 10 mm).
Vec3 blockEdges(double ratio) { return Vec3(ratio * kEdge, ratio * kEdge, kEdge); }
double cubeRounding() { return geometry::makeCuboid("cube", Vec3::Constant(kEdge)).rounding; }

// The orientation that lines up a cuboid's given edges with the world axes.
Quat uprightCuboid(const Vec3& edges) { return uprightShape(geometry::makeCuboid("c", edges)); }

Vec3 inclinedGravity(double angleDeg) {
  const double a = rad(angleDeg);
  return Vec3(kG * std::sin(a), 0, -kG * std::cos(a));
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

double tipAngle(double ratio) {
  const Vec3 e = blockEdges(ratio);
  const double r = geometry::makeCuboid("block", e).rounding;
  return deg(std::atan((e.x() - 2 * r) / e.z()));
}

double slideAngle(double mu) { return deg(std::atan(mu)); }

SceneDef builtScene(const StaticsCase& c, const StaticsRun& run) {
  const ContactPointOptions& options = run.options;
  const double tc = run.collisionTime;
  int stepsPerCollision = run.stepsPerCollision;
  SceneDef scene;
  if (c.family == "block") {
    scene = blockScene(c.parameter, c.value, tc);
  } else if (c.family == "overhang") {
    scene = overhangScene(static_cast<int>(c.parameter), c.value, tc);
  } else if (c.family == "edge_to_face") {
    scene = edgeToFaceScene(c.value * options.featureAngle, tc);
  } else if (c.family == "tilted_face") {
    scene = tiltedFaceScene(c.value, tc, c.outcome == Outcome::Slide ? 0.6 : 1.0);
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

}  // namespace cdem::validation::detail
