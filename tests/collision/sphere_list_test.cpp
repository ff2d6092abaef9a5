// The spheres' neighbour list against all pairs, over moving spheres.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "cdem/collision/sphere_list.h"
#include "cdem/random.h"

namespace cdem {
namespace {

// Its brute-force twin: every pair whose gap is below the step's reach must be a candidate,
// the candidates sorted and each once, while the list is reused for most steps. Some spheres
// move fast and some jump, and the radii differ by a factor of three.
TEST(SphereList, HoldsEveryPairWithinReachWhileSpheresMove) {
  for (double L : {1.0, 1e-3}) {
    const int n = 500;
    Random rng(7);
    std::vector<Vec3> x(n), v(n);
    std::vector<double> r(n);
    for (int i = 0; i < n; ++i) {
      x[i] = L * Vec3(rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 30));
      v[i] = L * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * (i % 10 == 0 ? 5.0 : 1.0);
      r[i] = L * rng.uniform(0.2, 0.6);
    }
    // Twenty pairs closing head-on at the fastest speed, from gaps of one to three skins:
    // the case that a list kept too long would miss first.
    for (int k = 0; k < 20; ++k) {
      const int a = 2 * k, b = 2 * k + 1;
      const double gap = 0.1 * L * (1.0 + 0.1 * k);
      x[b] = x[a] + Vec3(r[a] + r[b] + gap, 0, 0);
      v[a] = L * Vec3(5, 0, 0);
      v[b] = -v[a];
    }
    const double skin = 0.1 * L, dt = 0.0005;
    collision::SphereList list;
    std::int64_t within = 0;
    const int steps = 300;
    for (int step = 0; step < steps; ++step) {
      double fastest = 0;
      for (int i = 0; i < n; ++i) fastest = std::max(fastest, v[i].norm());
      const double reach = fastest * dt;
      for (int i = 0; i < n; ++i) x[i] += dt * v[i];
      if (step == 150) x[3] = x[4] + Vec3(r[3] + r[4], 0, 0);  // a jump into contact
      list.update(x, r, skin, reach);
      const std::vector<collision::ParticlePair>& pairs = list.pairs();
      ASSERT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
      ASSERT_TRUE(std::adjacent_find(pairs.begin(), pairs.end()) == pairs.end());
      for (const auto& p : pairs) ASSERT_LT(p.first, p.second);
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) {
          const double gap = (x[a] - x[b]).norm() - r[a] - r[b];
          if (gap >= reach) continue;
          ++within;
          ASSERT_TRUE(std::binary_search(pairs.begin(), pairs.end(), collision::ParticlePair(a, b)))
              << "pair " << a << "-" << b << " at gap " << gap << ", step " << step << ", scale " << L;
        }
    }
    EXPECT_GT(within, steps * 20);  // the sample has real contacts
    // The skin is 23 steps of the fastest sphere's travel: a list lasts about ten.
    EXPECT_LT(list.rebuilds(), steps / 5);
    EXPECT_GT(list.rebuilds(), 2);
  }
}

// A sphere far from the rest must not blow up the grid, and a NaN must not crash it.
TEST(SphereList, SparseAndNonFinitePositionsAreHandled) {
  std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(0.9, 0, 0), Vec3(1e9, 0, 0), Vec3(5, 5, 5)};
  std::vector<double> r{0.5, 0.5, 0.5, 0.5};
  collision::SphereList list;
  list.update(x, r, 0.1, 0.0);
  EXPECT_EQ(list.pairs(), (std::vector<collision::ParticlePair>{{0, 1}}));
  x[3] = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  list.update(x, r, 0.1, 0.0);
  EXPECT_EQ(list.pairs(), (std::vector<collision::ParticlePair>{{0, 1}}));
}

}  // namespace
}  // namespace cdem
