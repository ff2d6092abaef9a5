#include "cdem/world/model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cdem/contact/law_table.h"
#include "cdem/geometry/generators.h"
#include "cdem/world/insertion.h"

namespace cdem {

MeshWallInfo::MeshWallInfo(collision::MeshWall built) : mesh(std::move(built)), tree(mesh) {
  bounds.lo = bounds.hi = mesh.vertices.front();
  for (const Vec3& v : mesh.vertices) {
    bounds.lo = bounds.lo.cwiseMin(v);
    bounds.hi = bounds.hi.cwiseMax(v);
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) boxes.push_back(collision::boxOf(mesh, static_cast<int>(t)));
}

namespace {

geometry::PopulationParams populationParams(const PopulationDef& d) {
  geometry::PopulationParams p;
  p.count = d.count;
  p.sizeMean = d.size.mean;
  p.sizeSpread = d.size.spread;
  p.elongationMean = d.elongation.mean;
  p.elongationSpread = d.elongation.spread;
  p.flatnessMean = d.flatness.mean;
  p.flatnessSpread = d.flatness.spread;
  p.vertices = d.vertices;
  p.seed = d.seed;
  return p;
}

geometry::Shape buildShape(const ShapeDef& d, const std::string& file) {
  try {
    switch (d.type) {
      case ShapeType::Sphere: return geometry::makeSphere(d.name, d.radius);
      case ShapeType::Cuboid: return geometry::makeCuboid(d.name, d.edges, d.rounding);
      case ShapeType::Tetrahedron:
        return geometry::makePolyhedron(
            d.name, geometry::tetrahedronVertices(d.edge, d.heightRatio, d.eccentricity), d.rounding);
      case ShapeType::Polyhedron: return geometry::makePolyhedron(d.name, d.vertices, d.rounding);
      case ShapeType::Ellipsoid:
        if (d.facets > 0)
          return geometry::makePolyhedron(
              d.name, geometry::ellipsoidPolyhedronVertices(d.semiAxes, d.facets), d.rounding);
        return geometry::makeEllipsoid(d.name, d.semiAxes, d.rounding);
      case ShapeType::Cylinder:
        if (d.facets > 0)
          return geometry::makePolyhedron(
              d.name, geometry::cylinderPrismVertices(d.diameter, d.length, d.facets), d.rounding);
        return geometry::makeCylinder(d.name, d.diameter, d.length, d.rounding);
      case ShapeType::Sand:
      case ShapeType::Woodchips:
        // Populations are expanded into their members before any shape is built.
        throw std::logic_error("a population reached buildShape: its members are built instead");
    }
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(file, d.line, 0, "shape '" + d.name + "': " + e.what());
  }
  throw std::logic_error("buildShape: a shape type it does not know");
}

// The interaction in the contact layer's terms. Hertz-Mindlin needs both materials' moduli.
LawSpec lawSpec(const InteractionDef& d, const MaterialDef& ma, const MaterialDef& mb, const std::string& file) {
  LawSpec s;
  s.model = d.model == ContactModelDef::Linear ? ContactModel::Linear : ContactModel::HertzMindlin;
  s.stiffness = d.stiffness;
  s.collisionTime = d.collisionTime;
  s.restitution = d.restitution;
  s.friction = d.friction;
  s.rollingFriction = d.rollingFriction;
  s.rollingDampingRatio = d.rollingDampingRatio;
  s.tangentialStiffnessRatio = d.tangentialStiffnessRatio;
  s.tangentialDampingRatio = d.tangentialDampingRatio;
  s.impactSpeed = d.impactSpeed;
  if (s.model == ContactModel::HertzMindlin)
    for (const MaterialDef* m : {&ma, &mb})
      if (!(m->youngsModulus > 0))
        throw InputError(file, 0, 0, "material '" + m->name + "': a Hertz-Mindlin interaction "
                                     "needs youngs_modulus (Pa, > 0)");
  s.youngsA = ma.youngsModulus;
  s.poissonA = ma.poissonRatio;
  s.youngsB = mb.youngsModulus;
  s.poissonB = mb.poissonRatio;
  return s;
}

// Builds a Model in this order: each part may use the ones before it.
struct Compiler {
  const SceneDef& scene;
  Model& model;
  const std::string& file;

  MaterialId material(const std::string& name, const std::string& where) const {
    auto it = model.materialIds.find(name);
    if (it == model.materialIds.end()) throw InputError(file, 0, 0, where + ": unknown material '" + name + "'");
    return it->second;
  }
  void indexMaterials();
  void buildShapes();
  void buildWalls();
  void buildMeshWalls();
  void checkParticles() const;
  void buildFeeds();
  void checkRoom(std::size_t k, const FeedPlan& f) const;
  void buildLaws();
  void chooseTimeStep();
};

void Compiler::indexMaterials() {
  for (std::size_t k = 0; k < scene.materials.size(); ++k) {
    const MaterialDef& m = scene.materials[k];
    if (!(m.density > 0) || !std::isfinite(m.density))
      throw SceneError(file, "material[" + std::to_string(k) + "].density",
                       "must be > 0 kg/m^3 (got " + formatNumber(m.density, 4) + ") for material '" + m.name +
                           "'");
    model.materialIds[m.name] = static_cast<MaterialId>(model.materialIds.size());
  }
  model.materialCount = model.materialIds.size();
}

void Compiler::buildShapes() {
    for (const ShapeDef& d : scene.shapes) {
    std::vector<ShapeId>& group = model.shapeGroups[d.name];
    if (d.type == ShapeType::Sand || d.type == ShapeType::Woodchips) {
      std::vector<std::vector<Vec3>> grains;
      try {
        grains = geometry::randomConvexPopulation(populationParams(d.population));
      } catch (const InputError&) {
        throw;
      } catch (const Error& e) {
        throw InputError(file, d.line, 0, "shape '" + d.name + "': " + e.what());
      }
      for (std::size_t k = 0; k < grains.size(); ++k) {
        ShapeDef member = d;
        member.name = d.name + "#" + std::to_string(k);
        member.type = ShapeType::Polyhedron;
        member.vertices = grains[k];
        model.shapeIds[member.name] = static_cast<ShapeId>(model.shapes.size());
        group.push_back(static_cast<ShapeId>(model.shapes.size()));
        model.shapes.push_back(buildShape(member, file));
      }
      continue;
    }
    model.shapeIds[d.name] = static_cast<ShapeId>(model.shapes.size());
    group.push_back(static_cast<ShapeId>(model.shapes.size()));
    model.shapes.push_back(buildShape(d, file));
  }
}

void Compiler::buildWalls() {
  if (scene.vessel.present) {
    const MaterialId m = material(scene.vessel.material, "vessel");
    model.walls.push_back(WallInfo{WallInfo::Kind::Plane, Vec3::UnitZ(), 0.0, scene.vessel.radius,
                             scene.vessel.height, m});
    model.walls.push_back(WallInfo{WallInfo::Kind::CylinderInside, Vec3::UnitZ(), 0.0,
                             scene.vessel.radius, scene.vessel.height, m});
  }
  for (const PlaneDef& p : scene.planes) {
    const Vec3 n = p.normal.normalized();
    model.walls.push_back(WallInfo{WallInfo::Kind::Plane, n, n.dot(p.point), 0.0, 0.0,
                             material(p.material, "plane")});
  }
}

void Compiler::buildMeshWalls() {
  std::int64_t features = 0;
  for (std::size_t k = 0; k < scene.meshWalls.size(); ++k) {
    const WallDef& d = scene.meshWalls[k];
    const std::string where = "wall[" + std::to_string(k) + "]";
    auto info = std::make_shared<MeshWallInfo>(collision::buildMeshWall(d.vertices, d.triangles));
    info->material = material(d.material, where);
    info->firstFeature = static_cast<std::int32_t>(features);
    info->until = d.until;
    info->motion = d.motion;
    features += info->mesh.featureCount();
    if (features >= std::numeric_limits<std::int32_t>::max() - kMeshFeatureBase)
      throw InputError(file, 0, 0, where + ": the mesh walls have more than a billion features; decimate the meshes");
    model.meshWalls.push_back(std::move(info));
  }
}

// The particles placed by hand name known shapes and materials.
void Compiler::checkParticles() const {
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    const ParticleDef& d = scene.particles[k];
    const std::string where = "particle " + std::to_string(k + 1);
    if (!model.shapeIds.count(d.shape)) throw InputError(file, 0, 0, where + ": unknown shape '" + d.shape + "'");
    material(d.material, where);
  }
}

void Compiler::buildFeeds() {
  for (std::size_t k = 0; k < scene.insertions.size(); ++k) {
    FeedPlan f;
    f.def = scene.insertions[k];
    f.material = material(f.def.material, "insertion " + std::to_string(k + 1));
    for (const ShapeFraction& sf : f.def.shapes) {
      auto it = model.shapeGroups.find(sf.shape);
      if (it == model.shapeGroups.end())
        throw InputError(file, 0, 0,
                         "insertion " + std::to_string(k + 1) + ": unknown shape '" + sf.shape + "'");
      f.groups.push_back(it->second);
    }
    checkRoom(k, f);
    f.rng = Random(f.def.seed);
    f.queue = insertionOrder(f.def, f.groups, f.rng);
    model.feeds.push_back(std::move(f));
  }
}

// The insertion places whole bounding spheres inside its region: the largest shape must
// fit, and random sequential placement, which jams near 38 % of the volume and with a
// bounded number of attempts gives up well before, cannot place beyond 40 %.
void Compiler::checkRoom(std::size_t k, const FeedPlan& f) const {
  const InsertionDef& d = f.def;
  const std::string path = "insertion[" + std::to_string(k) + "]";
  double largest = 0.0, sphereVolume = 0.0;
  for (std::size_t g = 0; g < f.groups.size(); ++g) {
    double meanCubed = 0.0;
    for (ShapeId id : f.groups[g]) {
      const double r = model.shapes[id].boundingRadius;
      largest = std::max(largest, r);
      meanCubed += r * r * r / static_cast<double>(f.groups[g].size());
    }
    sphereVolume += d.shapes[g].fraction * 4.0 / 3.0 * kPi * meanCubed;
  }
  if (d.regionRadius < largest)
    throw SceneError(file, path + ".region.radius",
                     fmt::format("{} m is less than the bounding radius {:.4g} m of the largest shape, which "
                                 "must fit inside the region",
                                 d.regionRadius, largest));
  if (d.regionZMax - d.regionZMin < 2.0 * largest)
    throw SceneError(file, path + ".region.z_max",
                     fmt::format("the region is {:.4g} m tall, but the largest shape needs {:.4g} m (twice its "
                                 "bounding radius)",
                                 d.regionZMax - d.regionZMin, 2.0 * largest));
  const double regionVolume = kPi * d.regionRadius * d.regionRadius * (d.regionZMax - d.regionZMin);
  const int perPlacement = d.largestPlacement();
  const double fill = perPlacement * sphereVolume / regionVolume;
  const bool all = d.mode == InsertionMode::All;
  if (fill > 0.4)
    throw SceneError(file, path + ".count",
                     fmt::format("{} particles{} would fill {:.0f} % of the region with their bounding spheres, "
                                 "but random placement without overlaps rarely exceeds 30 %; make the region "
                                 "larger or {}",
                                 perPlacement, all ? "" : " per placement", 100.0 * fill,
                                 all ? "the count smaller" : "each placement smaller"));
}

void Compiler::buildLaws() {
  std::vector<double> lightest(model.materialCount, std::numeric_limits<double>::infinity());
  std::vector<double> smallest(model.materialCount, std::numeric_limits<double>::infinity());
  // The least mass a point of a body's surface presents, per material: it sets the shortest
  // contact, which the automatic step resolves.
  std::vector<double> lightestContact(model.materialCount, std::numeric_limits<double>::infinity());
  std::vector<double> massRatio(model.shapes.size(), 0.0);  // per shape, computed once
  auto weigh = [&](MaterialId material, ShapeId shape) {
    const auto k = static_cast<std::size_t>(material);
    const geometry::Shape& sh = model.shapes[shape];
    double& ratio = massRatio[static_cast<std::size_t>(shape)];
    if (ratio == 0.0) ratio = geometry::surfaceMassRatio(sh);
    const double mass = scene.materials[k].density * sh.volume;
    lightest[k] = std::min(lightest[k], mass);
    lightestContact[k] = std::min(lightestContact[k], ratio * mass);
    smallest[k] = std::min(smallest[k], 0.5 * sh.equivalentDiameter);
  };
  for (const ParticleDef& d : scene.particles) weigh(material(d.material, ""), model.shapeIds.at(d.shape));
  for (const FeedPlan& f : model.feeds)
    for (ShapeId shape : f.queue) weigh(f.material, shape);
  model.laws.assign(model.materialCount * model.materialCount, ContactLaw{});
  std::vector<bool> lawDefined(model.materialCount * model.materialCount, false);
  std::vector<double> pairTc(model.materialCount * model.materialCount, 0.0);
  for (const InteractionDef& d : scene.interactions) {
    const auto a = static_cast<std::size_t>(material(d.materialA, "interaction"));
    const auto b = static_cast<std::size_t>(material(d.materialB, "interaction"));
    // The reference pair: two of the lightest (smallest) particles, or one on a wall.
    auto pairOf = [](double x, double y) {
      if (std::isfinite(x) && std::isfinite(y)) return x * y / (x + y);
      return std::isfinite(x) ? x : (std::isfinite(y) ? y : 1.0);
    };
    const BuiltLaw built = buildLaw(lawSpec(d, scene.materials[a], scene.materials[b], file),
                                    ReferencePair{pairOf(lightest[a], lightest[b]), pairOf(smallest[a], smallest[b]),
                                                  pairOf(lightestContact[a], lightestContact[b])});
    for (auto [i, j] : {std::pair{a, b}, std::pair{b, a}}) {
      model.laws[i * model.materialCount + j] = built.law;
      lawDefined[i * model.materialCount + j] = true;
    }
    pairTc[a * model.materialCount + b] = pairTc[b * model.materialCount + a] = built.shortestCollisionTime;
    model.anyRollingLaw = model.anyRollingLaw || built.law.muRolling > 0;
  }
  // Their collision times bound the time step. A missing law is reported where its first
  // material is first given to a particle.
  std::vector<std::string> firstUse(model.materialCount);
  auto use = [&](const std::string& name, const std::string& path) {
    std::string& first = firstUse[static_cast<std::size_t>(material(name, path))];
    if (first.empty()) first = path;
  };
  for (std::size_t k = 0; k < scene.particles.size(); ++k)
    use(scene.particles[k].material, "particle[" + std::to_string(k) + "].material");
  for (std::size_t k = 0; k < scene.insertions.size(); ++k)
    if (scene.insertions[k].count > 0) use(scene.insertions[k].material, "insertion[" + std::to_string(k) + "].material");
  model.tcMin = std::numeric_limits<double>::infinity();
  auto require = [&](std::size_t a, std::size_t b, const std::string& what) {
    if (!lawDefined[a * model.materialCount + b]) {
      const std::string& na = scene.materials[a].name;
      const std::string& nb = scene.materials[b].name;
      throw SceneError(file, firstUse[a],
                       fmt::format("no [[interaction]] for materials '{}' and '{}' ({}); add one with "
                                   "materials = [\"{}\", \"{}\"]",
                                   na, nb, what, na, nb));
    }
    model.tcMin = std::min(model.tcMin, pairTc[a * model.materialCount + b]);
  };
  const std::size_t vesselWalls = scene.vessel.present ? 2 : 0;
  for (std::size_t a = 0; a < model.materialCount; ++a) {
    if (!std::isfinite(lightest[a])) continue;
    for (std::size_t b = a; b < model.materialCount; ++b)
      if (std::isfinite(lightest[b])) require(a, b, "particle-particle contact");
    for (std::size_t w = 0; w < model.walls.size(); ++w)
      require(a, static_cast<std::size_t>(model.walls[w].material),
              w < vesselWalls ? std::string("particle-vessel contact")
                              : fmt::format("particle contact with plane[{}]", w - vesselWalls));
  }
  if (!std::isfinite(model.tcMin)) model.tcMin = 1.0;
}

void Compiler::chooseTimeStep() {
  model.dt = scene.timeStep > 0 ? scene.timeStep : scene.timeStepFraction * model.tcMin;
  // The same bound as time_step_fraction's: past about 0.6 t_c the explicit integration of a
  // contact spring diverges, so such a step is an error, not a coarse result.
  if (scene.timeStep > 0.5 * model.tcMin)
    throw SceneError(file, "simulation.time_step",
                     "time_step " + formatNumber(scene.timeStep, 4) + " s is more than half the shortest collision time " +
                         formatNumber(model.tcMin, 4) + " s, where the contacts' integration is unstable; give at most " +
                         formatNumber(0.5 * model.tcMin, 4) + " s (a tenth of it or less for accurate collisions), or \"auto\"");
  // A scene without particles has no collision time to step by; the run refuses it as empty.
  const bool empty = scene.particles.empty() && scene.insertions.empty();
  // One step is a run (probing a configuration's contacts); less than one is not.
  if (!empty && model.dt > scene.endTime * (1 + 1e-12))
    throw SceneError(file, "simulation.time_step",
                     "the time step " + formatNumber(model.dt, 4) + " s is longer than end_time " + formatNumber(scene.endTime, 4) +
                         " s, so not even one step fits; give a smaller time_step or an end_time of at "
                         "least one step");
  if (scene.timeStep > 0 && scene.timeStep > 0.1 * model.tcMin)
    model.warnings.push_back("time_step " + formatNumber(scene.timeStep, 4) + " s is larger than a tenth of the " +
                       "shortest collision time " + formatNumber(model.tcMin, 4) +
                       " s: contacts are resolved in fewer than 10 steps and restitution will be wrong");
}

}  // namespace

Model compileModel(const SceneDef& scene) {
  Model model;
  model.scene = scene;
  Compiler c{model.scene, model, model.scene.sourceFile};
  c.indexMaterials();
  c.buildShapes();
  c.buildWalls();
  c.buildMeshWalls();
  c.checkParticles();
  c.buildFeeds();
  model.lengthScale = std::numeric_limits<double>::infinity();
  for (const geometry::Shape& s : model.shapes)
    model.lengthScale = std::min(model.lengthScale, s.equivalentDiameter);
  if (!std::isfinite(model.lengthScale)) model.lengthScale = 1.0;
  c.buildLaws();
  c.chooseTimeStep();
  return model;
}

}  // namespace cdem
