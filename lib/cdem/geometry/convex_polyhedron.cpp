#include "cdem/geometry/convex_polyhedron.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

namespace cdem::geometry {
namespace {

std::string num(double x) { return formatNumber(x, 6); }

// ---------------------------------------------------------------------------------------
// Exact orientation predicate.
//
// The triangle hull below decides visibility with the exact sign of
//   orient(a, b, c, d) = ((b - a) x (c - a)) . (d - a).
// With exact signs the incremental hull is always a valid convex polytope (every visible
// region is a topological disc and no degenerate triangle is ever created), whatever the
// coplanarity of the input; tolerances are applied only afterwards, when coplanar triangles
// are merged into faces. Exact signs come from floating-point expansions (J. R. Shewchuk,
// "Adaptive precision floating-point arithmetic and fast robust geometric predicates",
// Discrete Comput. Geom. 18, 1997): a number is held as a sum of doubles with
// non-overlapping bit ranges, kept in increasing order of magnitude. The exact path runs
// only when a forward error bound cannot certify the plain double result.

using Expansion = std::vector<double>;

// x + y == a + b exactly (Knuth's branch-free two-sum, round-to-nearest).
void twoSum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bVirtual = x - a;
  const double aVirtual = x - bVirtual;
  y = (a - aVirtual) + (b - bVirtual);
}

// x + y == a * b exactly; the fused multiply-add gives the rounding error of the product.
void twoProduct(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

// e + b for a non-overlapping expansion e sorted by increasing magnitude; the result has
// the same properties (zero components are dropped, which preserves them).
Expansion grow(const Expansion& e, double b) {
  Expansion h;
  h.reserve(e.size() + 1);
  double q = b;
  for (double ei : e) {
    double x = 0.0, y = 0.0;
    twoSum(q, ei, x, y);
    if (y != 0.0) h.push_back(y);
    q = x;
  }
  if (q != 0.0) h.push_back(q);
  return h;
}

Expansion add(const Expansion& e, const Expansion& f) {
  Expansion h = e;
  for (double fi : f) h = grow(h, fi);
  return h;
}

Expansion negate(Expansion e) {
  for (double& x : e) x = -x;
  return e;
}

// e * b, with the same invariants as grow().
Expansion scale(const Expansion& e, double b) {
  Expansion h;
  if (e.empty() || b == 0.0) return h;
  h.reserve(2 * e.size());
  double q = 0.0, low = 0.0;
  twoProduct(e[0], b, q, low);
  if (low != 0.0) h.push_back(low);
  for (std::size_t i = 1; i < e.size(); ++i) {
    double big = 0.0, small = 0.0;
    twoProduct(e[i], b, big, small);
    double s = 0.0, y = 0.0;
    twoSum(q, small, s, y);
    if (y != 0.0) h.push_back(y);
    twoSum(big, s, q, y);
    if (y != 0.0) h.push_back(y);
  }
  if (q != 0.0) h.push_back(q);
  return h;
}

Expansion multiply(const Expansion& e, const Expansion& f) {
  Expansion h;
  for (double fi : f) h = add(h, scale(e, fi));
  return h;
}

Expansion difference(double a, double b) {
  double x = 0.0, y = 0.0;
  twoSum(a, -b, x, y);
  Expansion e;
  if (y != 0.0) e.push_back(y);
  if (x != 0.0) e.push_back(x);
  return e;
}

// For a non-overlapping expansion the largest component exceeds the sum of all the others
// in magnitude, so it alone fixes the sign.
int sign(const Expansion& e) {
  double best = 0.0;
  for (double x : e)
    if (std::abs(x) > std::abs(best)) best = x;
  return (best > 0.0) - (best < 0.0);
}

int orientExact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Expansion ux = difference(b.x(), a.x()), uy = difference(b.y(), a.y()),
                  uz = difference(b.z(), a.z());
  const Expansion vx = difference(c.x(), a.x()), vy = difference(c.y(), a.y()),
                  vz = difference(c.z(), a.z());
  const Expansion wx = difference(d.x(), a.x()), wy = difference(d.y(), a.y()),
                  wz = difference(d.z(), a.z());
  const Expansion cx = add(multiply(vy, wz), negate(multiply(vz, wy)));
  const Expansion cy = add(multiply(vz, wx), negate(multiply(vx, wz)));
  const Expansion cz = add(multiply(vx, wy), negate(multiply(vy, wx)));
  return sign(add(add(multiply(ux, cx), multiply(uy, cy)), multiply(uz, cz)));
}

// Sign of orient(a, b, c, d): > 0 when d lies on the side the normal (b-a) x (c-a) points to.
int orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = c - a, w = d - a;
  const double det = u.x() * (v.y() * w.z() - v.z() * w.y()) +
                     u.y() * (v.z() * w.x() - v.x() * w.z()) +
                     u.z() * (v.x() * w.y() - v.y() * w.x());
  const double permanent = std::abs(u.x()) * (std::abs(v.y() * w.z()) + std::abs(v.z() * w.y())) +
                           std::abs(u.y()) * (std::abs(v.z() * w.x()) + std::abs(v.x() * w.z())) +
                           std::abs(u.z()) * (std::abs(v.x() * w.y()) + std::abs(v.y() * w.x()));
  // Three rounded differences, two products and three sums per term: the rounding error is
  // below about 8 units of 2^-53 times the permanent; 16 leaves a safety factor of two.
  const double bound = 16.0 * std::numeric_limits<double>::epsilon() * 0.5 * permanent;
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return orientExact(a, b, c, d);
}

// ---------------------------------------------------------------------------------------
// Incremental triangle hull (Quickhull point order: always the farthest outside point of
// some face, which discards interior points early).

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
  double distance(const Triangle& t, int i) const { return t.normal.dot(p_[i]) - t.offset; }
  bool sees(const Triangle& t, int i) const {
    return orient(p_[t.v[0]], p_[t.v[1]], p_[t.v[2]], p_[i]) > 0;
  }

  int addTriangle(int a, int b, int c) {
    Triangle t;
    t.v = {a, b, c};
    t.nb = {-1, -1, -1};
    const Vec3 n = (p_[b] - p_[a]).cross(p_[c] - p_[a]);
    const double len = n.norm();
    t.normal = len > 0.0 ? Vec3(n / len) : Vec3::Zero();
    t.offset = t.normal.dot(p_[a]);
    tris_.push_back(std::move(t));
    return static_cast<int>(tris_.size()) - 1;
  }

  // Gives point i to the listed triangle it sees from farthest away; drops it otherwise
  // (it is then inside or on the hull, see the Quickhull argument in build()).
  void assign(int i, const std::vector<int>& candidates) {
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

  void build(double eps) {
    const int n = static_cast<int>(p_.size());
    // Initial simplex from well-separated points; the tolerance tests reject point sets that
    // are collinear or coplanar to within eps (relative to their extent).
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
    const Vec3 axis = (p_[i1] - p_[i0]).normalized();
    int i2 = -1;
    best = -1.0;
    for (int i = 0; i < n; ++i) {
      const Vec3 r = p_[i] - p_[i0];
      const double d = (r - r.dot(axis) * axis).norm();
      if (d > best) {
        best = d;
        i2 = i;
      }
    }
    if (best <= eps)
      throw Error(
          "convex hull: degenerate point set, all points collinear (need at least 4 "
          "non-coplanar points)");
    const Vec3 planeNormal = (p_[i1] - p_[i0]).cross(p_[i2] - p_[i0]).normalized();
    int i3 = -1;
    best = -1.0;
    for (int i = 0; i < n; ++i) {
      const double d = std::abs(planeNormal.dot(p_[i] - p_[i0]));
      if (d > best) {
        best = d;
        i3 = i;
      }
    }
    if (best <= eps)
      throw Error(
          "convex hull: degenerate point set, all points coplanar (need at least 4 "
          "non-coplanar points)");

    if (orient(p_[i0], p_[i1], p_[i2], p_[i3]) > 0) std::swap(i1, i2);
    // Now i3 is below the triangle (i0, i1, i2).
    const std::array<std::array<int, 3>, 4> simplex{
        {{i0, i1, i2}, {i0, i3, i1}, {i1, i3, i2}, {i2, i3, i0}}};
    std::map<std::pair<int, int>, std::pair<int, int>> edgeOwner;
    for (const auto& f : simplex) {
      const int t = addTriangle(f[0], f[1], f[2]);
      for (int k = 0; k < 3; ++k) edgeOwner[{f[k], f[(k + 1) % 3]}] = {t, k};
    }
    for (int t = 0; t < 4; ++t)
      for (int k = 0; k < 3; ++k)
        tris_[t].nb[k] = edgeOwner.at({tris_[t].v[(k + 1) % 3], tris_[t].v[k]}).first;

    const std::vector<int> all{0, 1, 2, 3};
    for (int i = 0; i < n; ++i)
      if (i != i0 && i != i1 && i != i2 && i != i3) assign(i, all);

    std::deque<int> queue{0, 1, 2, 3};
    std::vector<int> visibleMark;  // per triangle: 0 unknown, 1 visible, 2 not visible
    std::vector<int> markStamp;
    std::vector<int> startOf(n, -1), endOf(n, -1);
    int stamp = 0;
    while (!queue.empty()) {
      const int f = queue.front();
      queue.pop_front();
      if (!tris_[f].alive || tris_[f].outside.empty()) continue;

      int apex = -1;
      double far = -std::numeric_limits<double>::infinity();
      for (int i : tris_[f].outside) {
        const double d = distance(tris_[f], i);
        if (d > far || (d == far && i < apex)) {
          far = d;
          apex = i;
        }
      }

      // Visible triangles: a connected region around f (exact signs make it a disc).
      ++stamp;
      visibleMark.resize(tris_.size(), 0);
      markStamp.resize(tris_.size(), 0);
      auto mark = [&](int t) -> int& {
        if (markStamp[t] != stamp) {
          markStamp[t] = stamp;
          visibleMark[t] = 0;
        }
        return visibleMark[t];
      };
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

      // Horizon edges, each turned into a new triangle with the apex.
      struct HorizonEdge {
        int a, b, outer;
      };
      std::vector<HorizonEdge> horizon;
      for (int t : visible)
        for (int k = 0; k < 3; ++k)
          if (mark(tris_[t].nb[k]) == 2)
            horizon.push_back({tris_[t].v[k], tris_[t].v[(k + 1) % 3], tris_[t].nb[k]});
      std::vector<int> created;
      created.reserve(horizon.size());
      for (const HorizonEdge& h : horizon) {
        if (startOf[h.a] >= 0 || endOf[h.b] >= 0)
          throw Error("convex hull: internal error, horizon is not a simple loop");
        const int t = addTriangle(h.a, h.b, apex);
        visibleMark.resize(tris_.size(), 0);
        markStamp.resize(tris_.size(), 0);
        tris_[t].nb[0] = h.outer;
        Triangle& outer = tris_[h.outer];
        for (int k = 0; k < 3; ++k)
          if (outer.v[k] == h.b && outer.v[(k + 1) % 3] == h.a) outer.nb[k] = t;
        startOf[h.a] = t;
        endOf[h.b] = t;
        created.push_back(t);
      }
      for (int t : created) {
        Triangle& tri = tris_[t];
        tri.nb[1] = startOf[tri.v[1]];
        tri.nb[2] = endOf[tri.v[0]];
        if (tri.nb[1] < 0 || tri.nb[2] < 0)
          throw Error("convex hull: internal error, horizon is not closed");
      }
      for (const HorizonEdge& h : horizon) {
        startOf[h.a] = -1;
        endOf[h.b] = -1;
      }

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

  const std::vector<Vec3>& p_;
  std::vector<Triangle> tris_;
};

// ---------------------------------------------------------------------------------------
// From triangles to merged polygonal faces.

// Fills the edge list; false if some edge is not shared by exactly two faces in opposite
// directions (not a closed oriented 2-manifold).
bool collectEdges(const std::vector<Face>& faces, std::vector<ConvexPolyhedron::Edge>& edges) {
  std::map<std::pair<int, int>, std::pair<int, int>> table;
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    const std::vector<int>& loop = faces[f].vertices;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      if (a == b) return false;
      auto it = table.try_emplace({std::min(a, b), std::max(a, b)}, -1, -1).first;
      int& slot = a < b ? it->second.first : it->second.second;
      if (slot >= 0) return false;
      slot = f;
    }
  }
  edges.clear();
  edges.reserve(table.size());
  for (const auto& [key, owners] : table) {
    if (owners.first < 0 || owners.second < 0) return false;
    edges.push_back({key.first, key.second, owners.first, owners.second});
  }
  return true;
}

// Area vector of a planar polygon loop (Newell's method: half the sum of the cross products
// of consecutive vertices), taken about the mean to limit cancellation.
Vec3 polygonAreaVector(const std::vector<Vec3>& pts, const std::vector<int>& loop) {
  Vec3 mean = Vec3::Zero();
  for (int i : loop) mean += pts[i];
  mean /= static_cast<double>(loop.size());
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < loop.size(); ++k)
    sum += (pts[loop[k]] - mean).cross(pts[loop[(k + 1) % loop.size()]] - mean);
  return 0.5 * sum;
}

struct Analysis {
  bool failed = false;
  std::vector<int> drop;    // points to remove before the next attempt
  std::vector<Face> faces;  // indices into the point array
};

// Removal of points that are within eps of the hull of others (their witnesses). A point is
// removed only if none of its witnesses is removed in the same pass, and its witnesses are
// then kept for the rest of the pass. So a cluster of nearly coincident or nearly collinear
// points always keeps a member, and one pass moves the hull by at most eps.
class DropSet {
 public:
  explicit DropSet(std::size_t n) : dropped_(n, 0), protected_(n, 0) {}
  template <class Witnesses>
  void request(int v, const Witnesses& witnesses) {
    if (dropped_[v] || protected_[v]) return;
    for (int w : witnesses)
      if (dropped_[w]) return;
    dropped_[v] = 1;
    any_ = true;
    for (int w : witnesses) protected_[w] = 1;
  }
  bool any() const { return any_; }
  std::vector<int> list() const {
    std::vector<int> out;
    for (int v = 0; v < static_cast<int>(dropped_.size()); ++v)
      if (dropped_[v]) out.push_back(v);
    return out;
  }

 private:
  std::vector<char> dropped_, protected_;
  bool any_ = false;
};

// Merges coplanar triangles of an exact hull into faces and decides which hull vertices are
// corners. Points are dropped (and the hull rebuilt without them) in three stages, each
// within eps of the hull of the remaining points:
//  1. apexes of slivers, whose height over their longest edge is at most eps;
//  2. vertices touching fewer than three merged faces (on an edge or inside a face);
//  3. vertices of a face polygon that do not turn by more than eps (nearly collinear).
Analysis analyse(const std::vector<Vec3>& p, const std::vector<Triangle>& all, double eps) {
  Analysis out;
  std::vector<int> alive;
  std::vector<int> local(all.size(), -1);
  for (int t = 0; t < static_cast<int>(all.size()); ++t)
    if (all[t].alive) {
      local[t] = static_cast<int>(alive.size());
      alive.push_back(t);
    }
  const int nt = static_cast<int>(alive.size());
  std::vector<double> area(nt);
  std::vector<Vec3> normal(nt);
  for (int i = 0; i < nt; ++i) {
    const Triangle& t = all[alive[i]];
    const Vec3 c = (p[t.v[1]] - p[t.v[0]]).cross(p[t.v[2]] - p[t.v[0]]);
    area[i] = 0.5 * c.norm();
    normal[i] = area[i] > 0.0 ? Vec3(c / c.norm()) : Vec3::Zero();
  }
  DropSet drops(p.size());
  auto finishDrop = [&]() {
    out.drop = drops.list();
    out.faces.clear();
    return out;
  };

  // Stage 1. Afterwards every triangle has a well-conditioned normal.
  for (int i = 0; i < nt; ++i) {
    const Triangle& t = all[alive[i]];
    int longest = 0;
    double longestLength = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double len = (p[t.v[(k + 1) % 3]] - p[t.v[k]]).norm();
      if (len > longestLength) {
        longestLength = len;
        longest = k;
      }
    }
    if (2.0 * area[i] <= eps * longestLength)
      drops.request(t.v[(longest + 2) % 3],
                    std::array<int, 2>{t.v[longest], t.v[(longest + 1) % 3]});
  }
  if (drops.any()) return finishDrop();

  // Grow each face from its largest unassigned triangle (the best-conditioned plane); a
  // neighbour joins when all its corners lie within eps of that plane.
  std::vector<int> order(nt);
  for (int i = 0; i < nt; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return area[a] > area[b]; });
  std::vector<int> group(nt, -1);
  int groups = 0;
  for (int seed : order) {
    if (group[seed] >= 0) continue;
    const int g = groups++;
    const Vec3 n = normal[seed];
    const double o = n.dot(p[all[alive[seed]].v[0]]);
    group[seed] = g;
    std::vector<int> stack{seed};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      for (int nbGlobal : all[alive[i]].nb) {
        const int j = local[nbGlobal];
        if (group[j] >= 0 || normal[j].dot(n) <= 0.0) continue;
        bool flat = true;
        for (int v : all[alive[j]].v) flat = flat && std::abs(n.dot(p[v]) - o) <= eps;
        if (!flat) continue;
        group[j] = g;
        stack.push_back(j);
      }
    }
  }

  // Stage 2.
  std::vector<std::vector<int>> vertexGroups(p.size()), link(p.size());
  auto addUnique = [](std::vector<int>& list, int x) {
    if (std::find(list.begin(), list.end(), x) == list.end()) list.push_back(x);
  };
  for (int i = 0; i < nt; ++i) {
    const Triangle& t = all[alive[i]];
    for (int k = 0; k < 3; ++k) {
      addUnique(vertexGroups[t.v[k]], group[i]);
      addUnique(link[t.v[k]], t.v[(k + 1) % 3]);
    }
  }
  for (int v = 0; v < static_cast<int>(p.size()); ++v)
    if (!vertexGroups[v].empty() && vertexGroups[v].size() < 3) drops.request(v, link[v]);
  if (drops.any()) return finishDrop();

  // Boundary loop of each face, walked along the triangle edges so that neighbouring faces
  // list the same vertices along their common boundary.
  std::vector<std::map<int, int>> next(groups);
  for (int i = 0; i < nt; ++i) {
    const Triangle& t = all[alive[i]];
    for (int k = 0; k < 3; ++k) {
      if (group[local[t.nb[k]]] == group[i]) continue;
      if (!next[group[i]].emplace(t.v[k], t.v[(k + 1) % 3]).second) {
        out.failed = true;
        return out;
      }
    }
  }
  out.faces.resize(groups);
  for (int g = 0; g < groups; ++g) {
    const std::map<int, int>& nx = next[g];
    if (nx.empty()) {
      out.failed = true;
      return out;
    }
    std::vector<int>& loop = out.faces[g].vertices;
    int v = nx.begin()->first;
    do {
      loop.push_back(v);
      auto it = nx.find(v);
      if (it == nx.end() || loop.size() > nx.size()) {
        out.failed = true;
        return out;
      }
      v = it->second;
    } while (v != loop.front());
    if (loop.size() != nx.size() || loop.size() < 3) {
      out.failed = true;
      return out;
    }
  }

  // Stage 3.
  for (Face& f : out.faces) {
    const std::vector<int>& loop = f.vertices;
    const int k = static_cast<int>(loop.size());
    const Vec3 n = polygonAreaVector(p, loop).normalized();
    for (int i = 0; i < k; ++i) {
      const int ia = loop[(i + k - 1) % k], ic = loop[(i + 1) % k];
      const Vec3& a = p[ia];
      const Vec3& b = p[loop[i]];
      const Vec3& c = p[ic];
      const double chord = (c - a).norm();
      // Height of b above the chord a-c, positive for a convex turn.
      const double height = chord > 0.0 ? (b - a).cross(c - a).dot(n) / chord : 0.0;
      if (height <= eps) drops.request(loop[i], std::array<int, 2>{ia, ic});
    }
  }
  if (drops.any()) return finishDrop();

  for (Face& f : out.faces) {
    f.normal = polygonAreaVector(p, f.vertices).normalized();
    double sum = 0.0;
    for (int v : f.vertices) sum += f.normal.dot(p[v]);
    f.offset = sum / static_cast<double>(f.vertices.size());
  }
  return out;
}

struct HullResult {
  std::vector<Vec3> vertices;
  std::vector<Face> faces;
  std::vector<ConvexPolyhedron::Edge> edges;
};

// One attempt at tolerance eps; nullopt if the merged faces are inconsistent (then a larger
// tolerance is tried). Degenerate input throws.
std::optional<HullResult> hullAttempt(const std::vector<Vec3>& input, double eps) {
  // Weld points closer than eps: sweep in x order and keep one representative per cluster.
  const int n = static_cast<int>(input.size());
  std::vector<int> byX(n);
  for (int i = 0; i < n; ++i) byX[i] = i;
  std::sort(byX.begin(), byX.end(), [&](int a, int b) {
    return input[a].x() < input[b].x() || (input[a].x() == input[b].x() && a < b);
  });
  std::vector<char> isRep(n, 0);
  for (int s = 0; s < n; ++s) {
    const int i = byX[s];
    bool welded = false;
    for (int t = s - 1; t >= 0 && input[i].x() - input[byX[t]].x() <= eps; --t)
      if (isRep[byX[t]] && (input[i] - input[byX[t]]).norm() <= eps) {
        welded = true;
        break;
      }
    if (!welded) isRep[i] = 1;
  }
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i)
    if (isRep[i]) pts.push_back(input[i]);
  if (pts.size() < 4)
    throw Error("convex hull: fewer than 4 non-coplanar points (only " +
                std::to_string(pts.size()) + " distinct points)");

  // Each pass either returns or removes at least one point, so this terminates.
  while (true) {
    const TriangleHull hull(pts, eps);
    Analysis a = analyse(pts, hull.triangles(), eps);
    if (a.failed) return std::nullopt;
    if (!a.drop.empty()) {
      std::vector<char> gone(pts.size(), 0);
      for (int v : a.drop) gone[v] = 1;
      // Points the exact hull already found to be interior are dropped as well.
      std::vector<char> onHull(pts.size(), 0);
      for (const Triangle& t : hull.triangles())
        if (t.alive)
          for (int v : t.v) onHull[v] = 1;
      std::vector<Vec3> kept;
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (onHull[i] && !gone[i]) kept.push_back(pts[i]);
      pts.swap(kept);
      if (pts.size() < 4)
        throw Error(
            "convex hull: degenerate point set, all points coplanar (need at least 4 "
            "non-coplanar points)");
      continue;
    }

    // Keep the corners in input order.
    std::vector<int> index(pts.size(), -1);
    for (const Face& f : a.faces)
      for (int v : f.vertices) index[v] = 0;
    HullResult result;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (index[i] == 0) {
        index[i] = static_cast<int>(result.vertices.size());
        result.vertices.push_back(pts[i]);
      }
    for (Face& f : a.faces)
      for (int& v : f.vertices) v = index[v];
    result.faces = std::move(a.faces);
    if (!collectEdges(result.faces, result.edges)) return std::nullopt;
    const long euler = static_cast<long>(result.vertices.size()) -
                       static_cast<long>(result.edges.size()) +
                       static_cast<long>(result.faces.size());
    if (euler != 2) return std::nullopt;
    // Convexity: every point within a few eps below every face plane.
    for (const Face& f : result.faces)
      for (const Vec3& q : pts)
        if (f.normal.dot(q) - f.offset > 4.0 * eps) return std::nullopt;
    return result;
  }
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::fromPoints(const std::vector<Vec3>& points, double relTol) {
  if (!(relTol > 0.0) || !std::isfinite(relTol) || relTol >= 1e-2)
    throw Error("convex hull: relative tolerance must be in (0, 0.01), got " + num(relTol));
  for (std::size_t k = 0; k < points.size(); ++k)
    if (!points[k].allFinite())
      throw Error("convex hull: NaN or Inf in vertex " + std::to_string(k));
  if (points.size() < 4)
    throw Error("convex hull: fewer than 4 non-coplanar points (got " +
                std::to_string(points.size()) + " points)");
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& q : points) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double extent = (hi - lo).norm();
  if (!(extent > 0.0))
    throw Error("convex hull: fewer than 4 non-coplanar points (all points coincide)");

  // A near-degenerate configuration can merge faces inconsistently at one tolerance; a
  // coarser tolerance then absorbs the offending sliver.
  for (int attempt = 0; attempt < 4; ++attempt) {
    const double rel = relTol * std::pow(10.0, attempt);
    if (attempt > 0 && rel > 1e-4) break;
    const double eps = rel * extent;
    std::optional<HullResult> r = hullAttempt(points, eps);
    if (!r) continue;
    ConvexPolyhedron poly;
    poly.vertices_ = std::move(r->vertices);
    poly.faces_ = std::move(r->faces);
    poly.edges_ = std::move(r->edges);
    return poly;
  }
  throw Error(
      "convex hull: could not build a consistent hull (input is nearly degenerate at "
      "relative tolerance " +
      num(relTol) + ")");
}

void ConvexPolyhedron::buildEdges() {
  if (!collectEdges(faces_, edges_))
    throw Error("convex polyhedron: faces do not form a closed oriented surface");
}

ConvexPolyhedron ConvexPolyhedron::transformed(const Mat3& rotation,
                                               const Vec3& translation) const {
  ConvexPolyhedron out = *this;
  for (Vec3& v : out.vertices_) v = rotation * v + translation;
  const bool mirrored = rotation.determinant() < 0.0;
  for (Face& f : out.faces_) {
    if (mirrored) std::reverse(f.vertices.begin(), f.vertices.end());
    // An orthogonal map sends outward normals to outward normals; a mirror only reverses
    // the sense of the vertex loops.
    f.normal = (rotation * f.normal).normalized();
    double sum = 0.0;
    for (int v : f.vertices) sum += f.normal.dot(out.vertices_[v]);
    f.offset = f.vertices.empty() ? 0.0 : sum / static_cast<double>(f.vertices.size());
  }
  if (mirrored) out.buildEdges();
  return out;
}

ConvexPolyhedron ConvexPolyhedron::shrunk(double distance) const {
  if (!std::isfinite(distance) || distance < 0.0)
    throw Error("shrunk: distance must be finite and >= 0, got " + num(distance));
  if (faces_.empty()) throw Error("shrunk: empty polyhedron");
  if (distance == 0.0) return *this;

  // Half-space intersection by successive clipping: the polyhedron is carried as a list of
  // face polygons; each moved plane clips every polygon (Sutherland-Hodgman) and closes the
  // cut with a cap polygon. Faces that vanish simply get clipped away, and vertices where
  // more than three planes meet come out as clusters of nearly equal points that the final
  // hull welds. Only the vertex set matters in the end: the result is the hull of it.
  const double extent = 2.0 * boundingRadius(vertices_[0]);
  const double weld = 1e-12 * extent;
  std::vector<std::vector<Vec3>> polygons;
  for (const Face& f : faces_) {
    std::vector<Vec3> poly;
    for (int v : f.vertices) poly.push_back(vertices_[v]);
    polygons.push_back(std::move(poly));
  }
  for (const Face& plane : faces_) {
    const Vec3& n = plane.normal;
    const double o = plane.offset - distance;
    std::vector<std::vector<Vec3>> clipped;
    std::vector<Vec3> cut;
    for (std::vector<Vec3>& poly : polygons) {
      bool untouched = true;
      for (const Vec3& x : poly) untouched = untouched && n.dot(x) - o <= 0.0;
      if (untouched) {
        clipped.push_back(std::move(poly));
        continue;
      }
      std::vector<Vec3> kept;
      const std::size_t k = poly.size();
      for (std::size_t i = 0; i < k; ++i) {
        const Vec3& a = poly[i];
        const Vec3& b = poly[(i + 1) % k];
        const double sa = n.dot(a) - o, sb = n.dot(b) - o;
        if (sa <= 0.0) kept.push_back(a);
        if ((sa <= 0.0) != (sb <= 0.0)) {
          const Vec3 x = a + (sa / (sa - sb)) * (b - a);
          kept.push_back(x);
          cut.push_back(x);
        }
      }
      if (kept.size() >= 3) clipped.push_back(std::move(kept));
    }
    if (cut.size() >= 3) {
      // The cap is convex: order its points by angle about their mean, in the plane.
      Vec3 mean = Vec3::Zero();
      for (const Vec3& x : cut) mean += x;
      mean /= static_cast<double>(cut.size());
      const Vec3 e1 = n.unitOrthogonal();
      const Vec3 e2 = n.cross(e1);
      std::vector<std::pair<double, Vec3>> ring;
      for (const Vec3& x : cut) {
        const Vec3 r = x - mean;
        ring.emplace_back(std::atan2(r.dot(e2), r.dot(e1)), x);
      }
      std::sort(ring.begin(), ring.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      std::vector<Vec3> cap;
      for (const auto& [angle, x] : ring)
        if (cap.empty() || (x - cap.back()).norm() > weld) cap.push_back(x);
      if (cap.size() >= 3) clipped.push_back(std::move(cap));
    }
    polygons.swap(clipped);
    if (polygons.empty()) break;
  }
  const Error degenerate("shrunk: moving every face inward by " + num(distance) +
                         " m leaves an empty or degenerate polyhedron; the distance must be "
                         "clearly smaller than the radius of the largest inscribed sphere");
  if (polygons.size() < 4) throw degenerate;
  std::vector<Vec3> points;
  for (const auto& poly : polygons) points.insert(points.end(), poly.begin(), poly.end());
  try {
    return fromPoints(points);
  } catch (const Error&) {
    throw degenerate;
  }
}

std::vector<int> ConvexPolyhedron::facesAround(int vertex) const {
  struct Incidence {
    int face, prev, next;
  };
  std::vector<Incidence> inc;
  for (int f = 0; f < static_cast<int>(faces_.size()); ++f) {
    const std::vector<int>& loop = faces_[f].vertices;
    const std::size_t k = loop.size();
    for (std::size_t i = 0; i < k; ++i)
      if (loop[i] == vertex) inc.push_back({f, loop[(i + k - 1) % k], loop[(i + 1) % k]});
  }
  std::vector<int> order;
  if (inc.empty()) return order;
  // Counter-clockwise about the vertex, the face after f is the one that shares f's
  // incoming edge (prev -> vertex), i.e. whose next vertex is f's previous one.
  std::vector<char> used(inc.size(), 0);
  std::size_t current = 0;
  used[0] = 1;
  order.push_back(inc[0].face);
  while (order.size() < inc.size()) {
    std::size_t found = inc.size();
    for (std::size_t j = 0; j < inc.size(); ++j)
      if (!used[j] && inc[j].next == inc[current].prev) found = j;
    if (found == inc.size())
      throw Error("convex polyhedron: faces around vertex " + std::to_string(vertex) +
                  " do not form a closed fan");
    used[found] = 1;
    order.push_back(inc[found].face);
    current = found;
  }
  return order;
}

int ConvexPolyhedron::alignedFace(const Vec3& direction, double minCos) const {
  int best = -1;
  double bestDot = minCos;
  for (std::size_t k = 0; k < faces_.size(); ++k) {
    const double c = faces_[k].normal.dot(direction);
    if (c >= bestDot) {
      bestDot = c;
      best = static_cast<int>(k);
    }
  }
  return best;
}

int ConvexPolyhedron::supportIndex(const Vec3& direction) const {
  int best = 0;
  double bestValue = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(vertices_.size()); ++i) {
    const double value = vertices_[i].dot(direction);
    if (value > bestValue) {
      bestValue = value;
      best = i;
    }
  }
  return best;
}

double ConvexPolyhedron::boundingRadius(const Vec3& centre) const {
  double r2 = 0.0;
  for (const Vec3& v : vertices_) r2 = std::max(r2, (v - centre).squaredNorm());
  return std::sqrt(r2);
}

double ConvexPolyhedron::surfaceArea() const {
  double area = 0.0;
  for (const Face& f : faces_)
    for (std::size_t k = 1; k + 1 < f.vertices.size(); ++k)
      area += 0.5 * (vertices_[f.vertices[k]] - vertices_[f.vertices[0]])
                        .cross(vertices_[f.vertices[k + 1]] - vertices_[f.vertices[0]])
                        .norm();
  return area;
}

double ConvexPolyhedron::meanCurvatureIntegral() const {
  double sum = 0.0;
  for (const Edge& e : edges_) {
    const Vec3& n1 = faces_[e.faceLeft].normal;
    const Vec3& n2 = faces_[e.faceRight].normal;
    const double angle = std::atan2(n1.cross(n2).norm(), n1.dot(n2));
    sum += 0.5 * (vertices_[e.b] - vertices_[e.a]).norm() * angle;
  }
  return sum;
}

}  // namespace cdem::geometry
