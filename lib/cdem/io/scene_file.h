#pragma once
// TOML scene files -> SceneDef. Every key is checked against a schema.
#include <string>

#include "cdem/world/model.h"
#include "cdem/world/scene_def.h"

namespace cdem::io {

/// Reads, validates and compiles a scene file, and returns it as read. output.directory is kept as written (relative to the
/// working directory); mesh files of [[shape]] tables are relative to the scene file's
/// folder, and are read here (a mesh becomes a Polyhedron with its convex hull's vertices).
/// Notes that do not stop the run, such as a non-convex mesh, go to SceneDef::warnings as
/// "file:line: key: message".
/// Throws cdem::InputError naming the file, line, column and key, and what would be valid;
/// for a mesh that cannot be used, at the `file` key, followed by the mesh's own message.
SceneDef loadScene(const std::string& path);

/// Same, from text; `sourceName` is used in messages, and its folder for mesh paths.
SceneDef parseScene(const std::string& text, const std::string& sourceName);

/// The scene compiled (compileModel) as well: its shapes built, so that what only they can
/// tell (a region's room for its particles) is checked, and reported at its key. A World is
/// made from the Model without building them again.
Model compileScene(const std::string& text, const std::string& sourceName);
Model loadModel(const std::string& path);

/// A SceneError raised after compiling (a world's placement of an insertion), thrown again
/// as an InputError at its key's line in the scene text it came from.
[[noreturn]] void throwAtKey(const SceneError& e, const std::string& text, const std::string& sourceName);

/// The schema's reading alone, without compiling (for the reader's fuzzer: shapes of any
/// size would be built otherwise).
SceneDef readScene(const std::string& text, const std::string& sourceName);

}  // namespace cdem::io
