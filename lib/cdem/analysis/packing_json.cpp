#include "cdem/analysis/packing_json.h"

#include <array>
#include <filesystem>
#include <vector>

namespace cdem::analysis {

namespace {

using io::Json;
using io::jsonNumber;

Json jsonArray(const std::array<double, 3>& v) {
  return Json::array({jsonNumber(v[0]), jsonNumber(v[1]), jsonNumber(v[2])});
}

template <class T, class F>
Json jsonList(const std::vector<T>& xs, F&& item) {
  Json out = Json::array();
  for (const T& x : xs) out.push_back(item(x));
  return out;
}

Json numbers(const std::vector<double>& xs) { return jsonList(xs, [](double x) { return jsonNumber(x); }); }

Json stateJson(const BedState& s) {
  return {{"settled", s.settled},
          {"run_status", s.runStatus},
          {"kinetic_energy_ratio", jsonNumber(s.energyRatio)},
          {"energy_ratio_limit", jsonNumber(s.energyLimit)},
          {"largest_speed_ratio", jsonNumber(s.speedRatio)},
          {"speed_ratio_limit", jsonNumber(s.speedLimit)},
          {"touching_nothing", jsonNumber(s.touchingNothing)},
          {"warning", s.warning}};
}

Json fabricJson(const ContactFabric& f) {
  return {{"contacts", f.contacts},
          {"tensor", io::jsonMatrix(f.fabric)},
          {"tensor_error", io::jsonMatrix(f.fabricError)},
          {"eigenvalues", io::jsonVector(f.eigenvalues)},
          {"anisotropy", jsonNumber(f.anisotropy)},
          {"anisotropy_error", jsonNumber(f.anisotropyError)}};
}

Json coreJson(const PackingAnalysis& a) {
  if (!a.coreMeasured) return {{"measured", false}, {"reason", a.coreReason}};
  return {{"measured", true},
          {"volume_m3", jsonNumber(a.coreVolume)},
          {"solid_fraction", jsonNumber(a.coreSolidFraction)},
          {"standard_error", jsonNumber(a.coreStandardError)},
          {"radius_m", jsonNumber(a.coreRadius)},
          {"bottom_m", jsonNumber(a.coreBottom)},
          {"top_m", jsonNumber(a.coreTop)}};
}

Json shapeJson(const ShapeMeasures& m) {
  return {{"shape", m.shape},
          {"particles", m.particles},
          {"p2_vertical", jsonArray(m.p2Vertical)},
          {"p2_vertical_error", jsonArray(m.p2VerticalError)},
          {"p2_wall", jsonArray(m.p2Wall)},
          {"p2_wall_error", jsonArray(m.p2WallError)},
          {"cubatic", jsonNumber(m.cubatic)},
          {"cubatic_error", jsonNumber(m.cubaticError)},
          {"mean_coordination", jsonNumber(m.meanCoordination)},
          {"coordination_error", jsonNumber(m.coordinationError)},
          {"wall_contacts_per_particle", jsonNumber(m.wallContactsPerParticle)},
          {"order_kind", orderKindName(m.orderKind)},
          {"order", jsonNumber(m.order)},
          {"order_error", jsonNumber(m.orderError)}};
}

Json orderBinJson(const OrderBin& b) {
  return {{"x", jsonNumber(b.x)},
          {"particles", b.particles},
          {"sparse", b.sparse},
          {"p2_vertical", jsonArray(b.vertical)},
          {"p2_vertical_error", jsonArray(b.verticalError)},
          {"p2_wall", jsonArray(b.wall)},
          {"p2_wall_error", jsonArray(b.wallError)},
          {"order", jsonNumber(b.order)},
          {"order_error", jsonNumber(b.orderError)},
          {"mechanical_coordination", jsonNumber(b.mechanicalCoordination)},
          {"mechanical_coordination_error", jsonNumber(b.mechanicalCoordinationError)},
          {"contacts", b.contacts},
          {"fabric_anisotropy", jsonNumber(b.anisotropy)},
          {"fabric_anisotropy_error", jsonNumber(b.anisotropyError)}};
}

Json profileJson(const char* x, const Profile& pr, const std::string& reason, int minBinParticles) {
  Json out = Json::object();
  if (!reason.empty()) out["reason"] = reason;
  out[x] = numbers(pr.x);
  out["solid_fraction"] = numbers(pr.solidFraction);
  out["standard_error"] = numbers(pr.standardError);
  out["particles"] = pr.particles;
  out["sparse"] = jsonList(pr.sparse, [](std::uint8_t v) { return v != 0; });
  out["sparse_below_particles"] = minBinParticles;
  return out;
}

}  // namespace

io::Json packingSummary(const World& world, const PackingAnalysis& a, const PackingOptions& o) {
  int wallContacts = 0;
  for (const ContactRecord& c : world.contacts()) wallContacts += isWall(c.b) ? 1 : 0;
  const int particleContacts = static_cast<int>(world.contacts().size()) - wallContacts;
  const ContactTypes& t = a.contactTypes;
  return {{"particles", a.particles},
          {"vessel", a.cylindrical ? "cylinder" : "walls"},
          {"wall_triangles", a.wallTriangles},
          {"particles_outside_walls", a.particlesOutside},
          {"bed_top_m", jsonNumber(a.bedTop)},
          {"mean_diameter_m", jsonNumber(a.meanDiameter)},
          {"overall_solid_fraction", io::jsonDecimals(a.overallSolidFraction, 5)},
          {"core_solid_fraction", jsonNumber(a.coreSolidFraction)},
          {"core_standard_error", jsonNumber(a.coreStandardError)},
          {"core_excludes_diameters",
           {{"bottom", jsonNumber(o.bottomExclusion)}, {"wall", jsonNumber(o.wallExclusion)}, {"top", jsonNumber(o.topExclusion)}}},
          {"core", coreJson(a)},
          {"mean_coordination", io::jsonDecimals(a.meanCoordination, 4)},
          {"wall_contacts_per_particle", io::jsonDecimals(a.wallContactsPerParticle, 4)},
          {"particle_contacts", particleContacts},
          {"wall_contacts", wallContacts},
          {"contact_types", {{"face_face", t.faceFace}, {"edge_face", t.edgeFace}, {"edge_edge", t.edgeEdge}, {"point", t.point}}},
          {"p2_vertical", jsonArray(a.p2Vertical)},
          {"p2_wall", jsonArray(a.p2Wall)},
          {"cubatic", io::jsonDecimals(a.cubatic, 5)},
          {"settled", a.state.settled},
          {"state", stateJson(a.state)},
          {"mechanical_coordination", jsonNumber(a.fabric.mechanicalCoordination)},
          {"mechanical_coordination_error", jsonNumber(a.fabric.mechanicalCoordinationError)},
          {"rattler_fraction", jsonNumber(a.fabric.rattlerFraction)},
          {"fabric_anisotropy", jsonNumber(a.fabric.anisotropy)},
          {"fabric", fabricJson(a.fabric)},
          {"normal_force_mean_n", jsonNumber(a.fabric.meanNormalForce)},
          {"normal_force_spread", jsonNumber(a.fabric.forceSpread)},
          {"by_shape", jsonList(a.byShape, shapeJson)}};
}

std::string radialProfileReason(const PackingAnalysis& a) {
  return a.coreHeight() ? "" : "the radial profiles span the core's height, and " + a.coreReason;
}

std::string analysisJson(const World& world, const PackingAnalysis& a, const PackingOptions& o,
                         const std::string& packingPath) {
  const SceneDef& scene = world.scene();
  const std::string& source = scene.packing.source;
  const std::string radialReason = radialProfileReason(a);
  // The plots' title: the scene the packing came from, else the packing file.
  const std::string sceneName = std::filesystem::path(source.empty() ? packingPath : source).stem().string();
  Json order = Json::object();
  if (!radialReason.empty()) order["reason"] = radialReason;
  order["sparse_below_particles"] = o.minOrderBinParticles;
  order["order_kind"] = orderKindName(a.radialOrderKind);
  order["bins"] = jsonList(a.orderRadial, orderBinJson);
  const Json doc = {{"packing", packingPath},
                    {"source", source},
                    {"scene_name", sceneName},
                    {"time_s", jsonNumber(scene.packing.time)},
                    {"status", scene.packing.status},
                    {"samples", o.samples},
                    {"summary", packingSummary(world, a, o)},
                    {"radial_profile", profileJson("distance_from_wall_d", a.radial, radialReason, o.minBinParticles)},
                    {"axial_profile", profileJson("height_d", a.axial, "", o.minBinParticles)},
                    {"radial_order", order},
                    {"coordination_histogram", a.coordinationHistogram},
                    {"normal_force_distribution",
                     {{"force_over_mean", numbers(a.fabric.forceBins)}, {"density", numbers(a.fabric.forceDensity)}}}};
  return io::jsonText(doc);
}

}  // namespace cdem::analysis
