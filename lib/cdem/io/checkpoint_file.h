#pragma once
// Checkpoints: the full state of a run, to continue it bit for bit (`cdem run --restart`).
// The file holds a magic word, a format version, the length and FNV-1a checksum of its
// body, and the body: the scene's path and text (so the checkpoint alone restarts the run)
// and World::saveState(). A truncated, corrupt or foreign file is refused.
#include <string>

#include "cdem/world/world.h"

namespace cdem::io {

// 2: the state holds a fingerprint of every shape. 3: every contact its spring scale.
// 4: every contact its kept axis, and the narrow phase its count of kept-axis answers.
// 5: every contact its kept support vertices. 6: the energy ledger's running terms.
// 7: the narrow phase's counts of pairs and wall pairs skipped.
inline constexpr int kCheckpointFormat = 7;

struct Checkpoint {
  std::string scenePath;  ///< as the run was given it (mesh paths are relative to it)
  std::string sceneText;
  std::string state;      ///< World::saveState()
};

/// Writes atomically (temporary file, then rename). `sceneText` is the scene file's text.
void writeCheckpoint(const World& world, const std::string& scenePath,
                     const std::string& sceneText, const std::string& path);

/// Throws cdem::InputError naming the file and what is wrong with it.
Checkpoint readCheckpoint(const std::string& path);

/// The text of a file (for the scene a checkpoint carries). Throws cdem::InputError.
std::string readTextFile(const std::string& path);

}  // namespace cdem::io
