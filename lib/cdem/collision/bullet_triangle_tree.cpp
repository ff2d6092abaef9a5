#include <BulletCollision/BroadphaseCollision/btDbvt.h>

#include <algorithm>
#include <limits>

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

std::pair<int, double> TriangleTree::nearest(const Vec3& x, const std::function<double(int)>& squaredDistance,
                                             double within) const {
  int best = -1;
  double bestSquared = within * within;
  const btDbvtNode* root = impl_->tree.m_root;
  if (root == nullptr) return {best, bestSquared};
  auto boxSquared = [&](const btDbvtNode* n) {
    const btVector3 &lo = n->volume.Mins(), &hi = n->volume.Maxs();
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double gap = std::max({lo[k] - x(k), 0.0, x(k) - hi[k]});
      sum += gap * gap;
    }
    return sum;
  };
  thread_local std::vector<std::pair<double, const btDbvtNode*>> stack;
  stack.assign(1, {boxSquared(root), root});
  while (!stack.empty()) {
    const auto [bound, node] = stack.back();
    stack.pop_back();
    if (bound >= bestSquared) continue;
    if (node->isleaf()) {
      const int t = node->dataAsInt;
      const double d = squaredDistance(t);
      if (d < bestSquared) {
        best = t;
        bestSquared = d;
      }
      continue;
    }
    const double b0 = boxSquared(node->childs[0]), b1 = boxSquared(node->childs[1]);
    const bool first = b0 <= b1;  // the nearer child is opened first: pushed last
    stack.emplace_back(first ? b1 : b0, node->childs[first ? 1 : 0]);
    stack.emplace_back(first ? b0 : b1, node->childs[first ? 0 : 1]);
  }
  return {best, bestSquared};
}

}  // namespace cdem::collision
