// Building a world from its scene: shapes, laws, walls, insertion feeds, the time step.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "cdem/contact/law_table.h"
#include "cdem/dynamics/integrator.h"
#include "cdem/geometry/generators.h"
#include "cdem/world/insertion.h"
#include "cdem/world/world_impl.h"

namespace cdem {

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
        throw Error("internal: a population reached buildShape");
    }
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(file, d.line, 0, "shape '" + d.name + "': " + e.what());
  }
  throw Error("unknown shape type");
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

}  // namespace

WorldImpl::WorldImpl(const SceneDef& sceneDef) : scene(sceneDef) {
  SceneIndex ids;
  indexMaterials(ids);
  buildShapes(ids);
  buildWalls(ids);
  placeParticles(ids);
  buildFeeds(ids);
  insertDue();
  lengthScale = std::numeric_limits<double>::infinity();
  for (const geometry::Shape& s : shapes) lengthScale = std::min(lengthScale, s.equivalentDiameter);
  if (!std::isfinite(lengthScale)) lengthScale = 1.0;
  skin = scene.skinFraction * lengthScale;
  buildLaws(ids);
  chooseTimeStep();
  broad = std::make_unique<collision::BroadPhase>(lengthScale);
  if (std::all_of(shapes.begin(), shapes.end(),
                  [](const geometry::Shape& s) { return s.kind == geometry::ShapeKind::Sphere; }))
    sphereList = std::make_unique<collision::SphereList>();
  narrow = std::make_unique<collision::NarrowPhase>(shapes, lengthScale, scene.contactPoint);
  resizeWallSlots();
  restoreContacts();
  computeForces();
  initialiseHalfStep(particles, dt);
}

MaterialId WorldImpl::SceneIndex::material(const std::string& name, const std::string& where) const {
  auto it = materials.find(name);
  if (it == materials.end()) throw InputError(file, 0, 0, where + ": unknown material '" + name + "'");
  return it->second;
}

void WorldImpl::indexMaterials(SceneIndex& ids) {
  ids.file = scene.sourceFile;
  for (const MaterialDef& m : scene.materials) {
    if (!(m.density > 0) || !std::isfinite(m.density))
      throw InputError(ids.file, 0, 0, "material '" + m.name + "': density must be > 0 kg/m^3");
    ids.materials[m.name] = static_cast<MaterialId>(ids.materials.size());
  }
  materialCount = ids.materials.size();
}

// A population (sand, woodchips) is a group of unique shapes named name#k; an insertion that
// asks for the population's name draws its members in equal numbers.
void WorldImpl::buildShapes(SceneIndex& ids) {
  const std::string& file = ids.file;
  for (const ShapeDef& d : scene.shapes) {
    std::vector<ShapeId>& group = ids.groups[d.name];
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
        ids.shapes[member.name] = static_cast<ShapeId>(shapes.size());
        group.push_back(static_cast<ShapeId>(shapes.size()));
        shapes.push_back(buildShape(member, file));
      }
      continue;
    }
    ids.shapes[d.name] = static_cast<ShapeId>(shapes.size());
    group.push_back(static_cast<ShapeId>(shapes.size()));
    shapes.push_back(buildShape(d, file));
  }
  for (const geometry::Shape& s : shapes) {
    shapeRadii.push_back(s.boundingRadius);
    shapeNames.push_back(s.name);
  }
}

void WorldImpl::buildWalls(const SceneIndex& ids) {
  if (scene.vessel.present) {
    const MaterialId m = ids.material(scene.vessel.material, "vessel");
    walls.push_back(WallInfo{WallInfo::Kind::Plane, Vec3::UnitZ(), 0.0, scene.vessel.radius,
                             scene.vessel.height, m});
    walls.push_back(WallInfo{WallInfo::Kind::CylinderInside, Vec3::UnitZ(), 0.0,
                             scene.vessel.radius, scene.vessel.height, m});
  }
  for (const PlaneDef& p : scene.planes) {
    const Vec3 n = p.normal.normalized();
    walls.push_back(WallInfo{WallInfo::Kind::Plane, n, n.dot(p.point), 0.0, 0.0,
                             ids.material(p.material, "plane")});
  }
}

// The particles placed by hand; the random insertions come around them.
void WorldImpl::placeParticles(const SceneIndex& ids) {
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    const ParticleDef& d = scene.particles[k];
    const std::string where = "particle " + std::to_string(k + 1);
    auto it = ids.shapes.find(d.shape);
    if (it == ids.shapes.end()) throw InputError(ids.file, 0, 0, where + ": unknown shape '" + d.shape + "'");
    const ParticleId id = addParticle(it->second, ids.material(d.material, where), d.position,
                                      d.orientation, d.fixed ? Vec3(Vec3::Zero()) : d.velocity,
                                      d.fixed ? Vec3(Vec3::Zero()) : d.angularVelocity, false);
    particles.fixed[static_cast<std::size_t>(id)] = d.fixed ? 1 : 0;
  }
}

void WorldImpl::buildFeeds(const SceneIndex& ids) {
  for (std::size_t k = 0; k < scene.insertions.size(); ++k) {
    Feed f;
    f.def = scene.insertions[k];
    f.material = ids.material(f.def.material, "insertion " + std::to_string(k + 1));
    for (const ShapeFraction& sf : f.def.shapes) {
      auto it = ids.groups.find(sf.shape);
      if (it == ids.groups.end())
        throw InputError(ids.file, 0, 0,
                         "insertion " + std::to_string(k + 1) + ": unknown shape '" + sf.shape + "'");
      f.groups.push_back(it->second);
    }
    f.rng = Random(f.def.seed);
    f.queue = insertionOrder(f.def, f.groups, f.rng);
    feeds.push_back(std::move(f));
  }
}

// A collision time refers to the lightest pair that can meet: two of the lightest particles
// of the two materials, or the lightest particle against a wall, placed or still to come
// (the step must resolve their contacts too). Every pair that can meet needs a law.
void WorldImpl::buildLaws(const SceneIndex& ids) {
  std::vector<double> lightest(materialCount, std::numeric_limits<double>::infinity());
  std::vector<double> smallest(materialCount, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < particles.size(); ++i) {
    auto m = static_cast<std::size_t>(particles.material[i]);
    lightest[m] = std::min(lightest[m], particles.mass[i]);
    smallest[m] = std::min(smallest[m], contactRadius(static_cast<ParticleId>(i)));
  }
  for (const Feed& f : feeds) {
    const auto m = static_cast<std::size_t>(f.material);
    for (std::size_t k = f.placed; k < f.queue.size(); ++k) {
      const geometry::Shape& sh = shapes[f.queue[k]];
      lightest[m] = std::min(lightest[m], scene.materials[m].density * sh.volume);
      smallest[m] = std::min(smallest[m], 0.5 * sh.equivalentDiameter);
    }
  }
  laws.assign(materialCount * materialCount, ContactLaw{});
  lawDefined.assign(materialCount * materialCount, false);
  std::vector<double> pairTc(materialCount * materialCount, 0.0);
  for (const InteractionDef& d : scene.interactions) {
    const auto a = static_cast<std::size_t>(ids.material(d.materialA, "interaction"));
    const auto b = static_cast<std::size_t>(ids.material(d.materialB, "interaction"));
    // The reference pair: two of the lightest (smallest) particles, or one on a wall.
    auto pairOf = [](double x, double y) {
      if (std::isfinite(x) && std::isfinite(y)) return x * y / (x + y);
      return std::isfinite(x) ? x : (std::isfinite(y) ? y : 1.0);
    };
    const BuiltLaw built = buildLaw(lawSpec(d, scene.materials[a], scene.materials[b], ids.file),
                                    ReferencePair{pairOf(lightest[a], lightest[b]), pairOf(smallest[a], smallest[b])});
    for (auto [i, j] : {std::pair{a, b}, std::pair{b, a}}) {
      laws[i * materialCount + j] = built.law;
      lawDefined[i * materialCount + j] = true;
    }
    pairTc[a * materialCount + b] = pairTc[b * materialCount + a] = built.collisionTime;
    anyRollingLaw = anyRollingLaw || built.law.muRolling > 0;
  }
  // Their collision times bound the time step.
  tcMin = std::numeric_limits<double>::infinity();
  auto require = [&](std::size_t a, std::size_t b, const std::string& what) {
    if (!lawDefined[a * materialCount + b])
      throw InputError(ids.file, 0, 0, "no [[interaction]] for materials '" + scene.materials[a].name + "' and '" +
                                           scene.materials[b].name + "' (" + what + ")");
    tcMin = std::min(tcMin, pairTc[a * materialCount + b]);
  };
  for (std::size_t a = 0; a < materialCount; ++a) {
    if (!std::isfinite(lightest[a])) continue;
    for (std::size_t b = a; b < materialCount; ++b)
      if (std::isfinite(lightest[b])) require(a, b, "particle-particle");
    for (const WallInfo& w : walls) require(a, static_cast<std::size_t>(w.material), "particle-wall");
  }
  if (!std::isfinite(tcMin)) tcMin = 1.0;
}

void WorldImpl::chooseTimeStep() {
  dt = scene.timeStep > 0 ? scene.timeStep : scene.timeStepFraction * tcMin;
  if (scene.timeStep > 0 && scene.timeStep > 0.1 * tcMin)
    warnings.push_back("time_step " + num(scene.timeStep) + " s is larger than a tenth of the " +
                       "smallest collision time " + num(tcMin) +
                       " s: contacts are resolved in fewer than 10 steps and restitution will be wrong");
}

void WorldImpl::restoreContacts() {
  const std::size_t nw = walls.size();
  std::vector<ContactRecord> packed;
  for (const ContactRecord& c : scene.packing.contacts) {
    if (isWall(c.b)) {
      const std::size_t slot =
          static_cast<std::size_t>(c.a) * nw + static_cast<std::size_t>(c.b - kWallBase);
      wallSlots[slot].tangentialSpring = c.tangentialSpring;
      wallExtras[slot].rollingSpring = c.rollingSpring;
      continue;
    }
    ContactRecord r;
    r.key = contactKey(c.a, c.b);
    r.a = c.a;
    r.b = c.b;
    r.tangentialSpring = c.tangentialSpring;
    r.rollingSpring = c.rollingSpring;
    r.lastNormal = c.geometry.normal;
    packed.push_back(r);
  }
  std::sort(packed.begin(), packed.end(),
            [](const ContactRecord& x, const ContactRecord& y) { return x.key < y.key; });
  StoreBlock restored;
  for (const ContactRecord& r : packed) restored.append(r);
  store.assign(std::move(restored));
}

ParticleId WorldImpl::addParticle(ShapeId id, MaterialId m, const Vec3& x, const Quat& q,
                                 const Vec3& v, const Vec3& omega, bool placed) {
  const geometry::Shape& s = shapes[id];
  const double density = scene.materials[static_cast<std::size_t>(m)].density;
  const double mass = density * s.volume;
  const ParticleId i =
      particles.add(id, m, mass, density * s.principalMoments, s.boundingRadius, x, q, v, omega);
  if (placed) {
    // Free of contacts, it feels its weight only: the half-step state the integrator
    // would have set up, so that its first step is exact free flight.
    const Vec3 g = scene.gravityAt(time);
    particles.force[i] = mass * g;
    particles.velocityHalf[i] = v - 0.5 * dt * g;
    resizeWallSlots();
  }
  return i;
}

void WorldImpl::insertDue() {
  for (Feed& f : feeds) {
    while (!f.done() && time >= f.nextTime() - 0.5 * dt) {
      const std::size_t due =
          std::min(f.queue.size(), static_cast<std::size_t>(f.def.dueAfter(f.placements)));
      ++f.placements;
      if (due <= f.placed) continue;
      // Only spheres that reach into the region's slab can meet a new particle.
      std::vector<std::pair<Vec3, double>> existing;
      for (std::size_t i = 0; i < particles.size(); ++i) {
        const double z = particles.position[i].z(), r = particles.boundingRadius[i];
        if (z + r > f.def.regionZMin && z - r < f.def.regionZMax)
          existing.emplace_back(particles.position[i], r);
      }
      std::vector<ShapeId> batch(f.queue.begin() + static_cast<std::ptrdiff_t>(f.placed),
                                 f.queue.begin() + static_cast<std::ptrdiff_t>(due));
      // All at once must fit; a batch or a stream that finds its region still full places
      // what fits and leaves the rest for the next placement.
      const bool partial = f.def.mode != InsertionMode::All;
      const std::vector<Placement> done =
          placeBatch(f.def, batch, shapeRadii, shapeNames, f.rng, existing, partial);
      std::copy(batch.begin(), batch.end(), f.queue.begin() + static_cast<std::ptrdiff_t>(f.placed));
      for (const Placement& pl : done)
        addParticle(pl.shape, f.material, pl.position, pl.orientation, f.def.velocity,
                    Vec3::Zero(), steps > 0 || dt > 0);
      f.placed += done.size();
      // Nothing more can come for this feed until the next placement time.
      if (done.size() < batch.size()) break;
    }
  }
}

}  // namespace cdem
