#pragma once
// TOML scene files -> SceneDef. Every key is checked against a schema.
#include <string>

#include "cdem/world/scene_def.h"

namespace cdem::io {

/// Reads and validates a scene file. output.directory is kept as written (relative to the
/// working directory); mesh files of [[shape]] tables are relative to the scene file's
/// folder, and are read here (a mesh becomes a Polyhedron with its convex hull's vertices).
/// Notes that do not stop the run, such as a non-convex mesh, go to SceneDef::warnings as
/// "file:line: key: message".
/// Throws cdem::InputError naming the file, line, column and key, and what would be valid;
/// for a mesh that cannot be used, at the `file` key, followed by the mesh's own message.
SceneDef loadScene(const std::string& path);

/// Same, from text; `sourceName` is used in messages, and its folder for mesh paths.
SceneDef parseScene(const std::string& text, const std::string& sourceName);

}  // namespace cdem::io
