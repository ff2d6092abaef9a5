#include "cdem/collision/mesh_contact.h"

namespace cdem::collision {
namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

/// Whether p projects into triangle t along n: on the inner side of each edge, to `slack`.
bool over(const MeshWall& m, int t, const Vec3& n, const Vec3& p, double slack) {
  const auto& c = m.triangles[at(t)];
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = m.vertices[at(c[at(k)])];
    const Vec3& b = m.vertices[at(c[at((k + 1) % 3)])];
    const Vec3 edge = b - a;
    // Signed distance of p from the edge, in the plane, positive inside (counter-clockwise).
    if (n.dot(edge.cross(p - a)) < -slack * edge.norm()) return false;
  }
  return true;
}

}  // namespace

int triangleUnder(const MeshWall& wall, int patch, const Vec3& point, double slack) {
  const MeshWall::Patch& p = wall.patches[at(patch)];
  for (int k = p.first; k < p.first + p.count; ++k) {
    const int t = wall.patchTriangles[at(k)];
    if (over(wall, t, p.normal, point, slack)) return t;
  }
  return -1;
}

PatchTouch collidePatch(const Pose& body, const MeshWall& wall, int patch, double reach, ContactGeometry& out,
                        const ContactPointOptions& options) {
  if (!collidePlane(body, planeOf(wall.patches[at(patch)]), reach, out, options)) return PatchTouch::Apart;
  // A point on a shared edge, or a hair beyond the patch's rim by round-off, is over it.
  const double slack = 1e-12 * wall.size;
  return triangleUnder(wall, patch, out.point, slack) >= 0 ? PatchTouch::Inside : PatchTouch::Outside;
}

}  // namespace cdem::collision
