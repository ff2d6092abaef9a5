#pragma once
// Which triangles of a mesh wall lie near a body: the walls' broad phase.
#include <functional>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "cdem/collision/broad_phase.h"
#include "cdem/collision/mesh_wall.h"

namespace cdem::collision {

/// A fixed wall's triangles in Bullet's AABB tree (btDbvt), built once. Answers are sorted
/// by triangle id, so that the tree's shape never shows in what a caller does with them.
class TriangleTree {
 public:
  explicit TriangleTree(const MeshWall& wall);
  ~TriangleTree();
  TriangleTree(const TriangleTree&) = delete;
  TriangleTree& operator=(const TriangleTree&) = delete;

  /// The triangles whose boxes meet `box` (m, edges included), ascending, into `out`
  /// (cleared first). Reads the tree only: any number of threads may ask at once.
  void query(const Aabb& box, std::vector<int>& out) const;
  /// A triangle of least `squaredDistance(t)` (m^2) from x among those nearer than `within`
  /// (m), and that distance; -1 and within^2 when none is. Boxes are opened nearest first and
  /// only while they could hold a strictly nearer triangle: of several at the same distance
  /// (the fan of triangles around a vertex) the first found is kept, not all opened.
  std::pair<int, double> nearest(const Vec3& x, const std::function<double(int)>& squaredDistance,
                                 double within = std::numeric_limits<double>::infinity()) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The box of triangle t (m).
Aabb boxOf(const MeshWall& wall, int t);

}  // namespace cdem::collision
