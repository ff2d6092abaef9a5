// The dbvt broad phase against all pairs, over moving boxes.
#include <gtest/gtest.h>

#include "cdem/collision/broad_phase.h"
#include "cdem/random.h"

namespace cdem {
namespace {

TEST(BroadPhase, MatchesAllPairsWhileBoxesMove) {
  for (double L : {1.0, 1e-3}) {
    const int n = 400;
    collision::BroadPhase bp(L);
    Random rng(21);
    std::vector<Vec3> x(n), v(n);
    std::vector<double> h(n);
    for (int i = 0; i < n; ++i) {
      x[i] = L * Vec3(rng.uniform(0, 12), rng.uniform(0, 12), rng.uniform(0, 12));
      v[i] = L * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      h[i] = L * rng.uniform(0.3, 0.7);
    }
    std::vector<collision::ParticlePair> pairs;
    std::int64_t totalPairs = 0;
    for (int step = 0; step < 60; ++step) {
      std::vector<collision::Aabb> boxes(n);
      for (int i = 0; i < n; ++i) {
        x[i] += 0.01 * v[i];
        boxes[i] = collision::Aabb{x[i] - Vec3::Constant(h[i]), x[i] + Vec3::Constant(h[i])};
        bp.update(i, boxes[i], 0.1 * L);
      }
      bp.pairs(pairs);
      std::vector<collision::ParticlePair> brute;
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
          if (boxes[a].overlaps(boxes[b])) brute.emplace_back(a, b);
      ASSERT_EQ(pairs, brute) << "step " << step << " scale " << L;
      totalPairs += static_cast<std::int64_t>(pairs.size());
    }
    EXPECT_GT(totalPairs, 60 * 50);  // the sample has real overlaps
    // The skin means far fewer tree updates than box moves.
    EXPECT_LT(bp.proxyUpdates(), 60 * n / 3);
  }
}

}  // namespace
}  // namespace cdem
