// [[insertion]]: counts, timing, shape fractions and the region's checks.
#include <fmt/format.h>

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cdem/io/scene_parser.h"

namespace cdem::io::detail {

void SceneParser::readInsertion(const toml::table& t, std::size_t i) {
  const TableReader r(rep_, t, indexPath("insertion", i),
                      {"count", "shapes", "material", "region", "velocity", "seed",
                       "random_orientation", "mode", "start_time", "batches", "interval",
                       "rate"},
                      "[[insertion]]");
  InsertionDef d;
  const toml::node& countNode = r.required("count");
  d.count = static_cast<int>(readInteger(rep_, countNode, r.path("count"), 1, kMaxCount));
  d.shapes = readShapeFractions(r);
  const toml::node& materialNode = r.required("material");
  d.material = materialRef(materialNode, r.path("material"));

  const toml::node& regionNode = r.required("region");
  const auto* regionTable = regionNode.as_table();
  if (!regionTable)
    rep_.fail(regionNode.source(),
              fmt::format("{}: expected a table {{ radius = ..., z_min = ..., z_max = ... }}, "
                          "got {}", r.path("region"), describeType(regionNode.type())));
  const TableReader region(rep_, *regionTable, r.path("region"),
                           {"radius", "z_min", "z_max"}, "an insertion region");
  d.regionRadius = region.requiredNumber("radius", positive());
  d.regionZMin = region.requiredNumber("z_min", anyFinite());
  const toml::node& zMaxNode = region.required("z_max");
  d.regionZMax = readNumber(rep_, zMaxNode, region.path("z_max"),
                            {d.regionZMin, kInf, false, true});
  readInsertionTiming(r, d);
  checkRegion(region, d);

  d.velocity = r.vec3("velocity", d.velocity, anyFinite());
  d.seed = static_cast<std::uint64_t>(
      r.integer("seed", static_cast<std::int64_t>(d.seed), 0,
                std::numeric_limits<std::int64_t>::max()));
  d.randomOrientation = r.boolean("random_orientation", d.randomOrientation);

  scene_.insertions.push_back(d);
}

void SceneParser::readInsertionTiming(const TableReader& r, InsertionDef& d) {
  d.mode = static_cast<InsertionMode>(choice(r, "mode", kInsertionModes, 0));
  d.startTime = r.number("start_time", d.startTime, nonNegative());
  const std::vector<std::pair<const char*, InsertionMode>> owners = {
      {"batches", InsertionMode::Batches}, {"rate", InsertionMode::Stream}};
  for (const auto& [key, mode] : owners)
    if (r.has(key) && d.mode != mode)
      rep_.fail(r.keySource(key),
                fmt::format("{}: only mode = \"{}\" uses {}", r.path(key),
                            kInsertionModes[static_cast<std::size_t>(mode)], key));
  if (r.has("interval") && d.mode == InsertionMode::All)
    rep_.fail(r.keySource("interval"),
              fmt::format("{}: mode = \"all\" places everything at once; interval needs "
                          "mode = \"batches\" or \"stream\"", r.path("interval")));
  if (d.mode == InsertionMode::Batches) {
    d.batches = static_cast<int>(readInteger(rep_, r.required("batches"), r.path("batches"), 1, kMaxCount));
    d.interval = r.requiredNumber("interval", kMinInterval);
  } else if (d.mode == InsertionMode::Stream) {
    d.rate = r.requiredNumber("rate", positive());
    // Groups of rate * interval: small enough to rain in, few enough to place cheaply.
    d.interval = r.number("interval", 0.01, kMinInterval);
  }
}

std::vector<ShapeFraction> SceneParser::readShapeFractions(const TableReader& r) {
  const toml::node& node = r.required("shapes");
  const std::string path = r.path("shapes");
  std::vector<ShapeFraction> out;
  if (node.is_string()) {
    out.push_back({shapeRef(node, path), 1.0});
    return out;
  }
  const auto* t = node.as_table();
  if (!t)
    rep_.fail(node.source(), fmt::format("{}: expected a table of number fractions, e.g. "
                                         "{{ ball = 0.5, cube = 0.5 }}, or one shape name, "
                                         "got {}", path, describeType(node.type())));
  // toml++ keeps keys sorted; file order is what a reader of the scene expects.
  std::vector<std::pair<const toml::key*, const toml::node*>> entries;
  for (const auto& [key, value] : *t) entries.emplace_back(&key, &value);
  std::sort(entries.begin(), entries.end(),
            [](const auto& a, const auto& b) { return before(a.first->source(), b.first->source()); });
  double sum = 0.0;
  for (const auto& [key, value] : entries) {
    const std::string name(key->str());
    if (shapeNames_.find(name) == shapeNames_.end())
      rep_.fail(key->source(), unknownName("shape", joinPath(path, name), name, shapeNames_));
    const double f = readNumber(rep_, *value, joinPath(path, name), nonNegative());
    sum += f;
    if (f > 0.0) out.push_back({name, f});
  }
  if (!(sum > 0.0))
    rep_.fail(node.source(), fmt::format("{}: the fractions must sum to more than 0", path));
  for (ShapeFraction& f : out) f.fraction /= sum;
  return out;
}

void SceneParser::checkRegion(const TableReader& region, const InsertionDef& d) const {
  if (scene_.vessel.present) {
    if (d.regionRadius > scene_.vessel.radius)
      rep_.fail(region.get("radius")->source(),
                fmt::format("{}: must be <= the vessel radius {} m (got {})",
                            region.path("radius"), scene_.vessel.radius, d.regionRadius));
    if (d.regionZMin < 0.0)
      rep_.fail(region.get("z_min")->source(),
                fmt::format("{}: must be >= 0, the vessel bottom (got {})",
                            region.path("z_min"), d.regionZMin));
  }
  for (std::size_t k = 0; k < scene_.planes.size(); ++k) {
    const PlaneDef& p = scene_.planes[k];
    // Lowest value of n . x over the region cylinder, measured from the plane.
    const double radial = std::hypot(p.normal.x(), p.normal.y()) * d.regionRadius;
    const double axial = std::min(p.normal.z() * d.regionZMin, p.normal.z() * d.regionZMax);
    const double gap = axial - radial - p.normal.dot(p.point);
    if (gap < 0.0)
      rep_.fail(region.table().source(),
                fmt::format("{}: part of the region lies behind plane[{}] (by {:.4g} m); "
                            "move the region or the plane",
                            region.path(), k, -gap));
  }
}

}  // namespace cdem::io::detail
