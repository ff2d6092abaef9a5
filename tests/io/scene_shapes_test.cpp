// The [[shape]] types beyond the basic ones: ellipsoid, cylinder, the tetrahedron family,
// mesh files and the sand and woodchips populations. Good values fill ShapeDef; a bad
// value of each key is reported at its line with its key path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <string>

#include "cdem/io/scene_file.h"
#include "mesh_test_files.h"
#include "support/helpers.h"

namespace cdem::io {
namespace {

using namespace cdem::test;
using namespace cdem::io::testing;

const std::string kShapes = R"(# One shape of each new type.
[[material]]
name = "grain"
density = 2600

[[shape]]
name = "egg"
type = "ellipsoid"
semi_axes = [0.003, 0.002, 0.0015]
rounding = 0.0001

[[shape]]
name = "pin"
type = "cylinder"
diameter = 0.002
length = 0.006

[[shape]]
name = "spike"
type = "tetrahedron"
edge = 0.004
height_ratio = 1.5
eccentricity = 0.4

[[shape]]
name = "beach"
type = "sand"
count = 200
size = { mean = 0.002, spread = 0.2 }
elongation = { mean = 0.75, spread = 0.05 }
flatness = { mean = 0.7 }
vertices = 30
seed = 9
rounding = 0.00002

[[shape]]
name = "chips"
type = "woodchips"
)";

void expectError(const std::string& text, int line, std::initializer_list<std::string> parts) {
  try {
    parseScene(text, "shapes.toml");
    ADD_FAILURE() << "no error; expected one at line " << line;
  } catch (const InputError& e) {
    checkError(e, "shapes.toml", line, parts);
  }
}

TEST(SceneShapes, GoodValuesFillShapeDef) {
  const SceneDef s = parseScene(kShapes, "shapes.toml");
  ASSERT_EQ(s.shapes.size(), 5u);
  EXPECT_TRUE(s.warnings.empty());

  const ShapeDef& egg = s.shapes[0];
  EXPECT_EQ(egg.type, ShapeType::Ellipsoid);
  EXPECT_EQ(egg.semiAxes, Vec3(0.003, 0.002, 0.0015));
  EXPECT_DOUBLE_EQ(egg.rounding, 0.0001);
  EXPECT_EQ(egg.line, lineOf(kShapes, "[[shape]]\nname = \"egg\""));

  const ShapeDef& pin = s.shapes[1];
  EXPECT_EQ(pin.type, ShapeType::Cylinder);
  EXPECT_DOUBLE_EQ(pin.diameter, 0.002);
  EXPECT_DOUBLE_EQ(pin.length, 0.006);
  EXPECT_LT(pin.rounding, 0.0);  // the default

  const ShapeDef& spike = s.shapes[2];
  EXPECT_EQ(spike.type, ShapeType::Tetrahedron);
  EXPECT_DOUBLE_EQ(spike.edge, 0.004);
  EXPECT_DOUBLE_EQ(spike.heightRatio, 1.5);
  EXPECT_DOUBLE_EQ(spike.eccentricity, 0.4);

  const ShapeDef& beach = s.shapes[3];
  EXPECT_EQ(beach.type, ShapeType::Sand);
  const PopulationDef& p = beach.population;
  EXPECT_EQ(p.count, 200);
  EXPECT_DOUBLE_EQ(p.size.mean, 0.002);
  EXPECT_DOUBLE_EQ(p.size.spread, 0.2);
  EXPECT_DOUBLE_EQ(p.elongation.mean, 0.75);
  EXPECT_DOUBLE_EQ(p.elongation.spread, 0.05);
  EXPECT_DOUBLE_EQ(p.flatness.mean, 0.7);
  EXPECT_DOUBLE_EQ(p.flatness.spread, 0.1);  // omitted: the sand default
  EXPECT_EQ(p.vertices, 30);
  EXPECT_EQ(p.seed, 9u);
  EXPECT_DOUBLE_EQ(beach.rounding, 0.00002);

  // Woodchips with every key omitted: flat and elongated defaults.
  const ShapeDef& chips = s.shapes[4];
  EXPECT_EQ(chips.type, ShapeType::Woodchips);
  const PopulationDef& w = chips.population;
  EXPECT_EQ(w.count, 50);
  EXPECT_DOUBLE_EQ(w.size.mean, 0.01);
  EXPECT_DOUBLE_EQ(w.size.spread, 0.2);
  EXPECT_DOUBLE_EQ(w.elongation.mean, 0.5);
  EXPECT_DOUBLE_EQ(w.flatness.mean, 0.3);
  EXPECT_EQ(w.vertices, 24);
  EXPECT_EQ(w.seed, 1u);
  EXPECT_LT(chips.rounding, 0.0);
}

TEST(SceneShapes, Defaults) {
  const SceneDef s = parseScene(R"(
[[shape]]
name = "tet"
type = "tetrahedron"
edge = 0.01

[[shape]]
name = "sand"
type = "sand"
)",
                                "d.toml");
  EXPECT_DOUBLE_EQ(s.shapes[0].heightRatio, 1.0);  // regular
  EXPECT_DOUBLE_EQ(s.shapes[0].eccentricity, 0.0);
  const PopulationDef& p = s.shapes[1].population;
  EXPECT_DOUBLE_EQ(p.size.mean, 0.005);
  EXPECT_DOUBLE_EQ(p.size.spread, 0.1);
  EXPECT_DOUBLE_EQ(p.elongation.mean, 0.8);  // near-equant
  EXPECT_DOUBLE_EQ(p.flatness.mean, 0.8);
  EXPECT_EQ(p.count, 50);
  EXPECT_EQ(p.vertices, 24);
}

TEST(SceneShapes, BadValuesGiveLineAndKey) {
  struct Case {
    std::string from, to, key, part;
  };
  const Case cases[] = {
      {"semi_axes = [0.003, 0.002, 0.0015]", "semi_axes = [0.003, 0, 0.0015]",
       "shape[0].semi_axes[1]", "must be > 0"},
      {"semi_axes = [0.003, 0.002, 0.0015]", "semi_axes = [0.003, 0.002]", "shape[0].semi_axes",
       "3 numbers"},
      // A quarter of the shortest semi-axis, 1.5 mm.
      {"rounding = 0.0001", "rounding = 0.001", "shape[0].rounding", "in [0, 0.000375]"},
      {"diameter = 0.002", "diameter = -0.002", "shape[1].diameter", "must be > 0"},
      {"length = 0.006", "length = 0", "shape[1].length", "must be > 0"},
      {"length = 0.006", "length = \"long\"", "shape[1].length", "expected a number"},
      {"edge = 0.004", "edge = 0", "shape[2].edge", "must be > 0"},
      {"height_ratio = 1.5", "height_ratio = 0", "shape[2].height_ratio", "must be > 0"},
      {"eccentricity = 0.4", "eccentricity = 1.5", "shape[2].eccentricity", "in [0, 1.5)"},
      {"eccentricity = 0.4", "eccentricity = -0.1", "shape[2].eccentricity", "in [0, 1.5)"},
      {"count = 200", "count = 0", "shape[3].count", "[1, 100000]"},
      {"count = 200", "count = 100001", "shape[3].count", "[1, 100000]"},
      {"count = 200", "count = 2.5", "shape[3].count", "expected an integer"},
      {"mean = 0.002, spread = 0.2", "mean = 0, spread = 0.2", "shape[3].size.mean",
       "must be > 0"},
      {"mean = 0.002, spread = 0.2", "mean = 0.002, spread = 1.5", "shape[3].size.spread",
       "in [0, 1]"},
      {"size = { mean = 0.002, spread = 0.2 }", "size = 0.002", "shape[3].size",
       "expected a table { mean = ..., spread = ... }"},
      {"elongation = { mean = 0.75", "elongation = { mean = 1.2", "shape[3].elongation.mean",
       "in (0, 1]"},
      {"elongation = { mean = 0.75, spread = 0.05 }", "elongation = { mean = 0.75, spread = -1 }",
       "shape[3].elongation.spread", "in [0, 1]"},
      {"flatness = { mean = 0.7 }", "flatness = { mean = 0 }", "shape[3].flatness.mean",
       "in (0, 1]"},
      {"flatness = { mean = 0.7 }", "flatness = { mena = 0.7 }", "shape[3].flatness.mena",
       "did you mean 'mean'?"},
      {"vertices = 30", "vertices = 7", "shape[3].vertices", "[8, 200]"},
      {"vertices = 30", "vertices = 201", "shape[3].vertices", "[8, 200]"},
      {"vertices = 30", "vertices = [[0, 0, 0]]", "shape[3].vertices", "expected an integer"},
      {"seed = 9", "seed = -1", "shape[3].seed", "must be an integer in [0,"},
      {"rounding = 0.00002", "rounding = -0.00002", "shape[3].rounding", ">= 0"},
      {"type = \"ellipsoid\"", "type = \"elipsoid\"", "shape[0].type", "did you mean 'ellipsoid'?"},
      {"type = \"woodchips\"", "type = \"woodchip\"", "shape[4].type", "did you mean 'woodchips'?"},
      // Keys of another type.
      {"diameter = 0.002", "semi_axes = [1, 1, 1]", "shape[1].semi_axes",
       "not used by a shape of type 'cylinder'"},
      {"height_ratio = 1.5", "length = 1.5", "shape[2].length",
       "not used by a shape of type 'tetrahedron'"},
      {"vertices = 30", "edge = 30", "shape[3].edge", "not used by a shape of type 'sand'"},
      {"type = \"woodchips\"", "type = \"woodchips\"\nscale = 2", "shape[4].scale",
       "not used by a shape of type 'woodchips'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const int line = lineOf(kShapes, c.from) + (c.to.find('\n') != std::string::npos ? 1 : 0);
    expectError(replaced(kShapes, c.from, c.to), line, {c.key, c.part});
  }
}

TEST(SceneShapes, MissingRequiredKeys) {
  expectError(replaced(kShapes, "length = 0.006\n", ""),
              lineOf(kShapes, "[[shape]]\nname = \"pin\""),
              {"shape[1]", "missing required key 'length'"});
  expectError(replaced(kShapes, "semi_axes = [0.003, 0.002, 0.0015]\n", ""),
              lineOf(kShapes, "[[shape]]\nname = \"egg\""),
              {"shape[0]", "missing required key 'semi_axes'"});
}

TEST(SceneShapes, PopulationSizeReachesRegionCheck) {
  // Woodchips of 10 mm equivalent diameter are about 24 mm long (L = d / cbrt(e^2 f)),
  // and the larger ones more: a 15 mm region cannot hold them. The check uses the built
  // population's largest bounding radius (21.7 mm).
  const std::string scene = kShapes + R"(
[[interaction]]
materials = ["grain", "grain"]
collision_time = 1e-4

[[insertion]]
count = 1
shapes = "chips"
material = "grain"
region = { radius = 0.015, z_min = 0, z_max = 0.2 }
)";
  expectError(scene, lineOf(scene, "region = { radius = 0.015"),
              {"insertion[0].region.radius", "bounding radius 0.02166"});
}

// --- Mesh files ---------------------------------------------------------------------------

class SceneMeshes : public ::testing::Test {
 protected:
  void SetUp() override {
    // A 1 mm cube written in millimetres, and an L-shape in a subfolder.
    writeMesh(unitCube(), Format::BinaryStl, dir_.file("cube_mm.stl"));
    std::filesystem::create_directory(dir_.path() / "meshes");
    writeMesh(lShape(), Format::Obj, (dir_.path() / "meshes" / "ell.obj").string());
    TestMesh open = unitCube();
    open.triangles.pop_back();
    writeMesh(open, Format::Obj, dir_.file("open.obj"));
  }

  /// The scene with `shapes` as its [[shape]] tables, written next to the meshes.
  std::string writeScene(const std::string& shapes) {
    const std::string path = dir_.file("scene.toml");
    writeText(shapes, path);
    return path;
  }

  void expectLoadError(const std::string& shapes, int line,
                       std::initializer_list<std::string> parts) {
    const std::string path = writeScene(shapes);
    try {
      loadScene(path);
      ADD_FAILURE() << "no error; expected one at line " << line;
    } catch (const InputError& e) {
      checkError(e, path, line, parts);
    }
  }

  TempDir dir_;
};

const std::string kMeshShapes = R"([[shape]]
name = "cube"
type = "mesh"
file = "cube_mm.stl"
scale = 0.001
expected_size = [0.0005, 0.002]
rounding = 0.00001

[[shape]]
name = "ell"
type = "mesh"
file = "meshes/ell.obj"
)";

TEST_F(SceneMeshes, MeshFillsPolyhedronWithHull) {
  const std::string path = writeScene(kMeshShapes);
  const SceneDef s = loadScene(path);
  ASSERT_EQ(s.shapes.size(), 2u);
  const ShapeDef& cube = s.shapes[0];
  EXPECT_EQ(cube.type, ShapeType::Polyhedron);
  // Relative to the scene's folder.
  EXPECT_EQ(cube.sourceFile, (dir_.path() / "cube_mm.stl").lexically_normal().string());
  ASSERT_EQ(cube.vertices.size(), 8u);
  for (const Vec3& v : cube.vertices) EXPECT_LE(v.cwiseAbs().maxCoeff(), 0.001 + 1e-15);
  EXPECT_DOUBLE_EQ(cube.rounding, 0.00001);

  const ShapeDef& ell = s.shapes[1];
  EXPECT_EQ(ell.type, ShapeType::Polyhedron);
  EXPECT_EQ(ell.vertices.size(), 10u);
  const std::string ellPath = (dir_.path() / "meshes" / "ell.obj").lexically_normal().string();
  EXPECT_EQ(ell.sourceFile, ellPath);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0], path + ":" + std::to_string(lineOf(kMeshShapes, "meshes/ell.obj")) +
                               ": shape[1].file: " + ellPath +
                               ": not convex; using its convex hull, whose volume is 1.17x "
                               "the mesh's");
}

TEST_F(SceneMeshes, UnitsOutsideExpectedSize) {
  // Without the scale the millimetre cube reads as 1 m; the error points at what to fix.
  const std::string noScale = replaced(kMeshShapes, "scale = 0.001\n", "");
  expectLoadError(noScale, lineOf(noScale, "file = \"cube_mm.stl\""),
                  {"shape[0].file", "1 m across", "expected_size [0.0005, 0.002]",
                   "units look wrong", "millimetres, scale = 0.001 gives 0.001 m"});
  const std::string wrongScale = replaced(kMeshShapes, "scale = 0.001", "scale = 0.01");
  expectLoadError(wrongScale, lineOf(wrongScale, "scale = 0.01"),
                  {"shape[0].scale", "0.01 m across", "units look wrong", "scale = 0.001"});
  // No common unit fits: a scale for the middle of the range.
  const std::string odd = replaced(kMeshShapes, "expected_size = [0.0005, 0.002]",
                                   "expected_size = [0.04, 0.05]");
  expectLoadError(odd, lineOf(odd, "scale = 0.001"),
                  {"shape[0].scale", "units look wrong", "scale = 0.0447"});
}

TEST_F(SceneMeshes, BadMeshKeys) {
  expectLoadError(replaced(kMeshShapes, "scale = 0.001", "scale = 0"),
                  lineOf(kMeshShapes, "scale = 0.001"), {"shape[0].scale", "must be > 0"});
  expectLoadError(replaced(kMeshShapes, "expected_size = [0.0005, 0.002]",
                           "expected_size = [0.002, 0.001]"),
                  lineOf(kMeshShapes, "expected_size"), {"shape[0].expected_size[1]", ">= 0.002"});
  expectLoadError(replaced(kMeshShapes, "expected_size = [0.0005, 0.002]",
                           "expected_size = [0.002]"),
                  lineOf(kMeshShapes, "expected_size"),
                  {"shape[0].expected_size", "expected [min, max]", "1 elements"});
  expectLoadError(replaced(kMeshShapes, "file = \"cube_mm.stl\"", "file = 3"),
                  lineOf(kMeshShapes, "file = \"cube_mm.stl\""),
                  {"shape[0].file", "expected a string"});
  expectLoadError(replaced(kMeshShapes, "file = \"cube_mm.stl\"", "flie = \"cube_mm.stl\""),
                  lineOf(kMeshShapes, "file = \"cube_mm.stl\""),
                  {"shape[0].flie", "did you mean 'file'?"});
  expectLoadError(replaced(kMeshShapes, "file = \"meshes/ell.obj\"\n", ""),
                  lineOf(kMeshShapes, "[[shape]]\nname = \"ell\""),
                  {"shape[1]", "missing required key 'file'"});
  expectLoadError(replaced(kMeshShapes, "rounding = 0.00001", "edges = [1, 1, 1]"),
                  lineOf(kMeshShapes, "rounding = 0.00001"),
                  {"shape[0].edges", "not used by a shape of type 'mesh'"});
}

TEST_F(SceneMeshes, MeshErrorsCarryTheFileKeyLine) {
  const std::string missing = replaced(kMeshShapes, "meshes/ell.obj", "meshes/nope.obj");
  expectLoadError(missing, lineOf(missing, "meshes/nope.obj"),
                  {"shape[1].file: ", "nope.obj: no such file"});
  const std::string open = replaced(kMeshShapes, "meshes/ell.obj", "open.obj");
  expectLoadError(open, lineOf(open, "open.obj"),
                  {"shape[1].file: ", "open.obj: the mesh is not closed",
                   "3 edges belong to only one triangle"});
}

TEST(SceneShapesParse, RelativeMeshPathFollowsSourceName) {
  TempDir dir;
  writeMesh(regularTetrahedron(0.002), Format::AsciiStl, dir.file("tet.stl"));
  const std::string sourceName = dir.file("virtual.toml");  // need not exist
  const SceneDef s = parseScene("[[shape]]\nname = \"t\"\ntype = \"mesh\"\nfile = \"tet.stl\"\n",
                                sourceName);
  ASSERT_EQ(s.shapes.size(), 1u);
  EXPECT_EQ(s.shapes[0].vertices.size(), 4u);
  EXPECT_TRUE(s.warnings.empty());
}

// The example in shapes/README.md, as a scene in data/scenes/ would hold it.
TEST(SceneShapesParse, ShippedMeshFromSceneFolder) {
  const SceneDef s = parseScene(R"([[shape]]
name = "grain"
type = "mesh"
file = "../../shapes/grain.obj"
expected_size = [0.0005, 0.002]
)",
                                CDEM_SOURCE_DIR "/data/scenes/example.toml");
  ASSERT_EQ(s.shapes.size(), 1u);
  EXPECT_EQ(s.shapes[0].vertices.size(), 19u);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(std::filesystem::path(s.shapes[0].sourceFile).filename(), "grain.obj");
}

}  // namespace
}  // namespace cdem::io
