#pragma once
// The shapes of a scene as built, one row each: what `cdem shapes` prints and every run's
// report carries.
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/geometry/shape.h"
#include "cdem/world/scene_def.h"

namespace cdem::analysis {

/// A shape made of one material: its mass and principal moments at that density.
struct ShapeMaterial {
  std::string material;
  double density = 0.0;              ///< kg/m^3
  double mass = 0.0;                 ///< kg
  Vec3 moments = Vec3::Zero();       ///< principal moments (kg m^2)
};

struct ShapeRow {
  ShapeId id = 0;
  std::string name;
  /// The scene's type ("cuboid", "mesh", "sand", ...) and the body the simulation uses
  /// ("sphere", "polyhedron", "ellipsoid", "cylinder").
  std::string type, kind;
  double volume = 0.0;                      ///< m^3
  Vec3 centroid = Vec3::Zero();             ///< m, in the frame the shape was given in
  /// Principal moments per unit mass (m^2) and their axes (unit columns, input frame):
  /// ascending for polyhedra, x, y, z for the curved kinds.
  Vec3 momentsPerMass = Vec3::Zero();
  Mat3 axes = Mat3::Identity();
  double rounding = 0.0;                    ///< m; a sphere's is 0
  double boundingRadius = 0.0;              ///< m, from the centroid
  double equivalentDiameter = 0.0;          ///< m
  /// The body's extent along each principal axis (m), and its aspect ratios from the
  /// extents sorted as S <= I <= L: elongation I / L and flatness S / I (1 for a cube or a
  /// sphere; a rod has a small elongation, a plate a small flatness).
  Vec3 extents = Vec3::Zero();
  double elongation = 1.0, flatness = 1.0;
  /// The core polytope's vertices and faces; -1 for a curved surface (none simulated).
  int vertices = -1, faces = -1;
  double surfaceMassRatio = 1.0;            ///< geometry::surfaceMassRatio
  /// The materials particles of this shape are made of, in the scene's order.
  std::vector<ShapeMaterial> materials;
  std::string meshFile;                     ///< "" unless from a mesh
  MeshQualityDef mesh;
};

/// The [[shape]] table (index into SceneDef::shapes) each built shape came from: a
/// population's members share theirs. Throws cdem::Error if `shapeCount` does not match.
std::vector<std::size_t> shapeDefinitions(const SceneDef& scene, std::size_t shapeCount);

/// One row per shape (population members each), in ShapeId order. `shapes` are the scene's
/// shapes as built (Model::shapes, World::shapes).
std::vector<ShapeRow> shapeTable(const SceneDef& scene, const std::vector<geometry::Shape>& shapes);

}  // namespace cdem::analysis
