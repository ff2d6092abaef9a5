#include "cdem/analysis/point_locator.h"

#include <algorithm>
#include <cmath>

namespace cdem::analysis {

PointLocator::PointLocator(const World& world) : world_(world) {
  const Particles& p = world.particles();
  for (std::size_t i = 0; i < p.size(); ++i) cell_ = std::max(cell_, 2 * p.boundingRadius[i]);
  if (!(cell_ > 0)) cell_ = 1;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 lo = p.position[i] - Vec3::Constant(p.boundingRadius[i]);
    const Vec3 hi = p.position[i] + Vec3::Constant(p.boundingRadius[i]);
    for (auto x = index(lo.x()); x <= index(hi.x()); ++x)
      for (auto y = index(lo.y()); y <= index(hi.y()); ++y)
        for (auto z = index(lo.z()); z <= index(hi.z()); ++z)
          cells_[key(x, y, z)].push_back(static_cast<ParticleId>(i));
  }
}

bool PointLocator::solid(const Vec3& point) const {
  const auto it = cells_.find(key(index(point.x()), index(point.y()), index(point.z())));
  if (it == cells_.end()) return false;
  const Particles& p = world_.particles();
  for (ParticleId i : it->second) {
    const Vec3 local = p.orientation[i].conjugate() * (point - p.position[i]);
    if (world_.shapes()[static_cast<std::size_t>(p.shape[i])].contains(local)) return true;
  }
  return false;
}

std::int64_t PointLocator::index(double x) const { return static_cast<std::int64_t>(std::floor(x / cell_)); }

std::int64_t PointLocator::key(std::int64_t x, std::int64_t y, std::int64_t z) {
  // 21 bits a coordinate: cells of a vessel of up to a million particle sizes a side.
  const auto m = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF; };
  return static_cast<std::int64_t>(m(x) << 42 | m(y) << 21 | m(z));
}

}  // namespace cdem::analysis
