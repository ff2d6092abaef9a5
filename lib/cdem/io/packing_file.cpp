#include "cdem/io/packing_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <toml++/toml.h>

#include "cdem/io/checkpoint_file.h"
#include "cdem/io/quoted.h"
#include "cdem/io/atomic_file.h"
#include "cdem/io/toml_writer.h"

namespace cdem::io {

namespace {

namespace fs = std::filesystem;

std::string vec(const Vec3& v) {
  return fmt::format("[{}, {}, {}]", tomlNumber(v.x()), tomlNumber(v.y()), tomlNumber(v.z()));
}
// A contact field of the packing file (cdem/contact/contact.h lists them).
std::string text(double x) { return tomlNumber(x); }
std::string text(const Vec3& v) { return vec(v); }

}  // namespace

void writePacking(const World& world, const std::string& scenePath, const std::string& path,
                  const PackingMeta& meta) {
  writePacking(world, scenePath, readTextFile(scenePath), path, meta);
}

void writePacking(const World& world, const std::string& scenePath, const std::string& sceneText,
                  const std::string& path, const PackingMeta& meta) {
  toml::table scene;
  try {
    scene = toml::parse(sceneText, scenePath);
  } catch (const toml::parse_error& e) {
    throw Error("packing: cannot read the scene " + scenePath + " again: " + std::string(e.description()));
  }
  // The particles are now listed one by one; a packing's own packing is replaced.
  for (const char* k : {"insertion", "particle", "packing"}) scene.erase(k);
  const fs::path sceneDir = fs::absolute(fs::path(scenePath)).parent_path();
  const fs::path packingDir = fs::absolute(fs::path(path)).parent_path();
  // Mesh files are found from the packing's folder.
  for (const char* table : {"shape", "wall"}) {
    auto* entries = scene[table].as_array();
    if (!entries) continue;
    for (auto& s : *entries) {
      auto* t = s.as_table();
      if (!t) continue;
      if (const auto* file = (*t)["file"].as_string()) {
        const fs::path mesh = (sceneDir / file->get()).lexically_normal();
        t->insert_or_assign("file", mesh.lexically_relative(packingDir).generic_string());
      }
    }
  }
  // A run of the packing writes beside this run's folder, not over it.
  if (!scene["output"].is_table()) scene.insert_or_assign("output", toml::table{});
  std::string runDir = fs::path(path).parent_path().generic_string();
  if (runDir.empty()) runDir = ".";
  scene["output"].as_table()->insert_or_assign("directory", runDir + "-continued");

  std::string out = fmt::format(
      "# A packing written by cdem at the end of a run of {}.\n"
      "# It is a scene: `cdem analyze` measures it, and `cdem run` continues from it (the\n"
      "# particles are listed below, and the contacts keep their springs).\n",
      scenePath);
  // The scene's tables in the order its documentation uses, then any others.
  const std::vector<std::string> order = {"simulation", "contact", "settle", "output", "material",
                                          "interaction", "shape", "vessel", "plane", "wall"};
  toml::table rest = scene;
  for (const std::string& k : order) {
    const toml::node* n = scene.get(k);
    if (!n) continue;
    toml::table one;
    one.insert(k, *n);
    appendToml(out, one);
    rest.erase(k);
  }
  appendToml(out, rest);

  const Particles& p = world.particles();
  const SceneDef& def = world.scene();
  out += fmt::format("\n[packing]\nformat = {}\nsource = {}\ntime = {}\nsteps = {}\nstatus = {}\n",
                     kPackingFormat, quoted(scenePath), tomlNumber(world.time()), world.stepCount(),
                     quoted(meta.status));
  // Particles an interrupted run had still to insert are not carried on: say so.
  if (world.pendingInsertions() > 0)
    out += fmt::format("pending_insertions = {}\n", world.pendingInsertions());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto id = static_cast<ParticleId>(i);
    const Quat& q = p.orientation[i];
    out += fmt::format(
        "\n[[particle]]\nshape = {}\nmaterial = {}\nposition = {}\norientation = [{}, {}, {}, {}]\n",
        quoted(world.shapes()[static_cast<std::size_t>(p.shape[i])].name),
        quoted(def.materials[static_cast<std::size_t>(p.material[i])].name), vec(p.position[i]),
        tomlNumber(q.w()), tomlNumber(q.x()), tomlNumber(q.y()), tomlNumber(q.z()));
    if (p.fixed[i]) out += "fixed = true\n";
    else
      out += fmt::format("velocity = {}\nangular_velocity = {}\n", vec(p.velocity[i]),
                         vec(p.omegaWorld(id)));
  }
  for (const ContactRecord& c : world.contacts()) {
    out += "\n[[packing.contacts]]\n";
    if (isMeshFeature(c.b)) {
      const World::WallFeature f = world.wallFeature(c.b);
      out += fmt::format("particle = {}\nwall = {}\nfeature = {}\n", c.a, f.wall, f.feature);
    } else if (isWall(c.b)) {
      out += fmt::format("particle = {}\nwall = {}\n", c.a, c.b - kWallBase);
    }
    else out += fmt::format("particles = [{}, {}]\n", c.a, c.b);
    out += fmt::format("type = \"{}\"\n", contactTypeName(contactType(c.geometry)));
    forEachContactField(c, [&](const char* name, const auto& field, auto uses) {
      if constexpr ((decltype(uses)::value & kInPacking) != 0) out += fmt::format("{} = {}\n", name, text(field));
    });
  }
  writeFileAtomic(path, out);
}

}  // namespace cdem::io
