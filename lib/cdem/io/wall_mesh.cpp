#include "cdem/io/wall_mesh.h"

#include <fmt/format.h>

#include "cdem/io/mesh_readers.h"

namespace cdem::io {
namespace {

using detail::fail;

/// A triangle as the user's file numbers it.
std::size_t fileNumber(const MeshData& m, int t) { return m.fileTriangle[static_cast<std::size_t>(t)] + 1; }

std::string point(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.x(), p.y(), p.z()); }

void refuseMisoriented(const MeshData& m) {
  if (m.misorientedEdges == 0) return;
  const auto [a, b] = m.misorientedPair;
  fail(m.path, fmt::format("triangles {} and {} (counting from 1 in the file) run along their shared edge the same "
                           "way, so they disagree on which side faces the particles{}; every triangle of a wall must "
                           "face the particles' side: turn the odd ones in the CAD tool, or export again with "
                           "consistent normals",
                           fileNumber(m, std::min(a, b)), fileNumber(m, std::max(a, b)),
                           m.misorientedEdges > 1 ? fmt::format(" ({} edges are so in all)", m.misorientedEdges) : ""));
}

void refuseNonManifold(const MeshData& m) {
  if (m.nonManifoldEdges == 0) return;
  const std::vector<int>& e = m.nonManifoldExample;
  std::string triangles;
  for (std::size_t k = 2; k < e.size(); ++k) triangles += fmt::format("{}{}", k > 2 ? ", " : "", fileNumber(m, e[k]));
  fail(m.path, fmt::format("the edge from {} to {} has {} triangles ({}; counting from 1 in the file){}; an edge of a "
                           "wall joins two triangles, or is the rim of one",
                           point(m.vertices[static_cast<std::size_t>(e[0])]),
                           point(m.vertices[static_cast<std::size_t>(e[1])]), e.size() - 2, triangles,
                           m.nonManifoldEdges > 1 ? fmt::format(" ({} edges are so in all)", m.nonManifoldEdges) : ""));
}

void refuseWithoutArea(const MeshData& m) {
  // Twice the area, against the square of the size: far below any triangle a CAD tool means.
  const double least = 1e-12 * m.size().squaredNorm();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& c = m.triangles[t];
    const Vec3& a = m.vertices[static_cast<std::size_t>(c[0])];
    const Vec3 n = (m.vertices[static_cast<std::size_t>(c[1])] - a).cross(m.vertices[static_cast<std::size_t>(c[2])] - a);
    if (!(n.norm() > least))
      fail(m.path, fmt::format("triangle {} (counting from 1 in the file) has no area: its corners {}, {} and {} lie on "
                               "one line, which leaves a gap between its neighbours; remove it or export the mesh "
                               "again",
                               fileNumber(m, static_cast<int>(t)), point(a),
                               point(m.vertices[static_cast<std::size_t>(c[1])]),
                               point(m.vertices[static_cast<std::size_t>(c[2])])));
  }
}

}  // namespace

MeshData readWallMesh(const std::string& path, double scale) {
  MeshData m = readMesh(path, scale);
  refuseNonManifold(m);
  // A triangle without area has no side of its own to face: it is named as what it is.
  refuseWithoutArea(m);
  refuseMisoriented(m);
  return m;
}

collision::MeshWall meshWallOf(const MeshData& mesh) { return collision::buildMeshWall(mesh.vertices, mesh.triangles); }

}  // namespace cdem::io
