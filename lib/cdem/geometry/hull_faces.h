#pragma once
// From the triangle hull to merged polygonal faces, with their edges: one attempt at a
// tolerance (ConvexPolyhedron::fromPoints tries larger ones).
#include <optional>
#include <vector>

#include "cdem/geometry/convex_polyhedron.h"

namespace cdem::geometry::detail {

struct HullResult {
  std::vector<Vec3> vertices;
  std::vector<Face> faces;
  std::vector<ConvexPolyhedron::Edge> edges;
};

/// Fills the edge list; false if some edge is not shared by exactly two faces in opposite
/// directions (not a closed oriented 2-manifold).
bool collectEdges(const std::vector<Face>& faces, std::vector<ConvexPolyhedron::Edge>& edges);

/// One attempt at tolerance eps; nullopt if the merged faces are inconsistent (then a larger
/// tolerance is tried). Degenerate input throws.
std::optional<HullResult> hullAttempt(const std::vector<Vec3>& input, double eps);

}  // namespace cdem::geometry::detail
