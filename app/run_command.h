#pragma once
// `cdem run`: a scene, or a restart from a checkpoint, to its end time or until it settles.
#include <cstdint>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cdem/world/communicator.h"

namespace cdem::app {

struct RunArgs {
  std::string scenePath;
  std::string outOverride;  ///< the output folder; empty: the scene's, or a restart's own
  int threads = -1;         ///< -1: the scene's
  bool quiet = false;
  double progressEvery = 0;  ///< s between progress lines; 0: 0.5 on a terminal, else 10
  bool overwrite = false;            ///< replace another run's results in the output folder
  std::int64_t checkpointEvery = 0;  ///< steps; 0: only at the end and when stopped
  std::int64_t logEvery = 0;         ///< steps between rows of log.csv; 0: no log
  /// s: the contact-work diagnostic's window (World::watchContactWork), into contact_work.csv;
  /// 0: off
  double contactWorkWindow = 0;
  std::string restartPath;
  double endTime = 0;  ///< s; 0: the scene's simulation.end_time
};

/// Adds the subcommand and its options to `app`.
CLI::App* addRunCommand(CLI::App& app, RunArgs& args);

/// Exit codes: 0 done, 3 stopped (a failed step, or a file that could not be written; the
/// last good state is saved as far as the disk allows, and the message lists what was
/// kept), 4 interrupted by SIGINT or SIGTERM. Bad input throws cdem::InputError.
/// `processes`: the run's processes under mpirun or srun (null: one process); every one of
/// them calls runCommand, and rank 0 writes the files.
int runCommand(const RunArgs& args, std::shared_ptr<Communicator> processes = nullptr);

}  // namespace cdem::app
