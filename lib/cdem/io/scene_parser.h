#pragma once
// The scene file's reader: one method per table, in scene_file.cpp (the document and the
// names), scene_tables.cpp (simulation, materials, laws, walls, particles), scene_shapes.cpp,
// scene_insertion.cpp and scene_packing.cpp. Not part of the library's interface.
#include <fmt/format.h>

#include <toml++/toml.h>

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cdem/io/toml_schema.h"
#include "cdem/world/scene_def.h"

namespace cdem::io::detail {

using namespace schema;

inline const std::vector<std::string> kRootKeys = {"simulation", "contact", "settle",  "output",
                                            "material",   "interaction", "shape", "vessel",
                                            "plane",      "wall",        "particle",    "insertion",
                                            "packing"};
inline const std::vector<std::string> kContactPoints = {"face_centroid", "epa", "bullet_manifold", "crowned"};
inline const std::vector<std::string> kCentroidWeights = {"depth", "area"};
inline const std::vector<std::string> kContactModels = {"linear", "hertz_mindlin"};
inline const std::vector<std::string> kSurfaceOutputs = {"compact", "full"};  // SurfaceOutput order
inline const std::vector<std::string> kInsertionModes = {"all", "batches", "stream"};
inline const std::vector<std::string> kContactTypes = {"face_face", "edge_face", "edge_edge", "point"};
inline const std::vector<std::string> kShapeTypes = {"sphere",   "cuboid", "tetrahedron",
                                              "ellipsoid", "cylinder", "polyhedron",
                                              "mesh",     "sand",   "woodchips"};

inline constexpr std::int64_t kMaxCount = 10'000'000;
inline constexpr std::int64_t kMaxThreads = 4096;
/// Unique shapes in one sand or woodchips population.
inline constexpr std::int64_t kMaxPopulation = 100'000;
/// Insertion intervals (s): placing more often than every microsecond only searches the
/// region many times per step.
inline const Range kMinInterval{1e-6, kInf, true, true};
/// Beyond this the apex lies far outside the base and the tetrahedron is a sliver.
inline constexpr double kMaxEccentricity = 1.5;
// Polyhedral versions of curved shapes: facets around the axis (0 keeps the analytic shape;
// 1 to 5 are refused by the geometry layer, which names the shape).
inline constexpr std::int64_t kMaxFacets = 256;

/// Where a name was defined, for duplicate and reference messages.
struct NamedEntry {
  std::size_t index = 0;
  int line = 0;
};

class SceneParser {
 public:
  SceneParser(const Reporter& rep, const toml::table& root, const std::string& source);

  SceneDef parse();
 private:

  void readSimulation(const toml::table& t);

  // One of `choices` (index), with a "did you mean" for a near miss.
  std::size_t choice(const TableReader& r, std::string_view key,
                     const std::vector<std::string>& choices, std::size_t fallback) const;

  void readContact(const toml::table& t);

  void readSettle(const toml::table& t);

  void readOutput(const toml::table& t);

  /// Calls `read` on each table of the array `key` of the root, with its index.
  void readEach(const TableReader& top, const char* key, void (SceneParser::*read)(const toml::table&, std::size_t));
  void readMaterial(const toml::table& t, std::size_t i);

  void readInteraction(const toml::table& t, std::size_t i);

  // The keys every contact model reads.
  void readFrictionAndDamping(const TableReader& r, InteractionDef& d) const;

  void readShape(const toml::table& t, std::size_t i);

  /// Circumscribed radius about the centroid and inradius (m) of the tetrahedron family, as
  /// the geometry layer builds it.
  static void tetrahedronSizes(const ShapeDef& s, double& circumradius, double& inradius);

  /// A relative path is taken from the scene file's folder, so that a scene and its meshes
  /// can move together.
  std::string resolveMeshPath(const std::string& file) const;

  /// type = "mesh": loads the file and fills the shape with its convex hull's vertices.
  void readMeshShape(const TableReader& r, ShapeDef& s);

  /// expected_size = [min, max] (m, 0 < min <= max).
  void readExpectedSize(const toml::node& node, const std::string& path, double& lo,
                        double& hi) const;

  /// The common units a mesh file might be in, and the scale that reads each as metres;
  /// names the first that brings `rawSize` (file units) into [lo, hi], or else the scale
  /// that puts it in the middle of the range (geometrically).
  static std::string suggestScale(double rawSize, double scale, double lo, double hi);

  static PopulationDef sandDefaults();
  /// Chips are flat and elongated, and larger than sand grains.
  static PopulationDef woodchipsDefaults();

  PopulationDef readPopulation(const TableReader& r, PopulationDef p) const;

  /// `key = { mean = ..., spread = ... }`; either may be omitted (then the default).
  Distribution readDistribution(const TableReader& r, std::string_view key, Distribution d,
                                const Range& meanRange) const;

  /// Optional rounding radius (m); the geometry layer refuses more than a quarter of the
  /// inradius, so it is checked here already when the inradius is known.
  double readRounding(const TableReader& r, double inradius) const;

  std::vector<Vec3> readVertices(const TableReader& r) const;

  void readVessel(const toml::table& t);

  void readPlane(const toml::table& t, std::size_t i);
  /// [[wall]]: a mesh file's triangles, placed; refused, naming the file and the triangles,
  /// when they disagree on which side faces the particles.
  void readWall(const toml::table& t, std::size_t i);

  /// One particle placed by hand (towers, impacts).
  void readParticle(const toml::table& t, std::size_t i);

  /// [packing]: what a run wrote at its end, and [[packing.contacts]] between the
  /// [[particle]] entries, whose springs the next run continues from.
  void readPacking(const toml::table& t);

  /// A particle's shape: a [[shape]] name, or a member "name#k" of a sand or woodchips
  /// population (as a saved packing names them).
  std::string particleShapeRef(const toml::node& node, const std::string& path) const;

  /// A unit quaternion [w, x, y, z] (normalised on reading), or { axis, angle_deg }.
  Quat readOrientation(const toml::node& node, const std::string& path) const;

  void readInsertion(const toml::table& t, std::size_t i);

  /// mode = "all" (default) | "batches" (batches, interval) | "stream" (rate, interval),
  /// and start_time. Each mode takes only its own keys, so that a forgotten mode is caught.
  void readInsertionTiming(const TableReader& r, InsertionDef& d);

  /// `shapes = { ball = 0.5, cube = 0.5 }` (number fractions, normalised), or a single name.
  std::vector<ShapeFraction> readShapeFractions(const TableReader& r);

  /// The region must lie inside the vessel and in front of every plane. Whether it holds
  /// the largest shape and has room for the count needs the built shapes: compileModel.
  void checkRegion(const TableReader& region, const InsertionDef& d) const;

  void addName(std::map<std::string, NamedEntry>& names, const std::string& name,
               const TableReader& r, const char* kind, std::size_t index) const;

  std::string unknownName(const char* kind, const std::string& path, const std::string& name,
                          const std::map<std::string, NamedEntry>& names) const;

  std::string materialRef(const toml::node& node, const std::string& path) const;

  std::string shapeRef(const toml::node& node, const std::string& path) const;

  static std::pair<std::string, std::string> pairKey(const std::string& a, const std::string& b);

  const Reporter& rep_;
  const toml::table& root_;
  SceneDef scene_;
  std::map<std::string, NamedEntry> materialNames_;
  std::map<std::string, NamedEntry> shapeNames_;
  std::map<std::pair<std::string, std::string>, int> interactionLines_;
};

}  // namespace cdem::io::detail
