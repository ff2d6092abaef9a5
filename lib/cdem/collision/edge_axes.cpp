#include "cdem/collision/edge_axes.h"

namespace cdem::collision {

std::vector<EdgeArc> edgeArcs(const geometry::ConvexPolyhedron& hull) {
  std::vector<EdgeArc> arcs;
  const auto& v = hull.vertices();
  const auto& faces = hull.faces();
  for (const auto& e : hull.edges()) {
    EdgeArc& arc = arcs.emplace_back();
    arc.direction = (v[static_cast<std::size_t>(e.b)] - v[static_cast<std::size_t>(e.a)]).normalized();
    arc.left = faces[static_cast<std::size_t>(e.faceLeft)].normal;
    arc.right = faces[static_cast<std::size_t>(e.faceRight)].normal;
    arc.arcNormal = arc.right.cross(arc.left);
  }
  return arcs;
}

}  // namespace cdem::collision
