#include "cdem/geometry/triangle_hull.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "cdem/geometry/exact_orient.h"

namespace cdem::geometry::detail {

double TriangleHull::distance(const Triangle& t, int i) const { return t.normal.dot(p_[i]) - t.offset; }
bool TriangleHull::sees(const Triangle& t, int i) const {
  return orient(p_[t.v[0]], p_[t.v[1]], p_[t.v[2]], p_[i]) > 0;
}

int TriangleHull::addTriangle(int a, int b, int c) {
  Triangle t;
  t.v = {a, b, c};
  t.nb = {-1, -1, -1};
  const Vec3 n = (p_[b] - p_[a]).cross(p_[c] - p_[a]);
  const double len = n.norm();
  t.normal = len > 0.0 ? Vec3(n / len) : Vec3::Zero();
  t.offset = t.normal.dot(p_[a]);
  tris_.push_back(std::move(t));
  visibleMark_.push_back(0);
  markStamp_.push_back(0);
  return static_cast<int>(tris_.size()) - 1;
}

void TriangleHull::assign(int i, const std::vector<int>& candidates) {
  int best = -1;
  double bestDist = -std::numeric_limits<double>::infinity();
  for (int t : candidates) {
    if (!sees(tris_[t], i)) continue;
    const double d = distance(tris_[t], i);
    if (best < 0 || d > bestDist) {
      best = t;
      bestDist = d;
    }
  }
  if (best >= 0) tris_[best].outside.push_back(i);
}

// The initial simplex from well-separated points, with its fourth point below the first
// three; the tolerance tests reject point sets that are collinear or coplanar to within
// eps (relative to their extent).
std::array<int, 4> TriangleHull::initialSimplex(double eps) const {
  const int n = static_cast<int>(p_.size());
  std::array<int, 6> extremes{0, 0, 0, 0, 0, 0};
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      if (p_[i][k] < p_[extremes[2 * k]][k]) extremes[2 * k] = i;
      if (p_[i][k] > p_[extremes[2 * k + 1]][k]) extremes[2 * k + 1] = i;
    }
  int i0 = extremes[0], i1 = extremes[1];
  double best = -1.0;
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b) {
      const double d = (p_[extremes[a]] - p_[extremes[b]]).squaredNorm();
      if (d > best) {
        best = d;
        i0 = extremes[a];
        i1 = extremes[b];
      }
    }
  // The point farthest by `distance`, which must exceed eps: else the set is `degenerate`.
  auto farthest = [&](auto distance, const char* degenerate) {
    int index = -1;
    double far = -1.0;
    for (int i = 0; i < n; ++i) {
      const double d = distance(p_[i] - p_[i0]);
      if (d > far) {
        far = d;
        index = i;
      }
    }
    if (far <= eps)
      throw Error(std::string("convex hull: degenerate point set, all points ") + degenerate +
                  " (need at least 4 non-coplanar points)");
    return index;
  };
  const Vec3 axis = (p_[i1] - p_[i0]).normalized();
  int i2 = farthest([&](const Vec3& r) { return (r - r.dot(axis) * axis).norm(); }, "collinear");
  const Vec3 planeNormal = (p_[i1] - p_[i0]).cross(p_[i2] - p_[i0]).normalized();
  const int i3 = farthest([&](const Vec3& r) { return std::abs(planeNormal.dot(r)); }, "coplanar");
  if (orient(p_[i0], p_[i1], p_[i2], p_[i3]) > 0) std::swap(i1, i2);
  return {i0, i1, i2, i3};
}

// The simplex's four triangles and their neighbours; every other point goes to one it sees.
void TriangleHull::startFrom(const std::array<int, 4>& v) {
  const auto [i0, i1, i2, i3] = v;
  const std::array<std::array<int, 3>, 4> simplex{{{i0, i1, i2}, {i0, i3, i1}, {i1, i3, i2}, {i2, i3, i0}}};
  std::map<std::pair<int, int>, std::pair<int, int>> edgeOwner;
  for (const auto& f : simplex) {
    const int t = addTriangle(f[0], f[1], f[2]);
    for (int k = 0; k < 3; ++k) edgeOwner[{f[k], f[(k + 1) % 3]}] = {t, k};
  }
  for (int t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k) tris_[t].nb[k] = edgeOwner.at({tris_[t].v[(k + 1) % 3], tris_[t].v[k]}).first;
  const std::vector<int> all{0, 1, 2, 3};
  for (int i = 0; i < static_cast<int>(p_.size()); ++i)
    if (i != i0 && i != i1 && i != i2 && i != i3) assign(i, all);
}

// The outside point of triangle f farthest from its plane (the lowest index of equals).
int TriangleHull::apexOf(int f) const {
  int apex = -1;
  double far = -std::numeric_limits<double>::infinity();
  for (int i : tris_[f].outside) {
    const double d = distance(tris_[f], i);
    if (d > far || (d == far && i < apex)) {
      far = d;
      apex = i;
    }
  }
  return apex;
}

int& TriangleHull::mark(int t) {
  if (markStamp_[t] != stamp_) {
    markStamp_[t] = stamp_;
    visibleMark_[t] = 0;
  }
  return visibleMark_[t];
}

// The triangles the apex sees: a connected region around f (exact signs make it a disc).
// Marks them 1, and their neighbours that it does not see 2.
std::vector<int> TriangleHull::visibleFrom(int f, int apex) {
  ++stamp_;
  std::vector<int> visible{f};
  mark(f) = 1;
  for (std::size_t s = 0; s < visible.size(); ++s) {
    const Triangle& t = tris_[visible[s]];
    for (int k = 0; k < 3; ++k) {
      int& m = mark(t.nb[k]);
      if (m != 0) continue;
      if (sees(tris_[t.nb[k]], apex)) {
        m = 1;
        visible.push_back(t.nb[k]);
      } else {
        m = 2;
      }
    }
  }
  return visible;
}

// The horizon of the visible region, each edge turned into a new triangle with the apex,
// linked to the old triangle beyond it and to its two new neighbours.
std::vector<int> TriangleHull::coneToApex(const std::vector<int>& visible, int apex) {
  struct HorizonEdge {
    int a, b, outer;
  };
  std::vector<HorizonEdge> horizon;
  for (int t : visible)
    for (int k = 0; k < 3; ++k)
      if (mark(tris_[t].nb[k]) == 2) horizon.push_back({tris_[t].v[k], tris_[t].v[(k + 1) % 3], tris_[t].nb[k]});
  startOf_.resize(p_.size(), -1);
  endOf_.resize(p_.size(), -1);
  std::vector<int> created;
  created.reserve(horizon.size());
  for (const HorizonEdge& h : horizon) {
    // Exact predicates make the visible region a disc, whose boundary is one simple loop.
    if (startOf_[h.a] >= 0 || endOf_[h.b] >= 0) throw std::logic_error("convex hull: the horizon is not a simple loop");
    const int t = addTriangle(h.a, h.b, apex);
    tris_[t].nb[0] = h.outer;
    Triangle& outer = tris_[h.outer];
    for (int k = 0; k < 3; ++k)
      if (outer.v[k] == h.b && outer.v[(k + 1) % 3] == h.a) outer.nb[k] = t;
    startOf_[h.a] = t;
    endOf_[h.b] = t;
    created.push_back(t);
  }
  for (int t : created) {
    Triangle& tri = tris_[t];
    tri.nb[1] = startOf_[tri.v[1]];
    tri.nb[2] = endOf_[tri.v[0]];
    if (tri.nb[1] < 0 || tri.nb[2] < 0) throw std::logic_error("convex hull: the horizon is not closed");
  }
  for (const HorizonEdge& h : horizon) {
    startOf_[h.a] = -1;
    endOf_[h.b] = -1;
  }
  return created;
}

// Quickhull: from the simplex, each triangle with points outside takes its farthest as the
// apex of a cone over the horizon of what that point sees.
void TriangleHull::build(double eps) {
  startFrom(initialSimplex(eps));
  std::deque<int> queue{0, 1, 2, 3};
  while (!queue.empty()) {
    const int f = queue.front();
    queue.pop_front();
    if (!tris_[f].alive || tris_[f].outside.empty()) continue;
    const int apex = apexOf(f);
    const std::vector<int> visible = visibleFrom(f, apex);
    const std::vector<int> created = coneToApex(visible, apex);
    // Quickhull reassignment: a point that was outside a visible triangle and now sees
    // no new triangle is inside the new hull. (The open segment from it to an interior
    // point of that triangle lies strictly above the triangle's plane, hence outside the
    // old hull; where it enters the new hull it must therefore cross a new triangle.)
    for (int t : visible) {
      tris_[t].alive = false;
      std::vector<int> pts;
      pts.swap(tris_[t].outside);
      for (int i : pts)
        if (i != apex) assign(i, created);
    }
    for (int t : created)
      if (!tris_[t].outside.empty()) queue.push_back(t);
  }
}

}  // namespace cdem::geometry::detail
