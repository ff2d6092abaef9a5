#pragma once
// TOML scene files -> SceneDef. Every key is checked against a schema.
#include <string>

#include "cdem/world/scene_def.h"

namespace cdem::io {

/// Reads and validates a scene file. output.directory is kept as written (relative to the
/// working directory).
/// Throws cdem::InputError naming the file, line, column and key, and what would be valid.
SceneDef loadScene(const std::string& path);

/// Same, from text; `sourceName` is used in messages.
SceneDef parseScene(const std::string& text, const std::string& sourceName);

}  // namespace cdem::io
