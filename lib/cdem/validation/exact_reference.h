#pragma once
// Brute-force references for validating the narrow phase: slow, simple and independent of
// Bullet. Used by the tests and by `cdem validate-detection`.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "cdem/collision/narrow_phase.h"
#include "cdem/geometry/shape.h"

namespace cdem::reference {

struct WorldPolytope {
  std::vector<Vec3> vertices;
  std::vector<std::vector<Vec3>> faces;  // polygons, counter-clockwise from outside
  std::vector<Vec3> normals;
  std::vector<std::pair<Vec3, Vec3>> edges;
};

inline WorldPolytope place(const geometry::ConvexPolyhedron& core, const Vec3& x, const Quat& q) {
  WorldPolytope w;
  for (const Vec3& v : core.vertices()) w.vertices.push_back(x + q * v);
  for (const geometry::Face& f : core.faces()) {
    std::vector<Vec3> poly;
    for (int i : f.vertices) poly.push_back(w.vertices[static_cast<std::size_t>(i)]);
    w.faces.push_back(poly);
    w.normals.push_back(q * f.normal);
  }
  for (const auto& e : core.edges())
    w.edges.emplace_back(w.vertices[static_cast<std::size_t>(e.a)], w.vertices[static_cast<std::size_t>(e.b)]);
  return w;
}

inline Vec3 closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return a + t * ab;
}

/// Closest point of a convex polygon (in 3D) to p.
inline Vec3 closestOnPolygon(const Vec3& p, const std::vector<Vec3>& poly, const Vec3& n) {
  const Vec3 onPlane = p - n * n.dot(p - poly[0]);
  bool inside = true;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % poly.size()];
    if ((b - a).cross(onPlane - a).dot(n) < 0) inside = false;
  }
  if (inside) return onPlane;
  Vec3 best = poly[0];
  double bestD = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec3 c = closestOnSegment(p, poly[i], poly[(i + 1) % poly.size()]);
    if ((c - p).squaredNorm() < bestD) {
      bestD = (c - p).squaredNorm();
      best = c;
    }
  }
  return best;
}

/// Closest points between segments [a0,a1] and [b0,b1]: the interior stationary point if it
/// lies inside both, else the best of the four endpoint-to-segment projections.
inline std::pair<Vec3, Vec3> closestSegments(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  std::pair<Vec3, Vec3> best{a0, b0};
  double bestD = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec3& p, const Vec3& q) {
    if ((p - q).squaredNorm() < bestD) {
      bestD = (p - q).squaredNorm();
      best = {p, q};
    }
  };
  const Vec3 u = a1 - a0, v = b1 - b0, w = a0 - b0;
  const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w), e = v.dot(w);
  const double den = a * c - b * b;
  if (den > 1e-14 * a * c) {
    const double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
    if (s >= 0 && s <= 1 && t >= 0 && t <= 1) consider(a0 + s * u, b0 + t * v);
  }
  consider(a0, closestOnSegment(a0, b0, b1));
  consider(a1, closestOnSegment(a1, b0, b1));
  consider(closestOnSegment(b0, a0, a1), b0);
  consider(closestOnSegment(b1, a0, a1), b1);
  return best;
}

/// Exact distance between two separated convex polytopes by enumerating feature pairs;
/// returns the closest points (on A, on B).
inline std::pair<Vec3, Vec3> closestPoints(const WorldPolytope& A, const WorldPolytope& B) {
  std::pair<Vec3, Vec3> best;
  double bestD = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec3& p, const Vec3& q) {
    if ((p - q).squaredNorm() < bestD) {
      bestD = (p - q).squaredNorm();
      best = {p, q};
    }
  };
  for (const Vec3& v : A.vertices)
    for (std::size_t f = 0; f < B.faces.size(); ++f) consider(v, closestOnPolygon(v, B.faces[f], B.normals[f]));
  for (const Vec3& v : B.vertices)
    for (std::size_t f = 0; f < A.faces.size(); ++f) consider(closestOnPolygon(v, A.faces[f], A.normals[f]), v);
  for (const auto& ea : A.edges)
    for (const auto& eb : B.edges) {
      const auto [p, q] = closestSegments(ea.first, ea.second, eb.first, eb.second);
      consider(p, q);
    }
  return best;
}

/// Penetration of two overlapping convex polytopes by the separating-axis test over face
/// normals and edge-edge cross products: the axis of least overlap, oriented A -> B.
inline std::pair<double, Vec3> satPenetration(const WorldPolytope& A, const WorldPolytope& B) {
  auto extent = [](const std::vector<Vec3>& vs, const Vec3& n) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& v : vs) {
      lo = std::min(lo, v.dot(n));
      hi = std::max(hi, v.dot(n));
    }
    return std::pair{lo, hi};
  };
  double best = std::numeric_limits<double>::infinity();
  Vec3 bestAxis = Vec3::UnitZ();
  auto tryAxis = [&](Vec3 n) {
    if (n.norm() < 1e-9) return;
    n.normalize();
    const auto [aLo, aHi] = extent(A.vertices, n);
    const auto [bLo, bHi] = extent(B.vertices, n);
    // Overlap with B on the positive side of A along n, and along -n.
    const double plus = aHi - bLo, minus = bHi - aLo;
    if (plus < best) { best = plus; bestAxis = n; }
    if (minus < best) { best = minus; bestAxis = -n; }
  };
  for (const Vec3& n : A.normals) tryAxis(n);
  for (const Vec3& n : B.normals) tryAxis(n);
  for (const auto& ea : A.edges)
    for (const auto& eb : B.edges) tryAxis((ea.second - ea.first).cross(eb.second - eb.first));
  return {best, bestAxis};
}

}  // namespace cdem::reference
