#pragma once
// The run report: what a run did and a first look at the packing it made.
#include <string>

#include "cdem/io/json.h"
#include "cdem/world/world.h"

namespace cdem::app {

/// What the run loop tracks over the whole run.
struct RunExtremes {
  double maxOverlap = 0.0;  ///< largest overlap / particle size seen in any step
};

/// What a run cost.
struct RunTimes {
  double setupWall = 0;  ///< s: reading the scene and building the shapes and the world
  double runWall = 0;    ///< s: the run loop
  double runCpu = 0;     ///< s: this process's CPU time over the run loop, all its threads
};

/// This process's CPU time so far, all its threads (s).
double processCpuSeconds();

/// The wall seconds of each step stage ("kick_drift": 1.2, ...).
io::Json stageSecondsJson(const StepProfile& profile);

/// Writes report.json in the scene's output folder; returns its path.
std::string writeRunReport(const World& world, const SceneDef& scene, const std::string& scenePath,
                           const std::string& status, const RunTimes& times, double settledAt,
                           const RunExtremes& extremes);

}  // namespace cdem::app
