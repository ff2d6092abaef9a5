// [packing]: what a run wrote at its end, and its contacts.
#include <fmt/format.h>

#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cdem/io/scene_parser.h"

namespace cdem::io::detail {

namespace {

// A saved contact's field, by the key the contact schema gives it (cdem/contact/contact.h);
// a key left out keeps the field's default.
void readContactField(const TableReader& c, const char* key, double& x) { x = c.number(key, x, anyFinite()); }
void readContactField(const TableReader& c, const char* key, Vec3& v) { v = c.vec3(key, v, anyFinite()); }

}  // namespace

void SceneParser::readPacking(const toml::table& t) {
  const TableReader r(rep_, t, "packing",
                      {"format", "source", "time", "steps", "status", "pending_insertions",
                       "contacts"},
                      "[packing]");
  PackingDef& p = scene_.packing;
  p.present = true;
  const toml::node& formatNode = r.required("format");
  p.format = static_cast<int>(readInteger(rep_, formatNode, r.path("format"), 1, 1000));
  if (p.format != kPackingFormat)
    rep_.fail(formatNode.source(),
              fmt::format("{}: this cdem reads packing format {}, the file has {}; rerun "
                          "the scene that made it", r.path("format"), kPackingFormat, p.format));
  p.source = r.string("source", "");
  p.time = r.number("time", 0.0, nonNegative());
  p.steps = r.integer("steps", 0, 0, std::numeric_limits<std::int64_t>::max());
  p.status = r.string("status", "");
  const std::int64_t pending = r.integer("pending_insertions", 0, 0, kMaxCount);
  if (pending > 0)
    scene_.warnings.push_back(fmt::format(
        "{}: the run that wrote this packing stopped with {} particles still to insert; "
        "they are not part of it, and a run of the packing does not insert them",
        r.path("pending_insertions"), pending));
  const auto contacts = r.tableArray("contacts");
  const std::size_t analyticWalls = (scene_.vessel.present ? 2 : 0) + scene_.planes.size();
  const std::size_t walls = analyticWalls + scene_.meshWalls.size();
  const auto particles = static_cast<std::int64_t>(scene_.particles.size());
  // The keys of a saved contact: its bodies, its type, and the schema's packing fields.
  std::vector<std::string> keys = {"particles", "particle", "wall", "feature", "type"};
  const ContactRecord blank;
  forEachContactField(blank, [&](const char* name, const auto&, auto uses) {
    if constexpr ((decltype(uses)::value & kInPacking) != 0) keys.emplace_back(name);
  });
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const TableReader c(rep_, *contacts[i], indexPath(r.path("contacts"), i), keys, "[[packing.contacts]]");
    ContactRecord sc;
    std::int32_t feature = -1;
    if (c.has("particles")) {
      const toml::node& pair = c.required("particles");
      const auto* a = pair.as_array();
      if (!a || a->size() != 2)
        rep_.fail(pair.source(), fmt::format("{}: expected [a, b], two particle indices",
                                             c.path("particles")));
      sc.a = static_cast<ParticleId>(
          readInteger(rep_, (*a)[0], indexPath(c.path("particles"), 0), 0, particles - 1));
      sc.b = static_cast<std::int32_t>(
          readInteger(rep_, (*a)[1], indexPath(c.path("particles"), 1), sc.a + 1, particles - 1));
    } else {
      sc.a = static_cast<ParticleId>(
          readInteger(rep_, c.required("particle"), c.path("particle"), 0, particles - 1));
      sc.b = kWallBase + static_cast<std::int32_t>(readInteger(
                             rep_, c.required("wall"), c.path("wall"), 0,
                             static_cast<std::int64_t>(walls) - 1));
      // A mesh wall's contact names the feature it touches (the world checks its range).
      const bool mesh = static_cast<std::size_t>(sc.b - kWallBase) >= analyticWalls;
      if (mesh)
        feature = static_cast<std::int32_t>(
            readInteger(rep_, c.required("feature"), c.path("feature"), 0, std::numeric_limits<std::int32_t>::max()));
      else if (const toml::node* f = c.get("feature"))
        rep_.fail(f->source(), fmt::format("{}: only a contact with a [[wall]] of triangles names a feature; wall {} "
                                           "is the vessel's or a plane",
                                           c.path("feature"), sc.b - kWallBase));
    }
    sc.key = contactKey(sc.a, sc.b);
    if (c.has("type")) choice(c, "type", kContactTypes, 0);
    sc.geometry.normal = Vec3::UnitZ();
    forEachContactField(sc, [&](const char* name, auto& field, auto uses) {
      if constexpr ((decltype(uses)::value & kInPacking) != 0) readContactField(c, name, field);
    });
    if (!(sc.geometry.normal.norm() > 0.0))
      rep_.fail(c.get("normal")->source(), fmt::format("{}: must not be zero", c.path("normal")));
    sc.geometry.normal.normalize();
    p.contacts.push_back(sc);
    p.contactFeatures.push_back(feature);
  }
}

}  // namespace cdem::io::detail
