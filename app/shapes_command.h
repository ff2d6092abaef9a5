#pragma once
// `cdem shapes SCENE`: every shape of a scene as built (volume, centroid, principal moments
// and axes, sizes, the least surface mass ratio, a mesh's quality), as a table on stdout and
// as JSON. Every run's report.json carries the same table.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cdem/analysis/shape_table.h"
#include "cdem/io/json.h"

namespace cdem::app {

struct ShapesOptions {
  std::string scenePath;
  /// JSON file; "": shapes.json in the scene's output directory, where its runs write
  /// report.json.
  std::string outPath;
};

/// Adds the subcommand and its options to `app`.
CLI::App* addShapesCommand(CLI::App& app, ShapesOptions& options);

/// The table as a JSON array, a shape an object.
io::Json shapeTableJson(const std::vector<analysis::ShapeRow>& rows);

/// Prints the table, writes the JSON; returns the exit code. Throws InputError for a scene
/// that cannot be read.
int shapesCommand(const ShapesOptions& options);

}  // namespace cdem::app
