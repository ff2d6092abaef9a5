#pragma once
// The parts of `cdem sweep` (sweep_command.cpp): the cases on disk (sweep_cases.cpp), the
// pool that runs them here (sweep_pool.cpp), the Slurm job array (sweep_slurm.cpp) and the
// collector of their results (sweep_collect.cpp).
#include <filesystem>
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/io/json.h"
#include "cdem/io/study_file.h"
#include "sweep_command.h"

namespace cdem::app::sweep {

namespace fs = std::filesystem;

/// What a case's folder says of it.
enum class State { Done, Analyse, Stopped, Restart, Fresh };

struct CaseFiles {
  fs::path dir;  ///< relative to the study's output folder
  std::string status;  ///< its report's status; "" without one
  State state = State::Fresh;
};

/// A run's status that leaves a packing to analyse.
bool finishedStatus(const std::string& status);
/// What is on disk of case c in the study's output folder.
CaseFiles caseFiles(const fs::path& outDir, const io::StudyCase& c, bool analyse);

/// A file's text; "" when it cannot be read.
std::string readText(const std::string& path);
/// A JSON file that cdem wrote, in its keys' order; null when it is missing or cut short.
io::Json readJson(const fs::path& path);
/// j's member `key`, or null when j is no object or has no such member.
const io::Json* member(const io::Json& j, const std::string& key);
/// j's member `key` as a string or a number, or `otherwise` when it is not one.
std::string textField(const io::Json& j, const std::string& key, const std::string& otherwise);
double numberField(const io::Json& j, const std::string& key, double otherwise);
/// A field as a CSV file needs it: quoted if it holds a comma, a quote or a line break.
std::string csvField(const std::string& s);
/// This executable, which runs every case.
fs::path executable();

struct Outcome {
  int failed = 0, stopped = 0, done = 0;
  bool interrupted = false;
};
/// Runs and analyses every case not yet done, `jobs` at once, each as its own process;
/// SIGINT or SIGTERM is passed on to them, and their checkpoints are kept.
Outcome runCases(const io::Study& s, const fs::path& outDir, const std::vector<io::StudyCase>& cases, int jobs);

/// slurm.sh (a job array, one case a task) and parallel.txt, in the output folder.
void writeSlurm(const io::Study& s, const SweepOptions& o, const fs::path& outDir,
                const std::vector<io::StudyCase>& cases);

/// results.csv, summary.csv (over the seeds) and the charts, from the cases that finished.
/// Returns 0 when every case was analysed, else 3.
int collect(const io::Study& s, const fs::path& outDir, const std::vector<io::StudyCase>& cases, bool charts,
            const std::vector<std::string>& chartMeasures);

}  // namespace cdem::app::sweep
