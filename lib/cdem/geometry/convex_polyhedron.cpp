#include "cdem/geometry/convex_polyhedron.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "cdem/geometry/hull_faces.h"

namespace cdem::geometry {
namespace {

}  // namespace

using detail::collectEdges;
using detail::hullAttempt;
using detail::HullResult;


ConvexPolyhedron ConvexPolyhedron::fromPoints(const std::vector<Vec3>& points, double relTol) {
  if (!(relTol > 0.0) || !std::isfinite(relTol) || relTol >= 1e-2)
    throw Error("convex hull: relative tolerance must be in (0, 0.01), got " + formatNumber(relTol));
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
    poly.buildAdjacency();
    return poly;
  }
  throw Error(
      "convex hull: could not build a consistent hull (input is nearly degenerate at "
      "relative tolerance " +
      formatNumber(relTol) + ")");
}

void ConvexPolyhedron::buildEdges() {
  if (!collectEdges(faces_, edges_))
    throw Error("convex polyhedron: faces do not form a closed oriented surface");
  buildAdjacency();
}

void ConvexPolyhedron::buildAdjacency() {
  vertexEdgeStart_.assign(vertices_.size() + 1, 0);
  for (const Edge& e : edges_) {
    ++vertexEdgeStart_[static_cast<std::size_t>(e.a) + 1];
    ++vertexEdgeStart_[static_cast<std::size_t>(e.b) + 1];
  }
  for (std::size_t v = 0; v < vertices_.size(); ++v) vertexEdgeStart_[v + 1] += vertexEdgeStart_[v];
  vertexEdges_.assign(static_cast<std::size_t>(vertexEdgeStart_.back()), 0);
  std::vector<int> fill(vertexEdgeStart_.begin(), vertexEdgeStart_.end() - 1);
  for (std::size_t k = 0; k < edges_.size(); ++k)
    for (int v : {edges_[k].a, edges_[k].b}) vertexEdges_[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = static_cast<int>(k);
  buildNearFaces();
}

// A direction d whose support vertex is v lies in v's cone of normals, the cone spanned by
// the normals of v's faces, and so within r of their mean direction c, r being the widest
// angle from c to one of them (a cap narrower than a hemisphere is convex). A face within
// angle a of d is then within r + a of c. The slack covers rounding in the normals and in
// the support vertex; a cone too wide for the cap keeps every face.
void ConvexPolyhedron::buildNearFaces() {
  constexpr double kSlack = 1e-6;  // rad
  std::vector<std::vector<int>> incident(vertices_.size());
  for (std::size_t f = 0; f < faces_.size(); ++f)
    for (int v : faces_[f].vertices) incident[static_cast<std::size_t>(v)].push_back(static_cast<int>(f));
  nearFaceStart_.assign(1, 0);
  nearFaces_.clear();
  for (const std::vector<int>& around : incident) {
    Vec3 c = Vec3::Zero();
    for (int f : around) c += faces_[static_cast<std::size_t>(f)].normal;
    double r = kPi;
    if (c.norm() > 1e-12) {
      c.normalize();
      r = 0;
      for (int f : around)
        r = std::max(r, std::acos(std::clamp(c.dot(faces_[static_cast<std::size_t>(f)].normal), -1.0, 1.0)));
    }
    const double reach = r + kNearFaceAngle + kSlack;
    const bool all = r + kSlack >= 0.5 * kPi || reach >= kPi;
    for (std::size_t f = 0; f < faces_.size(); ++f)
      if (all || c.dot(faces_[f].normal) >= std::cos(reach)) nearFaces_.push_back(static_cast<int>(f));
    nearFaceStart_.push_back(static_cast<int>(nearFaces_.size()));
  }
}

int ConvexPolyhedron::alignedFaceAt(const Vec3& direction, double minCos, int top) const {
  static const double kNearFaceCos = std::cos(kNearFaceAngle);
  if (!(minCos >= kNearFaceCos) || top < 0 ||
      static_cast<std::size_t>(top) + 1 >= nearFaceStart_.size())
    return alignedFace(direction, minCos);
  int best = -1;
  double bestDot = minCos;
  const auto v = static_cast<std::size_t>(top);
  for (int k = nearFaceStart_[v]; k < nearFaceStart_[v + 1]; ++k) {
    const int f = nearFaces_[static_cast<std::size_t>(k)];
    const double c = faces_[static_cast<std::size_t>(f)].normal.dot(direction);
    if (c >= bestDot) {
      bestDot = c;
      best = f;
    }
  }
  return best;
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

int ConvexPolyhedron::climb(const Vec3& d, int start) const {
  auto neighbour = [&](int v, int k) {
    const Edge& e = edges_[static_cast<std::size_t>(k)];
    return e.a == v ? e.b : e.a;
  };
  int at = start;
  double value = vertices_[static_cast<std::size_t>(start)].dot(d);
  bool tie = false;
  for (;;) {
    int next = -1;
    double nextValue = value;
    tie = false;
    for (int k : edgesAt(at)) {
      const int w = neighbour(at, k);
      const double x = vertices_[static_cast<std::size_t>(w)].dot(d);
      if (x > nextValue) {
        nextValue = x;
        next = w;
      }
      tie = tie || x == value;
    }
    if (next < 0) break;
    at = next;
    value = nextValue;
  }
  if (!tie) return at;
  // A flat top (a face or an edge square to d): the lowest index among the tied vertices
  // joined to this one, as the scan would pick.
  constexpr int kPlateau = 64;
  int seen[kPlateau];
  int count = 0, done = 0, lowest = at;
  seen[count++] = at;
  while (done < count) {
    const int v = seen[done++];
    for (int k : edgesAt(v)) {
      const int w = neighbour(v, k);
      if (vertices_[static_cast<std::size_t>(w)].dot(d) != value) continue;
      if (std::find(seen, seen + count, w) != seen + count || count == kPlateau) continue;
      seen[count++] = w;
      lowest = std::min(lowest, w);
    }
  }
  return lowest;
}

int ConvexPolyhedron::verticesAbove(const Vec3& direction, int top, double floor, int* out,
                                    int capacity) const {
  if (capacity < 1) return -1;
  int count = 0, done = 0;
  out[count++] = top;
  while (done < count) {
    const int v = out[done++];
    for (int k : edgesAt(v)) {
      const Edge& e = edges_[static_cast<std::size_t>(k)];
      const int w = e.a == v ? e.b : e.a;
      if (vertices_[static_cast<std::size_t>(w)].dot(direction) < floor) continue;
      if (std::find(out, out + count, w) != out + count) continue;
      if (count == capacity) return -1;
      out[count++] = w;
    }
  }
  std::sort(out, out + count);
  return count;
}

int ConvexPolyhedron::supportIndex(const Vec3& direction) const {
  return vertices_.size() > kScannedVertices ? climb(direction, 0) : scan(direction);
}

int ConvexPolyhedron::scan(const Vec3& direction) const {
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
