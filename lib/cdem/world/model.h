#pragma once
// A scene compiled once: its shapes built (populations expanded), its names resolved, its
// walls, the law of every material pair, the insertion queues and the time step. A World
// is made from it; io compiles a scene file into one to check what only the built shapes
// can tell (a region's room, a shape's rounding).
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cdem/collision/broad_phase.h"
#include "cdem/collision/mesh_wall.h"
#include "cdem/collision/triangle_tree.h"
#include "cdem/common.h"
#include "cdem/contact/force_law.h"
#include "cdem/geometry/shape.h"
#include "cdem/random.h"
#include "cdem/world/scene_def.h"

namespace cdem {

/// Wall descriptions as the world holds them (for output and analysis).
struct WallInfo {
  enum class Kind { Plane, CylinderInside } kind = Kind::Plane;
  Vec3 normal = Vec3(0, 0, 1);  ///< plane: unit normal into the free space
  double offset = 0.0;          ///< plane: normal . x = offset on the wall
  double radius = 0.0;          ///< cylinder: inner radius, axis z (m)
  double height = 0.0;          ///< cylinder: drawn height (m)
  MaterialId material = 0;
};

/// A [[wall]] of triangles as the world touches it: its features, the tree of its
/// triangles, its bounding box, its material, and where its features start among those of
/// all mesh walls (a contact's b is kMeshFeatureBase + firstFeature + feature).
struct MeshWallInfo {
  explicit MeshWallInfo(collision::MeshWall built);
  collision::MeshWall mesh;
  collision::TriangleTree tree;  // over `mesh`, which therefore never moves
  collision::Aabb bounds;        // m
  std::vector<collision::Aabb> boxes;  // per triangle (m)
  MaterialId material = 0;
  std::int32_t firstFeature = 0;
  double until = std::numeric_limits<double>::infinity();  // s: taken away from this time on
  WallMotion motion;  // `mesh` is the wall as placed at t = 0
  /// Whether the wall acts on the forces of time t (s).
  bool presentAt(double t) const { return t < until; }
};

/// One [[insertion]], ready to place: its shapes in placement order and the random stream
/// that follows, so that each batch depends only on the scene.
struct FeedPlan {
  InsertionDef def;
  MaterialId material = 0;
  std::vector<std::vector<ShapeId>> groups;
  std::vector<ShapeId> queue;
  Random rng{1};
};

struct Model {
  SceneDef scene;
  std::vector<geometry::Shape> shapes;
  std::map<std::string, MaterialId> materialIds;
  std::map<std::string, ShapeId> shapeIds;
  /// A population's members (name#k) under its name, or the shape itself.
  std::map<std::string, std::vector<ShapeId>> shapeGroups;
  std::vector<WallInfo> walls;
  /// After `walls` in the wall numbers; shared, since they never change.
  std::vector<std::shared_ptr<const MeshWallInfo>> meshWalls;
  std::size_t materialCount = 0;
  std::vector<ContactLaw> laws;  ///< materialCount^2, by (a, b)
  bool anyRollingLaw = false;
  std::vector<FeedPlan> feeds;
  double lengthScale = 1.0;  ///< smallest equivalent diameter (m)
  /// Shortest collision time (s): of the lightest pair, at the least mass a point of their
  /// surfaces presents (a cube's corner: about a quarter of its mass).
  double tcMin = 1.0;
  double dt = 0.0;           ///< time step (s)
  std::vector<std::string> warnings;
};

/// Compiles `scene`. Throws InputError, naming the file and the table or key at fault.
Model compileModel(const SceneDef& scene);

}  // namespace cdem
