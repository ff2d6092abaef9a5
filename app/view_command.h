#pragma once
// `cdem view OUT [--png FILE]`: a run's frames in ParaView through the view.py the run wrote,
// with ParaView's Python modules found and, for an image without a display, a virtual one.
#include <string>

#include <CLI/CLI.hpp>

namespace cdem::app {

struct ViewOptions {
  std::string runDir;   ///< a run's output folder (it holds view.py)
  std::string pngPath;  ///< "": open ParaView's window; else the last frame, drawn off screen
};

/// Adds the subcommand and its options to `app`.
CLI::App* addViewCommand(CLI::App& app, ViewOptions& options);

/// Runs ParaView; returns the exit code. Throws InputError for a folder without view.py and
/// Error when ParaView or what it needs is missing, saying what to install.
int viewCommand(const ViewOptions& options);

}  // namespace cdem::app
