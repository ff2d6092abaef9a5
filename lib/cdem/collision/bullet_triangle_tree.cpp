#include <BulletCollision/BroadphaseCollision/btDbvt.h>

#include <algorithm>

#include "cdem/collision/triangle_tree.h"

namespace cdem::collision {
namespace {

btVector3 toBullet(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }

/// Collects the ids of the leaves the query box meets.
struct Collector : btDbvt::ICollide {
  explicit Collector(std::vector<int>& out) : ids(out) {}
  void Process(const btDbvtNode* leaf) override { ids.push_back(leaf->dataAsInt); }
  std::vector<int>& ids;
};

}  // namespace

Aabb boxOf(const MeshWall& wall, int t) {
  const auto& c = wall.triangles[static_cast<std::size_t>(t)];
  Aabb box;
  box.lo = box.hi = wall.vertices[static_cast<std::size_t>(c[0])];
  for (int k = 1; k < 3; ++k) {
    const Vec3& v = wall.vertices[static_cast<std::size_t>(c[static_cast<std::size_t>(k)])];
    box.lo = box.lo.cwiseMin(v);
    box.hi = box.hi.cwiseMax(v);
  }
  return box;
}

// The tree alone (not btDbvtBroadphase): no margins, no prediction, only comparisons, so
// the answers do not depend on the scene's units.
struct TriangleTree::Impl {
  btDbvt tree;
};

TriangleTree::TriangleTree(const MeshWall& wall) : impl_(std::make_unique<Impl>()) {
  for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
    const Aabb box = boxOf(wall, static_cast<int>(t));
    btDbvtNode* leaf = impl_->tree.insert(btDbvtVolume::FromMM(toBullet(box.lo), toBullet(box.hi)), nullptr);
    leaf->dataAsInt = static_cast<int>(t);
  }
  impl_->tree.optimizeTopDown();
}

TriangleTree::~TriangleTree() = default;

void TriangleTree::query(const Aabb& box, std::vector<int>& out) const {
  out.clear();
  Collector collect(out);
  impl_->tree.collideTV(impl_->tree.m_root, btDbvtVolume::FromMM(toBullet(box.lo), toBullet(box.hi)), collect);
  std::sort(out.begin(), out.end());
}

}  // namespace cdem::collision
