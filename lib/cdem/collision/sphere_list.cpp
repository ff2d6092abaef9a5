#include "cdem/collision/sphere_list.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cdem::collision {

void SphereList::update(const std::vector<Vec3>& x, const std::vector<double>& r, double skin,
                        double reach) {
  if (stale(x, skin, reach)) rebuild(x, r, skin);
}

bool SphereList::stale(const std::vector<Vec3>& x, double skin, double reach) const {
  if (anchor_.size() != x.size() || skin != skin_) return true;
  // A pair left out had a gap of at least `skin`; each of its spheres has since moved at most
  // the largest displacement, so its gap is still at least reach while that is below half
  // of (skin - reach).
  const double allowed = 0.5 * (skin - reach);
  if (!(allowed > 0)) return true;
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, (x[i] - anchor_[i]).squaredNorm());
  // NaN fails the test, and a rebuild then leaves the NaN to the world's state check.
  return !(worst <= allowed * allowed);
}

void SphereList::rebuild(const std::vector<Vec3>& x, const std::vector<double>& r, double skin) {
  ++rebuilds_;
  anchor_ = x;
  skin_ = skin;
  list_.clear();
  const std::size_t n = x.size();
  if (n < 2) return;
  // Cells no smaller than the widest pair the list can hold, so that its pairs lie in
  // neighbouring cells; larger when the particles are spread thin, so that the grid stays
  // within a few cells per particle.
  double rMax = 0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    rMax = std::max(rMax, r[i]);
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
  }
  double cell = std::max(2 * rMax + skin, 1e-300);
  const double maxCells = 4.0 * static_cast<double>(n) + 64.0;
  std::int64_t dims[3];
  for (;;) {
    double cells = 1;
    for (int k = 0; k < 3; ++k) {
      const double span = hi[k] - lo[k];
      const double d = std::isfinite(span) ? std::floor(span / cell) + 1 : 1;
      dims[k] = static_cast<std::int64_t>(std::min(d, 1e6));
      cells *= static_cast<double>(dims[k]);
    }
    if (cells <= maxCells) break;
    cell *= std::cbrt(cells / maxCells) * 1.01;
  }
  const auto coordinate = [&](const Vec3& p, int k) {
    const double c = std::floor((p[k] - lo[k]) / cell);
    // A non-finite position lands in cell 0; the world's state check reports it.
    if (!(c >= 0)) return std::int64_t{0};
    return std::min(static_cast<std::int64_t>(std::min(c, 1e12)), dims[k] - 1);
  };
  const std::int64_t cellCount = dims[0] * dims[1] * dims[2];
  cellOf_.resize(n);
  cellStart_.assign(static_cast<std::size_t>(cellCount) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t c = (coordinate(x[i], 2) * dims[1] + coordinate(x[i], 1)) * dims[0] + coordinate(x[i], 0);
    cellOf_[i] = c;
    ++cellStart_[static_cast<std::size_t>(c) + 1];
  }
  for (std::int64_t c = 0; c < cellCount; ++c)
    cellStart_[static_cast<std::size_t>(c) + 1] += cellStart_[static_cast<std::size_t>(c)];
  // Particles by cell, in id order within each cell (a counting sort).
  byCell_.resize(n);
  {
    std::vector<std::int32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      byCell_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cellOf_[i])]++)] = static_cast<ParticleId>(i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t c = cellOf_[i];
    const std::int64_t cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, dims[2] - 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, dims[1] - 1); ++y)
        for (std::int64_t xc = std::max<std::int64_t>(cx - 1, 0); xc <= std::min(cx + 1, dims[0] - 1); ++xc) {
          const auto k = static_cast<std::size_t>((z * dims[1] + y) * dims[0] + xc);
          for (std::int32_t s = cellStart_[k]; s < cellStart_[k + 1]; ++s) {
            const ParticleId j = byCell_[static_cast<std::size_t>(s)];
            if (j <= static_cast<ParticleId>(i)) continue;
            const double far = r[i] + r[static_cast<std::size_t>(j)] + skin;
            if ((x[static_cast<std::size_t>(j)] - x[i]).squaredNorm() < far * far)
              list_.emplace_back(static_cast<ParticleId>(i), j);
          }
        }
  }
  std::sort(list_.begin(), list_.end());
}

}  // namespace cdem::collision
