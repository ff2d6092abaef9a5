#pragma once
// The incremental triangle hull of a point set, with exact visibility (exact_orient.h):
// always a valid convex polytope of triangles, which face merging then turns into faces.
#include <array>
#include <vector>

#include "cdem/common.h"

namespace cdem::geometry::detail {

struct Triangle {
  std::array<int, 3> v{};   // counter-clockwise seen from outside
  std::array<int, 3> nb{};  // nb[k] lies across the edge v[k] -> v[(k + 1) % 3]
  Vec3 normal = Vec3::Zero();
  double offset = 0.0;
  std::vector<int> outside;
  bool alive = true;
};

class TriangleHull {
 public:
  TriangleHull(const std::vector<Vec3>& points, double eps) : p_(points) { build(eps); }
  const std::vector<Triangle>& triangles() const { return tris_; }

 private:
  double distance(const Triangle& t, int i) const;
  bool sees(const Triangle& t, int i) const;
  int addTriangle(int a, int b, int c);
  // Gives point i to the listed triangle it sees from farthest away; drops it otherwise
  // (it is then inside or on the hull, see the Quickhull argument in build()).
  void assign(int i, const std::vector<int>& candidates);
  void build(double eps);
  std::array<int, 4> initialSimplex(double eps) const;
  void startFrom(const std::array<int, 4>& simplex);
  int apexOf(int f) const;
  int& mark(int t);
  std::vector<int> visibleFrom(int f, int apex);
  std::vector<int> coneToApex(const std::vector<int>& visible, int apex);

  const std::vector<Vec3>& p_;
  std::vector<Triangle> tris_;
  // Scratch of the build: per triangle (grown by addTriangle), its mark (0 unknown, 1
  // visible, 2 not) at the pass `stamp_`; per point, the new triangle whose horizon edge
  // starts and ends there.
  std::vector<int> visibleMark_, markStamp_;
  int stamp_ = 0;
  std::vector<int> startOf_, endOf_;
};

}  // namespace cdem::geometry::detail
