#pragma once
// Which particle, if any, holds a point: the packing analysis's exact membership test.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "cdem/world/world.h"

namespace cdem::analysis {

/// A uniform grid of cells, each listing the particles whose bounding boxes meet it; a
/// point is tested exactly against the rounded bodies of its cell. Read-only once built.
class PointLocator {
 public:
  explicit PointLocator(const World& world);
  bool solid(const Vec3& point) const;

 private:
  std::int64_t index(double x) const;
  static std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z);
  const World& world_;
  double cell_ = 0;
  std::unordered_map<std::int64_t, std::vector<ParticleId>> cells_;
};

}  // namespace cdem::analysis
