// Packing files: a saved contact's springs are what the next run starts from, population
// members are named, and bad packings are refused with the key at fault.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "cdem/io/packing_file.h"
#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

// A 10 mm cube pressed 10 um into a floor, no gravity, k_n = 1e4 N/m, k_t = 0.5 k_n.
const std::string kBase = R"(
[simulation]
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
[[shape]]
name = "grain"
type = "sand"
count = 4
[[plane]]
normal = [0.0, 0.0, 1.0]
material = "m"
[[particle]]
shape = "cube"
material = "m"
position = [0.0, 0.0, 0.00499]
)";

std::string withPacking(const std::string& contacts) {
  return kBase + "[packing]\nformat = 1\nstatus = \"settled\"\n" + contacts;
}

Vec3 wallForceOnParticle(const World& w) {
  for (const ContactRecord& c : w.contacts())
    if (isWall(c.b)) return -c.force;
  return Vec3::Zero();
}

TEST(PackingFile, SavedTangentialSpringIsWhereTheNextRunStarts) {
  // Without history: the normal spring only, k_n * 10 um = 0.1 N.
  const World fresh(io::parseScene(withPacking(""), "fresh.toml"));
  const Vec3 f0 = wallForceOnParticle(fresh);
  EXPECT_NEAR(f0.z(), 0.1, 1e-9);
  EXPECT_NEAR(std::hypot(f0.x(), f0.y()), 0.0, 1e-12);
  // A saved spring of 2 um along x: the tangential force k_t * 2 um = 0.01 N along x, inside
  // the Coulomb limit 0.05 N.
  const World restored(io::parseScene(
      withPacking("[[packing.contacts]]\nparticle = 0\nwall = 0\nnormal = [0.0, 0.0, -1.0]\n"
                  "tangential_spring = [2e-6, 0.0, 0.0]\n"),
      "restored.toml"));
  const Vec3 f1 = wallForceOnParticle(restored);
  EXPECT_NEAR(f1.z(), 0.1, 1e-9);
  EXPECT_NEAR(std::abs(f1.x()), 0.01, 1e-9);
  EXPECT_NEAR(f1.y(), 0.0, 1e-12);
}

TEST(PackingFile, WritesAndReadsBackPopulationMembersAndTheSceneTables) {
  const std::string dir = ::testing::TempDir() + "/cdem_packing_file";
  std::filesystem::create_directories(dir);
  const std::string scenePath = dir + "/scene.toml";
  std::ofstream(scenePath) << kBase
                           << "[[particle]]\nshape = \"grain#3\"\nmaterial = \"m\"\n"
                              "position = [0.05, 0.0, 0.01]\n";
  const World w(io::loadScene(scenePath));
  const std::string path = dir + "/out/packing.toml";
  std::filesystem::create_directories(dir + "/out");
  io::writePacking(w, scenePath, path, io::PackingMeta{"end_time"});
  const SceneDef again = io::loadScene(path);
  ASSERT_EQ(again.particles.size(), 2u);
  EXPECT_EQ(again.particles[1].shape, "grain#3");
  EXPECT_EQ(again.packing.status, "end_time");
  ASSERT_EQ(again.interactions.size(), 1u);
  EXPECT_EQ(again.interactions[0].stiffness, 1e4);
  EXPECT_EQ(again.interactions[0].tangentialStiffnessRatio, 0.5);
  ASSERT_EQ(again.packing.contacts.size(), 1u);  // the cube on the floor
  EXPECT_EQ(again.packing.contacts[0].b, kWallBase);
  const World w2(again);
  EXPECT_EQ(w2.shapes()[static_cast<std::size_t>(w2.particles().shape[1])].name, "grain#3");
  EXPECT_EQ(w2.particles().mass[1], w.particles().mass[1]);
}

TEST(PackingFile, RootInlineTablesAndTheOutputFolderAreWrittenSoTheyReadBack) {
  // `settle = { ... }` at the root, written after a [[shape]] header, would otherwise land
  // in that shape's table; and the packing's continued run writes beside its folder.
  const std::string dir = ::testing::TempDir() + "/cdem_packing_inline";
  std::filesystem::create_directories(dir + "/run");
  const std::string scenePath = dir + "/scene.toml";
  std::ofstream(scenePath) << "settle = { energy_ratio = 1e-3, speed_ratio = 0.05 }\n" << kBase;
  const World w(io::loadScene(scenePath));
  const std::string path = dir + "/run/packing.toml";
  io::writePacking(w, scenePath, path, io::PackingMeta{"settled"});
  const SceneDef again = io::loadScene(path);
  EXPECT_EQ(again.settleEnergyRatio, 1e-3);
  EXPECT_EQ(std::filesystem::path(again.outputDirectory).lexically_normal(),
            std::filesystem::path(dir + "/run-continued").lexically_normal());
}

void expectRefused(const std::string& text, const std::vector<std::string>& parts) {
  try {
    io::parseScene(text, "bad.toml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    for (const std::string& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what() << "\n lacks " << p;
  }
}

TEST(PackingFile, BadPackingsAreRefusedWithTheKeyAtFault) {
  expectRefused(kBase + "[packing]\nstatus = \"settled\"\n", {"packing", "format"});
  expectRefused(kBase + "[packing]\nformat = 2\n", {"packing.format", "format 1"});
  expectRefused(withPacking("[[packing.contacts]]\nparticles = [0, 1]\n"),
                {"packing.contacts[0].particles[1]", "[1, 0]"});
  expectRefused(withPacking("[[packing.contacts]]\nparticle = 0\nwall = 3\n"),
                {"packing.contacts[0].wall", "[0, 0]"});
  expectRefused(withPacking("[[packing.contacts]]\nparticle = 0\nwall = 0\ntype = \"face\"\n"),
                {"packing.contacts[0].type", "face_face"});
  expectRefused(kBase + "[[particle]]\nshape = \"grain#4\"\nmaterial = \"m\"\nposition = [0.05, 0.0, 0.01]\n",
                {"particle[1].shape", "grain#0 to grain#3"});
}

}  // namespace
}  // namespace cdem
