#pragma once
// `cdem bench`: whole-scene timings. Each scene runs on each thread count, from its start
// to a settled packing (or its end time, or a step limit), with no output written; the
// results go to a JSON file with the machine and the commit.
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cdem::app {

struct BenchOptions {
  /// Scene files; empty: every .toml in data/scenes/bench (from the working directory).
  std::vector<std::string> scenes;
  std::vector<int> threads = {1, 2};
  /// Steps per run at most; 0: until settled or end_time. A limit gives particle-steps per
  /// second over the start of the run only (the pour, not the settled bed).
  std::int64_t maxSteps = 0;
  std::string outDir = "bench/results";
  bool quiet = false;
};

/// Adds the subcommand and its options to `app`.
CLI::App* addBenchCommand(CLI::App& app, BenchOptions& options);

/// Returns the exit code: 0, or 3 when a run stopped with an error, or when two thread
/// counts of one scene gave different bits.
int benchCommand(const BenchOptions& options);

}  // namespace cdem::app
