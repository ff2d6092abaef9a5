// [[wall]]: a mesh file's triangles placed as the scene says (scale, then orientation, then
// position), found from the scene's folder; a wall contact's feature saved in the packing,
// its spring where the next run starts; bad walls refused at their line, naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cdem/io/packing_file.h"
#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"
#include "mesh_test_files.h"
#include "support/helpers.h"

namespace cdem::io {
namespace {

using namespace cdem::test;
using namespace cdem::io::testing;

// A 10 mm cube pressed 10 um into a floor of triangles 0.1 m across, no gravity,
// k_n = 1e4 N/m, k_t = 0.5 k_n.
const std::string kScene = R"([simulation]
gravity = [0.0, 0.0, 0.0]
time_step = 1e-6
[[material]]
name = "m"
density = 1000.0
[[interaction]]
materials = ["m", "m"]
stiffness = 1e4
tangential_stiffness_ratio = 0.5
friction = 0.5
restitution = 0.5
[[shape]]
name = "cube"
type = "cuboid"
edges = [0.01, 0.01, 0.01]
rounding = 0.0
[[wall]]
file = "floor.obj"
scale = 0.1
position = [-0.1, -0.05, 0.0]
material = "m"
[[particle]]
shape = "cube"
material = "m"
position = [0.0, 0.0, 0.00499]
)";

struct WallScene {
  TempDir dir;
  std::string path;
  explicit WallScene(const std::string& text = kScene, const TestMesh& mesh = floor4()) {
    writeMesh(mesh, Format::Obj, dir.file("floor.obj"));
    path = dir.file("scene.toml");
    writeText(text, path);
  }
};

TEST(SceneWalls, AWallIsScaledTurnedAndMovedAsTheSceneSays) {
  const std::string text = replaced(kScene, "position = [-0.1, -0.05, 0.0]",
                                    "position = [0.1, 0.0, 0.2]\norientation = { axis = [0, 0, 1], angle_deg = 90 }");
  const WallScene files(text);
  const SceneDef s = loadScene(files.path);
  ASSERT_EQ(s.meshWalls.size(), 1u);
  const WallDef& w = s.meshWalls[0];
  EXPECT_EQ(w.sourceFile, files.dir.file("floor.obj")) << "found beside the scene";
  EXPECT_EQ(w.material, "m");
  ASSERT_EQ(w.vertices.size(), 6u);
  ASSERT_EQ(w.triangles.size(), 4u);
  // (2, 1, 0) in the file: scaled to (0.2, 0.1, 0), turned to (-0.1, 0.2, 0), moved.
  bool found = false;
  for (const Vec3& v : w.vertices) found = found || (v - Vec3(0.0, 0.2, 0.2)).norm() < 1e-12;
  EXPECT_TRUE(found);
  const World world(s);
  ASSERT_EQ(world.meshWalls().size(), 1u);
  ASSERT_EQ(world.meshWalls()[0]->mesh.patches.size(), 1u) << "one flat floor";
  EXPECT_NEAR(world.meshWalls()[0]->mesh.patches[0].normal.z(), 1.0, 1e-15) << "still facing up";
}

Vec3 wallForceOnParticle(const World& w) {
  for (const ContactRecord& c : w.contacts())
    if (isWall(c.b)) return -c.force;
  return Vec3::Zero();
}

TEST(SceneWalls, AWallContactsSpringIsSavedWithItsFeatureAndIsWhereTheNextRunStarts) {
  // Without history: the normal spring only, k_n * 10 um = 0.1 N.
  const WallScene fresh;
  const World w(loadScene(fresh.path));
  const Vec3 f0 = wallForceOnParticle(w);
  EXPECT_NEAR(f0.z(), 0.1, 1e-9);
  EXPECT_NEAR(std::hypot(f0.x(), f0.y()), 0.0, 1e-12);
  // A saved spring of 2 um along x on the floor's patch (feature 0): k_t * 2 um = 0.01 N
  // along x, inside the Coulomb limit 0.05 N.
  const WallScene saved(kScene + "[packing]\nformat = 1\nstatus = \"settled\"\n[[packing.contacts]]\nparticle = 0\n"
                                 "wall = 0\nfeature = 0\nnormal = [0.0, 0.0, -1.0]\ntangential_spring = [2e-6, 0.0, 0.0]\n");
  const World restored(loadScene(saved.path));
  const Vec3 f1 = wallForceOnParticle(restored);
  EXPECT_NEAR(f1.z(), 0.1, 1e-9);
  EXPECT_NEAR(std::abs(f1.x()), 0.01, 1e-9);
  // Written again, the contact names its wall and feature, and reads back to the same force.
  const std::string again = saved.dir.file("again.toml");
  writePacking(restored, saved.path, again, PackingMeta{"settled"});
  const std::string text = readText(again);
  EXPECT_NE(text.find("wall = 0\nfeature = 0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("file = \"floor.obj\""), std::string::npos) << "found from the packing's folder";
  const World reread(loadScene(again));
  EXPECT_EQ(wallForceOnParticle(reread), f1);
}

void expectRefused(const std::string& text, const std::string& at, std::initializer_list<std::string> parts,
                   const TestMesh& mesh = floor4()) {
  const WallScene files(text, mesh);
  try {
    loadScene(files.path);
    ADD_FAILURE() << "no error; expected one at " << at;
  } catch (const InputError& e) {
    checkError(e, files.path, lineOf(text, at), parts);
  }
}

TEST(SceneWalls, BadWallsAreRefusedAtTheirLineNamingTheFile) {
  expectRefused(replaced(kScene, "material = \"m\"\n[[particle]]", "material = \"m\"\nvelocity = [0.0, nan, 1.0]\n[[particle]]"),
                "velocity = [0.0, nan, 1.0]", {"wall[0].velocity"});
  expectRefused(replaced(kScene, "material = \"m\"\n[[particle]]", "material = \"m\"\nuntil = 0.0\n[[particle]]"),
                "until = 0.0", {"wall[0].until"});
  expectRefused(replaced(kScene, "file = \"floor.obj\"", "file = \"missing.obj\""), "file = \"missing.obj\"",
                {"wall[0].file", "missing.obj"});
  expectRefused(replaced(kScene, "scale = 0.1", "scale = -0.1"), "scale = -0.1", {"wall[0].scale"});
  expectRefused(replaced(kScene, "material = \"m\"\n[[particle]]", "material = \"rock\"\n[[particle]]"),
                "material = \"rock\"", {"wall[0].material", "rock"});
  expectRefused(replaced(kScene, "scale = 0.1", "scale = 0.1\nsize = 3"), "size = 3", {"wall[0]", "size"});
  // One triangle turned: the reader names the two that disagree, counted from 1 in the file.
  TestMesh odd = floor4();
  std::swap(odd.triangles[1][1], odd.triangles[1][2]);
  expectRefused(kScene, "file = \"floor.obj\"", {"wall[0].file", "floor.obj", "disagree on which side"}, odd);
  const std::string packing = kScene + "[packing]\nformat = 1\n[[packing.contacts]]\nparticle = 0\nwall = 0\n";
  expectRefused(packing + "normal = [0.0, 0.0, -1.0]\n", "[[packing.contacts]]", {"packing.contacts[0]", "feature"});
}

TEST(SceneWalls, APackingsFeatureTheMeshDoesNotHaveIsRefused) {
  const WallScene files(kScene + "[packing]\nformat = 1\n[[packing.contacts]]\nparticle = 0\nwall = 0\nfeature = 99\n"
                                 "normal = [0.0, 0.0, -1.0]\n");
  expectThrowsWith([&] { const World w(loadScene(files.path)); }, "feature 99 of wall 0 does not exist");
}

}  // namespace
}  // namespace cdem::io
