#include "cdem/analysis/shape_table.h"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include "cdem/collision/pose.h"

namespace cdem::analysis {

namespace {

std::string typeName(const ShapeDef& d) {
  if (d.mesh.present) return "mesh";
  switch (d.type) {
    case ShapeType::Sphere: return "sphere";
    case ShapeType::Polyhedron: return "polyhedron";
    case ShapeType::Cuboid: return "cuboid";
    case ShapeType::Tetrahedron: return "tetrahedron";
    case ShapeType::Ellipsoid: return "ellipsoid";
    case ShapeType::Cylinder: return "cylinder";
    case ShapeType::Sand: return "sand";
    case ShapeType::Woodchips: return "woodchips";
  }
  return "unknown";
}

std::string kindName(geometry::ShapeKind k) {
  switch (k) {
    case geometry::ShapeKind::Sphere: return "sphere";
    case geometry::ShapeKind::Polyhedron: return "polyhedron";
    case geometry::ShapeKind::Ellipsoid: return "ellipsoid";
    case geometry::ShapeKind::Cylinder: return "cylinder";
  }
  return "unknown";
}

bool isPopulation(const ShapeDef& d) { return d.type == ShapeType::Sand || d.type == ShapeType::Woodchips; }

}  // namespace

std::vector<std::size_t> shapeDefinitions(const SceneDef& scene, std::size_t shapeCount) {
  // compileModel builds the shapes in the scene's order, a population's members one after
  // another.
  std::vector<std::size_t> defOf;
  for (std::size_t k = 0; k < scene.shapes.size(); ++k) {
    const ShapeDef& d = scene.shapes[k];
    defOf.insert(defOf.end(), isPopulation(d) ? static_cast<std::size_t>(d.population.count) : 1, k);
  }
  if (defOf.size() != shapeCount) throw std::logic_error("shapeTable: the shapes do not match the scene's [[shape]] tables");
  return defOf;
}

std::vector<ShapeRow> shapeTable(const SceneDef& scene, const std::vector<geometry::Shape>& shapes) {
  const std::vector<std::size_t> defOf = shapeDefinitions(scene, shapes.size());

  // Which materials each shape is used with. A particle or insertion names a built shape, or
  // a population's [[shape]] table, which stands for all its members.
  std::unordered_map<std::string, std::size_t> shapeByName, defByName;
  for (std::size_t i = 0; i < shapes.size(); ++i) shapeByName.emplace(shapes[i].name, i);
  for (std::size_t k = 0; k < scene.shapes.size(); ++k) defByName.emplace(scene.shapes[k].name, k);
  std::vector<std::vector<std::string>> used(shapes.size());
  auto add = [&](std::size_t i, const std::string& material) {
    std::vector<std::string>& m = used[i];
    if (std::find(m.begin(), m.end(), material) == m.end()) m.push_back(material);
  };
  auto use = [&](const std::string& shape, const std::string& material) {
    if (const auto it = shapeByName.find(shape); it != shapeByName.end()) return add(it->second, material);
    if (const auto d = defByName.find(shape); d != defByName.end())
      for (std::size_t i = 0; i < shapes.size(); ++i)
        if (defOf[i] == d->second) add(i, material);
  };
  for (const ParticleDef& p : scene.particles) use(p.shape, p.material);
  for (const InsertionDef& f : scene.insertions)
    for (const ShapeFraction& s : f.shapes) use(s.shape, f.material);

  std::vector<ShapeRow> rows;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const geometry::Shape& s = shapes[i];
    const ShapeDef& d = scene.shapes[defOf[i]];
    ShapeRow r;
    r.id = static_cast<ShapeId>(i);
    r.name = s.name;
    r.type = typeName(d);
    r.kind = kindName(s.kind);
    r.volume = s.volume;
    r.centroid = s.centroidInInput;
    r.momentsPerMass = s.principalMoments / s.volume;
    // principal = rotationFromInput * (input - centroid): its rows are the axes.
    r.axes = s.rotationFromInput.transpose();
    r.rounding = s.kind == geometry::ShapeKind::Sphere ? 0.0 : s.rounding;
    r.boundingRadius = s.boundingRadius;
    r.equivalentDiameter = s.equivalentDiameter;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = Vec3::Unit(k);
      const collision::Pose pose{&s, Vec3::Zero(), Quat::Identity()};
      r.extents(k) = collision::supportWorld(pose, e).dot(e) - collision::supportWorld(pose, -e).dot(e);
    }
    {
      Vec3 sorted = r.extents;
      std::sort(sorted.data(), sorted.data() + 3);  // S <= I <= L
      r.elongation = sorted(2) > 0 ? sorted(1) / sorted(2) : 1.0;
      r.flatness = sorted(1) > 0 ? sorted(0) / sorted(1) : 1.0;
    }
    if (s.kind == geometry::ShapeKind::Polyhedron) {
      r.vertices = static_cast<int>(s.core.vertices().size());
      r.faces = static_cast<int>(s.core.faces().size());
    }
    r.surfaceMassRatio = geometry::surfaceMassRatio(s);
    for (const MaterialDef& m : scene.materials)  // in the scene's order
      if (std::find(used[i].begin(), used[i].end(), m.name) != used[i].end())
        r.materials.push_back({m.name, m.density, m.density * s.volume, m.density * s.principalMoments});
    r.meshFile = d.sourceFile;
    r.mesh = d.mesh;
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace cdem::analysis
