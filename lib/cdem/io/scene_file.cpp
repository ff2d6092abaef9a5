// TOML scene files -> SceneDef, each table read through its schema (toml_schema.h), so that
// a user can fix a scene from the message alone.
#include "cdem/io/scene_file.h"

#include <fmt/format.h>

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cdem/geometry/generators.h"
#include "cdem/io/mesh_file.h"
#include "cdem/io/toml_schema.h"

namespace cdem::io {
namespace {

using namespace schema;
constexpr double kPi = 3.14159265358979323846;

// A saved contact's field, by the key the contact schema gives it (cdem/contact/contact.h);
// a key left out keeps the field's default.
void readContactField(const TableReader& c, const char* key, double& x) { x = c.number(key, x, anyFinite()); }
void readContactField(const TableReader& c, const char* key, Vec3& v) { v = c.vec3(key, v, anyFinite()); }

// ---------------------------------------------------------------------------------------
// The scene

const std::vector<std::string> kRootKeys = {"simulation", "contact", "settle",  "output",
                                            "material",   "interaction", "shape", "vessel",
                                            "plane",      "particle",    "insertion",
                                            "packing"};
const std::vector<std::string> kContactPoints = {"face_centroid", "epa", "bullet_manifold", "crowned"};
const std::vector<std::string> kCentroidWeights = {"depth", "area"};
const std::vector<std::string> kContactModels = {"linear", "hertz_mindlin"};
const std::vector<std::string> kInsertionModes = {"all", "batches", "stream"};
const std::vector<std::string> kContactTypes = {"face_face", "edge_face", "edge_edge", "point"};
const std::vector<std::string> kShapeTypes = {"sphere",   "cuboid", "tetrahedron",
                                              "ellipsoid", "cylinder", "polyhedron",
                                              "mesh",     "sand",   "woodchips"};

constexpr std::int64_t kMaxCount = 10'000'000;
constexpr std::int64_t kMaxThreads = 4096;
/// Unique shapes in one sand or woodchips population.
constexpr std::int64_t kMaxPopulation = 100'000;
/// Insertion intervals (s): placing more often than every microsecond only searches the
/// region many times per step.
const Range kMinInterval{1e-6, kInf, true, true};
/// Beyond this the apex lies far outside the base and the tetrahedron is a sliver.
constexpr double kMaxEccentricity = 1.5;
// Polyhedral versions of curved shapes: facets around the axis (0 keeps the analytic shape;
// 1 to 5 are refused by the geometry layer, which names the shape).
constexpr std::int64_t kMaxFacets = 256;

/// Where a name was defined, for duplicate and reference messages.
struct NamedEntry {
  std::size_t index = 0;
  int line = 0;
};

class SceneParser {
 public:
  SceneParser(const Reporter& rep, const toml::table& root, const std::string& source)
      : rep_(rep), root_(root) {
    scene_.sourceFile = source;
  }

  SceneDef parse() {
    const TableReader top(rep_, root_, "", kRootKeys, "the scene");
    if (const auto* t = top.subTable("simulation")) readSimulation(*t);
    if (const auto* t = top.subTable("contact")) readContact(*t);
    if (const auto* t = top.subTable("settle")) readSettle(*t);
    if (const auto* t = top.subTable("output")) readOutput(*t);
    const auto materials = top.tableArray("material");
    for (std::size_t i = 0; i < materials.size(); ++i) readMaterial(*materials[i], i);
    const auto interactions = top.tableArray("interaction");
    for (std::size_t i = 0; i < interactions.size(); ++i) readInteraction(*interactions[i], i);
    const auto shapes = top.tableArray("shape");
    for (std::size_t i = 0; i < shapes.size(); ++i) readShape(*shapes[i], i);
    if (const auto* t = top.subTable("vessel")) readVessel(*t);
    const auto planes = top.tableArray("plane");
    for (std::size_t i = 0; i < planes.size(); ++i) readPlane(*planes[i], i);
    const auto particles = top.tableArray("particle");
    for (std::size_t i = 0; i < particles.size(); ++i) readParticle(*particles[i], i);
    const auto insertions = top.tableArray("insertion");
    for (std::size_t i = 0; i < insertions.size(); ++i) readInsertion(*insertions[i], i);
    if (const auto* t = top.subTable("packing")) readPacking(*t);
    checkInteractionCoverage();
    return scene_;
  }

 private:
  void readSimulation(const toml::table& t) {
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

  // One of `choices` (index), with a "did you mean" for a near miss.
  std::size_t choice(const TableReader& r, std::string_view key,
                     const std::vector<std::string>& choices, std::size_t fallback) const {
    const toml::node* n = r.get(key);
    if (!n) return fallback;
    const std::string value = readString(rep_, *n, r.path(key));
    for (std::size_t i = 0; i < choices.size(); ++i)
      if (choices[i] == value) return i;
    rep_.fail(n->source(), fmt::format("{}: unknown value '{}'{} (valid: {})", r.path(key), value,
                                       didYouMean(value, choices), join(choices)));
  }

  void readContact(const toml::table& t) {
    const TableReader r(rep_, t, "contact",
                        {"point", "centroid_weight", "feature_angle", "crown_angle"}, "[contact]");
    ContactPointOptions& o = scene_.contactPoint;
    o.method = static_cast<ContactPointMethod>(
        choice(r, "point", kContactPoints, static_cast<std::size_t>(o.method)));
    o.weight = static_cast<CentroidWeight>(
        choice(r, "centroid_weight", kCentroidWeights, static_cast<std::size_t>(o.weight)));
    // Beyond ~0.2 rad (11 degrees) distinct faces of ordinary grains start to merge.
    o.featureAngle = r.number("feature_angle", o.featureAngle, leftOpen(0.0, 0.2));
    // A face must be left by its rim before it stops being the support feature.
    o.crownAngle = r.number("crown_angle", o.crownAngle, leftOpen(0.0, 0.25 * o.featureAngle));
  }

  void readSettle(const toml::table& t) {
    const TableReader r(rep_, t, "settle", {"energy_ratio", "speed_ratio", "min_time"},
                        "[settle]");
    // The table's presence enables the test; these defaults are a calm packing.
    scene_.settleEnergyRatio = r.number("energy_ratio", 1e-5, nonNegative());
    scene_.settleSpeedRatio = r.number("speed_ratio", 0.01, nonNegative());
    scene_.settleMinTime = r.number("min_time", 0.0, nonNegative());
  }

  void readOutput(const toml::table& t) {
    const TableReader r(rep_, t, "output", {"interval", "directory"}, "[output]");
    scene_.outputInterval = r.number("interval", scene_.outputInterval, nonNegative());
    scene_.outputDirectory = r.string("directory", scene_.outputDirectory);
  }

  void readMaterial(const toml::table& t, std::size_t i) {
    const TableReader r(rep_, t, indexPath("material", i),
                        {"name", "density", "youngs_modulus", "poisson_ratio"}, "[[material]]");
    MaterialDef m;
    m.name = r.requiredString("name");
    addName(materialNames_, m.name, r, "material", scene_.materials.size());
    m.density = r.requiredNumber("density", positive());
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

  void readInteraction(const toml::table& t, std::size_t i) {
    const TableReader r(rep_, t, indexPath("interaction", i),
                        {"materials", "model", "stiffness", "collision_time", "impact_speed",
                         "restitution", "friction", "rolling_friction", "rolling_damping_ratio",
                         "tangential_stiffness_ratio", "tangential_damping_ratio"},
                        "[[interaction]]");
    InteractionDef d;
    d.model = static_cast<ContactModelDef>(choice(r, "model", kContactModels, 0));
    const toml::node& pair = r.required("materials");
    const auto* a = pair.as_array();
    if (!a || a->size() != 2)
      rep_.fail(pair.source(),
                fmt::format("{}: expected an array of 2 material names, e.g. [\"glass\", "
                            "\"steel\"] (the same name twice for like materials), got {}",
                            r.path("materials"),
                            a ? fmt::format("an array of {} elements", a->size())
                              : std::string(describeType(pair.type()))));
    d.materialA = materialRef((*a)[0], indexPath(r.path("materials"), 0));
    d.materialB = materialRef((*a)[1], indexPath(r.path("materials"), 1));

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

  // The keys every contact model reads.
  void readFrictionAndDamping(const TableReader& r, InteractionDef& d) const {
    d.restitution = r.number("restitution", d.restitution, closed(0.0, 1.0));
    d.friction = r.number("friction", d.friction, nonNegative());
    d.rollingFriction = r.number("rolling_friction", d.rollingFriction, nonNegative());
    d.rollingDampingRatio =
        r.number("rolling_damping_ratio", d.rollingDampingRatio, closed(0.0, 1.0));
    d.tangentialDampingRatio =
        r.number("tangential_damping_ratio", d.tangentialDampingRatio, closed(0.0, 1.0));
  }

  void readShape(const toml::table& t, std::size_t i) {
    const TableReader r(rep_, t, indexPath("shape", i),
                        {"name", "type", "radius", "edges", "edge", "height_ratio",
                         "eccentricity", "semi_axes", "diameter", "length", "vertices", "file",
                         "scale", "expected_size", "count", "size", "elongation", "flatness",
                         "seed", "rounding", "facets"},
                        "[[shape]]");
    ShapeDef s;
    s.line = static_cast<int>(t.source().begin.line);
    s.name = r.requiredString("name");
    addName(shapeNames_, s.name, r, "shape", scene_.shapes.size());

    const toml::node& typeNode = r.required("type");
    const std::string type = readString(rep_, typeNode, r.path("type"));
    const std::string why = fmt::format("a shape of type '{}'", type);
    double bound = 0.0;
    double meanBoundCubed = -1.0;  // < 0: bound^3 (one size only)
    if (type == "sphere") {
      r.restrictTo({"name", "type", "radius"}, why);
      s.type = ShapeType::Sphere;
      s.radius = r.requiredNumber("radius", positive());
      bound = s.radius;
    } else if (type == "cuboid") {
      r.restrictTo({"name", "type", "edges", "rounding"}, why);
      s.type = ShapeType::Cuboid;
      s.edges = readVec3(rep_, r.required("edges"), r.path("edges"), positive());
      bound = 0.5 * s.edges.norm();
      // A box's inradius is half its shortest edge.
      s.rounding = readRounding(r, 0.5 * s.edges.minCoeff());
    } else if (type == "tetrahedron") {
      r.restrictTo({"name", "type", "edge", "height_ratio", "eccentricity", "rounding"}, why);
      s.type = ShapeType::Tetrahedron;
      s.edge = r.requiredNumber("edge", positive());
      s.heightRatio = r.number("height_ratio", s.heightRatio, positive());
      s.eccentricity =
          r.number("eccentricity", s.eccentricity, {0.0, kMaxEccentricity, true, false});
      double inradius = 0.0;
      tetrahedronSizes(s, bound, inradius);
      s.rounding = readRounding(r, inradius);
    } else if (type == "ellipsoid") {
      r.restrictTo({"name", "type", "semi_axes", "rounding", "facets"}, why);
      s.type = ShapeType::Ellipsoid;
      s.facets = static_cast<int>(r.integer("facets", 0, 0, kMaxFacets));
      s.semiAxes = readVec3(rep_, r.required("semi_axes"), r.path("semi_axes"), positive());
      bound = s.semiAxes.maxCoeff();
      // The largest sphere inside an ellipsoid has its shortest semi-axis as radius.
      s.rounding = readRounding(r, s.semiAxes.minCoeff());
    } else if (type == "cylinder") {
      r.restrictTo({"name", "type", "diameter", "length", "rounding", "facets"}, why);
      s.type = ShapeType::Cylinder;
      s.facets = static_cast<int>(r.integer("facets", 0, 0, kMaxFacets));
      s.diameter = r.requiredNumber("diameter", positive());
      s.length = r.requiredNumber("length", positive());
      bound = 0.5 * std::hypot(s.diameter, s.length);
      s.rounding = readRounding(r, 0.5 * std::min(s.diameter, s.length));
    } else if (type == "polyhedron") {
      r.restrictTo({"name", "type", "vertices", "rounding"}, why);
      s.type = ShapeType::Polyhedron;
      s.vertices = readVertices(r);
      Vec3 mean = Vec3::Zero();
      for (const Vec3& v : s.vertices) mean += v;
      mean /= static_cast<double>(s.vertices.size());
      for (const Vec3& v : s.vertices) bound = std::max(bound, (v - mean).norm());
      // The inradius needs the hull; the geometry layer checks the rounding against it.
      s.rounding = readRounding(r, kInf);
    } else if (type == "mesh") {
      r.restrictTo({"name", "type", "file", "scale", "expected_size", "rounding"}, why);
      bound = readMeshShape(r, s);
      s.rounding = readRounding(r, kInf);  // as for a polyhedron
    } else if (type == "sand" || type == "woodchips") {
      r.restrictTo({"name", "type", "count", "size", "elongation", "flatness", "vertices",
                    "seed", "rounding"},
                   why);
      s.type = type == "sand" ? ShapeType::Sand : ShapeType::Woodchips;
      s.population = readPopulation(r, type == "sand" ? sandDefaults() : woodchipsDefaults());
      populationBounds(s.population, bound, meanBoundCubed);
      // Each shape of the population has its own inradius; the geometry layer checks.
      s.rounding = readRounding(r, kInf);
    } else {
      rep_.fail(typeNode.source(), fmt::format("{}: unknown shape type '{}'{} (valid types: {})",
                                               r.path("type"), type, didYouMean(type, kShapeTypes),
                                               join(kShapeTypes)));
    }
    boundingRadiusGuess_.push_back(bound);
    meanBoundCubed_.push_back(meanBoundCubed >= 0.0 ? meanBoundCubed : bound * bound * bound);
    scene_.shapes.push_back(s);
  }

  /// Circumscribed radius about the centroid and inradius (m) of the tetrahedron family, as
  /// the geometry layer builds it.
  static void tetrahedronSizes(const ShapeDef& s, double& circumradius, double& inradius) {
    const std::vector<Vec3> v = geometry::tetrahedronVertices(s.edge, s.heightRatio, s.eccentricity);
    const Vec3 centroid = 0.25 * (v[0] + v[1] + v[2] + v[3]);
    circumradius = 0.0;
    for (const Vec3& p : v) circumradius = std::max(circumradius, (p - centroid).norm());
    const double volume = std::abs((v[1] - v[0]).cross(v[2] - v[0]).dot(v[3] - v[0])) / 6.0;
    double area = 0.0;
    for (std::size_t k = 0; k < 4; ++k)  // face k omits vertex k
      area += 0.5 * (v[(k + 2) % 4] - v[(k + 1) % 4]).cross(v[(k + 3) % 4] - v[(k + 1) % 4]).norm();
    inradius = 3.0 * volume / area;
  }

  /// A relative path is taken from the scene file's folder, so that a scene and its meshes
  /// can move together.
  std::string resolveMeshPath(const std::string& file) const {
    const std::filesystem::path p(file);
    if (p.is_absolute()) return file;
    const std::filesystem::path base = std::filesystem::path(scene_.sourceFile).parent_path();
    return (base / p).lexically_normal().string();
  }

  /// type = "mesh": loads the file, fills the shape with its convex hull's vertices and
  /// returns the bounding radius about the hull's centroid.
  double readMeshShape(const TableReader& r, ShapeDef& s) {
    const toml::node& fileNode = r.required("file");
    const std::string file = readString(rep_, fileNode, r.path("file"));
    const double scale = r.number("scale", 1.0, positive());
    const toml::node* expectedNode = r.get("expected_size");
    double expectedMin = 0.0, expectedMax = kInf;
    if (expectedNode)
      readExpectedSize(*expectedNode, r.path("expected_size"), expectedMin, expectedMax);

    const std::string path = resolveMeshPath(file);
    io::MeshData mesh;
    io::MeshHull hull;
    try {
      mesh = io::loadMesh(path, scale);
      hull = io::convexHullOf(mesh);
    } catch (const Error& e) {
      rep_.fail(fileNode.source(), fmt::format("{}: {}", r.path("file"), e.what()));
    }

    // A mesh in millimetres read as metres is a thousand times too large, and nothing
    // else would notice: the scene would simply run with boulders.
    const double size = mesh.size().maxCoeff();
    if (expectedNode && !(size >= expectedMin && size <= expectedMax)) {
      const toml::node* scaleNode = r.get("scale");
      const toml::node& at = scaleNode ? *scaleNode : fileNode;
      rep_.fail(at.source(),
                fmt::format("{}: the mesh {} is {:.4g} m across (largest bounding-box edge at "
                            "scale = {}), outside expected_size [{}, {}] m; the units look "
                            "wrong: {}",
                            r.path(scaleNode ? "scale" : "file"), path, size, scale,
                            expectedMin, expectedMax,
                            suggestScale(size / scale, scale, expectedMin, expectedMax)));
    }

    s.type = ShapeType::Polyhedron;
    s.vertices = hull.vertices;
    s.sourceFile = path;
    const int line = static_cast<int>(fileNode.source().begin.line);
    for (const std::string& w : hull.warnings)
      scene_.warnings.push_back(
          fmt::format("{}:{}: {}: {}", scene_.sourceFile, line, r.path("file"), w));
    double bound = 0.0;
    for (const Vec3& v : hull.vertices) bound = std::max(bound, (v - hull.centroid).norm());
    return bound;
  }

  /// expected_size = [min, max] (m, 0 < min <= max).
  void readExpectedSize(const toml::node& node, const std::string& path, double& lo,
                        double& hi) const {
    const auto* a = node.as_array();
    if (!a || a->size() != 2)
      rep_.fail(node.source(),
                fmt::format("{}: expected [min, max], the range of the mesh's largest extent "
                            "in m, got {}",
                            path, a ? fmt::format("an array of {} elements", a->size())
                                    : std::string(describeType(node.type()))));
    lo = readNumber(rep_, (*a)[0], indexPath(path, 0), positive());
    hi = readNumber(rep_, (*a)[1], indexPath(path, 1), {lo, kInf, true, true});
  }

  /// The common units a mesh file might be in, and the scale that reads each as metres;
  /// names the first that brings `rawSize` (file units) into [lo, hi], or else the scale
  /// that puts it in the middle of the range (geometrically).
  static std::string suggestScale(double rawSize, double scale, double lo, double hi) {
    const std::pair<double, const char*> units[] = {
        {1e-3, "millimetres"}, {0.0254, "inches"},      {1e-2, "centimetres"},
        {1.0, "metres"},       {1e-6, "micrometres"}, {0.3048, "feet"}};
    for (const auto& [factor, name] : units) {
      if (factor == scale) continue;
      const double size = rawSize * factor;
      if (size >= lo && size <= hi)
        return fmt::format("if the file is in {}, scale = {} gives {:.4g} m", name, factor, size);
    }
    const double target = std::sqrt(lo * hi);
    return fmt::format("scale = {:.3g} would make it {:.4g} m across", target / rawSize, target);
  }

  static PopulationDef sandDefaults() { return PopulationDef{}; }
  /// Chips are flat and elongated, and larger than sand grains.
  static PopulationDef woodchipsDefaults() {
    PopulationDef p;
    p.size = {0.01, 0.2};
    p.elongation = {0.5, 0.1};
    p.flatness = {0.3, 0.1};
    return p;
  }

  PopulationDef readPopulation(const TableReader& r, PopulationDef p) const {
    p.count = static_cast<int>(r.integer("count", p.count, 1, kMaxPopulation));
    p.size = readDistribution(r, "size", p.size, positive());
    p.elongation = readDistribution(r, "elongation", p.elongation, leftOpen(0.0, 1.0));
    p.flatness = readDistribution(r, "flatness", p.flatness, leftOpen(0.0, 1.0));
    p.vertices = static_cast<int>(r.integer("vertices", p.vertices, 8, 200));
    p.seed = static_cast<std::uint64_t>(
        r.integer("seed", static_cast<std::int64_t>(p.seed), 0,
                  std::numeric_limits<std::int64_t>::max()));
    return p;
  }

  /// `key = { mean = ..., spread = ... }`; either may be omitted (then the default).
  Distribution readDistribution(const TableReader& r, std::string_view key, Distribution d,
                                const Range& meanRange) const {
    const toml::node* n = r.get(key);
    if (!n) return d;
    const auto* t = n->as_table();
    if (!t)
      rep_.fail(n->source(), fmt::format("{}: expected a table {{ mean = ..., spread = ... }}, "
                                         "got {}", r.path(key), describeType(n->type())));
    const TableReader dr(rep_, *t, r.path(key), {"mean", "spread"}, "a distribution");
    d.mean = dr.number("mean", d.mean, meanRange);
    d.spread = dr.number("spread", d.spread, closed(0.0, 1.0));
    return d;
  }

  /// Largest and mean-cubed bounding radius of a population, for the insertion checks.
  /// The shapes themselves are made later, so this assumes ellipsoid-like shapes with the
  /// mean aspect ratios: the longest extent L of a body of equivalent diameter d is
  /// d / cbrt(e^2 f). Sizes are log-normal; the largest is taken two standard deviations
  /// above the median.
  static void populationBounds(const PopulationDef& p, double& largest, double& meanCubed) {
    const double shape = std::cbrt(p.elongation.mean * p.elongation.mean * p.flatness.mean);
    const double sigma2 = std::log1p(p.size.spread * p.size.spread);
    const double sigma = std::sqrt(sigma2);
    largest = 0.5 * p.size.mean * std::exp(2.0 * sigma - 0.5 * sigma2) / shape;
    const double typical = 0.5 * p.size.mean / shape;
    meanCubed = typical * typical * typical * std::exp(3.0 * sigma2);  // E[d^3] of a log-normal
  }

  /// Optional rounding radius (m); the geometry layer refuses more than a quarter of the
  /// inradius, so it is checked here already when the inradius is known.
  double readRounding(const TableReader& r, double inradius) const {
    const toml::node* n = r.get("rounding");
    if (!n) return -1.0;  // default fraction of the size
    const Range range = std::isfinite(inradius) ? closed(0.0, 0.25 * inradius) : nonNegative();
    const double rounding = readNumber(rep_, *n, r.path("rounding"), range);
    return rounding;
  }

  std::vector<Vec3> readVertices(const TableReader& r) const {
    const toml::node& node = r.required("vertices");
    const std::string path = r.path("vertices");
    const auto* a = node.as_array();
    if (!a || a->size() < 4)
      rep_.fail(node.source(),
                fmt::format("{}: expected an array of at least 4 points [[x, y, z], ...], got {}",
                            path, a ? fmt::format("{} points", a->size())
                                    : std::string(describeType(node.type()))));
    std::vector<Vec3> points;
    for (std::size_t k = 0; k < a->size(); ++k)
      points.push_back(readVec3(rep_, (*a)[k], indexPath(path, k), anyFinite()));

    // A hull needs volume; tolerance relative to the extent of the points.
    Vec3 lo = points[0], hi = points[0];
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const std::string deficiency = spanDeficiency(points, 1e-9 * (hi - lo).norm());
    if (!deficiency.empty())
      rep_.fail(node.source(), fmt::format("{}: the points are not a solid ({}); a polyhedron "
                                           "needs 4 points that are not coplanar", path, deficiency));
    return points;
  }

  void readVessel(const toml::table& t) {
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

  void readPlane(const toml::table& t, std::size_t i) {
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

  /// One particle placed by hand (towers, impacts).
  void readParticle(const toml::table& t, std::size_t i) {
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
    particleMaterials_.insert(d.material);
    materialUse_.emplace(d.material, MaterialUse{&materialNode, r.path("material")});
    scene_.particles.push_back(d);
  }

  /// [packing]: what a run wrote at its end, and [[packing.contacts]] between the
  /// [[particle]] entries, whose springs the next run continues from.
  void readPacking(const toml::table& t) {
    const TableReader r(rep_, t, "packing",
                        {"format", "source", "time", "steps", "status", "pending_insertions",
                         "contacts"},
                        "[packing]");
    PackingDef& p = scene_.packing;
    p.present = true;
    const toml::node& formatNode = r.required("format");
    p.format = static_cast<int>(readInteger(rep_, formatNode, r.path("format"), 1, 1000));
    if (p.format != kPackingFormat)
      rep_.fail(formatNode.source(),
                fmt::format("{}: this cdem reads packing format {}, the file has {}; rerun "
                            "the scene that made it", r.path("format"), kPackingFormat, p.format));
    p.source = r.string("source", "");
    p.time = r.number("time", 0.0, nonNegative());
    p.steps = r.integer("steps", 0, 0, std::numeric_limits<std::int64_t>::max());
    p.status = r.string("status", "");
    const std::int64_t pending = r.integer("pending_insertions", 0, 0, kMaxCount);
    if (pending > 0)
      scene_.warnings.push_back(fmt::format(
          "{}: the run that wrote this packing stopped with {} particles still to insert; "
          "they are not part of it, and a run of the packing does not insert them",
          r.path("pending_insertions"), pending));
    const auto contacts = r.tableArray("contacts");
    const std::size_t walls = (scene_.vessel.present ? 2 : 0) + scene_.planes.size();
    const auto particles = static_cast<std::int64_t>(scene_.particles.size());
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      std::vector<std::string> keys = {"particles", "particle", "wall", "type"};
      const ContactRecord blank;
      forEachContactField(blank, [&](const char* name, const auto&, auto uses) {
        if constexpr ((decltype(uses)::value & kInPacking) != 0) keys.emplace_back(name);
      });
      const TableReader c(rep_, *contacts[i], indexPath(r.path("contacts"), i), keys, "[[packing.contacts]]");
      ContactRecord sc;
      if (c.has("particles")) {
        const toml::node& pair = c.required("particles");
        const auto* a = pair.as_array();
        if (!a || a->size() != 2)
          rep_.fail(pair.source(), fmt::format("{}: expected [a, b], two particle indices",
                                               c.path("particles")));
        sc.a = static_cast<ParticleId>(
            readInteger(rep_, (*a)[0], indexPath(c.path("particles"), 0), 0, particles - 1));
        sc.b = static_cast<std::int32_t>(
            readInteger(rep_, (*a)[1], indexPath(c.path("particles"), 1), sc.a + 1, particles - 1));
      } else {
        sc.a = static_cast<ParticleId>(
            readInteger(rep_, c.required("particle"), c.path("particle"), 0, particles - 1));
        sc.b = kWallBase + static_cast<std::int32_t>(readInteger(
                               rep_, c.required("wall"), c.path("wall"), 0,
                               static_cast<std::int64_t>(walls) - 1));
      }
      sc.key = contactKey(sc.a, sc.b);
      if (c.has("type")) choice(c, "type", kContactTypes, 0);
      sc.geometry.normal = Vec3::UnitZ();
      forEachContactField(sc, [&](const char* name, auto& field, auto uses) {
        if constexpr ((decltype(uses)::value & kInPacking) != 0) readContactField(c, name, field);
      });
      if (!(sc.geometry.normal.norm() > 0.0))
        rep_.fail(c.get("normal")->source(), fmt::format("{}: must not be zero", c.path("normal")));
      sc.geometry.normal.normalize();
      p.contacts.push_back(sc);
    }
  }

  /// A particle's shape: a [[shape]] name, or a member "name#k" of a sand or woodchips
  /// population (as a saved packing names them).
  std::string particleShapeRef(const toml::node& node, const std::string& path) const {
    const std::string name = readString(rep_, node, path);
    const auto hash = name.rfind('#');
    if (hash == std::string::npos || shapeNames_.count(name)) return shapeRef(node, path);
    const auto it = shapeNames_.find(name.substr(0, hash));
    const std::string digits = name.substr(hash + 1);
    if (it != shapeNames_.end()) {
      const ShapeDef& d = scene_.shapes[it->second.index];
      const bool population = d.type == ShapeType::Sand || d.type == ShapeType::Woodchips;
      const bool number = !digits.empty() && digits.size() < 10 &&
                          std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
      if (population && number && std::stoll(digits) < d.population.count) return name;
      if (population)
        rep_.fail(node.source(), fmt::format("{}: '{}' is not a member of population '{}', "
                                             "whose members are {}#0 to {}#{}",
                                             path, name, d.name, d.name, d.name,
                                             d.population.count - 1));
    }
    return shapeRef(node, path);
  }

  /// A unit quaternion [w, x, y, z] (normalised on reading), or { axis, angle_deg }.
  Quat readOrientation(const toml::node& node, const std::string& path) const {
    if (const auto* t = node.as_table()) {
      const TableReader r(rep_, *t, path, {"axis", "angle_deg"}, "an orientation");
      const toml::node& axisNode = r.required("axis");
      const Vec3 axis = readVec3(rep_, axisNode, r.path("axis"), anyFinite());
      if (!(axis.norm() > 0.0))
        rep_.fail(axisNode.source(), fmt::format("{}: must not be the zero vector", r.path("axis")));
      const double degrees = r.requiredNumber("angle_deg", anyFinite());
      return Quat(Eigen::AngleAxisd(degrees * kPi / 180.0, axis.normalized()));
    }
    const auto* a = node.as_array();
    if (!a || a->size() != 4)
      rep_.fail(node.source(),
                fmt::format("{}: expected a quaternion [w, x, y, z] or {{ axis = [x, y, z], "
                            "angle_deg = ... }}, got {}",
                            path, a ? fmt::format("an array of {} elements", a->size())
                                    : std::string(describeType(node.type()))));
    double q[4];
    for (std::size_t k = 0; k < 4; ++k) q[k] = readNumber(rep_, (*a)[k], indexPath(path, k), anyFinite());
    const Quat quat(q[0], q[1], q[2], q[3]);
    if (!(quat.norm() > 0.0))
      rep_.fail(node.source(), fmt::format("{}: must not be zero", path));
    return quat.normalized();
  }

  void readInsertion(const toml::table& t, std::size_t i) {
    const TableReader r(rep_, t, indexPath("insertion", i),
                        {"count", "shapes", "material", "region", "velocity", "seed",
                         "random_orientation", "mode", "start_time", "batches", "interval",
                         "rate"},
                        "[[insertion]]");
    InsertionDef d;
    const toml::node& countNode = r.required("count");
    d.count = static_cast<int>(readInteger(rep_, countNode, r.path("count"), 0, kMaxCount));
    d.shapes = readShapeFractions(r);
    const toml::node& materialNode = r.required("material");
    d.material = materialRef(materialNode, r.path("material"));

    const toml::node& regionNode = r.required("region");
    const auto* regionTable = regionNode.as_table();
    if (!regionTable)
      rep_.fail(regionNode.source(),
                fmt::format("{}: expected a table {{ radius = ..., z_min = ..., z_max = ... }}, "
                            "got {}", r.path("region"), describeType(regionNode.type())));
    const TableReader region(rep_, *regionTable, r.path("region"),
                             {"radius", "z_min", "z_max"}, "an insertion region");
    d.regionRadius = region.requiredNumber("radius", positive());
    d.regionZMin = region.requiredNumber("z_min", anyFinite());
    const toml::node& zMaxNode = region.required("z_max");
    d.regionZMax = readNumber(rep_, zMaxNode, region.path("z_max"),
                              {d.regionZMin, kInf, false, true});
    readInsertionTiming(r, d);
    checkRegion(r, region, d);

    d.velocity = r.vec3("velocity", d.velocity, anyFinite());
    d.seed = static_cast<std::uint64_t>(
        r.integer("seed", static_cast<std::int64_t>(d.seed), 0,
                  std::numeric_limits<std::int64_t>::max()));
    d.randomOrientation = r.boolean("random_orientation", d.randomOrientation);

    if (d.count > 0) {
      particleMaterials_.insert(d.material);
      materialUse_.emplace(d.material, MaterialUse{&materialNode, r.path("material")});
    }
    scene_.insertions.push_back(d);
  }

  /// mode = "all" (default) | "batches" (batches, interval) | "stream" (rate, interval),
  /// and start_time. Each mode takes only its own keys, so that a forgotten mode is caught.
  void readInsertionTiming(const TableReader& r, InsertionDef& d) {
    d.mode = static_cast<InsertionMode>(choice(r, "mode", kInsertionModes, 0));
    d.startTime = r.number("start_time", d.startTime, nonNegative());
    const std::vector<std::pair<const char*, InsertionMode>> owners = {
        {"batches", InsertionMode::Batches}, {"rate", InsertionMode::Stream}};
    for (const auto& [key, mode] : owners)
      if (r.has(key) && d.mode != mode)
        rep_.fail(r.keySource(key),
                  fmt::format("{}: only mode = \"{}\" uses {}", r.path(key),
                              kInsertionModes[static_cast<std::size_t>(mode)], key));
    if (r.has("interval") && d.mode == InsertionMode::All)
      rep_.fail(r.keySource("interval"),
                fmt::format("{}: mode = \"all\" places everything at once; interval needs "
                            "mode = \"batches\" or \"stream\"", r.path("interval")));
    if (d.mode == InsertionMode::Batches) {
      d.batches = static_cast<int>(readInteger(rep_, r.required("batches"), r.path("batches"), 1, kMaxCount));
      d.interval = r.requiredNumber("interval", kMinInterval);
    } else if (d.mode == InsertionMode::Stream) {
      d.rate = r.requiredNumber("rate", positive());
      // Groups of rate * interval: small enough to rain in, few enough to place cheaply.
      d.interval = r.number("interval", 0.01, kMinInterval);
    }
  }

  /// `shapes = { ball = 0.5, cube = 0.5 }` (number fractions, normalised), or a single name.
  std::vector<ShapeFraction> readShapeFractions(const TableReader& r) {
    const toml::node& node = r.required("shapes");
    const std::string path = r.path("shapes");
    std::vector<ShapeFraction> out;
    if (node.is_string()) {
      out.push_back({shapeRef(node, path), 1.0});
      return out;
    }
    const auto* t = node.as_table();
    if (!t)
      rep_.fail(node.source(), fmt::format("{}: expected a table of number fractions, e.g. "
                                           "{{ ball = 0.5, cube = 0.5 }}, or one shape name, "
                                           "got {}", path, describeType(node.type())));
    // toml++ keeps keys sorted; file order is what a reader of the scene expects.
    std::vector<std::pair<const toml::key*, const toml::node*>> entries;
    for (const auto& [key, value] : *t) entries.emplace_back(&key, &value);
    std::sort(entries.begin(), entries.end(),
              [](const auto& a, const auto& b) { return before(a.first->source(), b.first->source()); });
    double sum = 0.0;
    for (const auto& [key, value] : entries) {
      const std::string name(key->str());
      if (shapeNames_.find(name) == shapeNames_.end())
        rep_.fail(key->source(), unknownName("shape", joinPath(path, name), name, shapeNames_));
      const double f = readNumber(rep_, *value, joinPath(path, name), nonNegative());
      sum += f;
      if (f > 0.0) out.push_back({name, f});
    }
    if (!(sum > 0.0))
      rep_.fail(node.source(), fmt::format("{}: the fractions must sum to more than 0", path));
    for (ShapeFraction& f : out) f.fraction /= sum;
    return out;
  }

  /// Largest bounding radius among the shapes an insertion uses (a guess for polyhedra).
  double largestBound(const InsertionDef& d) const {
    double r = 0.0;
    for (const ShapeFraction& f : d.shapes)
      r = std::max(r, boundingRadiusGuess_[shapeNames_.at(f.shape).index]);
    return r;
  }

  /// The insertion places whole bounding spheres inside the region. So the region must
  /// hold the largest shape, lie inside the vessel and in front of every plane, and have
  /// room for the count; each failure here would otherwise surface later without a line.
  void checkRegion(const TableReader& r, const TableReader& region, const InsertionDef& d) const {
    const double rb = largestBound(d);
    if (d.regionRadius < rb)
      rep_.fail(region.get("radius")->source(),
                fmt::format("{}: {} m is less than the bounding radius {:.4g} m of the largest "
                            "shape, which must fit inside the region",
                            region.path("radius"), d.regionRadius, rb));
    if (d.regionZMax - d.regionZMin < 2.0 * rb)
      rep_.fail(region.get("z_max")->source(),
                fmt::format("{}: the region is {:.4g} m tall, but the largest shape needs "
                            "{:.4g} m (twice its bounding radius)",
                            region.path("z_max"), d.regionZMax - d.regionZMin, 2.0 * rb));
    if (scene_.vessel.present) {
      if (d.regionRadius > scene_.vessel.radius)
        rep_.fail(region.get("radius")->source(),
                  fmt::format("{}: must be <= the vessel radius {} m (got {})",
                              region.path("radius"), scene_.vessel.radius, d.regionRadius));
      if (d.regionZMin < 0.0)
        rep_.fail(region.get("z_min")->source(),
                  fmt::format("{}: must be >= 0, the vessel bottom (got {})",
                              region.path("z_min"), d.regionZMin));
    }
    for (std::size_t k = 0; k < scene_.planes.size(); ++k) {
      const PlaneDef& p = scene_.planes[k];
      // Lowest value of n . x over the region cylinder, measured from the plane.
      const double radial = std::hypot(p.normal.x(), p.normal.y()) * d.regionRadius;
      const double axial = std::min(p.normal.z() * d.regionZMin, p.normal.z() * d.regionZMax);
      const double gap = axial - radial - p.normal.dot(p.point);
      if (gap < 0.0)
        rep_.fail(region.table().source(),
                  fmt::format("{}: part of the region lies behind plane[{}] (by {:.4g} m); "
                              "move the region or the plane",
                              region.path(), k, -gap));
    }
    // Random sequential placement of spheres jams near 38 % of the volume and, with a
    // bounded number of attempts, gives up well before; beyond 40 % it cannot succeed.
    double sphereVolume = 0.0;
    for (const ShapeFraction& f : d.shapes)
      sphereVolume +=
          f.fraction * 4.0 / 3.0 * kPi * meanBoundCubed_[shapeNames_.at(f.shape).index];
    const double regionVolume =
        kPi * d.regionRadius * d.regionRadius * (d.regionZMax - d.regionZMin);
    const int perPlacement = d.largestPlacement();
    const double fill = perPlacement * sphereVolume / regionVolume;
    if (fill > 0.4)
      rep_.fail(r.get("count")->source(),
                fmt::format("{}: {} particles{} would fill {:.0f} % of the region with their "
                            "bounding spheres, but random placement without overlaps rarely "
                            "exceeds 30 %; make the region larger or {}",
                            r.path("count"), perPlacement,
                            d.mode == InsertionMode::All ? "" : " per placement", 100.0 * fill,
                            d.mode == InsertionMode::All ? "the count smaller"
                                                         : "each placement smaller"));
  }

  /// Every material pair that can meet needs a contact law: particle-particle among the
  /// materials of all particles, and particle-wall for each wall's material. A silent
  /// default law would hide a forgotten table, so a missing one is an error.
  void checkInteractionCoverage() const {
    struct Need {
      std::string a, b;
      std::string what;
    };
    for (const auto& [material, use] : materialUse_) {
      std::vector<Need> needs;
      for (const std::string& other : particleMaterials_)
        needs.push_back({material, other, "particle-particle contact"});
      if (scene_.vessel.present)
        needs.push_back({material, scene_.vessel.material, "particle-vessel contact"});
      for (std::size_t k = 0; k < scene_.planes.size(); ++k)
        needs.push_back({material, scene_.planes[k].material,
                         fmt::format("particle contact with plane[{}]", k)});
      for (const Need& n : needs) {
        if (interactionLines_.count(pairKey(n.a, n.b))) continue;
        rep_.fail(use.node->source(),
                  fmt::format("{}: no [[interaction]] for materials '{}' and '{}' ({}); add "
                              "one with materials = [\"{}\", \"{}\"]",
                              use.path, n.a, n.b, n.what, n.a, n.b));
      }
    }
  }

  void addName(std::map<std::string, NamedEntry>& names, const std::string& name,
               const TableReader& r, const char* kind, std::size_t index) const {
    const toml::node* n = r.get("name");
    const auto [it, inserted] =
        names.emplace(name, NamedEntry{index, static_cast<int>(n->source().begin.line)});
    if (!inserted)
      rep_.fail(n->source(), fmt::format("{}: duplicate {} name '{}' (first defined at line {})",
                                         r.path("name"), kind, name, it->second.line));
  }

  std::string unknownName(const char* kind, const std::string& path, const std::string& name,
                          const std::map<std::string, NamedEntry>& names) const {
    std::vector<std::string> defined;
    for (const auto& [n, entry] : names) defined.push_back(n);
    return fmt::format("{}: {} '{}' is not defined{} (defined {}s: {})", path, kind, name,
                       didYouMean(name, defined), kind, join(defined));
  }

  std::string materialRef(const toml::node& node, const std::string& path) const {
    const std::string name = readString(rep_, node, path);
    if (materialNames_.find(name) == materialNames_.end())
      rep_.fail(node.source(), unknownName("material", path, name, materialNames_));
    return name;
  }

  std::string shapeRef(const toml::node& node, const std::string& path) const {
    const std::string name = readString(rep_, node, path);
    if (shapeNames_.find(name) == shapeNames_.end())
      rep_.fail(node.source(), unknownName("shape", path, name, shapeNames_));
    return name;
  }

  static std::pair<std::string, std::string> pairKey(const std::string& a, const std::string& b) {
    return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
  }

  const Reporter& rep_;
  const toml::table& root_;
  SceneDef scene_;
  std::map<std::string, NamedEntry> materialNames_;
  std::map<std::string, NamedEntry> shapeNames_;
  std::vector<double> boundingRadiusGuess_;  ///< per shape, the largest (m)
  /// Per shape, the mean cube of the bounding radius (m^3): populations vary in size.
  std::vector<double> meanBoundCubed_;
  std::map<std::pair<std::string, std::string>, int> interactionLines_;
  std::set<std::string> particleMaterials_;
  /// First `material` value of an insertion that uses each particle material.
  struct MaterialUse {
    const toml::node* node = nullptr;
    std::string path;
  };
  std::map<std::string, MaterialUse> materialUse_;
};

}  // namespace

SceneDef parseScene(const std::string& text, const std::string& sourceName) {
  const Reporter rep(sourceName);
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(sourceName));
  } catch (const toml::parse_error& e) {
    rep.fail(e.source(), fmt::format("TOML syntax error: {}", e.description()));
  }
  return SceneParser(rep, root, sourceName).parse();
}

SceneDef loadScene(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path, 0, 0, "is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "cannot open the scene file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, 0, "error while reading the scene file");
  return parseScene(text.str(), path);
}

}  // namespace cdem::io
