#pragma once
// The run report: what a run did and a first look at the packing it made.
#include <string>

#include "cdem/world/world.h"

namespace cdem::app {

/// Writes report.json in the scene's output folder; returns its path.
std::string writeRunReport(const World& world, const SceneDef& scene, const std::string& scenePath,
                           const std::string& status, double setupSeconds, double runSeconds,
                           double settledAt);

}  // namespace cdem::app
