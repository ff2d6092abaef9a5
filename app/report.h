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

/// The wall seconds of each step stage ("kick_drift": 1.2, ...).
io::Json stageSecondsJson(const StepProfile& profile);

/// Writes report.json in the scene's output folder; returns its path.
std::string writeRunReport(const World& world, const SceneDef& scene, const std::string& scenePath,
                           const std::string& status, double setupSeconds, double runSeconds,
                           double settledAt, const RunExtremes& extremes);

}  // namespace cdem::app
