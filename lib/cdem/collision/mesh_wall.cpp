#include "cdem/collision/mesh_wall.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdem/geometry/triangle_edges.h"

namespace cdem::collision {
namespace {

using EdgeKind = MeshWall::EdgeKind;
using VertexKind = MeshWall::VertexKind;

/// Twice the triangle's area along its normal: summed over a patch, the patch's normal
/// weighted by area, exact where the triangles lie in a coordinate plane.
Vec3 areaNormal(const MeshWall& m, std::size_t t) {
  const auto& c = m.triangles[t];
  const Vec3& a = m.vertices[meshIndex(c[0])];
  return (m.vertices[meshIndex(c[1])] - a).cross(m.vertices[meshIndex(c[2])] - a);
}

/// -0 becomes +0, so that a floor's normal is the bits of (0, 0, 1) a plane has.
Vec3 unitWithoutNegativeZeros(Vec3 n) {
  n.normalize();
  for (int k = 0; k < 3; ++k)
    if (n[k] == 0.0) n[k] = 0.0;
  return n;
}

/// The corner of triangle t that is not on edge e.
int cornerOff(const MeshWall& m, std::size_t t, const MeshWall::Edge& e) {
  for (int v : m.triangles[t])
    if (v != e.v0 && v != e.v1) return v;
  CDEM_ASSERT(false);
  return m.triangles[t][0];
}

/// Ridge or groove, seen from the particles' side: a ridge puts the second triangle's far
/// corner behind the first triangle's plane.
EdgeKind bend(const MeshWall& m, const MeshWall::Edge& e) {
  const Vec3& n0 = m.normals[meshIndex(e.tri0)];
  const Vec3 w = m.vertices[meshIndex(cornerOff(m, meshIndex(e.tri1), e))];
  return n0.dot(w - m.vertices[meshIndex(e.v0)]) < 0.0 ? EdgeKind::Convex : EdgeKind::Concave;
}

/// Every edge once, with its triangles; an edge whose triangles' normals agree within the
/// tolerance is flat for now (the patches may still split it).
void findEdges(MeshWall& m, const FlatTolerance& tol) {
  const std::vector<geometry::EdgeUse> uses = geometry::sortedEdgeUses(m.triangles);
  m.triangleEdges.assign(m.triangles.size(), {-1, -1, -1});
  geometry::forEachEdge(uses, [&](std::size_t i, std::size_t j) {
    CDEM_ASSERT(j - i <= 2);  // the wall reader refuses edges of three triangles or more
    MeshWall::Edge e;
    e.v0 = uses[i].lo;
    e.v1 = uses[i].hi;
    e.tri0 = uses[i].triangle;
    e.tri1 = j - i == 2 ? uses[i + 1].triangle : -1;
    if (e.tri1 < 0) {
      e.kind = EdgeKind::Boundary;
    } else {
      const Vec3& n0 = m.normals[meshIndex(e.tri0)];
      const Vec3& n1 = m.normals[meshIndex(e.tri1)];
      e.kind = n0.dot(n1) > 0.0 && n0.cross(n1).norm() <= tol.sine ? EdgeKind::Flat : bend(m, e);
    }
    const int id = static_cast<int>(m.edges.size());
    for (std::size_t k = i; k < j; ++k) m.triangleEdges[meshIndex(uses[k].triangle)][meshIndex(uses[k].corner)] = id;
    m.edges.push_back(e);
  });
}

/// Grows each patch from its lowest triangle across flat edges, in triangle order, taking
/// a triangle only while its corners stay within the tolerance of the first one's plane; a
/// flat edge between two patches then bends after all.
void growPatches(MeshWall& m, const FlatTolerance& tol) {
  const double within = tol.distance * m.size;
  m.patchOf.assign(m.triangles.size(), -1);
  std::vector<int> queue;
  for (std::size_t seed = 0; seed < m.triangles.size(); ++seed) {
    if (m.patchOf[seed] >= 0) continue;
    const int patch = static_cast<int>(m.patches.size());
    const Vec3& n = m.normals[seed];
    const double offset = n.dot(m.vertices[meshIndex(m.triangles[seed][0])]);
    m.patchOf[seed] = patch;
    queue.assign(1, static_cast<int>(seed));
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (int e : m.triangleEdges[meshIndex(queue[q])]) {
        const MeshWall::Edge& edge = m.edges[meshIndex(e)];
        if (edge.kind != EdgeKind::Flat) continue;
        const int next = edge.tri0 == queue[q] ? edge.tri1 : edge.tri0;
        if (m.patchOf[meshIndex(next)] >= 0) continue;
        const Vec3& w = m.vertices[meshIndex(cornerOff(m, meshIndex(next), edge))];
        if (std::abs(n.dot(w) - offset) > within) continue;
        m.patchOf[meshIndex(next)] = patch;
        queue.push_back(next);
      }
    m.patches.push_back({});
  }
  for (MeshWall::Edge& e : m.edges)
    if (e.kind == EdgeKind::Flat && m.patchOf[meshIndex(e.tri0)] != m.patchOf[meshIndex(e.tri1)]) e.kind = bend(m, e);
}

/// Each patch's triangles, normal (by area) and offset (the mean over its corners).
void describePatches(MeshWall& m) {
  std::vector<int> count(m.patches.size(), 0);
  for (int p : m.patchOf) ++count[meshIndex(p)];
  int first = 0;
  for (std::size_t p = 0; p < m.patches.size(); ++p) {
    m.patches[p].first = first;
    first += count[p];
  }
  m.patchTriangles.assign(m.triangles.size(), -1);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    MeshWall::Patch& p = m.patches[meshIndex(m.patchOf[t])];
    m.patchTriangles[meshIndex(p.first + p.count++)] = static_cast<int>(t);
  }
  for (MeshWall::Patch& p : m.patches) {
    Vec3 sum = Vec3::Zero();
    for (int k = p.first; k < p.first + p.count; ++k) sum += areaNormal(m, meshIndex(m.patchTriangles[meshIndex(k)]));
    p.normal = unitWithoutNegativeZeros(sum);
    double offset = 0.0;
    for (int k = p.first; k < p.first + p.count; ++k)
      for (int v : m.triangles[meshIndex(m.patchTriangles[meshIndex(k)])]) offset += p.normal.dot(m.vertices[meshIndex(v)]);
    p.offset = offset / (3.0 * p.count);
  }
}

void listVertexTriangles(MeshWall& m) {
  m.vertexFirst.assign(m.vertices.size() + 1, 0);
  for (const auto& c : m.triangles)
    for (int v : c) ++m.vertexFirst[meshIndex(v) + 1];
  for (std::size_t v = 0; v < m.vertices.size(); ++v) m.vertexFirst[v + 1] += m.vertexFirst[v];
  m.vertexTriangles.assign(3 * m.triangles.size(), -1);
  std::vector<int> next(m.vertexFirst.begin(), m.vertexFirst.end() - 1);
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int v : m.triangles[t]) m.vertexTriangles[meshIndex(next[meshIndex(v)]++)] = static_cast<int>(t);
}

void classifyVertices(MeshWall& m) {
  enum : std::uint8_t { kConvex = 1, kConcave = 2, kRim = 4 };
  std::vector<std::uint8_t> seen(m.vertices.size(), 0);
  for (const MeshWall::Edge& e : m.edges) {
    const std::uint8_t bit = e.kind == EdgeKind::Convex    ? kConvex
                             : e.kind == EdgeKind::Concave ? kConcave
                             : e.kind == EdgeKind::Boundary ? kRim
                                                            : 0;
    seen[meshIndex(e.v0)] |= bit;
    seen[meshIndex(e.v1)] |= bit;
  }
  m.vertexKinds.resize(m.vertices.size());
  for (std::size_t v = 0; v < seen.size(); ++v) {
    const std::uint8_t s = seen[v];
    m.vertexKinds[v] = (s & kRim)                          ? VertexKind::Boundary
                       : (s & kConvex) && (s & kConcave) ? VertexKind::Saddle
                       : (s & kConvex)                   ? VertexKind::Convex
                       : (s & kConcave)                  ? VertexKind::Concave
                                                         : VertexKind::Flat;
  }
}

}  // namespace

MeshWall buildMeshWall(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles,
                       const FlatTolerance& tolerance) {
  MeshWall m;
  m.vertices = std::move(vertices);
  m.triangles = std::move(triangles);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : m.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  m.size = m.vertices.empty() ? 0.0 : (hi - lo).norm();
  m.normals.reserve(m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    m.normals.push_back(unitWithoutNegativeZeros(areaNormal(m, t)));
    CDEM_ASSERT(m.normals.back().allFinite());  // the wall reader drops triangles without area
  }
  findEdges(m, tolerance);
  growPatches(m, tolerance);
  describePatches(m);
  classifyVertices(m);
  listVertexTriangles(m);
  return m;
}

}  // namespace cdem::collision
