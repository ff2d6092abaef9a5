// [[shape]]: every type, meshes, populations, rounding and vertices.
#include <fmt/format.h>

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cdem/geometry/generators.h"
#include "cdem/io/mesh_file.h"
#include "cdem/io/scene_parser.h"

namespace cdem::io::detail {

void SceneParser::readShape(const toml::table& t, std::size_t i) {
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
  if (type == "sphere") {
    r.restrictTo({"name", "type", "radius"}, why);
    s.type = ShapeType::Sphere;
    s.radius = r.requiredNumber("radius", positive());
  } else if (type == "cuboid") {
    r.restrictTo({"name", "type", "edges", "rounding"}, why);
    s.type = ShapeType::Cuboid;
    s.edges = readVec3(rep_, r.required("edges"), r.path("edges"), positive());
    // A box's inradius is half its shortest edge.
    s.rounding = readRounding(r, 0.5 * s.edges.minCoeff());
  } else if (type == "tetrahedron") {
    r.restrictTo({"name", "type", "edge", "height_ratio", "eccentricity", "rounding"}, why);
    s.type = ShapeType::Tetrahedron;
    s.edge = r.requiredNumber("edge", positive());
    s.heightRatio = r.number("height_ratio", s.heightRatio, positive());
    s.eccentricity =
        r.number("eccentricity", s.eccentricity, {0.0, kMaxEccentricity, true, false});
    double circumradius = 0.0, inradius = 0.0;
    tetrahedronSizes(s, circumradius, inradius);
    s.rounding = readRounding(r, inradius);
  } else if (type == "ellipsoid") {
    r.restrictTo({"name", "type", "semi_axes", "rounding", "facets"}, why);
    s.type = ShapeType::Ellipsoid;
    s.facets = static_cast<int>(r.integer("facets", 0, 0, kMaxFacets));
    s.semiAxes = readVec3(rep_, r.required("semi_axes"), r.path("semi_axes"), positive());
    // The largest sphere inside an ellipsoid has its shortest semi-axis as radius.
    s.rounding = readRounding(r, s.semiAxes.minCoeff());
  } else if (type == "cylinder") {
    r.restrictTo({"name", "type", "diameter", "length", "rounding", "facets"}, why);
    s.type = ShapeType::Cylinder;
    s.facets = static_cast<int>(r.integer("facets", 0, 0, kMaxFacets));
    s.diameter = r.requiredNumber("diameter", positive());
    s.length = r.requiredNumber("length", positive());
    s.rounding = readRounding(r, 0.5 * std::min(s.diameter, s.length));
  } else if (type == "polyhedron") {
    r.restrictTo({"name", "type", "vertices", "rounding"}, why);
    s.type = ShapeType::Polyhedron;
    s.vertices = readVertices(r);
    // The inradius needs the hull; the geometry layer checks the rounding against it.
    s.rounding = readRounding(r, kInf);
  } else if (type == "mesh") {
    r.restrictTo({"name", "type", "file", "scale", "expected_size", "rounding"}, why);
    readMeshShape(r, s);
    s.rounding = readRounding(r, kInf);  // as for a polyhedron
  } else if (type == "sand" || type == "woodchips") {
    r.restrictTo({"name", "type", "count", "size", "elongation", "flatness", "vertices",
                  "seed", "rounding"},
                 why);
    s.type = type == "sand" ? ShapeType::Sand : ShapeType::Woodchips;
    s.population = readPopulation(r, type == "sand" ? sandDefaults() : woodchipsDefaults());
    // Each shape of the population has its own inradius; the geometry layer checks.
    s.rounding = readRounding(r, kInf);
  } else {
    rep_.fail(typeNode.source(), fmt::format("{}: unknown shape type '{}'{} (valid types: {})",
                                             r.path("type"), type, didYouMean(type, kShapeTypes),
                                             join(kShapeTypes)));
  }
  scene_.shapes.push_back(s);
}

void SceneParser::tetrahedronSizes(const ShapeDef& s, double& circumradius, double& inradius) {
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

std::string SceneParser::resolveMeshPath(const std::string& file) const {
  const std::filesystem::path p(file);
  if (p.is_absolute()) return file;
  const std::filesystem::path base = std::filesystem::path(scene_.sourceFile).parent_path();
  return (base / p).lexically_normal().string();
}

void SceneParser::readMeshShape(const TableReader& r, ShapeDef& s) {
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
  MeshQualityDef& q = s.mesh;
  q.present = true;
  q.scale = scale;
  q.triangles = mesh.triangleCount();
  q.degenerateTriangles = mesh.collapsedTriangles;
  q.weldTolerance = mesh.weldTolerance;
  q.parts = mesh.parts;
  q.misorientedEdges = mesh.misorientedEdges;
  q.meshVolume = hull.meshVolume;
  q.hullVolume = hull.hullVolume;
  q.extent = size;
  if (expectedNode) {
    q.units = fmt::format("metres at scale = {}: {:.4g} m across, within expected_size [{}, {}] m",
                          scale, size, expectedMin, expectedMax);
  } else {
    // Without expected_size nothing checks the units: a grain from a micrometre to a metre
    // across passes as metres; outside that, the likely unit is named.
    constexpr double kGrainMin = 1e-6, kGrainMax = 1.0;
    q.units = size >= kGrainMin && size <= kGrainMax
                  ? fmt::format("unchecked (no expected_size): {:.4g} m across at scale = {}", size, scale)
                  : fmt::format("doubtful (no expected_size): {:.4g} m across at scale = {}; {}", size,
                                scale, suggestScale(size / scale, scale, kGrainMin, kGrainMax));
  }
  const int line = static_cast<int>(fileNode.source().begin.line);
  for (const std::string& w : hull.warnings)
    scene_.warnings.push_back(
        fmt::format("{}:{}: {}: {}", scene_.sourceFile, line, r.path("file"), w));
}

void SceneParser::readExpectedSize(const toml::node& node, const std::string& path, double& lo,
                                   double& hi) const {
  const toml::array& a = readArray(rep_, node, path, 2, "[min, max], the range of the mesh's largest extent in m");
  lo = readNumber(rep_, a[0], indexPath(path, 0), positive());
  hi = readNumber(rep_, a[1], indexPath(path, 1), {lo, kInf, true, true});
}

std::string SceneParser::suggestScale(double rawSize, double scale, double lo, double hi) {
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

PopulationDef SceneParser::sandDefaults() { return PopulationDef{}; }

PopulationDef SceneParser::woodchipsDefaults() {
  PopulationDef p;
  p.size = {0.01, 0.2};
  p.elongation = {0.5, 0.1};
  p.flatness = {0.3, 0.1};
  return p;
}

PopulationDef SceneParser::readPopulation(const TableReader& r, PopulationDef p) const {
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

Distribution SceneParser::readDistribution(const TableReader& r, std::string_view key, Distribution d,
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

double SceneParser::readRounding(const TableReader& r, double inradius) const {
  const toml::node* n = r.get("rounding");
  if (!n) return -1.0;  // default fraction of the size
  const Range range = std::isfinite(inradius) ? closed(0.0, 0.25 * inradius) : nonNegative();
  const double rounding = readNumber(rep_, *n, r.path("rounding"), range);
  return rounding;
}

std::vector<Vec3> SceneParser::readVertices(const TableReader& r) const {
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

std::string SceneParser::particleShapeRef(const toml::node& node, const std::string& path) const {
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

}  // namespace cdem::io::detail
