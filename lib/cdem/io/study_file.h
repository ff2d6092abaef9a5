#pragma once
// A parameter study (`cdem sweep`, docs/sweeps.md): a base scene, the key paths to vary and
// their values, the seeds, and how each case is run. Read once; every combination of the
// values becomes a case, a scene of its own, which the scene reader checks before anything
// is written or run.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cdem::io {

/// One varied parameter: key paths into the base scene that change together, step by step.
struct StudyAxis {
  std::string name;                 ///< the column's name and the case name's key
  std::vector<std::string> keys;    ///< key paths, such as "interaction[0].friction"
  std::vector<std::string> labels;  ///< per step: the value as the case name and the charts show it
  bool seed = false;                ///< the [seeds] axis, which summary.csv averages over
  std::size_t size() const { return labels.size(); }
};

/// The study's [run] table: how each case is run and analysed.
struct StudyRun {
  double endTime = 0;  ///< s; 0: the scene's
  int threads = 1;
  std::int64_t checkpointEvery = 0;  ///< steps; 0: none
  std::int64_t samples = 0;          ///< cdem analyze's samples; 0: its default
  double bottom = -1, wall = -1, top = -1;  ///< the core's margins (diameters); < 0: the default
  std::int64_t analysisSeed = -1;           ///< < 0: cdem analyze's default
  bool plots = false;                       ///< each case's own profile plots
  /// false: the cases are run, not analysed (a scene without a vessel holds no packing to
  /// measure; its study reads the runs' own files).
  bool analyze = true;

  /// `cdem run`'s arguments for the case in `caseDir`, a folder relative to the study's
  /// output folder, where the command runs: from its scene, or from its checkpoint.
  std::vector<std::string> runArguments(const std::string& caseDir, bool restart) const;
  /// `cdem analyze`'s arguments for the packing the case's run wrote.
  std::vector<std::string> analyzeArguments(const std::string& caseDir) const;
};

struct Study {
  std::string path;      ///< the study file
  std::string name;      ///< letters, digits and . _ + -: it names the cases' folders
  std::string basePath;  ///< the base scene, relative to the working folder
  std::string outDir;    ///< the study's `directory`, else out/sweeps/NAME
  std::vector<StudyAxis> axes;  ///< the seed's, if any, last
  StudyRun run;
  /// The base scene and each key's values as read; what the cases are made from.
  struct Document;
  std::shared_ptr<const Document> document;
};

/// One combination of the values.
struct StudyCase {
  std::string name;               ///< STUDY__axis=label__..., a folder's name
  std::vector<std::size_t> step;  ///< per axis, the index of its value
  std::string sceneText;          ///< the case's scene, with a header that says what it changes
};

/// Reads and checks a study file. Throws cdem::InputError naming the file, the line and
/// what would be valid (a key path the base scene lacks, a range that is empty, ...).
Study readStudy(const std::string& path);

/// Every combination of the axes' values, the last axis fastest. Each scene writes its
/// output to OUT/runs/NAME and names its meshes by absolute paths, so that the same study
/// makes the same files from any folder. Throws cdem::InputError past 100 000 cases.
std::vector<StudyCase> makeCases(const Study& study, const std::string& outDir);

/// The scene reader reads each case and builds its world, as `cdem run` would; the first
/// that fails throws cdem::InputError naming the study, the case and the scene's line.
void checkCases(const Study& study, const std::vector<StudyCase>& cases, const std::string& outDir);

}  // namespace cdem::io
