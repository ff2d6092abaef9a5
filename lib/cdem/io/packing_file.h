#pragma once
// A packing saved as a scene file: the scene's own tables (materials, laws, shapes, walls,
// settings) without its insertions, then [packing] with the run's time and status, one
// [[particle]] per particle (shape, material, position, orientation, velocities) and
// [[packing.contacts]] with each touching contact's force and springs.
// `cdem analyze` reads it, and `cdem run` continues from it like from any scene.
#include <string>

#include "cdem/world/world.h"

namespace cdem::io {

struct PackingMeta {
  std::string status;  ///< "settled", "end_time", or why the run stopped
};

/// Writes `world`'s state to `path` (atomically). `scenePath` is the scene file the world
/// was built from: its tables are copied, mesh paths rewritten relative to `path`'s folder
/// and output.directory set to that folder with the suffix "-continued", so that a run of
/// the packing does not overwrite the run that made it. Particles still to insert are
/// not carried on; [packing] pending_insertions counts them. Numbers are written in the shortest
/// form that reads back to the same double, so a packing reloads bit for bit.
/// Throws cdem::Error if the scene cannot be read again or the file cannot be written.
void writePacking(const World& world, const std::string& scenePath, const std::string& path,
                  const PackingMeta& meta);
/// The same, with the scene's text given (a restarted run has it from its checkpoint).
void writePacking(const World& world, const std::string& scenePath, const std::string& sceneText,
                  const std::string& path, const PackingMeta& meta);

}  // namespace cdem::io
