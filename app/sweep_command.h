#pragma once
// `cdem sweep STUDY.toml`: a parameter study as one command. The study names a base scene
// and the keys to vary; every combination becomes a scene of its own, run and analysed by
// this same executable as separate processes (or by a Slurm job array), and the results
// are gathered into CSV files and charts. The format is in docs/sweeps.md.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cdem::app {

struct SweepOptions {
  std::string studyPath;
  std::string outDir;  ///< "": the study's `directory`, else out/sweeps/NAME
  int jobs = 1;        ///< cases run at once
  bool slurm = false;  ///< write the scenes and slurm.sh, run nothing
  bool collect = false;  ///< gather the finished cases into the CSV files and charts only
  bool noCharts = false;
  std::vector<std::string> chartMeasures;  ///< "": the physical measures (plot_sweep.py)
  std::string slurmTime = "24:00:00";
  std::string slurmMem = "2G";
  std::string slurmPartition;
  int slurmTasks = 1;  ///< processes that share each case's run in slurm.sh (srun), 1: one
};

/// Adds the subcommand and its options to `app`.
CLI::App* addSweepCommand(CLI::App& app, SweepOptions& options);

/// Exit codes: 0 every case finished, 2 bad input (nothing is written), 3 a case failed or
/// stopped (the others ran on), 4 interrupted by SIGINT or SIGTERM (the cases that were
/// running saved their state and continue on the next call).
int sweepCommand(const SweepOptions& options);

}  // namespace cdem::app
