#include "cdem/geometry/hull_faces.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <utility>

#include "cdem/geometry/triangle_hull.h"

namespace cdem::geometry::detail {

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

namespace {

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

// The live triangles of the hull, numbered 0..n-1, with their areas and unit normals.
struct LiveTriangles {
  std::vector<int> alive;  // local -> index into all
  std::vector<int> local;  // index into all -> local, or -1
  std::vector<double> area;
  std::vector<Vec3> normal;
  int size() const { return static_cast<int>(alive.size()); }
};

LiveTriangles liveTriangles(const std::vector<Vec3>& p, const std::vector<Triangle>& all) {
  LiveTriangles lt;
  lt.local.assign(all.size(), -1);
  for (int t = 0; t < static_cast<int>(all.size()); ++t)
    if (all[t].alive) {
      lt.local[t] = static_cast<int>(lt.alive.size());
      lt.alive.push_back(t);
    }
  const int nt = lt.size();
  lt.area.resize(nt);
  lt.normal.resize(nt);
  for (int i = 0; i < nt; ++i) {
    const Triangle& t = all[lt.alive[i]];
    const Vec3 c = (p[t.v[1]] - p[t.v[0]]).cross(p[t.v[2]] - p[t.v[0]]);
    lt.area[i] = 0.5 * c.norm();
    lt.normal[i] = lt.area[i] > 0.0 ? Vec3(c / c.norm()) : Vec3::Zero();
  }
  return lt;
}

// Stage 1: a triangle thinner than eps drops the corner opposite its longest edge.
// Afterwards every triangle has a well-conditioned normal.
void dropSlivers(const std::vector<Vec3>& p, const std::vector<Triangle>& all, const LiveTriangles& lt, double eps,
                 DropSet& drops) {
  for (int i = 0; i < lt.size(); ++i) {
    const Triangle& t = all[lt.alive[i]];
    int longest = 0;
    double longestLength = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double len = (p[t.v[(k + 1) % 3]] - p[t.v[k]]).norm();
      if (len > longestLength) {
        longestLength = len;
        longest = k;
      }
    }
    if (2.0 * lt.area[i] <= eps * longestLength)
      drops.request(t.v[(longest + 2) % 3], std::array<int, 2>{t.v[longest], t.v[(longest + 1) % 3]});
  }
}

// Grow each face from its largest unassigned triangle (the best-conditioned plane); a
// neighbour joins when all its corners lie within eps of that plane. Each triangle's face
// into `group`; returns the count of faces.
int growFaces(const std::vector<Vec3>& p, const std::vector<Triangle>& all, const LiveTriangles& lt, double eps,
              std::vector<int>& group) {
  const int nt = lt.size();
  std::vector<int> order(nt);
  for (int i = 0; i < nt; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return lt.area[a] > lt.area[b]; });
  group.assign(nt, -1);
  int groups = 0;
  for (int seed : order) {
    if (group[seed] >= 0) continue;
    const int g = groups++;
    const Vec3 n = lt.normal[seed];
    const double o = n.dot(p[all[lt.alive[seed]].v[0]]);
    group[seed] = g;
    std::vector<int> stack{seed};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      for (int nbGlobal : all[lt.alive[i]].nb) {
        const int j = lt.local[nbGlobal];
        if (group[j] >= 0 || lt.normal[j].dot(n) <= 0.0) continue;
        bool flat = true;
        for (int v : all[lt.alive[j]].v) flat = flat && std::abs(n.dot(p[v]) - o) <= eps;
        if (!flat) continue;
        group[j] = g;
        stack.push_back(j);
      }
    }
  }
  return groups;
}

// Stage 2: a vertex on fewer than three faces is no corner of the polytope.
void dropFlatVertices(const std::vector<Vec3>& p, const std::vector<Triangle>& all, const LiveTriangles& lt,
                      const std::vector<int>& group, DropSet& drops) {
  std::vector<std::vector<int>> vertexGroups(p.size()), link(p.size());
  auto addUnique = [](std::vector<int>& list, int x) {
    if (std::find(list.begin(), list.end(), x) == list.end()) list.push_back(x);
  };
  for (int i = 0; i < lt.size(); ++i) {
    const Triangle& t = all[lt.alive[i]];
    for (int k = 0; k < 3; ++k) {
      addUnique(vertexGroups[t.v[k]], group[i]);
      addUnique(link[t.v[k]], t.v[(k + 1) % 3]);
    }
  }
  for (int v = 0; v < static_cast<int>(p.size()); ++v)
    if (!vertexGroups[v].empty() && vertexGroups[v].size() < 3) drops.request(v, link[v]);
}

// Boundary loop of each face, walked along the triangle edges so that neighbouring faces
// list the same vertices along their common boundary. False if a face's boundary is not
// one simple loop.
bool boundaryLoops(const std::vector<Triangle>& all, const LiveTriangles& lt, const std::vector<int>& group,
                   int groups, std::vector<Face>& faces) {
  std::vector<std::map<int, int>> next(groups);
  for (int i = 0; i < lt.size(); ++i) {
    const Triangle& t = all[lt.alive[i]];
    for (int k = 0; k < 3; ++k) {
      if (group[lt.local[t.nb[k]]] == group[i]) continue;
      if (!next[group[i]].emplace(t.v[k], t.v[(k + 1) % 3]).second) return false;
    }
  }
  faces.resize(groups);
  for (int g = 0; g < groups; ++g) {
    const std::map<int, int>& nx = next[g];
    if (nx.empty()) return false;
    std::vector<int>& loop = faces[g].vertices;
    int v = nx.begin()->first;
    do {
      loop.push_back(v);
      auto it = nx.find(v);
      if (it == nx.end() || loop.size() > nx.size()) return false;
      v = it->second;
    } while (v != loop.front());
    if (loop.size() != nx.size() || loop.size() < 3) return false;
  }
  return true;
}

// Stage 3: a face corner within eps of the chord of its two neighbours is no corner.
void dropStraightCorners(const std::vector<Vec3>& p, const std::vector<Face>& faces, double eps, DropSet& drops) {
  for (const Face& f : faces) {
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
}

// Merges coplanar triangles of an exact hull into faces and decides which hull vertices are
// corners. Points are dropped (and the hull rebuilt without them) in three stages, each
// within eps of the hull of the remaining points:
//  1. apexes of slivers, whose height over their longest edge is at most eps;
//  2. vertices touching fewer than three merged faces (on an edge or inside a face);
//  3. vertices of a face polygon that do not turn by more than eps (nearly collinear).
Analysis analyse(const std::vector<Vec3>& p, const std::vector<Triangle>& all, double eps) {
  Analysis out;
  const LiveTriangles lt = liveTriangles(p, all);
  DropSet drops(p.size());
  auto finishDrop = [&]() {
    out.drop = drops.list();
    out.faces.clear();
    return out;
  };
  dropSlivers(p, all, lt, eps, drops);
  if (drops.any()) return finishDrop();
  std::vector<int> group;
  const int groups = growFaces(p, all, lt, eps, group);
  dropFlatVertices(p, all, lt, group, drops);
  if (drops.any()) return finishDrop();
  if (!boundaryLoops(all, lt, group, groups, out.faces)) {
    out.faces.clear();
    out.failed = true;
    return out;
  }
  dropStraightCorners(p, out.faces, eps, drops);
  if (drops.any()) return finishDrop();
  for (Face& f : out.faces) {
    f.normal = polygonAreaVector(p, f.vertices).normalized();
    double sum = 0.0;
    for (int v : f.vertices) sum += f.normal.dot(p[v]);
    f.offset = sum / static_cast<double>(f.vertices.size());
  }
  return out;
}

}  // namespace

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

}  // namespace cdem::geometry::detail
