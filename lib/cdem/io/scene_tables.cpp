// The scene's tables: simulation, contact, settle, output, materials, interactions, the
// vessel and planes, and particles placed by hand.
#include <fmt/format.h>

#include <toml++/toml.h>

#include <cmath>
#include <string>

#include "cdem/io/scene_parser.h"
#include "cdem/io/wall_mesh.h"

namespace cdem::io::detail {

void SceneParser::readSimulation(const toml::table& t) {
  const TableReader r(rep_, t, "simulation",
                      {"gravity", "gravity_ramp", "time_step", "time_step_fraction", "end_time",
                       "threads", "skin_fraction", "max_overlap_fraction", "local_damping"},
                      "[simulation]");
  scene_.gravity = r.vec3("gravity", scene_.gravity, anyFinite());
  scene_.gravityRamp = r.number("gravity_ramp", scene_.gravityRamp, nonNegative());
  if (const toml::node* n = r.get("time_step")) {
    // "auto" reads better in a file than the 0 that SceneDef uses for it.
    if (const auto* s = n->as_string()) {
      if (s->get() != "auto")
        rep_.fail(n->source(), fmt::format("{}: expected a number > 0, 0 or \"auto\" "
                                           "(got \"{}\")", r.path("time_step"), s->get()));
      scene_.timeStep = 0.0;
    } else {
      scene_.timeStep = readNumber(rep_, *n, r.path("time_step"), nonNegative());
    }
  }
  // Beyond ~0.6 t_c the explicit integration of the contact spring is unstable; half
  // of t_c is already far too coarse for accurate collisions but lets a user try.
  scene_.timeStepFraction =
      r.number("time_step_fraction", scene_.timeStepFraction, leftOpen(0.0, 0.5));
  scene_.endTime = r.number("end_time", scene_.endTime, positive());
  scene_.threads = static_cast<int>(r.integer("threads", scene_.threads, 0, kMaxThreads));
  scene_.skinFraction = r.number("skin_fraction", scene_.skinFraction, closed(0.0, 10.0));
  scene_.maxOverlapFraction =
      r.number("max_overlap_fraction", scene_.maxOverlapFraction, leftOpen(0.0, 1.0));
  scene_.localDamping =
      r.number("local_damping", scene_.localDamping, Range{0.0, 1.0, true, false});
}

void SceneParser::readContact(const toml::table& t) {
  const TableReader r(rep_, t, "contact",
                      {"point", "centroid_weight", "feature_angle", "crown_angle", "coherence", "skip_apart"},
                      "[contact]");
  ContactPointOptions& o = scene_.contactPoint;
  o.method = static_cast<ContactPointMethod>(
      choice(r, "point", kContactPoints, static_cast<std::size_t>(o.method)));
  o.weight = static_cast<CentroidWeight>(
      choice(r, "centroid_weight", kCentroidWeights, static_cast<std::size_t>(o.weight)));
  // Beyond ~0.2 rad (11 degrees) distinct faces of ordinary grains start to merge.
  o.featureAngle = r.number("feature_angle", o.featureAngle, leftOpen(0.0, 0.2));
  // A face must be left by its rim before it stops being the support feature.
  o.crownAngle = r.number("crown_angle", o.crownAngle, leftOpen(0.0, 0.25 * o.featureAngle));
  o.coherence = r.boolean("coherence", o.coherence);
  o.skipApart = r.boolean("skip_apart", o.skipApart);
}

void SceneParser::readSettle(const toml::table& t) {
  const TableReader r(rep_, t, "settle", {"energy_ratio", "speed_ratio", "min_time"},
                      "[settle]");
  // The table's presence enables the test; these defaults are a calm packing.
  scene_.settleEnergyRatio = r.number("energy_ratio", 1e-5, nonNegative());
  scene_.settleSpeedRatio = r.number("speed_ratio", 0.01, nonNegative());
  scene_.settleMinTime = r.number("min_time", 0.0, nonNegative());
}

void SceneParser::readOutput(const toml::table& t) {
  const TableReader r(rep_, t, "output", {"interval", "directory", "surfaces"}, "[output]");
  scene_.outputInterval = r.number("interval", scene_.outputInterval, nonNegative());
  scene_.outputDirectory = r.string("directory", scene_.outputDirectory);
  scene_.outputSurfaces = static_cast<SurfaceOutput>(
      choice(r, "surfaces", kSurfaceOutputs, static_cast<std::size_t>(scene_.outputSurfaces)));
}

void SceneParser::readMaterial(const toml::table& t, std::size_t i) {
  const TableReader r(rep_, t, indexPath("material", i),
                      {"name", "density", "youngs_modulus", "poisson_ratio"}, "[[material]]");
  MaterialDef m;
  m.name = r.requiredString("name");
  addName(materialNames_, m.name, r, "material", scene_.materials.size());
  m.density = r.requiredNumber("density", anyFinite());  // > 0: compileModel checks it
  if (const toml::node* n = r.get("youngs_modulus")) {
    // "rigid" reads better than an infinite modulus, which TOML would allow but we refuse.
    if (const auto* str = n->as_string()) {
      if (str->get() != "rigid")
        rep_.fail(n->source(), fmt::format("{}: expected a number > 0 (Pa) or \"rigid\" "
                                           "(got \"{}\")", r.path("youngs_modulus"), str->get()));
      m.youngsModulus = kInf;
    } else {
      m.youngsModulus = readNumber(rep_, *n, r.path("youngs_modulus"), positive());
    }
  }
  // nu = 0.5 is incompressible, where E* and G* stay finite but the material is no solid.
  m.poissonRatio = r.number("poisson_ratio", m.poissonRatio, Range{0.0, 0.5, true, false});
  scene_.materials.push_back(m);
}

void SceneParser::readInteraction(const toml::table& t, std::size_t i) {
  const TableReader r(rep_, t, indexPath("interaction", i),
                      {"materials", "model", "stiffness", "collision_time", "impact_speed",
                       "restitution", "friction", "rolling_friction", "rolling_damping_ratio",
                       "tangential_stiffness_ratio", "tangential_damping_ratio"},
                      "[[interaction]]");
  InteractionDef d;
  d.model = static_cast<ContactModelDef>(choice(r, "model", kContactModels, 0));
  const toml::node& pair = r.required("materials");
  const toml::array& a = readArray(rep_, pair, r.path("materials"), 2,
                                   "an array of 2 material names, e.g. [\"glass\", \"steel\"] (the "
                                   "same name twice for like materials)");
  d.materialA = materialRef(a[0], indexPath(r.path("materials"), 0));
  d.materialB = materialRef(a[1], indexPath(r.path("materials"), 1));

  const auto key = pairKey(d.materialA, d.materialB);
  const int line = static_cast<int>(pair.source().begin.line);
  if (const auto it = interactionLines_.find(key); it != interactionLines_.end())
    rep_.fail(pair.source(), fmt::format("{}: a second [[interaction]] for '{}' and '{}' "
                                         "(the first is at line {})",
                                         r.path("materials"), d.materialA, d.materialB,
                                         it->second));
  interactionLines_[key] = line;

  if (d.model == ContactModelDef::HertzMindlin) {
    // The springs come from the materials' E and nu.
    r.restrictTo({"materials", "model", "impact_speed", "restitution", "friction",
                  "rolling_friction", "rolling_damping_ratio", "tangential_damping_ratio"},
                 "a hertz_mindlin interaction (its stiffness comes from the materials' "
                 "youngs_modulus and poisson_ratio)");
    d.impactSpeed = r.number("impact_speed", d.impactSpeed, positive());
    readFrictionAndDamping(r, d);
    scene_.interactions.push_back(d);
    return;
  }
  if (r.has("impact_speed"))
    rep_.fail(r.keySource("impact_speed"),
              fmt::format("{}: only a hertz_mindlin interaction uses impact_speed", r.path()));
  // The normal spring is given directly or through the collision time it produces;
  // both at once would contradict each other.
  const bool hasK = r.has("stiffness"), hasTc = r.has("collision_time");
  if (hasK && hasTc) {
    const auto& later = before(r.keySource("stiffness"), r.keySource("collision_time"))
                            ? r.keySource("collision_time")
                            : r.keySource("stiffness");
    rep_.fail(later, fmt::format("{}: give either stiffness (N/m) or collision_time (s), "
                                 "not both", r.path()));
  }
  if (!hasK && !hasTc)
    r.missing("collision_time", " (or 'stiffness'); collision_time in s, stiffness in N/m");
  if (hasK) {
    d.stiffness = r.requiredNumber("stiffness", positive());
  } else {
    d.stiffness = 0.0;
    d.collisionTime = r.requiredNumber("collision_time", positive());
  }
  d.tangentialStiffnessRatio =
      r.number("tangential_stiffness_ratio", d.tangentialStiffnessRatio, leftOpen(0.0, 1.0));
  readFrictionAndDamping(r, d);
  scene_.interactions.push_back(d);
}

void SceneParser::readFrictionAndDamping(const TableReader& r, InteractionDef& d) const {
  d.restitution = r.number("restitution", d.restitution, closed(0.0, 1.0));
  d.friction = r.number("friction", d.friction, nonNegative());
  d.rollingFriction = r.number("rolling_friction", d.rollingFriction, nonNegative());
  d.rollingDampingRatio =
      r.number("rolling_damping_ratio", d.rollingDampingRatio, closed(0.0, 1.0));
  d.tangentialDampingRatio =
      r.number("tangential_damping_ratio", d.tangentialDampingRatio, closed(0.0, 1.0));
}

void SceneParser::readVessel(const toml::table& t) {
  const TableReader r(rep_, t, "vessel", {"type", "radius", "height", "material"}, "[vessel]");
  if (const toml::node* n = r.get("type")) {
    const std::string type = readString(rep_, *n, r.path("type"));
    if (type != "cylinder")
      rep_.fail(n->source(), fmt::format("{}: unknown vessel type '{}' (valid types: "
                                         "cylinder)", r.path("type"), type));
  }
  scene_.vessel.present = true;
  scene_.vessel.radius = r.requiredNumber("radius", positive());
  scene_.vessel.height = r.requiredNumber("height", positive());
  scene_.vessel.material = materialRef(r.required("material"), r.path("material"));
}

void SceneParser::readPlane(const toml::table& t, std::size_t i) {
  const TableReader r(rep_, t, indexPath("plane", i), {"normal", "point", "material"},
                      "[[plane]]");
  PlaneDef p;
  const toml::node& nn = r.required("normal");
  const Vec3 normal = readVec3(rep_, nn, r.path("normal"), anyFinite());
  if (!(normal.norm() > 0.0))
    rep_.fail(nn.source(), fmt::format("{}: must not be the zero vector; it points from the "
                                       "wall into the free space", r.path("normal")));
  p.normal = normal.normalized();
  p.point = r.vec3("point", p.point, anyFinite());
  p.material = materialRef(r.required("material"), r.path("material"));
  scene_.planes.push_back(p);
}

void SceneParser::readWall(const toml::table& t, std::size_t i) {
  const TableReader r(rep_, t, indexPath("wall", i),
                      {"file", "scale", "position", "orientation", "material", "until", "velocity", "angular_velocity"},
                      "[[wall]]");
  WallDef w;
  const toml::node& fileNode = r.required("file");
  const std::string file = readString(rep_, fileNode, r.path("file"));
  w.scale = r.number("scale", w.scale, positive());
  w.position = r.vec3("position", w.position, anyFinite());
  if (const toml::node* n = r.get("orientation")) w.orientation = readOrientation(*n, r.path("orientation"));
  w.material = materialRef(r.required("material"), r.path("material"));
  w.until = r.number("until", w.until, positive());
  w.motion.origin = w.position;
  w.motion.velocity = r.vec3("velocity", w.motion.velocity, anyFinite());
  w.motion.angularVelocity = r.vec3("angular_velocity", w.motion.angularVelocity, anyFinite());
  w.sourceFile = resolveMeshPath(file);
  MeshData mesh;
  try {
    mesh = readWallMesh(w.sourceFile, w.scale);
  } catch (const Error& e) {
    rep_.fail(fileNode.source(), fmt::format("{}: {}", r.path("file"), e.what()));
  }
  w.vertices.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) w.vertices.push_back(w.orientation * v + w.position);
  w.triangles = std::move(mesh.triangles);
  scene_.meshWalls.push_back(std::move(w));
}

void SceneParser::readParticle(const toml::table& t, std::size_t i) {
  const TableReader r(rep_, t, indexPath("particle", i),
                      {"shape", "material", "position", "orientation", "velocity",
                       "angular_velocity", "fixed"},
                      "[[particle]]");
  ParticleDef d;
  d.shape = particleShapeRef(r.required("shape"), r.path("shape"));
  const toml::node& materialNode = r.required("material");
  d.material = materialRef(materialNode, r.path("material"));
  const toml::node& positionNode = r.required("position");
  d.position = readVec3(rep_, positionNode, r.path("position"), anyFinite());
  if (const toml::node* n = r.get("orientation"))
    d.orientation = readOrientation(*n, r.path("orientation"));
  d.velocity = r.vec3("velocity", d.velocity, anyFinite());
  d.angularVelocity = r.vec3("angular_velocity", d.angularVelocity, anyFinite());
  d.fixed = r.boolean("fixed", d.fixed);

  // Only the centre is checked against the walls: a particle may rest on a wall, and
  // whether its body touches one depends on its orientation. A saved packing is what a
  // run accepted, which allows centres within its overlap tolerance of a wall.
  const bool savedPacking = root_.contains("packing");
  if (!savedPacking && scene_.vessel.present &&
      (std::hypot(d.position.x(), d.position.y()) >= scene_.vessel.radius ||
       d.position.z() <= 0.0))
    rep_.fail(positionNode.source(),
              fmt::format("{}: the centre lies outside the vessel (radius {} m, bottom at "
                          "z = 0)", r.path("position"), scene_.vessel.radius));
  for (std::size_t k = 0; k < scene_.planes.size() && !savedPacking; ++k) {
    const PlaneDef& p = scene_.planes[k];
    if (p.normal.dot(d.position - p.point) <= 0.0)
      rep_.fail(positionNode.source(),
                fmt::format("{}: the centre lies behind plane[{}]", r.path("position"), k));
  }
  scene_.particles.push_back(d);
}

Quat SceneParser::readOrientation(const toml::node& node, const std::string& path) const {
  if (const auto* t = node.as_table()) {
    const TableReader r(rep_, *t, path, {"axis", "angle_deg"}, "an orientation");
    const toml::node& axisNode = r.required("axis");
    const Vec3 axis = readVec3(rep_, axisNode, r.path("axis"), anyFinite());
    if (!(axis.norm() > 0.0))
      rep_.fail(axisNode.source(), fmt::format("{}: must not be the zero vector", r.path("axis")));
    const double degrees = r.requiredNumber("angle_deg", anyFinite());
    return Quat(Eigen::AngleAxisd(degrees * kPi / 180.0, axis.normalized()));
  }
  const toml::array& a =
      readArray(rep_, node, path, 4, "a quaternion [w, x, y, z] or { axis = [x, y, z], angle_deg = ... }");
  double q[4];
  for (std::size_t k = 0; k < 4; ++k) q[k] = readNumber(rep_, a[k], indexPath(path, k), anyFinite());
  const Quat quat(q[0], q[1], q[2], q[3]);
  if (!(quat.norm() > 0.0))
    rep_.fail(node.source(), fmt::format("{}: must not be zero", path));
  return quat.normalized();
}

}  // namespace cdem::io::detail
