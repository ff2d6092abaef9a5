// Checkpoints: a run continued from one is bit-identical to the uninterrupted run, with
// batches still to come and on 1 or 2 threads; broken or foreign files are refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cdem/io/checkpoint_file.h"
#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"
#include "support/helpers.h"

namespace cdem {
namespace {

// Spheres and cubes poured in three batches; the checkpoint falls between the second and
// the third, while particles fly, collide and slide.
const std::string kScene = test::readText(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/checkpoint_batches.toml");

constexpr int kBefore = 36000, kAfter = 20000;  // 0.09 s, then 0.05 s more, at dt = 2.5 us

TEST(Checkpoint, ContinuedRunIsBitIdenticalOnOneAndTwoThreads) {
  const SceneDef scene = io::parseScene(kScene, "checkpoint.toml");
  World straight(scene);
  straight.setThreads(1);
  for (int k = 0; k < kBefore + kAfter; ++k) straight.step();
  ASSERT_EQ(straight.particles().size(), 60u);
  ASSERT_GT(straight.contacts().size(), 20u) << "the test needs contacts with history";

  World first(scene);
  first.setThreads(1);
  for (int k = 0; k < kBefore; ++k) first.step();
  ASSERT_GT(first.pendingInsertions(), 0u) << "the checkpoint should fall before the last batch";
  const std::string path = ::testing::TempDir() + "/cdem_checkpoint_test.bin";
  io::writeCheckpoint(first, "checkpoint.toml", kScene, path);

  for (int threads : {1, 2}) {
    const io::Checkpoint c = io::readCheckpoint(path);
    EXPECT_EQ(c.sceneText, kScene);
    World continued(io::parseScene(c.sceneText, c.scenePath));
    continued.setThreads(threads);
    continued.restoreState(c.state);
    EXPECT_EQ(continued.stepCount(), kBefore);
    for (int k = 0; k < kAfter; ++k) continued.step();
    EXPECT_EQ(continued.time(), straight.time());
    ASSERT_EQ(continued.particles().size(), straight.particles().size());
    EXPECT_EQ(continued.particles().stateHash(), straight.particles().stateHash()) << threads << " threads";
    EXPECT_EQ(continued.narrowPhaseStats().gjkCalls, straight.narrowPhaseStats().gjkCalls);
  }
}

TEST(Checkpoint, StateOfFreeParticlesWithoutWallsRestores) {
  // No walls and no contacts: the smallest state per particle, which the reader's size
  // check must accept.
  const std::string text = R"(
[simulation]
gravity = [0.0, 0.0, 0.0]
time_step = 1e-5
[[material]]
name = "m"
density = 1000.0
[[interaction]]
materials = ["m", "m"]
stiffness = 1e3
[[shape]]
name = "ball"
type = "sphere"
radius = 0.001
)" + [] {
    std::string p;
    for (int i = 0; i < 8; ++i)
      p += "[[particle]]\nshape = \"ball\"\nmaterial = \"m\"\nposition = [" + std::to_string(0.01 * i) +
           ", 0.0, 0.0]\nvelocity = [0.0, 0.1, 0.0]\n";
    return p;
  }();
  World a(io::parseScene(text, "free.toml"));
  for (int k = 0; k < 10; ++k) a.step();
  World b(io::parseScene(text, "free.toml"));
  b.restoreState(a.saveState());
  a.step();
  b.step();
  EXPECT_EQ(a.particles().stateHash(), b.particles().stateHash());
}

void expectRefused(const std::string& path, const std::string& text) {
  try {
    io::readCheckpoint(path);
    ADD_FAILURE() << "accepted " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, CorruptTruncatedForeignAndMismatchedFilesAreRefused) {
  const SceneDef scene = io::parseScene(kScene, "checkpoint.toml");
  World w(scene);
  for (int k = 0; k < 100; ++k) w.step();
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "/cdem_ckpt_good.bin";
  io::writeCheckpoint(w, "checkpoint.toml", kScene, good);
  std::string bytes = io::readTextFile(good);

  const std::string flipped = dir + "/cdem_ckpt_flipped.bin";
  std::string f = bytes;
  f[f.size() / 2] = static_cast<char>(f[f.size() / 2] ^ 0x10);
  std::ofstream(flipped, std::ios::binary) << f;
  expectRefused(flipped, "checksum");

  const std::string cut = dir + "/cdem_ckpt_cut.bin";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 7);
  expectRefused(cut, "truncated");

  const std::string foreign = dir + "/cdem_ckpt_foreign.bin";
  std::ofstream(foreign, std::ios::binary) << kScene;
  expectRefused(foreign, "not a cdem checkpoint");

  const std::string future = dir + "/cdem_ckpt_future.bin";
  f = bytes;
  f[8] = 9;  // the format version's low byte
  std::ofstream(future, std::ios::binary) << f;
  expectRefused(future, "format 9");

  // A state of this scene into a world of another (one wall more) is refused, unchanged.
  World other(io::parseScene(kScene + "[[plane]]\nnormal = [1.0, 0.0, 0.0]\npoint = [-0.02, 0.0, 0.0]\nmaterial = \"steel\"\n",
                             "other.toml"));
  const std::uint64_t before = other.particles().stateHash();
  EXPECT_THROW(other.restoreState(io::readCheckpoint(good).state), Error);
  EXPECT_EQ(other.particles().stateHash(), before);

  // The same scene with a cube 0.1 % larger (as from an edited mesh file) is refused by name.
  std::string edited = kScene;
  const std::string edges = "edges = [0.003, 0.003, 0.003]";
  ASSERT_NE(edited.find(edges), std::string::npos);
  edited.replace(edited.find(edges), edges.size(), "edges = [0.003003, 0.003, 0.003]");
  World changed(io::parseScene(edited, "edited.toml"));
  try {
    changed.restoreState(io::readCheckpoint(good).state);
    ADD_FAILURE() << "a checkpoint of other shapes was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("shape 'cube'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cdem
