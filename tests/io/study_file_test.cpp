// The study file: its axes, the cases it makes, and the errors it names.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cdem/io/study_file.h"

#include "support/helpers.h"

namespace cdem::io {
namespace {

using namespace cdem::test;
namespace fs = std::filesystem;

const fs::path kSweep = fs::path(CDEM_SOURCE_DIR) / "data" / "scenes" / "tests" / "sweep";

// A study beside the test's base scene, with `body` after its `base`.
std::string writeStudy(const std::string& name, const std::string& body) {
  const fs::path dir = fs::path(CDEM_BINARY_DIR) / "test_output" / "io" / "study";
  fs::create_directories(dir);
  fs::copy_file(kSweep / "base.toml", dir / "base.toml", fs::copy_options::overwrite_existing);
  const fs::path path = dir / (name + ".toml");
  std::ofstream(path) << "base = \"base.toml\"\n" << body;
  return path.string();
}

TEST(StudyFile, AxesCasesAndTheirScenes) {
  const Study s = readStudy((kSweep / "study.toml").string());
  EXPECT_EQ(s.name, "tiny");
  ASSERT_EQ(s.axes.size(), 2u);
  EXPECT_EQ(s.axes[0].name, "friction");
  EXPECT_EQ(s.axes[0].keys, std::vector<std::string>{"interaction[0].friction"});
  EXPECT_EQ(s.axes[0].labels, (std::vector<std::string>{"0.2", "0.6"}));
  EXPECT_FALSE(s.axes[0].seed);
  EXPECT_TRUE(s.axes[1].seed) << "the [seeds] axis comes last";
  EXPECT_EQ(s.run.samples, 2000);
  EXPECT_EQ(s.run.threads, 1);
  EXPECT_TRUE(s.run.analyze) << "a case is analysed unless the study says not";

  const std::vector<StudyCase> cases = makeCases(s, "OUT");
  ASSERT_EQ(cases.size(), 4u);
  // The last axis runs fastest.
  EXPECT_EQ(cases[0].name, "tiny__friction=0.2__seed=1");
  EXPECT_EQ(cases[1].name, "tiny__friction=0.2__seed=2");
  EXPECT_EQ(cases[2].name, "tiny__friction=0.6__seed=1");
  EXPECT_EQ(cases[3].step, (std::vector<std::size_t>{1, 1}));
  // Each scene holds its values and writes into its own folder.
  const std::string& text = cases[3].sceneText;
  EXPECT_NE(text.find("friction = 0.6"), std::string::npos) << text;
  EXPECT_NE(text.find("seed = 2"), std::string::npos) << text;
  EXPECT_NE(text.find((fs::path("OUT") / "runs" / cases[3].name).string()), std::string::npos) << text;
  EXPECT_NO_THROW(checkCases(s, cases, "OUT"));
}

TEST(StudyFile, RangesGiveTheValuesMeant) {
  const Study s = readStudy(writeStudy("range", "[parameters]\n\"interaction[0].friction\" = { from = 0.1, to = 0.5, step = 0.1 }\n"
                                                "[seeds]\n\"insertion[0].seed\" = { from = 1, to = 3, steps = 3 }\n"));
  // 0.1 + 2 * 0.1 is not 0.3 in floating point; the study means 0.3.
  EXPECT_EQ(s.axes[0].labels, (std::vector<std::string>{"0.1", "0.2", "0.3", "0.4", "0.5"}));
  EXPECT_EQ(s.axes[1].labels, (std::vector<std::string>{"1", "2", "3"})) << "integers stay integers";
  EXPECT_EQ(makeCases(s, "OUT").size(), 15u);
}

TEST(StudyFile, AStudyMayRunItsCasesWithoutAnalysis) {
  const Study s = readStudy(writeStudy("run_only", "[parameters]\n\"interaction[0].friction\" = [0.1, 0.4]\n"
                                                   "[run]\nanalyze = false\n"));
  EXPECT_FALSE(s.run.analyze);
  EXPECT_THROW(readStudy(writeStudy("run_only_bad", "[parameters]\n\"interaction[0].friction\" = [0.1]\n"
                                                    "[run]\nanalyze = 0\n")),
               InputError)
      << "analyze takes true or false";
}

TEST(StudyFile, GroupsChangeTogether) {
  const Study s = readStudy(writeStudy("group", "[parameters.mu]\n\"interaction[0].friction\" = [0.1, 0.4]\n"
                                                "\"interaction[1].friction\" = [0.2, 0.5]\nlabels = [\"low\", \"high\"]\n"));
  ASSERT_EQ(s.axes.size(), 1u);
  EXPECT_EQ(s.axes[0].name, "mu");
  EXPECT_EQ(s.axes[0].keys.size(), 2u);
  const std::vector<StudyCase> cases = makeCases(s, "OUT");
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[1].name, "group__mu=high");
  EXPECT_NE(cases[1].sceneText.find("friction = 0.4"), std::string::npos);
  EXPECT_NE(cases[1].sceneText.find("friction = 0.5"), std::string::npos);
}

TEST(StudyFile, RunSettingsBecomeTheCommandLines) {
  StudyRun run;
  run.threads = 2;
  run.endTime = 0.5;
  run.wall = 1.5;
  EXPECT_EQ(run.runArguments("runs/a", false),
            (std::vector<std::string>{"run", "runs/a/scene.toml", "--out", "runs/a", "--overwrite", "--threads", "2",
                                      "--end-time", "0.5"}));
  EXPECT_EQ(run.runArguments("runs/a", true),
            (std::vector<std::string>{"run", "--restart", "runs/a/checkpoint.bin", "--threads", "2", "--end-time", "0.5"}));
  EXPECT_EQ(run.analyzeArguments("runs/a"),
            (std::vector<std::string>{"analyze", "runs/a/packing.toml", "--out", "runs/a/analysis", "--threads", "2",
                                      "--wall", "1.5", "--no-plots"}));
}

// Each error names the study, the line of the offending key, and what would be valid.
TEST(StudyFile, ErrorsNameTheLineAndWhatIsValid) {
  struct Bad {
    std::string name, body, needle, says;
  };
  const Bad bad[] = {
      {"unknown_key", "[parameters]\n\"interaction[0].frction\" = [0.1]\n", "frction", "did you mean 'friction'"},
      {"index", "[parameters]\n\"interaction[2].friction\" = [0.1]\n", "interaction[2]", "valid indices are 0 to 1"},
      {"empty", "[parameters]\n\"interaction[0].friction\" = []\n", "[]", "the list of values is empty"},
      {"open_range", "[parameters]\n\"interaction[0].friction\" = { from = 0.1, to = 0.5 }\n", "from",
       "either steps (how many values) or step"},
      {"unequal", "[parameters.mu]\n\"interaction[0].friction\" = [0.1, 0.2]\n\"interaction[1].friction\" = [0.1]\n",
       "interaction[1]", "has 1 values and"},
      {"twice", "[parameters]\n\"interaction[0].friction\" = [0.1]\n[parameters.mu]\n\"interaction[0].friction\" = [0.2]\n",
       "[parameters]", "is varied twice"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.name);
    const std::string path = writeStudy(b.name, b.body);
    try {
      readStudy(path);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.line(), lineOf("base = \"base.toml\"\n" + b.body, b.needle)) << e.what();
      EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
    }
  }
  expectThrowsWith([] { readStudy("no/such/study.toml"); }, "no such study file");
}

TEST(StudyFile, ACaseTheSceneReaderRefusesIsNamed) {
  const Study s = readStudy(writeStudy("value", "[parameters]\n\"interaction[0].friction\" = [0.3, -1.0]\n"));
  const std::vector<StudyCase> cases = makeCases(s, "OUT");
  expectThrowsWith([&] { checkCases(s, cases, "OUT"); },
                   "case value__friction=-1.0: the scene reader refuses the scene it makes (its line");
}

}  // namespace
}  // namespace cdem::io
