// A mesh wall's features against what its shape says: a tessellated floor is one patch
// with the plane's own bits, however it is cut; a cube seen from outside has convex edges
// and corners, a cup seen from inside concave ones; an open sheet has a rim; a ridge and a
// groove bend the ways they look; and coplanar triangles stay one patch within the flat
// tolerance, and no further.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

#include "cdem/collision/mesh_wall.h"
#include "test_meshes.h"

namespace cdem::collision {
namespace {

using Kind = MeshWall::EdgeKind;
using VKind = MeshWall::VertexKind;
using testing::cube;
using testing::grid;

std::size_t count(const MeshWall& m, Kind k) {
  return static_cast<std::size_t>(
      std::count_if(m.edges.begin(), m.edges.end(), [&](const MeshWall::Edge& e) { return e.kind == k; }));
}
std::size_t count(const MeshWall& m, VKind k) {
  return static_cast<std::size_t>(std::count(m.vertexKinds.begin(), m.vertexKinds.end(), k));
}

TEST(MeshWall, AFloorIsOnePatchWithThePlanesBits) {
  for (const int n : {2, 3, 11}) {  // 2, 8 and 200 triangles
    const MeshWall m = grid(n, 0.1, 7u + static_cast<unsigned>(n));
    ASSERT_EQ(m.triangles.size(), static_cast<std::size_t>(2 * (n - 1) * (n - 1)));
    ASSERT_EQ(m.patches.size(), 1u) << n;
    // The bits of [[plane]]'s z = 0: normal (0, 0, 1) with no -0, offset +0.
    const MeshWall::Patch& p = m.patches[0];
    EXPECT_EQ(p.normal, Vec3(0, 0, 1));
    EXPECT_FALSE(std::signbit(p.normal.x()) || std::signbit(p.normal.y()));
    EXPECT_EQ(p.offset, 0.0);
    EXPECT_EQ(p.count, static_cast<int>(m.triangles.size()));
    EXPECT_EQ(count(m, Kind::Boundary), static_cast<std::size_t>(4 * (n - 1)));
    EXPECT_EQ(count(m, Kind::Convex) + count(m, Kind::Concave), 0u);
    EXPECT_EQ(count(m, VKind::Boundary), static_cast<std::size_t>(4 * (n - 1)));
    EXPECT_EQ(count(m, VKind::Flat), static_cast<std::size_t>((n - 2) * (n - 2)));
    // Every triangle's edges are the mesh's, each naming it.
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int e : m.triangleEdges[t]) {
        const MeshWall::Edge& edge = m.edges[static_cast<std::size_t>(e)];
        EXPECT_TRUE(edge.tri0 == static_cast<int>(t) || edge.tri1 == static_cast<int>(t));
      }
  }
}

TEST(MeshWall, ACubeFromOutsideHasConvexEdgesAndCorners) {
  const MeshWall m = cube(false);
  EXPECT_EQ(m.patches.size(), 6u);
  EXPECT_EQ(m.edges.size(), 18u);  // 12 of the cube, 6 face diagonals
  EXPECT_EQ(count(m, Kind::Convex), 12u);
  EXPECT_EQ(count(m, Kind::Flat), 6u);
  EXPECT_EQ(count(m, VKind::Convex), 8u);
  for (const MeshWall::Patch& p : m.patches) {
    EXPECT_EQ(p.count, 2);
    EXPECT_NEAR(p.normal.cwiseAbs().maxCoeff(), 1.0, 0.0) << "axis-aligned faces: exact normals";
  }
  // The -z face: the first patch, facing down, n . x = 0.
  EXPECT_EQ(m.patches[0].normal, Vec3(0, 0, -1));
  EXPECT_EQ(m.patches[0].offset, 0.0);
}

TEST(MeshWall, ACupFromInsideHasConcaveCreasesAndARim) {
  const MeshWall m = cube(true, false);
  EXPECT_EQ(m.patches.size(), 5u);
  EXPECT_EQ(count(m, Kind::Concave), 8u);  // 4 round the floor, 4 up the corners
  EXPECT_EQ(count(m, Kind::Boundary), 4u);
  EXPECT_EQ(count(m, Kind::Convex), 0u);
  EXPECT_EQ(count(m, VKind::Concave), 4u);
  EXPECT_EQ(count(m, VKind::Boundary), 4u);
  EXPECT_EQ(m.patches[0].normal, Vec3(0, 0, 1)) << "the floor faces up, into the cup";
  // The closed vessel: no rim, every corner concave.
  const MeshWall closed = cube(true);
  EXPECT_EQ(count(closed, Kind::Concave), 12u);
  EXPECT_EQ(count(closed, VKind::Concave), 8u);
}

TEST(MeshWall, ARidgeIsConvexAndAGrooveConcave) {
  // Two triangles sharing the edge (0, 0, 0)-(0, 1, 0), their far corners at x = -1 and
  // x = 1, raised or lowered by 0.2: a roof or a valley, both facing up.
  for (const double z : {-0.2, 0.2}) {
    std::vector<Vec3> v = {{0, 0, 0}, {0, 1, 0}, {-1, 0.5, z}, {1, 0.5, z}};
    const MeshWall m = buildMeshWall(v, {{0, 1, 2}, {1, 0, 3}});
    ASSERT_GT(m.normals[0].z(), 0.0);
    ASSERT_GT(m.normals[1].z(), 0.0);
    ASSERT_EQ(m.patches.size(), 2u);
    const auto shared = std::find_if(m.edges.begin(), m.edges.end(), [](const MeshWall::Edge& e) { return e.tri1 >= 0; });
    ASSERT_NE(shared, m.edges.end());
    EXPECT_EQ(shared->kind, z < 0 ? Kind::Convex : Kind::Concave) << z;
  }
}

TEST(MeshWall, ASaddleVertexHasBothBends) {
  // A fan about the origin whose four corners go alternately up and down (a saddle): the
  // edges up to the raised corners are ridges, those down to the lowered ones grooves.
  const std::vector<Vec3> v = {{0, 0, 0}, {1, 0, 0.3}, {0, 1, -0.3}, {-1, 0, 0.3}, {0, -1, -0.3}};
  const MeshWall m = buildMeshWall(v, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}});
  EXPECT_EQ(m.vertexKinds[0], VKind::Saddle);
  EXPECT_EQ(count(m, Kind::Convex), 2u);
  EXPECT_EQ(count(m, Kind::Concave), 2u);
}

TEST(MeshWall, CoplanarWithinTheToleranceIsOnePatchAndBeyondItIsNot) {
  // Single-precision noise (1e-8 of the size) off the plane: still one floor.
  const MeshWall noisy = grid(11, 0.1, 3u, 1e-8 * 0.1);
  EXPECT_EQ(noisy.patches.size(), 1u);
  EXPECT_NEAR(noisy.patches[0].normal.z(), 1.0, 1e-12);
  // A bump of a thousandth of the size is a surface of its own patches.
  const MeshWall bumpy = grid(11, 0.1, 3u, 1e-3 * 0.1);
  EXPECT_GT(bumpy.patches.size(), 10u);
  EXPECT_GT(count(bumpy, Kind::Convex), 0u);
  EXPECT_GT(count(bumpy, Kind::Concave), 0u);
  // A patch's triangles are ascending, and the patches together hold each triangle once.
  std::vector<int> seen;
  for (const MeshWall::Patch& p : bumpy.patches) {
    EXPECT_TRUE(std::is_sorted(bumpy.patchTriangles.begin() + p.first,
                               bumpy.patchTriangles.begin() + p.first + p.count));
    for (int k = p.first; k < p.first + p.count; ++k) seen.push_back(bumpy.patchTriangles[static_cast<std::size_t>(k)]);
  }
  std::sort(seen.begin(), seen.end());
  for (std::size_t t = 0; t < seen.size(); ++t) EXPECT_EQ(seen[t], static_cast<int>(t));
  EXPECT_EQ(seen.size(), bumpy.triangles.size());
}

}  // namespace
}  // namespace cdem::collision
