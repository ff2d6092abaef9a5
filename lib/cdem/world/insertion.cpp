#include "cdem/world/insertion.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "cdem/random.h"

namespace cdem {

namespace {

std::vector<int> exactCounts(int total, const std::vector<double>& fractions) {
  const double sum = std::accumulate(fractions.begin(), fractions.end(), 0.0);
  std::vector<int> counts(fractions.size());
  std::vector<std::pair<double, std::size_t>> remainders;
  int assigned = 0;
  for (std::size_t k = 0; k < fractions.size(); ++k) {
    const double want = total * fractions[k] / sum;
    counts[k] = static_cast<int>(std::floor(want));
    assigned += counts[k];
    remainders.emplace_back(want - counts[k], k);
  }
  // Largest remainders first; ties to the earlier shape, so the result is reproducible.
  std::stable_sort(remainders.begin(), remainders.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  for (std::size_t k = 0; assigned < total; ++k, ++assigned) ++counts[remainders[k].second];
  return counts;
}

/// Uniform grid over bounding spheres, cell = largest diameter, for O(1) overlap queries.
class SphereGrid {
 public:
  explicit SphereGrid(double cell) : cell_(cell) {}
  void add(const Vec3& c, double r) {
    spheres_.emplace_back(c, r);
    cells_[key(cellOf(c))].push_back(spheres_.size() - 1);
  }
  bool overlaps(const Vec3& c, double r) const {
    const Eigen::Vector3i k = cellOf(c);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key(k + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::size_t s : it->second) {
            const double reach = r + spheres_[s].second;
            if ((spheres_[s].first - c).squaredNorm() < reach * reach) return true;
          }
        }
    return false;
  }

 private:
  Eigen::Vector3i cellOf(const Vec3& c) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(c.x() / cell_)),
                           static_cast<int>(std::floor(c.y() / cell_)),
                           static_cast<int>(std::floor(c.z() / cell_)));
  }
  static std::int64_t key(const Eigen::Vector3i& k) {
    return (static_cast<std::int64_t>(k.x() & 0x1FFFFF) << 42) |
           (static_cast<std::int64_t>(k.y() & 0x1FFFFF) << 21) | (k.z() & 0x1FFFFF);
  }
  double cell_;
  std::vector<std::pair<Vec3, double>> spheres_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

std::vector<ShapeId> insertionOrder(const InsertionDef& def,
                                    const std::vector<std::vector<ShapeId>>& groups, Random& rng) {
  std::vector<double> fractions;
  for (const ShapeFraction& f : def.shapes) fractions.push_back(f.fraction);
  const std::vector<int> counts = exactCounts(def.count, fractions);
  std::vector<ShapeId> order;  // one shape per particle
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const auto n = static_cast<int>(groups[k].size());
    for (int j = 0; j < n; ++j)
      order.insert(order.end(), static_cast<std::size_t>(counts[k] / n + (j < counts[k] % n ? 1 : 0)),
                   groups[k][static_cast<std::size_t>(j)]);
  }
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  return order;
}

std::vector<Placement> placeBatch(const InsertionDef& def, std::vector<ShapeId>& order,
                                  const std::vector<double>& radius,
                                  const std::vector<std::string>& names, Random& rng,
                                  std::vector<std::pair<Vec3, double>>& existing, bool partial) {
  // Largest first: a large particle finds no room once many small ones are placed (its
  // excluded volume around each grows with the sum of the radii). Positions stay uniform.
  std::stable_sort(order.begin(), order.end(),
                   [&](ShapeId x, ShapeId y) { return radius[x] > radius[y]; });

  double rMax = 0;
  for (ShapeId id : order) rMax = std::max(rMax, radius[id]);
  for (const auto& e : existing) rMax = std::max(rMax, e.second);
  SphereGrid grid(std::max(2 * rMax, 1e-12));
  for (const auto& e : existing) grid.add(e.first, e.second);

  std::vector<Placement> out;
  out.reserve(order.size());
  std::vector<ShapeId> waiting;  // partial: found no place this time
  constexpr int kAttempts = 2000;
  for (ShapeId shape : order) {
    const double r = radius[shape];
    const double rhoMax = def.regionRadius - r;
    const double z0 = def.regionZMin + r, z1 = def.regionZMax - r;
    if (rhoMax < 0 || z1 < z0)
      throw Error("a particle of bounding radius " + std::to_string(r) +
                  " m does not fit in the region (radius " + std::to_string(def.regionRadius) +
                  " m, height " + std::to_string(def.regionZMax - def.regionZMin) + " m)");
    bool placed = false;
    for (int attempt = 0; attempt < kAttempts && !placed; ++attempt) {
      // Uniform over the disc: radius from the square root of a uniform number.
      const double rho = rhoMax * std::sqrt(rng.uniform());
      const double phi = rng.uniform(0, 2 * kPi);
      const Vec3 c(rho * std::cos(phi), rho * std::sin(phi), rng.uniform(z0, z1));
      if (grid.overlaps(c, r)) continue;
      grid.add(c, r);
      existing.emplace_back(c, r);
      const Quat q = def.randomOrientation ? rng.rotation() : Quat::Identity();
      out.push_back(Placement{shape, c, q});
      placed = true;
    }
    // A particle that finds no room waits for the next placement, but the smaller ones
    // behind it may still fit: stopping at the first would let shapes with large bounding
    // spheres trickle in.
    if (!placed && partial) {
      waiting.push_back(shape);
      continue;
    }
    if (!placed)
      throw Error("placed only " + std::to_string(out.size()) + " of " +
                  std::to_string(order.size()) + " particles without overlap (the next, '" +
                  names[shape] + "', found no free place in " + std::to_string(kAttempts) +
                  " tries); make the region taller or wider, or the count smaller");
  }
  // Placed first, in placement order, then the waiting ones: the caller counts the first
  // out.size() of `order` as placed.
  if (partial) {
    order.clear();
    for (const Placement& p : out) order.push_back(p.shape);
    order.insert(order.end(), waiting.begin(), waiting.end());
  }
  return out;
}

}  // namespace cdem
