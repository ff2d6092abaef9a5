#pragma once
// cdem stability: the statics suite with every contact-point method, as tables and CSVs.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cdem::app {

struct StabilityOptions {
  std::string sceneDir = "data/scenes/stability";  ///< the comfortable suite's scenes
  std::string outDir = "docs/stability";
  std::string suite = "all";                       ///< "comfortable", "limits" or "all"
  std::vector<double> collisionTimes = {5e-4, 1e-4, 2e-5};  ///< s, the near-limit suite's
  std::vector<std::string> methods;                ///< empty: every method
  std::vector<std::string> cases;                  ///< names or name prefixes; empty: all
  int jobs = 1;                                    ///< cases run at once
  /// The near-limit suite's step, t_c / this; 0: each case's own (validation::StaticsRun)
  int stepsPerCollision = 0;
};

/// Adds the subcommand and its options to `app`.
CLI::App* addStabilityCommand(CLI::App& app, StabilityOptions& options);

/// Runs the suites; writes stability.csv (the comfortable suite) and limits.csv (the
/// near-limit suite) into options.outDir. Returns the exit code.
int stabilityCommand(const StabilityOptions& options);

}  // namespace cdem::app
