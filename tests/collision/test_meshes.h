#pragma once
// What the mesh-wall tests share: tessellated floors, the unit cube's faces, random turns.
#include <array>
#include <random>
#include <vector>

#include "cdem/collision/mesh_wall.h"

namespace cdem::collision::testing {

/// The square [0, L]^2 in z = 0, an n x n grid of vertices, each cell cut along a diagonal
/// chosen at random: facing +z.
inline MeshWall grid(int n, double L, unsigned seed, double jitter = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> v;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const bool inner = i > 0 && j > 0 && i < n - 1 && j < n - 1;
      // Inner vertices move in the plane (irregular triangles, none turned over), and off it
      // by up to `jitter`.
      const double h = L / (n - 1);
      v.emplace_back(h * (i + (inner ? 0.15 * u(rng) : 0.0)), h * (j + (inner ? 0.15 * u(rng) : 0.0)),
                     inner ? jitter * u(rng) : 0.0);
    }
  std::vector<std::array<int, 3>> t;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      if (rng() % 2) {
        t.push_back({a, b, c});
        t.push_back({a, c, d});
      } else {
        t.push_back({a, b, d});
        t.push_back({b, c, d});
      }
    }
  return buildMeshWall(std::move(v), std::move(t));
}

/// The unit cube's faces as two triangles each, facing outward (or inward: a closed vessel).
inline MeshWall cube(bool inward, bool lid = true) {
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  // Counter-clockwise seen from outside: -z, +z, -y, +y, -x, +x.
  const std::array<std::array<int, 4>, 6> faces = {{{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  std::vector<std::array<int, 3>> t;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (!lid && f == 1) continue;
    const auto& q = faces[f];
    std::array<int, 3> a = {q[0], q[1], q[2]}, b = {q[0], q[2], q[3]};
    if (inward) {
      std::swap(a[1], a[2]);
      std::swap(b[1], b[2]);
    }
    t.push_back(a);
    t.push_back(b);
  }
  return buildMeshWall(std::move(v), std::move(t));
}

/// An orientation drawn uniformly.
inline Quat randomTurn(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
}

}  // namespace cdem::collision::testing
