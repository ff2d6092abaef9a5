#pragma once
// `cdem analyze`: a packing's analysis as files: analysis.json (made by
// analysis/packing_json.h, which the run report and the Python module share), CSV
// profiles, ParaView fields on the particles, and PNG plots.
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cdem/analysis/packing.h"

namespace cdem::app {

/// Folder of the running executable, where the build puts the plot scripts beside it.
std::filesystem::path executableDir();

/// Runs `python3 script dir extra...` (Debian's interpreter first); 0 if it succeeded.
int runPlots(const std::filesystem::path& script, const std::filesystem::path& dir,
             const std::vector<std::string>& extra = {});

struct AnalyzeOptions {
  analysis::PackingOptions packing;
  bool plots = true;  ///< run the matplotlib script on the CSV files
};

/// `cdem analyze PACKING`: reads the packing (any scene with a vessel; a run's packing.toml
/// has the settled state), measures it and writes into `outDir`:
///   analysis.json           everything below, and the packing's origin
///   radial_fraction.csv     solid fraction against distance from the wall (/ d)
///   axial_fraction.csv      solid fraction against height (/ d)
///   radial_order.csv        P2 of each principal axis with the vertical and the wall normal
///   coordination.csv        particles by number of particle contacts
///   particles.vtp           particle surfaces with the fields coordination, wall_contacts,
///                           p2_vertical_1..3, p2_wall_1..3, cubatic
///   contacts.vtp, walls.vtp for ParaView
///   profiles.png, order.png, coordination.png (when python3 with matplotlib is present)
/// Returns the process exit code.
int analyzeCommand(const std::string& packingPath, const std::string& outDir,
                   const AnalyzeOptions& options);

/// `cdem analyze`'s command line.
struct AnalyzeArgs {
  std::string packingPath;
  std::string outDir;  ///< "": analysis/ beside the packing
  bool noPlots = false;
  AnalyzeOptions options;
};

/// Adds the subcommand and its options to `app`.
CLI::App* addAnalyzeCommand(CLI::App& app, AnalyzeArgs& args);

/// analyzeCommand with the command line's defaults: the folder beside the packing, plots
/// unless --no-plots.
int analyzeCommand(const AnalyzeArgs& args);

}  // namespace cdem::app
