// The dbvt broad phase against all pairs, over moving boxes.
#include <gtest/gtest.h>

#include <cmath>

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

// Boxes that change size (a rotating particle's box does), shrink inside their fat box and
// grow out of it, and some that jump far: the list must drop pairs whose fat boxes parted
// and find them again when they meet.
TEST(BroadPhase, MatchesAllPairsWhenBoxesResizeAndJump) {
  const int n = 300;
  collision::BroadPhase bp(1.0);
  Random rng(4);
  std::vector<Vec3> x(n);
  std::vector<double> phase(n);
  for (int i = 0; i < n; ++i) {
    x[i] = Vec3(rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10));
    phase[i] = rng.uniform(0, 6.28);
  }
  std::vector<collision::ParticlePair> pairs;
  std::int64_t totalPairs = 0;
  for (int step = 0; step < 80; ++step) {
    std::vector<collision::Aabb> boxes(n);
    for (int i = 0; i < n; ++i) {
      if (rng.uniform(0, 1) < 0.01) x[i] = Vec3(rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10));
      const double h = 0.4 + 0.3 * std::sin(phase[i] + 0.2 * step);
      boxes[i] = collision::Aabb{x[i] - Vec3(h, 0.5, 0.6 - 0.5 * h), x[i] + Vec3(h, 0.5, 0.6 - 0.5 * h)};
      bp.update(i, boxes[i], 0.1);
    }
    bp.pairs(pairs);
    std::vector<collision::ParticlePair> brute;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (boxes[a].overlaps(boxes[b])) brute.emplace_back(a, b);
    ASSERT_EQ(pairs, brute) << "step " << step;
    totalPairs += static_cast<std::int64_t>(pairs.size());
  }
  EXPECT_GT(totalPairs, 80 * 100);
}

}  // namespace
}  // namespace cdem
