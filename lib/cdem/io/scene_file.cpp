// TOML scene files -> SceneDef, each table read through its schema (toml_schema.h), so that
// a user can fix a scene from the message alone.
#include "cdem/io/scene_file.h"

#include <fmt/format.h>

#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cdem/io/scene_parser.h"

namespace cdem::io {
namespace detail {

SceneParser::SceneParser(const Reporter& rep, const toml::table& root, const std::string& source)
    : rep_(rep), root_(root) {
  scene_.sourceFile = source;
}

void SceneParser::readEach(const TableReader& top, const char* key,
                           void (SceneParser::*read)(const toml::table&, std::size_t)) {
  const auto tables = top.tableArray(key);
  for (std::size_t i = 0; i < tables.size(); ++i) (this->*read)(*tables[i], i);
}

SceneDef SceneParser::parse() {
  const TableReader top(rep_, root_, "", kRootKeys, "the scene");
  if (const auto* t = top.subTable("simulation")) readSimulation(*t);
  if (const auto* t = top.subTable("contact")) readContact(*t);
  if (const auto* t = top.subTable("settle")) readSettle(*t);
  if (const auto* t = top.subTable("output")) readOutput(*t);
  readEach(top, "material", &SceneParser::readMaterial);
  readEach(top, "interaction", &SceneParser::readInteraction);
  readEach(top, "shape", &SceneParser::readShape);
  if (const auto* t = top.subTable("vessel")) readVessel(*t);
  readEach(top, "plane", &SceneParser::readPlane);
  readEach(top, "wall", &SceneParser::readWall);
  readEach(top, "particle", &SceneParser::readParticle);
  readEach(top, "insertion", &SceneParser::readInsertion);
  if (const auto* t = top.subTable("packing")) readPacking(*t);
  return scene_;
}

std::size_t SceneParser::choice(const TableReader& r, std::string_view key,
                                const std::vector<std::string>& choices, std::size_t fallback) const {
  const toml::node* n = r.get(key);
  if (!n) return fallback;
  const std::string value = readString(rep_, *n, r.path(key));
  for (std::size_t i = 0; i < choices.size(); ++i)
    if (choices[i] == value) return i;
  rep_.fail(n->source(), fmt::format("{}: unknown value '{}'{} (valid: {})", r.path(key), value,
                                     didYouMean(value, choices), join(choices)));
}

void SceneParser::addName(std::map<std::string, NamedEntry>& names, const std::string& name,
                          const TableReader& r, const char* kind, std::size_t index) const {
  const toml::node* n = r.get("name");
  const auto [it, inserted] =
      names.emplace(name, NamedEntry{index, static_cast<int>(n->source().begin.line)});
  if (!inserted)
    rep_.fail(n->source(), fmt::format("{}: duplicate {} name '{}' (first defined at line {})",
                                       r.path("name"), kind, name, it->second.line));
}

std::string SceneParser::unknownName(const char* kind, const std::string& path, const std::string& name,
                                     const std::map<std::string, NamedEntry>& names) const {
  std::vector<std::string> defined;
  for (const auto& [n, entry] : names) defined.push_back(n);
  return fmt::format("{}: {} '{}' is not defined{} (defined {}s: {})", path, kind, name,
                     didYouMean(name, defined), kind, join(defined));
}

std::string SceneParser::materialRef(const toml::node& node, const std::string& path) const {
  const std::string name = readString(rep_, node, path);
  if (materialNames_.find(name) == materialNames_.end())
    rep_.fail(node.source(), unknownName("material", path, name, materialNames_));
  return name;
}

std::string SceneParser::shapeRef(const toml::node& node, const std::string& path) const {
  const std::string name = readString(rep_, node, path);
  if (shapeNames_.find(name) == shapeNames_.end())
    rep_.fail(node.source(), unknownName("shape", path, name, shapeNames_));
  return name;
}

std::pair<std::string, std::string> SceneParser::pairKey(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

}  // namespace detail

using detail::Reporter;
using detail::SceneParser;

namespace {

toml::table parseDocument(const Reporter& rep, const std::string& text, const std::string& sourceName) {
  try {
    return toml::parse(std::string_view(text), std::string_view(sourceName));
  } catch (const toml::parse_error& e) {
    rep.fail(e.source(), fmt::format("TOML syntax error: {}", e.description()));
  }
}

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path, 0, 0, "is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "cannot open the scene file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, 0, "error while reading the scene file");
  return text.str();
}

}  // namespace

SceneDef readScene(const std::string& text, const std::string& sourceName) {
  const Reporter rep(sourceName);
  const toml::table root = parseDocument(rep, text, sourceName);
  return SceneParser(rep, root, sourceName).parse();
}

Model compileScene(const std::string& text, const std::string& sourceName) {
  const Reporter rep(sourceName);
  const toml::table root = parseDocument(rep, text, sourceName);
  SceneDef scene = SceneParser(rep, root, sourceName).parse();
  try {
    return compileModel(scene);
  } catch (const SceneError& e) {
    throwAtKey(e, text, sourceName);
  }
}

void throwAtKey(const SceneError& e, const std::string& text, const std::string& sourceName) {
  const Reporter rep(sourceName);
  const toml::table root = parseDocument(rep, text, sourceName);
  // Back to the key's place in the file, where the document has it.
  if (const toml::node* node = root.at_path(e.path()).node()) rep.fail(node->source(), e.message());
  throw e;
}

SceneDef parseScene(const std::string& text, const std::string& sourceName) {
  return compileScene(text, sourceName).scene;
}

SceneDef loadScene(const std::string& path) { return parseScene(readFile(path), path); }

Model loadModel(const std::string& path) { return compileScene(readFile(path), path); }

}  // namespace cdem::io
