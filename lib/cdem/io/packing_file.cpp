#include "cdem/io/packing_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <toml++/toml.h>

#include "cdem/io/checkpoint_file.h"
#include "cdem/io/quoted.h"
#include "cdem/io/atomic_file.h"

namespace cdem::io {

namespace {

namespace fs = std::filesystem;

// A small TOML writer. toml++'s own formatter writes floats either with 17 digits
// (0.0050000000000000001) or rounded to 6; fmt's shortest round-trip form keeps both the
// file readable and the values exact.
std::string number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string key(const std::string& k) {
  const bool bare = !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  return bare ? k : quoted(k);
}

std::string vec(const Vec3& v) { return fmt::format("[{}, {}, {}]", number(v.x()), number(v.y()), number(v.z())); }
// A contact field of the packing file (cdem/contact/contact.h lists them).
std::string text(double x) { return number(x); }
std::string text(const Vec3& v) { return vec(v); }

std::string inlineValue(const toml::node& n);

std::string inlineTable(const toml::table& t) {
  std::string out = "{ ";
  bool first = true;
  for (const auto& [k, v] : t) {
    out += fmt::format("{}{} = {}", first ? "" : ", ", key(std::string(k.str())), inlineValue(v));
    first = false;
  }
  return out + (first ? "}" : " }");
}

std::string inlineValue(const toml::node& n) {
  if (const auto* t = n.as_table()) return inlineTable(*t);
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + inlineValue((*a)[i]);
    return out + "]";
  }
  if (const auto* s = n.as_string()) return quoted(s->get());
  if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = n.as_floating_point()) return number(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  // Dates and times have no meaning in a scene; the scene reader refuses them anyway.
  throw Error("packing: a scene value of an unexpected type (date or time)");
}

bool isTableArray(const toml::node& n) { return n.is_array_of_tables() && !n.as_array()->empty(); }

/// Plain keys first, then sub-tables as [path.key], then arrays of tables as [[path.key]].
/// At the root every table gets a header, inline or not: the file is written table after
/// table, and a plain key after a header would belong to that header's table.
void emitTable(std::string& out, const toml::table& t, const std::string& path) {
  const bool root = path.empty();
  auto asHeader = [&](const toml::node& v) {
    return v.is_table() && (root || !v.as_table()->is_inline());
  };
  for (const auto& [k, v] : t)
    if (!asHeader(v) && !isTableArray(v))
      out += fmt::format("{} = {}\n", key(std::string(k.str())), inlineValue(v));
  for (const auto& [k, v] : t) {
    const std::string sub = (path.empty() ? "" : path + ".") + key(std::string(k.str()));
    if (asHeader(v)) {
      out += fmt::format("\n[{}]\n", sub);
      emitTable(out, *v.as_table(), sub);
    } else if (isTableArray(v)) {
      for (const auto& e : *v.as_array()) {
        out += fmt::format("\n[[{}]]\n", sub);
        emitTable(out, *e.as_table(), sub);
      }
    }
  }
}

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
  if (auto* shapes = scene["shape"].as_array()) {
    for (auto& s : *shapes) {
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
                                          "interaction", "shape", "vessel", "plane"};
  toml::table rest = scene;
  for (const std::string& k : order) {
    const toml::node* n = scene.get(k);
    if (!n) continue;
    toml::table one;
    one.insert(k, *n);
    emitTable(out, one, "");
    rest.erase(k);
  }
  emitTable(out, rest, "");

  const Particles& p = world.particles();
  const SceneDef& def = world.scene();
  out += fmt::format("\n[packing]\nformat = {}\nsource = {}\ntime = {}\nsteps = {}\nstatus = {}\n",
                     kPackingFormat, quoted(scenePath), number(world.time()), world.stepCount(),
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
        number(q.w()), number(q.x()), number(q.y()), number(q.z()));
    if (p.fixed[i]) out += "fixed = true\n";
    else
      out += fmt::format("velocity = {}\nangular_velocity = {}\n", vec(p.velocity[i]),
                         vec(p.omegaWorld(id)));
  }
  for (const ContactRecord& c : world.contacts()) {
    out += "\n[[packing.contacts]]\n";
    if (isWall(c.b)) out += fmt::format("particle = {}\nwall = {}\n", c.a, c.b - kWallBase);
    else out += fmt::format("particles = [{}, {}]\n", c.a, c.b);
    out += fmt::format("type = \"{}\"\n", contactTypeName(contactType(c.geometry)));
    forEachContactField(c, [&](const char* name, const auto& field, auto uses) {
      if constexpr ((decltype(uses)::value & kInPacking) != 0) out += fmt::format("{} = {}\n", name, text(field));
    });
  }
  writeFileAtomic(path, out);
}

}  // namespace cdem::io
