// Mesh files: known solids in OBJ, ASCII STL and binary STL load with the right welded
// topology, volume and hull; every kind of broken file is refused with a message that
// names the file and the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>

#include "cdem/io/mesh_file.h"
#include "mesh_test_files.h"

namespace cdem::io {
namespace {

using namespace cdem::io::testing;

class MeshFormats : public ::testing::TestWithParam<Format> {
 protected:
  std::string write(const TestMesh& m, const std::string& stem) {
    const std::string path = dir_.file(stem + "_" + formatName(GetParam()) + extension(GetParam()));
    writeMesh(m, GetParam(), path);
    return path;
  }
  TempDir dir_;
};

TEST_P(MeshFormats, UnitCube) {
  const std::string path = write(unitCube(), "cube");
  const MeshData m = loadMesh(path);
  EXPECT_EQ(m.path, path);
  EXPECT_EQ(m.vertices.size(), 8u);  // STL repeats corners: welding joins them
  EXPECT_EQ(m.triangleCount(), 12u);
  EXPECT_TRUE(m.closed);
  EXPECT_EQ(m.boundaryEdges, 0u);
  EXPECT_EQ(m.nonManifoldEdges, 0u);
  EXPECT_EQ(m.misorientedEdges, 0u);
  EXPECT_EQ(m.parts, 1u);
  EXPECT_NEAR(m.volume, 1.0, 1e-12);
  EXPECT_NEAR((m.size() - Vec3(1, 1, 1)).norm(), 0.0, 1e-12);

  const MeshHull h = convexHullOf(m);
  EXPECT_EQ(h.vertices.size(), 8u);
  EXPECT_NEAR(h.hullVolume, 1.0, 1e-12);
  EXPECT_NEAR(h.meshVolume, 1.0, 1e-12);
  EXPECT_NEAR((h.centroid - Vec3(0.5, 0.5, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(h.warnings.empty()) << h.warnings.front();
}

TEST_P(MeshFormats, RegularTetrahedron) {
  const double a = 0.01;
  const std::string path = write(regularTetrahedron(a), "tetra");
  const MeshData m = loadMesh(path);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.triangleCount(), 4u);
  EXPECT_TRUE(m.closed);
  const double volume = a * a * a / (6.0 * std::sqrt(2.0));
  // The coordinates are irrational, and assimp and STL hold them in single precision
  // (about 6e-8 relative).
  const double tol = 1e-6;
  EXPECT_NEAR(m.volume / volume, 1.0, tol);
  const MeshHull h = convexHullOf(m);
  EXPECT_EQ(h.vertices.size(), 4u);
  EXPECT_NEAR(h.hullVolume / volume, 1.0, tol);
  EXPECT_TRUE(h.warnings.empty()) << h.warnings.front();
}

TEST_P(MeshFormats, LShapeIsNotConvex) {
  const std::string path = write(lShape(), "ell");
  const MeshData m = loadMesh(path);
  EXPECT_EQ(m.vertices.size(), 16u);
  EXPECT_EQ(m.triangleCount(), 28u);
  EXPECT_TRUE(m.closed);
  EXPECT_NEAR(m.volume, 3.0, 1e-12);
  const MeshHull h = convexHullOf(m);
  EXPECT_EQ(h.vertices.size(), 10u);
  EXPECT_NEAR(h.hullVolume, 3.5, 1e-12);
  ASSERT_EQ(h.warnings.size(), 1u);
  // 3.5 / 3 = 1.1667
  EXPECT_EQ(h.warnings[0],
            path + ": not convex; using its convex hull, whose volume is 1.17x the mesh's");
}

TEST_P(MeshFormats, ScaleGivesMetres) {
  const std::string path = write(unitCube(), "cube_mm");
  const MeshData m = loadMesh(path, 0.001);
  EXPECT_NEAR(m.volume, 1e-9, 1e-21);
  EXPECT_NEAR(m.size().maxCoeff(), 0.001, 1e-15);
  EXPECT_EQ(m.vertices.size(), 8u);
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshFormats,
                         ::testing::Values(Format::Obj, Format::AsciiStl, Format::BinaryStl,
                                           Format::Off, Format::AsciiPly, Format::BinaryPly,
                                           Format::BigEndianPly),
                         [](const auto& p) { return std::string(formatName(p.param)); });

/// loadMesh(path) must throw cdem::Error whose text starts with the path and holds every part.
void expectRefused(const std::string& path, std::initializer_list<std::string> parts,
                   double scale = 1.0) {
  expectRefusedAs([&] { loadMesh(path, scale); }, path, parts);
}

TEST(MeshFile, MissingFile) {
  expectRefused("no/such/mesh.obj", {"no such file"});
}

TEST(MeshFile, Directory) {
  TempDir dir;
  expectRefused(dir.path().string(), {"is a directory"});
}

TEST(MeshFile, EmptyFile) {
  TempDir dir;
  writeText("", dir.file("empty.stl"));
  expectRefused(dir.file("empty.stl"), {"empty"});
  // A file with text but no geometry.
  writeText("# A comment, and no vertices or faces at all.\n# Another comment line.\n",
            dir.file("blank.obj"));
  expectRefused(dir.file("blank.obj"), {"no vertices"});
}

TEST(MeshFile, UnknownFormat) {
  TempDir dir;
  writeObj(unitCube(), dir.file("cube.notamesh"));
  expectRefused(dir.file("cube.notamesh"), {"unknown mesh format '.notamesh'", ".obj", ".stl"});
  writeObj(unitCube(), dir.file("cube"));
  expectRefused(dir.file("cube"), {"unknown mesh format (no extension)"});
}

TEST(MeshFile, GarbageBytes) {
  TempDir dir;
  std::string bytes;
  std::uint32_t x = 12345;
  for (int k = 0; k < 1001; ++k) {  // not 84 + 50 n bytes, and not "solid ..."
    x = x * 1664525u + 1013904223u;
    bytes.push_back(static_cast<char>(x >> 24));
  }
  bytes[0] = 'X';
  writeBytes(bytes, dir.file("garbage.stl"));
  expectRefused(dir.file("garbage.stl"), {"is not a readable STL file"});
}

TEST(MeshFile, FaceWithMissingVertex) {
  TempDir dir;
  writeText("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", dir.file("bad_index.obj"));
  try {
    loadMesh(dir.file("bad_index.obj"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(dir.file("bad_index.obj") + ": ", 0), 0u) << e.what();
  }
}

// OFF and PLY are read by our own readers (assimp's failed under fuzzing): every fault
// names the line, or for binary PLY the element, and what would be valid.
std::string offTetra(const std::string& faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n") {
  return "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + faces;
}

TEST(MeshFile, MalformedOffNamesTheLine) {
  TempDir dir;
  const auto refused = [&](const std::string& text, std::initializer_list<std::string> parts) {
    writeText(text, dir.file("bad.off"));
    expectRefused(dir.file("bad.off"), parts);
  };
  writeText(offTetra(), dir.file("good.off"));
  EXPECT_NEAR(loadMesh(dir.file("good.off")).volume, 1.0 / 6.0, 1e-15);
  refused("COFF\n4 4 6\n", {"line 1", "starts with the word OFF", "COFF"});
  refused("OFF\n4 four\n", {"line 2", "counts line"});
  refused("OFF\n4 4 6\n0 0 0\n1 0 0\n0 x 0\n0 0 1\n3 0 2 1\n", {"line 5", "three numbers, x y z"});
  refused(offTetra("3 0 2 1\n3 0 1 9\n3 0 3 2\n3 1 2 3\n"),
          {"line 8", "face corner '9' is not a vertex index from 0 to 3"});
  // The input on which assimp read out of bounds: a corner that is not a number.
  refused(offTetra("3 0 2 1\n3 0 1 z\n3 0 3 2\n3 1 2 3\n"), {"line 8", "face corner 'z'"});
  refused(offTetra("3 0 2 1\n2 0 1\n3 0 3 2\n3 1 2 3\n"), {"line 8", "3 or more"});
  refused(offTetra("3 0 2 1\n3 0 1 3\n"), {"ends after 2 of its 4 faces"});
  // A count far beyond the file is not trusted for memory: reading ends at the last line.
  refused("OFF\n1000000000 1 0\n0 0 0\n", {"line 3", "ends after 1 of its 1000000000 vertices"});
}

std::string plyTetra(const std::string& header, const std::string& body) {
  return "ply\nformat ascii 1.0\n" + header + "end_header\n" + body;
}
const std::string kPlyTetraHeader =
    "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\n";
const std::string kPlyTetraVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
const std::string kPlyTetraFaces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(MeshFile, MalformedPlyNamesTheLineOrElement) {
  TempDir dir;
  const auto refused = [&](const std::string& text, std::initializer_list<std::string> parts) {
    writeBytes(text, dir.file("bad.ply"));
    expectRefused(dir.file("bad.ply"), parts);
  };
  writeText(plyTetra(kPlyTetraHeader, kPlyTetraVertices + kPlyTetraFaces), dir.file("good.ply"));
  EXPECT_NEAR(loadMesh(dir.file("good.ply")).volume, 1.0 / 6.0, 1e-15);

  refused("plx\n", {"line 1", "starts with the line 'ply'"});
  // The input that held assimp for 25 s: a property of no PLY type.
  refused(plyTetra("element vertex 4\nproperty flot x\n", ""),
          {"line 4 of the PLY header", "PLY types", "uchar"});
  refused(plyTetra("element vertex 4\nproperty list float int vertex_indices\n", ""),
          {"line 4 of the PLY header", "integer type"});
  refused(plyTetra("elemnt vertex 4\n", ""), {"line 3 of the PLY header", "not a header line"});
  refused(plyTetra("property float x\n", ""), {"line 3", "before any element"});
  refused("ply\nformat binary 1.0\nend_header\n", {"line 2", "format 'binary'"});
  refused("ply\nelement vertex 4\nend_header\n", {"line 2", "before the format line"});
  refused("ply\nformat ascii 1.0\nelement vertex 4\n", {"no end_header line", "truncated"});
  refused(plyTetra("element vertex 999999999\nproperty float x\nproperty float y\n"
                   "property float z\n", kPlyTetraVertices),
          {"declares 999999999 'vertex' elements (line 3)", "corrupt or truncated"});
  refused(plyTetra("element vertex 4\nproperty float x\nproperty float z\n", ""),
          {"vertex element (line 3", "x, y and z"});
  refused(plyTetra("element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 4\nproperty list uchar int corners\n",
                   kPlyTetraVertices + kPlyTetraFaces),
          {"face element (line 7", "vertex_indices"});
  refused(plyTetra(kPlyTetraHeader, "0 0 0\n1 abc 0\n0 1 0\n0 0 1\n" + kPlyTetraFaces),
          {"line 11: 'abc' is not a number (vertex 1 of 4, property y)"});
  refused(plyTetra(kPlyTetraHeader, kPlyTetraVertices + "3 0 2 1\n3 0 1 7\n3 0 3 2\n3 1 2 3\n"),
          {"line 15: face 1 has the corner 7, which is not a vertex index from 0 to 3"});
  refused(plyTetra(kPlyTetraHeader, kPlyTetraVertices + "3 0 2 1\n3 0 1"),
          {"the file ends inside face 1 of 4", "truncated"});
  // Binary: the same faults are named by element.
  TestMesh tetra = regularTetrahedron(1.0);
  std::string bytes = binaryPly(tetra, false);
  refused(bytes.substr(0, bytes.size() - 3), {"the file ends inside face 3 of 4", "truncated"});
  bytes[bytes.size() - 4] = 9;  // the last corner of the last face (little-endian)
  refused(bytes, {"face 3 has the corner 9", "from 0 to 3"});
}

TEST(MeshFile, PlyPointsAndLinesAreNoSurface) {
  TempDir dir;
  writeText(plyTetra(kPlyTetraHeader, kPlyTetraVertices + "1 0\n2 0 1\n2 1 2\n1 3\n"),
            dir.file("lines.ply"));
  expectRefused(dir.file("lines.ply"), {"contains no triangles (4 points or lines only)"});
  // Polygons become fans: a cube of quads loads as 12 triangles.
  std::string cube = "ply\nformat ascii 1.0\nelement vertex 8\nproperty int x\nproperty int y\n"
                     "property int z\nelement face 6\nproperty list uchar int vertex_indices\n"
                     "end_header\n";
  for (int k = 0; k < 8; ++k)
    cube += std::to_string(k & 1) + " " + std::to_string((k >> 1) & 1) + " " + std::to_string((k >> 2) & 1) + "\n";
  cube += "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
  writeText(cube, dir.file("quads.ply"));
  const MeshData m = loadMesh(dir.file("quads.ply"));
  EXPECT_EQ(m.triangleCount(), 12u);
  EXPECT_NEAR(m.volume, 1.0, 1e-15);
}

TEST(MeshFile, OpenMeshNamesBoundaryEdges) {
  TempDir dir;
  TestMesh m = unitCube();
  m.triangles.resize(10);  // drop the x = 1 face: a square hole of 4 edges
  for (Format f : {Format::Obj, Format::AsciiStl, Format::BinaryStl, Format::Off,
                   Format::AsciiPly, Format::BinaryPly}) {
    const std::string path = dir.file(std::string("open_") + formatName(f) + extension(f));
    writeMesh(m, f, path);
    expectRefused(path, {"not closed", "4 edges belong to only one triangle", "watertight"});
    // readMesh reports the facts without refusing.
    const MeshData data = readMesh(path);
    EXPECT_FALSE(data.closed);
    EXPECT_EQ(data.boundaryEdges, 4u);
    EXPECT_EQ(data.triangleCount(), 10u);
  }
}

TEST(MeshFile, NonManifoldEdges) {
  TempDir dir;
  TestMesh m = unitCube();
  m.triangles.push_back(m.triangles[0]);  // a repeated triangle: its 3 edges have 3 users
  writeObj(m, dir.file("repeated.obj"));
  expectRefused(dir.file("repeated.obj"),
                {"not closed", "3 edges are shared by more than two triangles"});
}

TEST(MeshFile, FlatMesh) {
  TempDir dir;
  TestMesh square;
  square.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  square.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 2, 1}, {0, 3, 2}};  // both sides
  for (Format f : {Format::Obj, Format::BinaryStl}) {
    const std::string path = dir.file(std::string("flat_") + formatName(f) + extension(f));
    writeMesh(square, f, path);
    expectRefused(path, {"degenerate mesh", "flat", "one plane", "at least 4 points"});
  }
  TestMesh line;
  line.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  line.triangles = {{0, 1, 2}};
  writeObj(line, dir.file("line.obj"));
  expectRefused(dir.file("line.obj"), {"degenerate mesh", "one line"});
}

TEST(MeshFile, NanCoordinate) {
  TempDir dir;
  writeText("v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
            dir.file("nan.obj"));
  expectRefused(dir.file("nan.obj"), {"not a finite number", "nan"});
  // assimp reads these as finite numbers (NaN as 0), so cdem checks the vertex lines itself.
  for (const char* bad : {"NaN", "-nan", "INF", "1e999", "0x"}) {
    writeText(std::string("# a tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 ") + bad +
                  " 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
              dir.file("bad.obj"));
    expectRefused(dir.file("bad.obj"),
                  {"bad.obj", "line 4: vertex 3", std::string("'") + bad + "'", "not a finite number"});
  }
  TestMesh m = unitCube();
  m.points[5].y() = std::numeric_limits<double>::infinity();
  writeMesh(m, Format::BinaryStl, dir.file("inf.stl"));
  expectRefused(dir.file("inf.stl"), {"not a finite number", "inf"});
}

TEST(MeshFile, BadScale) {
  TempDir dir;
  writeObj(unitCube(), dir.file("cube.obj"));
  expectRefused(dir.file("cube.obj"), {"scale", "> 0", "got 0"}, 0.0);
  expectRefused(dir.file("cube.obj"), {"scale", "> 0"}, -1.0);
}

TEST(MeshFile, TooManyTriangles) {
  TempDir dir;
  // A binary STL header that announces one triangle more than allowed, padded (sparsely)
  // to the length that the count implies, so that the file is otherwise well formed.
  const std::uint32_t n = static_cast<std::uint32_t>(kMaxMeshTriangles + 1);
  std::string header(80, ' ');
  putU32(header, n);
  const std::string path = dir.file("huge.stl");
  writeBytes(header, path);
  std::filesystem::resize_file(path, 84 + 50ull * n);
  expectRefused(path, {"2000001 triangles", "more than the 2000000 allowed", "simplify"});
}

TEST(MeshFile, TooLargeFile) {
  TempDir dir;
  const std::string path = dir.file("big.obj");
  writeText("v 0 0 0\n", path);
  std::filesystem::resize_file(path, kMaxMeshFileBytes + 1);  // sparse: no disk used
  expectRefused(path, {"more than the 200 MB allowed"});
}

TEST(MeshFile, InconsistentOrientationIsRepaired) {
  TempDir dir;
  TestMesh m = unitCube();
  std::swap(m.triangles[3][1], m.triangles[3][2]);  // one triangle faces inward
  writeObj(m, dir.file("mixed.obj"));
  writeObj(unitCube(), dir.file("unit.obj"));
  const MeshData raw = readMesh(dir.file("mixed.obj"));
  EXPECT_EQ(raw.misorientedEdges, 3u);
  // The pair named holds the turned triangle, which is the file's fourth.
  const auto [a, b] = raw.misorientedPair;
  ASSERT_GE(std::min(a, b), 0);
  EXPECT_TRUE(raw.fileTriangle[static_cast<std::size_t>(a)] == 3 || raw.fileTriangle[static_cast<std::size_t>(b)] == 3)
      << a << " " << b;
  EXPECT_EQ(readMesh(dir.file("unit.obj")).misorientedPair, (std::array<int, 2>{-1, -1}));
  const MeshData fixed = loadMesh(dir.file("mixed.obj"));
  EXPECT_NEAR(fixed.volume, 1.0, 1e-12);
  EXPECT_EQ(fixed.triangleCount(), 12u);
}

TEST(MeshFile, TrianglesKeepTheirNumberInTheFile) {
  TempDir dir;
  TestMesh m = unitCube();
  // A sliver (two corners the same) at the file's third triangle vanishes in welding.
  m.triangles.insert(m.triangles.begin() + 2, {m.triangles[0][0], m.triangles[0][0], m.triangles[0][1]});
  writeObj(m, dir.file("sliver.obj"));
  const MeshData read = readMesh(dir.file("sliver.obj"));
  EXPECT_EQ(read.collapsedTriangles, 1u);
  ASSERT_EQ(read.fileTriangle.size(), 12u);
  for (std::size_t t = 0; t < 12; ++t) EXPECT_EQ(read.fileTriangle[t], t < 2 ? t : t + 1) << t;
}

TEST(MeshFile, InsideOutMeshFacesOutward) {
  TempDir dir;
  writeMesh(flipped(unitCube()), Format::BinaryStl, dir.file("inside_out.stl"));
  EXPECT_NEAR(readMesh(dir.file("inside_out.stl")).volume, -1.0, 1e-12);
  EXPECT_NEAR(loadMesh(dir.file("inside_out.stl")).volume, 1.0, 1e-12);
}

TEST(MeshFile, SeparatePartsWarn) {
  TempDir dir;
  writeObj(merged(unitCube(), translated(unitCube(), Vec3(3, 0, 0))), dir.file("two.obj"));
  const MeshData m = loadMesh(dir.file("two.obj"));
  EXPECT_EQ(m.parts, 2u);
  EXPECT_NEAR(m.volume, 2.0, 1e-12);
  const MeshHull h = convexHullOf(m);
  EXPECT_NEAR(h.hullVolume, 4.0, 1e-12);  // the box [0, 4] x [0, 1] x [0, 1]
  ASSERT_EQ(h.warnings.size(), 2u);
  EXPECT_NE(h.warnings[0].find("not convex"), std::string::npos);
  EXPECT_NE(h.warnings[0].find("2.00x"), std::string::npos) << h.warnings[0];
  EXPECT_NE(h.warnings[1].find("2 separate parts"), std::string::npos) << h.warnings[1];
}

TEST(MeshFile, WeldsNearlyCoincidentCorners) {
  TempDir dir;
  // Each corner written with its own rounding noise, far below the weld tolerance.
  TestMesh cube = unitCube();
  TestMesh noisy;
  for (const auto& t : cube.triangles) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      tri[static_cast<std::size_t>(k)] = static_cast<int>(noisy.points.size());
      const double e = 1e-9 * static_cast<double>(noisy.points.size() % 7);
      noisy.points.push_back(cube.points[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] +
                             Vec3(e, -e, e));
    }
    noisy.triangles.push_back(tri);
  }
  writeObj(noisy, dir.file("noisy.obj"));
  const MeshData m = loadMesh(dir.file("noisy.obj"));
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_TRUE(m.closed);
  EXPECT_NEAR(m.volume, 1.0, 1e-7);
}

// The meshes in shapes/ are made by shapes/make_meshes.py; they must stay loadable.
TEST(MeshFile, ShippedMeshes) {
  const MeshData grain = loadMesh(CDEM_SOURCE_DIR "/shapes/grain.obj");
  const MeshHull grainHull = convexHullOf(grain);
  EXPECT_TRUE(grainHull.warnings.empty()) << grainHull.warnings.front();
  EXPECT_GT(grain.size().maxCoeff(), 0.0008);  // about 1 mm
  EXPECT_LT(grain.size().maxCoeff(), 0.0015);
  EXPECT_EQ(grainHull.vertices.size(), grain.vertices.size());  // every point is a corner

  const MeshData chip = loadMesh(CDEM_SOURCE_DIR "/shapes/chip.stl");
  const MeshHull chipHull = convexHullOf(chip);
  EXPECT_TRUE(chipHull.warnings.empty()) << chipHull.warnings.front();
  const Vec3 size = chip.size();
  EXPECT_GT(size.x(), 1.8 * size.y());  // elongated
  EXPECT_GT(size.y(), 2.5 * size.z());  // flat

  const MeshData ell = loadMesh(CDEM_SOURCE_DIR "/shapes/ell.obj");
  const MeshHull ellHull = convexHullOf(ell);
  ASSERT_EQ(ellHull.warnings.size(), 1u);
  EXPECT_NE(ellHull.warnings[0].find("not convex"), std::string::npos);
  EXPECT_NEAR(ellHull.hullVolume / ellHull.meshVolume, 3.5 / 3.0, 1e-9);
}

}  // namespace
}  // namespace cdem::io
