#include "cdem/collision/mesh_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdem/collision/contact_point.h"
#include "cdem/collision/triangle_point.h"

namespace cdem::collision {
namespace {

/// Whether x, seen along n, lies within the convex outline `points` (either way round),
/// its edges included to within `slack` (m).
bool withinOutline(const Vec3* points, int count, const Vec3& n, const Vec3& x, double slack) {
  double turn = 0.0;  // the outline's sense round n
  for (int k = 0; k < count; ++k) turn += n.dot(points[k].cross(points[(k + 1) % count]));
  const double sense = turn >= 0 ? 1.0 : -1.0;
  for (int k = 0; k < count; ++k) {
    const Vec3& a = points[k];
    const Vec3 edge = points[(k + 1) % count] - a;
    // The signed distance of x from the edge, in the plane, positive inside.
    if (sense * n.dot(edge.cross(x - a)) < -slack * edge.norm()) return false;
  }
  return true;
}

/// Whether p projects into triangle t of a patch of normal n, its edges included to within
/// `slack` (m): withinOutline for a triangle known to run counter-clockwise round n (every
/// triangle of a patch does), with no square root but at the edges.
bool over(const MeshWall& m, int t, const Vec3& n, const Vec3& p, double slack) {
  const auto& c = m.triangles[meshIndex(t)];
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = m.vertices[meshIndex(c[meshIndex(k)])];
    const Vec3 edge = m.vertices[meshIndex(c[meshIndex((k + 1) % 3)])] - a;
    const double inside = n.dot(edge.cross(p - a));  // |edge| times the distance inside
    if (inside < 0 && inside * inside > slack * slack * edge.squaredNorm()) return false;
  }
  return true;
}

/// A face across the patch's rim, its contact point beyond: the patch's point nearest the
/// contact point, if the face lies over it, at the face's depth there (its plane's, without
/// the crown).
bool ontoRim(const Pose& body, const MeshWall& wall, int patch, double reach, const ContactPointOptions& options,
             ContactGeometry& out) {
  const MeshWall::Patch& p = wall.patches[meshIndex(patch)];
  const Vec3& n = p.normal;
  const SupportFeature f = supportFeature(body, -n, options.featureAngle);
  if (f.kind != FeatureKind::Face || !f.ordered || f.count < 3) return false;
  Vec3 x = Vec3::Zero();
  double nearest = std::numeric_limits<double>::infinity();
  for (int k = p.first; k < p.first + p.count; ++k) {
    const Vec3 q = nearestOnTriangle(wall, wall.patchTriangles[meshIndex(k)], out.point).point;
    if (const double d = (q - out.point).squaredNorm(); d < nearest) {
      nearest = d;
      x = q;
    }
  }
  if (!withinOutline(f.points, f.count, n, x, 1e-12 * wall.size)) return false;
  // The face's surface above x, along n: f.normal . (x + s n - f0) = 0.
  const double along = f.normal.dot(n);
  if (!(along < 0)) return false;
  const double overlap = -f.normal.dot(f.points[0] - x) / along;
  if (overlap <= -reach) return false;
  const FeatureKind kind = out.featureA;
  out = ContactGeometry{};
  out.normal = -n;
  out.overlap = overlap;
  out.point = x - 0.5 * overlap * n;
  out.featureA = kind;
  return true;
}

}  // namespace

int triangleUnder(const MeshWall& wall, int patch, const Vec3& point, double slack, const std::vector<int>* near) {
  const MeshWall::Patch& p = wall.patches[meshIndex(patch)];
  if (near)
    for (const int t : *near)
      if (wall.patchOf[meshIndex(t)] == patch && over(wall, t, p.normal, point, slack)) return t;
  for (int k = p.first; k < p.first + p.count; ++k) {
    const int t = wall.patchTriangles[meshIndex(k)];
    if (over(wall, t, p.normal, point, slack)) return t;
  }
  return -1;
}

PatchTouch collidePatch(const Pose& body, const MeshWall& wall, int patch, double reach, ContactGeometry& out,
                        const ContactPointOptions& options, const std::vector<int>* near) {
  const PlaneWall plane = planeOf(wall.patches[meshIndex(patch)]);
  if (plane.normal.dot(body.position) < plane.offset) {
    out = ContactGeometry{};
    return PatchTouch::Apart;
  }
  if (!collidePlane(body, plane, reach, out, options)) return PatchTouch::Apart;
  // A point on a shared edge, or a hair beyond the patch's rim by round-off, is over it.
  const double slack = 1e-12 * wall.size;
  if (triangleUnder(wall, patch, out.point, slack, near) >= 0) return PatchTouch::Inside;
  return ontoRim(body, wall, patch, reach, options, out) ? PatchTouch::Rim : PatchTouch::Outside;
}

namespace {

/// A patch that holds a contact: under the contact point, or at its rim.
bool holds(PatchTouch t) { return t == PatchTouch::Inside || t == PatchTouch::Rim; }

/// The features listed (with repeats), each once in order, through `touch(feature, kind
/// index, geometry)` for patches, edges and vertices; the hits, shallow creases merged.
template <class Patch, class Edge, class Vertex>
void hitsOf(const MeshWall& wall, std::vector<int>& features, std::vector<MeshHit>& hits, Patch&& patch, Edge&& edge,
            Vertex&& vertex) {
  std::sort(features.begin(), features.end());
  features.erase(std::unique(features.begin(), features.end()), features.end());
  const int edges = wall.edgeFeature(0), vertices = wall.vertexFeature(0);
  for (const int f : features) {
    MeshHit h;
    h.feature = f;
    const bool touched = f < edges      ? patch(f, h.geometry)
                         : f < vertices ? edge(f - edges, h.geometry)
                                        : vertex(f - vertices, h.geometry);
    if (touched) hits.push_back(h);
  }
  mergeShallowCreases(wall, hits);
}

}  // namespace

void mergeShallowCreases(const MeshWall& wall, std::vector<MeshHit>& hits) {
  const double cosine = std::cos(kShallowCrease);
  const int patches = wall.edgeFeature(0);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (hits[i].feature >= patches) continue;
    for (std::size_t j = 0; j < hits.size(); ++j) {
      if (j == i || hits[j].feature >= patches) continue;
      const ContactGeometry &a = hits[i].geometry, &b = hits[j].geometry;
      // The deeper holds; of two as deep, the patch that comes first.
      const bool beaten = b.overlap > a.overlap || (b.overlap == a.overlap && j < i);
      if (beaten && a.normal.dot(b.normal) > cosine) {
        hits[i].feature = -1;
        break;
      }
    }
  }
  hits.erase(std::remove_if(hits.begin(), hits.end(), [](const MeshHit& h) { return h.feature < 0; }), hits.end());
}

namespace {

/// The feature the point nearest the sphere lies on, as a contact would be kept under:
/// flat edges and vertices are their patch's; grooves and concave corners none (-1).
int featureOf(const MeshWall& m, int t, const TrianglePoint& n) {
  using EdgeKind = MeshWall::EdgeKind;
  using VertexKind = MeshWall::VertexKind;
  const int patch = m.patchFeature(m.patchOf[meshIndex(t)]);
  if (n.kind == TrianglePoint::Edge) {
    const int e = m.triangleEdges[meshIndex(t)][meshIndex(n.k)];
    const EdgeKind kind = m.edges[meshIndex(e)].kind;
    return kind == EdgeKind::Flat ? patch : kind == EdgeKind::Concave ? -1 : m.edgeFeature(e);
  }
  if (n.kind == TrianglePoint::Corner) {
    const int v = m.triangles[meshIndex(t)][meshIndex(n.k)];
    const VertexKind kind = m.vertexKinds[meshIndex(v)];
    return kind == VertexKind::Flat ? patch : kind == VertexKind::Concave ? -1 : m.vertexFeature(v);
  }
  return patch;
}

/// The sphere touching the wall at q, a point of a ridge, a rim or a vertex.
bool touchAt(const Pose& sphere, const Vec3& q, double reach, ContactGeometry& g) {
  const Vec3 d = sphere.position - q;
  const double distance = d.norm();
  const double overlap = sphere.shape->radius - distance;
  if (!(distance > 0) || overlap <= -reach) return false;
  const Vec3 u = d / distance;
  g = ContactGeometry{};
  g.normal = -u;
  g.overlap = overlap;
  g.point = q - 0.5 * overlap * u;  // midway through the overlap, as on a plane
  return true;
}

/// Edge e, touched within its normal cone: the centre strictly away from each triangle on
/// it (u . d < 0 for the direction d into the triangle, square to the edge).
bool edgeHit(const Pose& sphere, const MeshWall& m, int e, double reach, ContactGeometry& g) {
  const MeshWall::Edge& edge = m.edges[meshIndex(e)];
  const Vec3& a = m.vertices[meshIndex(edge.v0)];
  const Vec3 ab = m.vertices[meshIndex(edge.v1)] - a;
  const double s = (sphere.position - a).dot(ab) / ab.squaredNorm();
  if (!(s > 0 && s < 1)) return false;  // past an end: the vertex's
  const Vec3 q = a + s * ab;
  const Vec3 u = sphere.position - q;
  for (const int t : {edge.tri0, edge.tri1}) {
    if (t < 0) continue;
    const Vec3 into = m.normals[meshIndex(t)].cross(ab);
    const Vec3 w = m.vertices[meshIndex(m.triangles[meshIndex(t)][0] + m.triangles[meshIndex(t)][1] + m.triangles[meshIndex(t)][2] - edge.v0 - edge.v1)];
    const double side = into.dot(w - a) > 0 ? 1.0 : -1.0;
    if (!(side * into.dot(u) < 0)) return false;
  }
  return touchAt(sphere, q, reach, g);
}

/// Vertex v, touched within its normal cone: the centre strictly away from every edge of
/// every triangle at it.
bool vertexHit(const Pose& sphere, const MeshWall& m, int v, double reach, ContactGeometry& g) {
  const Vec3& p = m.vertices[meshIndex(v)];
  const Vec3 u = sphere.position - p;
  for (int k = m.vertexFirst[meshIndex(v)]; k < m.vertexFirst[meshIndex(v) + 1]; ++k)
    for (const int w : m.triangles[meshIndex(m.vertexTriangles[meshIndex(k)])])
      if (w != v && !(u.dot(m.vertices[meshIndex(w)] - p) < 0)) return false;
  return touchAt(sphere, p, reach, g);
}

}  // namespace

void collideSphereWithMesh(const Pose& sphere, const MeshWall& wall, const std::vector<int>& near, double reach,
                           std::vector<MeshHit>& hits, const ContactPointOptions& options) {
  hits.clear();
  const Vec3& c = sphere.position;
  const double within = sphere.shape->radius + reach;
  thread_local std::vector<int> features;  // kept from call to call: no allocation a step
  features.clear();
  for (const int t : near) {
    const TrianglePoint n = nearestOnTriangle(wall, t, c);
    if ((c - n.point).squaredNorm() >= within * within) continue;
    // The patch always: a centre right over its rim belongs to the patch, not the rim.
    features.push_back(wall.patchFeature(wall.patchOf[meshIndex(t)]));
    if (const int f = featureOf(wall, t, n); f >= 0) features.push_back(f);
  }
  hitsOf(
      wall, features, hits,
      [&](int f, ContactGeometry& g) { return holds(collidePatch(sphere, wall, f, reach, g, options, &near)); },
      [&](int e, ContactGeometry& g) { return edgeHit(sphere, wall, e, reach, g); },
      [&](int v, ContactGeometry& g) { return vertexHit(sphere, wall, v, reach, g); });
}

namespace {

/// The directions an edge can be touched along: n(theta) = cos theta n0 + sin theta m,
/// theta in [0, span].
struct Cone {
  Vec3 n0, m;
  double span = 0.0;
  Vec3 at(double theta) const { return std::cos(theta) * n0 + std::sin(theta) * m; }
};

/// A ridge's cone runs from one face's normal to the other's; a rim's from its face's
/// normal round the outside (away from the triangle) to the face's back.
bool coneOf(const MeshWall& w, const MeshWall::Edge& e, Cone& cone) {
  const Vec3& a = w.vertices[meshIndex(e.v0)];
  const Vec3 t = (w.vertices[meshIndex(e.v1)] - a).normalized();
  cone.n0 = w.normals[meshIndex(e.tri0)];
  if (e.kind == MeshWall::EdgeKind::Boundary) {
    const auto& c = w.triangles[meshIndex(e.tri0)];
    const Vec3 inside = w.vertices[meshIndex(c[0] + c[1] + c[2] - e.v0 - e.v1)] - a;
    cone.m = t.cross(cone.n0);
    if (cone.m.dot(inside) > 0) cone.m = -cone.m;
    cone.span = kPi;
    return true;
  }
  if (e.kind != MeshWall::EdgeKind::Convex) return false;
  const Vec3& n1 = w.normals[meshIndex(e.tri1)];
  cone.m = (n1 - n1.dot(cone.n0) * cone.n0).normalized();
  cone.span = std::atan2(n1.dot(cone.m), n1.dot(cone.n0));
  return cone.span > 0;
}

/// The body's depth past the edge's line along n: n . a + h(-n).
double depthAlong(const Pose& body, const Vec3& a, const Vec3& n) { return n.dot(a - supportWorld(body, -n)); }

/// The least depth over the cone: the least of 16 samples, then golden sections about it.
double leastDepthAngle(const Pose& body, const Vec3& a, const Cone& cone) {
  constexpr int kSamples = 16;
  int best = 0;
  double least = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kSamples; ++k) {
    const double d = depthAlong(body, a, cone.at(cone.span * k / kSamples));
    if (d < least) {
      least = d;
      best = k;
    }
  }
  double lo = cone.span * std::max(0, best - 1) / kSamples, hi = cone.span * std::min(kSamples, best + 1) / kSamples;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = depthAlong(body, a, cone.at(x1)), f2 = depthAlong(body, a, cone.at(x2));
  for (int it = 0; it < 60 && hi - lo > 1e-13 * cone.span; ++it) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = depthAlong(body, a, cone.at(x1));
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = depthAlong(body, a, cone.at(x2));
    }
  }
  return 0.5 * (lo + hi);
}

/// Where along the edge (from a, along unit t, within [0, length]) the body's touching
/// feature lies, seen along n: the middle of the stretch it covers; the deepest point's
/// place when the feature misses the line by round-off.
double middleOfTouch(const Pose& body, const Vec3& a, const Vec3& t, double length, const Vec3& n,
                     const ContactPointOptions& options) {
  const SupportFeature f = supportFeature(body, -n, options.featureAngle);
  const Vec3 w = n.cross(t);  // across the edge, in the plane square to n
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto cross = [&](const Vec3& p, const Vec3& q) {
    const double wp = w.dot(p - a), wq = w.dot(q - a);
    if (wp == wq) {
      if (wp == 0) {
        lo = std::min({lo, t.dot(p - a), t.dot(q - a)});
        hi = std::max({hi, t.dot(p - a), t.dot(q - a)});
      }
      return;
    }
    if ((wp > 0) == (wq > 0) && wp != 0 && wq != 0) return;
    const double s = wp / (wp - wq);
    const double along = t.dot(p - a) + s * (t.dot(q - a) - t.dot(p - a));
    lo = std::min(lo, along);
    hi = std::max(hi, along);
  };
  if (f.kind == FeatureKind::Face && f.ordered) {
    for (int k = 0; k < f.count; ++k) cross(f.points[k], f.points[(k + 1) % f.count]);
  } else {
    for (int i = 0; i < f.count; ++i)
      for (int j = i + 1; j < f.count; ++j) cross(f.points[i], f.points[j]);
  }
  if (!(lo <= hi)) lo = hi = t.dot(supportWorld(body, -n) - a);
  return 0.5 * (std::clamp(lo, 0.0, length) + std::clamp(hi, 0.0, length));
}

}  // namespace

bool collideEdge(const Pose& body, const MeshWall& wall, int edge, double reach, ContactGeometry& out,
                 const ContactPointOptions& options) {
  const MeshWall::Edge& e = wall.edges[meshIndex(edge)];
  Cone cone;
  if (!coneOf(wall, e, cone)) return false;
  const Vec3& a = wall.vertices[meshIndex(e.v0)];
  const Vec3 ab = wall.vertices[meshIndex(e.v1)] - a;
  const double length = ab.norm();
  const Vec3 t = ab / length;
  // A body whose bounding sphere stays beyond reach of the segment cannot touch it: the
  // cone's search (some 50 support queries) is for bodies at the edge.
  const Vec3 nearest = a + std::clamp(t.dot(body.position - a), 0.0, length) * t;
  const double bound = body.shape->boundingRadius + reach;
  if ((body.position - nearest).squaredNorm() > bound * bound) return false;
  const double theta = leastDepthAngle(body, a, cone);
  // At an end of the cone a face is as deep: the face holds the contact.
  const double margin = 1e-9 * cone.span;
  if (!(theta > margin && theta < cone.span - margin)) return false;
  const Vec3 n = cone.at(theta);
  const Vec3 deepest = supportWorld(body, -n);
  const double overlap = n.dot(a - deepest);
  if (overlap <= -reach) return false;
  const double along = t.dot(deepest - a);
  if (!(along > 0 && along < length)) return false;  // past an end: the corner's
  out = ContactGeometry{};
  out.normal = -n;
  out.overlap = overlap;
  out.point = a + middleOfTouch(body, a, t, length, n, options) * t - 0.5 * overlap * n;
  return true;
}

namespace {

/// Whether a vertex of this kind is touched on its own: not inside a patch, nor a hollow.
bool touchableCorner(MeshWall::VertexKind k) {
  return k != MeshWall::VertexKind::Flat && k != MeshWall::VertexKind::Concave;
}

/// The directions from vertex v along its edges (each edge once, unit).
void spokesOf(const MeshWall& m, int v, std::vector<Vec3>& out) {
  out.clear();
  const Vec3& p = m.vertices[meshIndex(v)];
  for (int k = m.vertexFirst[meshIndex(v)]; k < m.vertexFirst[meshIndex(v) + 1]; ++k)
    for (const int w : m.triangles[meshIndex(m.vertexTriangles[meshIndex(k)])]) {
      if (w == v) continue;
      const Vec3 s = (m.vertices[meshIndex(w)] - p).normalized();
      if (std::none_of(out.begin(), out.end(), [&](const Vec3& o) { return (o - s).squaredNorm() < 1e-24; }))
        out.push_back(s);
    }
}

/// 64 directions spread evenly over the sphere (a Fibonacci lattice), made once.
const std::vector<Vec3>& sphereCover() {
  static const std::vector<Vec3> cover = [] {
    constexpr int kCover = 64;
    std::vector<Vec3> v;
    for (int k = 0; k < kCover; ++k) {
      const double z = 1 - (2 * k + 1.0) / kCover, r = std::sqrt(1 - z * z), phi = k * kPi * (3 - std::sqrt(5.0));
      v.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
    return v;
  }();
  return cover;
}

/// The compass search's sixteen ways round, as (cos, sin), made once.
const std::vector<std::pair<double, double>>& compassWays() {
  static const std::vector<std::pair<double, double>> ways = [] {
    constexpr int kWays = 16;
    std::vector<std::pair<double, double>> v;
    for (int k = 0; k < kWays; ++k) v.emplace_back(std::cos(2 * kPi * k / kWays), std::sin(2 * kPi * k / kWays));
    return v;
  }();
  return ways;
}

/// Whether n points away from every spoke by more than `margin` (a sine): the vertex's
/// normal cone, as vertexHit's; `margin` 0 takes its boundary in.
bool inCornerCone(const Vec3& n, const std::vector<Vec3>& spokes, double margin) {
  return std::all_of(spokes.begin(), spokes.end(), [&](const Vec3& s) { return n.dot(s) <= -margin; });
}

}  // namespace

bool collideVertex(const Pose& body, const MeshWall& wall, int v, double reach, ContactGeometry& out,
                   const ContactPointOptions& /*options*/) {
  if (!touchableCorner(wall.vertexKinds[meshIndex(v)])) return false;
  const Vec3& p = wall.vertices[meshIndex(v)];
  const double bound = body.shape->boundingRadius + reach;
  if ((body.position - p).squaredNorm() > bound * bound) return false;
  thread_local std::vector<Vec3> spokes;
  spokesOf(wall, v, spokes);
  // Seeds: toward the body, the triangles' normals and the ways between them and their
  // mean, and a cover of the sphere (a rim's cone reaches round the outside).
  thread_local std::vector<Vec3> seeds;
  seeds.clear();
  Vec3 mean = Vec3::Zero();
  for (int k = wall.vertexFirst[meshIndex(v)]; k < wall.vertexFirst[meshIndex(v) + 1]; ++k)
    mean += wall.normals[meshIndex(wall.vertexTriangles[meshIndex(k)])];
  if (mean.squaredNorm() > 0) mean.normalize();
  seeds.push_back(mean);
  if ((body.position - p).squaredNorm() > 0) seeds.push_back((body.position - p).normalized());
  for (int k = wall.vertexFirst[meshIndex(v)]; k < wall.vertexFirst[meshIndex(v) + 1]; ++k) {
    const Vec3& n = wall.normals[meshIndex(wall.vertexTriangles[meshIndex(k)])];
    for (const double s : {0.35, 0.7, 0.95}) seeds.push_back((mean + s * (n - mean)).normalized());
  }
  const std::vector<Vec3>& cover = sphereCover();
  seeds.insert(seeds.end(), cover.begin(), cover.end());
  // The least depth over every direction, not the cone's alone: inside a flat-faced body
  // each face's direction is a least of its own, and the cone may hold a far face's while
  // the nearest lies outside it, where a face or an edge of the wall holds the contact. A
  // compass search from each of the three best seeds, sixteen ways round (the depth of a
  // flat-faced body has creases, where one search may stall), halving its step when none
  // is better; the least of the three.
  thread_local std::vector<std::pair<double, Vec3>> starts;
  starts.clear();
  for (const Vec3& s : seeds)
    if (s.squaredNorm() > 0) starts.emplace_back(depthAlong(body, p, s), s);
  // A seed along which the body lies wholly beyond the plane through the corner by more
  // than reach proves it apart: no search (the least depth is below any seed's).
  for (const auto& [d, s] : starts)
    if (d <= -reach) return false;
  const std::size_t tries = std::min<std::size_t>(3, starts.size());
  std::partial_sort(starts.begin(), starts.begin() + static_cast<std::ptrdiff_t>(tries), starts.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  Vec3 n = Vec3::Zero();
  double least = std::numeric_limits<double>::infinity();
  // Each search stops after kBudget support queries: along a crease of a flat-faced body it
  // zigzags with steps too short to matter, and a grain at a hopper's rim met dozens of
  // corners a step.
  constexpr int kBudget = 400;
  const std::vector<std::pair<double, double>>& ways = compassWays();
  for (std::size_t t = 0; t < tries; ++t) {
    auto [d, m] = starts[t];
    int queries = 0;
    for (double step = 0.25; step > 1e-9 && queries < kBudget;) {
      const Vec3 u = m.unitOrthogonal(), w = m.cross(u);
      bool moved = false;
      for (std::size_t k = 0; k < ways.size() && !moved; ++k) {
        const Vec3 x = (m + step * (ways[k].first * u + ways[k].second * w)).normalized();
        ++queries;
        if (const double dx = depthAlong(body, p, x); dx < d) {
          d = dx;
          m = x;
          moved = true;
        }
      }
      if (!moved) step *= 0.5;
    }
    if (d < least) {
      least = d;
      n = m;
    }
  }
  if (!(least < std::numeric_limits<double>::infinity())) return false;
  // Outside the cone, or on its boundary, an edge or a face is as deep: it holds the contact.
  if (!inCornerCone(n, spokes, 1e-9)) return false;
  const double overlap = n.dot(p - supportWorld(body, -n));
  if (overlap <= -reach) return false;
  out = ContactGeometry{};
  out.normal = -n;
  out.overlap = overlap;
  out.point = p - 0.5 * overlap * n;
  return true;
}

void collideWithMesh(const Pose& body, const MeshWall& wall, const std::vector<int>& near, double reach,
                     std::vector<MeshHit>& hits, const ContactPointOptions& options) {
  if (body.shape->kind == geometry::ShapeKind::Sphere) {
    collideSphereWithMesh(body, wall, near, reach, hits, options);
    return;
  }
  hits.clear();
  thread_local std::vector<int> features;  // kept from call to call: no allocation a step
  features.clear();
  for (const int t : near) {
    features.push_back(wall.patchFeature(wall.patchOf[meshIndex(t)]));
    for (const int e : wall.triangleEdges[meshIndex(t)]) {
      const MeshWall::EdgeKind kind = wall.edges[meshIndex(e)].kind;
      if (kind == MeshWall::EdgeKind::Convex || kind == MeshWall::EdgeKind::Boundary)
        features.push_back(wall.edgeFeature(e));
    }
    for (const int v : wall.triangles[meshIndex(t)])
      if (touchableCorner(wall.vertexKinds[meshIndex(v)])) features.push_back(wall.vertexFeature(v));
  }
  hitsOf(
      wall, features, hits,
      [&](int f, ContactGeometry& g) { return holds(collidePatch(body, wall, f, reach, g, options, &near)); },
      [&](int e, ContactGeometry& g) { return collideEdge(body, wall, e, reach, g, options); },
      [&](int v, ContactGeometry& g) { return collideVertex(body, wall, v, reach, g, options); });
}

}  // namespace cdem::collision
