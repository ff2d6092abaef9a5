// Moving every face of a polyhedron inward: the core of a rounded body.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cdem/geometry/convex_polyhedron.h"

namespace cdem::geometry {
namespace {

}  // namespace

ConvexPolyhedron ConvexPolyhedron::shrunk(double distance) const {
  if (!std::isfinite(distance) || distance < 0.0)
    throw Error("shrunk: distance must be finite and >= 0, got " + formatNumber(distance));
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
  const Error degenerate("shrunk: moving every face inward by " + formatNumber(distance) +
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

}  // namespace cdem::geometry
