// The walls' broad phase against its brute-force twin: the triangles whose boxes meet a
// box, for boxes of every size over a bumpy floor of 968 triangles, and the same answers
// from several threads at once.
#include <gtest/gtest.h>

#include <random>
#include <thread>
#include <vector>

#include "cdem/collision/triangle_tree.h"
#include "test_meshes.h"

namespace cdem::collision {
namespace {

std::vector<int> bruteForce(const MeshWall& wall, const Aabb& box) {
  std::vector<int> out;
  for (std::size_t t = 0; t < wall.triangles.size(); ++t)
    if (boxOf(wall, static_cast<int>(t)).overlaps(box)) out.push_back(static_cast<int>(t));
  return out;
}

std::vector<Aabb> queries(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> at(-0.01, 0.11), size(0.0, 0.02), z(-0.002, 0.002);
  std::vector<Aabb> boxes;
  for (int k = 0; k < n; ++k) {
    Aabb b;
    b.lo = Vec3(at(rng), at(rng), z(rng));
    b.hi = b.lo + Vec3(size(rng), size(rng), 0.5 * size(rng));
    boxes.push_back(b);
  }
  return boxes;
}

TEST(TriangleTree, FindsWhatBruteForceFindsInTriangleOrder) {
  const MeshWall floor = testing::grid(23, 0.1, 4u, 1e-3);  // 968 triangles, bumps of 0.1 mm
  const TriangleTree tree(floor);
  std::vector<int> found;
  std::size_t hits = 0;
  for (const Aabb& box : queries(9u, 2000)) {
    tree.query(box, found);
    EXPECT_EQ(found, bruteForce(floor, box));
    hits += found.size();
  }
  EXPECT_GT(hits, 2000u) << "the boxes should mostly meet triangles";
  // A box touching a triangle's box only at its edge still counts (a particle resting on it).
  const Aabb t0 = boxOf(floor, 0);
  Aabb touching;
  touching.lo = Vec3(t0.hi.x(), t0.lo.y(), t0.lo.z());
  touching.hi = touching.lo + Vec3(0.001, 0.001, 0.001);
  tree.query(touching, found);
  EXPECT_EQ(found, bruteForce(floor, touching));
  EXPECT_TRUE(std::binary_search(found.begin(), found.end(), 0));
}

TEST(TriangleTree, ThreadsAskingAtOnceGetTheSameAnswers) {
  const MeshWall floor = testing::grid(23, 0.1, 4u, 1e-3);
  const TriangleTree tree(floor);
  const std::vector<Aabb> boxes = queries(3u, 500);
  std::vector<std::vector<int>> expected(boxes.size());
  for (std::size_t k = 0; k < boxes.size(); ++k) expected[k] = bruteForce(floor, boxes[k]);
  std::vector<int> wrong(4, 0);
  std::vector<std::thread> threads;
  for (int w = 0; w < 4; ++w)
    threads.emplace_back([&, w] {
      std::vector<int> found;
      for (int round = 0; round < 5; ++round)
        for (std::size_t k = 0; k < boxes.size(); ++k) {
          tree.query(boxes[k], found);
          wrong[static_cast<std::size_t>(w)] += found != expected[k];
        }
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(wrong, std::vector<int>(4, 0));
}

}  // namespace
}  // namespace cdem::collision
