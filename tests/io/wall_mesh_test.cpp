// A wall's mesh as read: open surfaces and inward faces kept as the file has them, and a
// file whose triangles disagree on the particles' side, share an edge three ways or have
// no area refused, naming the file and the triangles by their number in it.
#include <gtest/gtest.h>

#include <string>

#include "cdem/io/wall_mesh.h"
#include "mesh_test_files.h"

namespace cdem::io {
namespace {

using namespace cdem::io::testing;
using Kind = collision::MeshWall::EdgeKind;

/// The unit cube's faces but its lid, facing inward: a cup seen by the particles in it.
TestMesh cup() {
  TestMesh m = flipped(unitCube());
  // unitCube's faces come in pairs of triangles; the lid is the pair facing +z outward.
  for (std::size_t t = 0; t < m.triangles.size(); t += 2) {
    const Vec3 n = normalOf(m, m.triangles[t]);
    if (n.z() < -0.5) {
      m.triangles.erase(m.triangles.begin() + static_cast<long>(t), m.triangles.begin() + static_cast<long>(t) + 2);
      break;
    }
  }
  return m;
}

void expectRefused(const std::string& path, std::initializer_list<std::string> parts) {
  expectRefusedAs([&] { readWallMesh(path); }, path, parts);
}

TEST(WallMesh, AnOpenCupIsReadAsItFacesAndHasConcaveCreases) {
  TempDir dir;
  for (const Format f : {Format::Obj, Format::BinaryStl, Format::AsciiPly}) {
    const std::string path = dir.file(std::string("cup") + extension(f));
    writeMesh(cup(), f, path);
    const MeshData m = readWallMesh(path, 0.1);
    EXPECT_FALSE(m.closed);
    EXPECT_EQ(m.triangleCount(), 10u);
    EXPECT_LT(m.volume, 0.0) << "not turned outward as a particle's mesh is";
    const collision::MeshWall w = meshWallOf(m);
    ASSERT_EQ(w.patches.size(), 5u) << formatName(f);
    int concave = 0, rim = 0;
    for (const auto& e : w.edges) {
      concave += e.kind == Kind::Concave;
      rim += e.kind == Kind::Boundary;
    }
    EXPECT_EQ(concave, 8);
    EXPECT_EQ(rim, 4);
    // Scaled: the floor is the plane z = 0 facing up, the far side x = 0.1 facing -x.
    bool floor = false, side = false;
    for (const auto& p : w.patches) {
      floor |= p.normal == Vec3(0, 0, 1) && p.offset == 0.0;
      side |= p.normal == Vec3(-1, 0, 0) && std::abs(p.offset + 0.1) < 1e-15;
    }
    EXPECT_TRUE(floor && side) << formatName(f);
  }
}

TEST(WallMesh, TrianglesThatDisagreeOnTheParticlesSideAreNamed) {
  TempDir dir;
  TestMesh m = floor4();
  std::swap(m.triangles[2][1], m.triangles[2][2]);  // the file's third triangle faces down
  writeObj(m, dir.file("mixed.obj"));
  // Its one shared edge is with the fourth, its own quad's other half.
  expectRefused(dir.file("mixed.obj"),
                {"triangles 3 and 4 (counting from 1 in the file)", "disagree on which side", "turn the odd ones"});
  // Three of the four turned: the first disagreeing edge is named, and how many there are.
  TestMesh most = floor4();
  for (std::size_t t = 1; t < 4; ++t) std::swap(most.triangles[t][1], most.triangles[t][2]);
  writeObj(most, dir.file("most.obj"));
  expectRefused(dir.file("most.obj"), {"triangles 1 and ", "(2 edges are so in all)"});
}

TEST(WallMesh, AnEdgeOfThreeTrianglesIsNamed) {
  TempDir dir;
  TestMesh m = floor4();
  // A fin standing on the shared edge x = 1 of the two quads.
  m.points.push_back({1, 0.5, 1});
  m.triangles.push_back({1, 4, 6});
  writeObj(m, dir.file("fin.obj"));
  expectRefused(dir.file("fin.obj"),
                {"the edge from (1, 0, 0) to (1, 1, 0) has 3 triangles (", "counting from 1 in the file",
                 "joins two triangles, or is the rim of one"});
}

TEST(WallMesh, ATriangleWithoutAreaIsNamed) {
  TempDir dir;
  TestMesh m = floor4();
  m.points.push_back({3, 0, 0});
  m.triangles.push_back({1, 2, 6});  // (1, 0, 0), (2, 0, 0), (3, 0, 0): one line
  writeObj(m, dir.file("sliver.obj"));
  expectRefused(dir.file("sliver.obj"), {"triangle 5 (counting from 1 in the file) has no area", "(3, 0, 0)",
                                         "lie on one line"});
}

}  // namespace
}  // namespace cdem::io
