#include "cdem/analysis/packing_json.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <vector>

#include "cdem/io/quoted.h"

namespace cdem::analysis {

namespace {

std::string jsonNumber(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : "null"; }

std::string jsonArray(const std::array<double, 3>& v) {
  return fmt::format("[{}, {}, {}]", jsonNumber(v[0]), jsonNumber(v[1]), jsonNumber(v[2]));
}

template <class T, class F>
std::string jsonList(const std::vector<T>& xs, F&& item) {
  std::string out = "[";
  for (std::size_t i = 0; i < xs.size(); ++i) out += (i ? ", " : "") + item(xs[i]);
  return out + "]";
}

std::string jsonMatrix(const Mat3& m) {
  return fmt::format("[{}, {}, {}]", jsonArray({m(0, 0), m(0, 1), m(0, 2)}), jsonArray({m(1, 0), m(1, 1), m(1, 2)}),
                     jsonArray({m(2, 0), m(2, 1), m(2, 2)}));
}

std::string stateJson(const BedState& s) {
  return fmt::format("{{ \"settled\": {}, \"run_status\": {}, \"kinetic_energy_ratio\": {}, "
                     "\"energy_ratio_limit\": {}, \"largest_speed_ratio\": {}, \"speed_ratio_limit\": {}, "
                     "\"touching_nothing\": {}, \"warning\": {} }}",
                     s.settled ? "true" : "false", io::quoted(s.runStatus), jsonNumber(s.energyRatio),
                     jsonNumber(s.energyLimit), jsonNumber(s.speedRatio), jsonNumber(s.speedLimit),
                     jsonNumber(s.touchingNothing), io::quoted(s.warning));
}

std::string fabricJson(const ContactFabric& f) {
  return fmt::format("{{ \"contacts\": {}, \"tensor\": {}, \"tensor_error\": {}, \"eigenvalues\": {}, "
                     "\"anisotropy\": {}, \"anisotropy_error\": {} }}",
                     f.contacts, jsonMatrix(f.fabric), jsonMatrix(f.fabricError),
                     jsonArray({f.eigenvalues(0), f.eigenvalues(1), f.eigenvalues(2)}), jsonNumber(f.anisotropy),
                     jsonNumber(f.anisotropyError));
}

}  // namespace

std::string packingSummaryJson(const World& world, const PackingAnalysis& a, const PackingOptions& o,
                               int indent) {
  int wallContacts = 0;
  for (const ContactRecord& c : world.contacts()) wallContacts += isWall(c.b) ? 1 : 0;
  const int particleContacts = static_cast<int>(world.contacts().size()) - wallContacts;
  const ContactTypes& t = a.contactTypes;
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  const std::string core =
      a.coreMeasured
          ? fmt::format("{{ \"measured\": true, \"solid_fraction\": {}, \"standard_error\": {}, "
                        "\"radius_m\": {}, \"bottom_m\": {}, \"top_m\": {} }}",
                        jsonNumber(a.coreSolidFraction), jsonNumber(a.coreStandardError),
                        jsonNumber(a.coreRadius), jsonNumber(a.coreBottom), jsonNumber(a.coreTop))
          : fmt::format("{{ \"measured\": false, \"reason\": {} }}", io::quoted(a.coreReason));
  const std::string byShape = jsonList(a.byShape, [&](const ShapeMeasures& m) {
    return fmt::format(
        "\n{0}    {{ \"shape\": {1}, \"particles\": {2}, \"p2_vertical\": {3}, \"p2_vertical_error\": {4}, "
        "\"p2_wall\": {5}, \"p2_wall_error\": {6}, \"cubatic\": {7}, \"cubatic_error\": {8}, "
        "\"mean_coordination\": {9}, \"coordination_error\": {10}, \"wall_contacts_per_particle\": {11}, "
        "\"order_kind\": \"{12}\", \"order\": {13}, \"order_error\": {14} }}",
        pad, io::quoted(m.shape), m.particles, jsonArray(m.p2Vertical), jsonArray(m.p2VerticalError),
        jsonArray(m.p2Wall), jsonArray(m.p2WallError), jsonNumber(m.cubatic), jsonNumber(m.cubaticError),
        jsonNumber(m.meanCoordination), jsonNumber(m.coordinationError), jsonNumber(m.wallContactsPerParticle),
        orderKindName(m.orderKind), jsonNumber(m.order), jsonNumber(m.orderError));
  });
  return fmt::format(
      "{{\n{0}  \"particles\": {1},\n{0}  \"bed_top_m\": {2:.6g},\n{0}  \"mean_diameter_m\": {3:.6g},\n"
      "{0}  \"overall_solid_fraction\": {4:.5f},\n{0}  \"core_solid_fraction\": {5},\n"
      "{0}  \"core_standard_error\": {6},\n{0}  \"core_excludes_diameters\": "
      "{{ \"bottom\": {7:g}, \"wall\": {8:g}, \"top\": {9:g} }},\n{0}  \"core\": {21},\n"
      "{0}  \"mean_coordination\": {10:.4f},\n{0}  \"wall_contacts_per_particle\": {11:.4f},\n"
      "{0}  \"particle_contacts\": {12},\n{0}  \"wall_contacts\": {13},\n"
      "{0}  \"contact_types\": {{ \"face_face\": {14}, \"edge_face\": {15}, \"edge_edge\": {16}, "
      "\"point\": {17} }},\n{0}  \"p2_vertical\": {18},\n{0}  \"p2_wall\": {19},\n"
      "{0}  \"cubatic\": {20:.5f},\n{0}  \"settled\": {23},\n{0}  \"state\": {24},\n"
      "{0}  \"mechanical_coordination\": {25},\n{0}  \"mechanical_coordination_error\": {26},\n"
      "{0}  \"rattler_fraction\": {27},\n{0}  \"fabric_anisotropy\": {28},\n{0}  \"fabric\": {29},\n"
      "{0}  \"normal_force_mean_n\": {30},\n{0}  \"normal_force_spread\": {31},\n{0}  \"by_shape\": {22}\n{0}}}",
      pad, a.particles, a.bedTop, a.meanDiameter, a.overallSolidFraction,
      jsonNumber(a.coreSolidFraction), jsonNumber(a.coreStandardError), o.bottomExclusion,
      o.wallExclusion, o.topExclusion, a.meanCoordination, a.wallContactsPerParticle,
      particleContacts, wallContacts, t.faceFace, t.edgeFace, t.edgeEdge, t.point,
      jsonArray(a.p2Vertical), jsonArray(a.p2Wall), a.cubatic, core, byShape, a.state.settled ? "true" : "false",
      stateJson(a.state), jsonNumber(a.fabric.mechanicalCoordination),
      jsonNumber(a.fabric.mechanicalCoordinationError), jsonNumber(a.fabric.rattlerFraction),
      jsonNumber(a.fabric.anisotropy), fabricJson(a.fabric), jsonNumber(a.fabric.meanNormalForce),
      jsonNumber(a.fabric.forceSpread));
}

std::string radialProfileReason(const PackingAnalysis& a) {
  return a.coreHeight() ? "" : "the radial profiles span the core's height, and " + a.coreReason;
}

std::string analysisJson(const World& world, const PackingAnalysis& a, const PackingOptions& o,
                         const std::string& packingPath) {
  const SceneDef& scene = world.scene();
  const std::string& source = scene.packing.source;
  const std::string& status = scene.packing.status;
  const double time = scene.packing.time;
  const std::string radialReason = radialProfileReason(a);
  auto profileJson = [&](const char* x, const Profile& pr, const std::string& reason) {
    std::vector<int> sparse(pr.sparse.begin(), pr.sparse.end());
    return fmt::format("{{ {}\"{}\": {}, \"solid_fraction\": {}, \"standard_error\": {}, "
                       "\"particles\": {}, \"sparse\": {}, \"sparse_below_particles\": {} }}",
                       reason.empty() ? "" : fmt::format("\"reason\": {}, ", io::quoted(reason)), x,
                       jsonList(pr.x, jsonNumber), jsonList(pr.solidFraction, jsonNumber),
                       jsonList(pr.standardError, jsonNumber),
                       jsonList(pr.particles, [](int k) { return std::to_string(k); }),
                       jsonList(sparse, [](int v) { return v ? std::string("true") : std::string("false"); }),
                       o.minBinParticles);
  };
  // The plots' title: the scene the packing came from, else the packing file.
  const std::string sceneName = std::filesystem::path(source.empty() ? packingPath : source).stem().string();
  return fmt::format(
      "{{\n  \"packing\": {},\n  \"source\": {},\n  \"scene_name\": {},\n  \"time_s\": {},\n"
      "  \"status\": {},\n  \"samples\": {},\n  \"summary\": {},\n"
      "  \"radial_profile\": {},\n  \"axial_profile\": {},\n"
      "  \"radial_order\": {{ {}\"sparse_below_particles\": {}, \"order_kind\": \"{}\", \"bins\": {} }},\n"
      "  \"coordination_histogram\": {},\n"
      "  \"normal_force_distribution\": {{ \"force_over_mean\": {}, \"density\": {} }}\n}}\n",
      io::quoted(packingPath), io::quoted(source), io::quoted(sceneName), jsonNumber(time), io::quoted(status),
      o.samples, packingSummaryJson(world, a, o, 2),
      profileJson("distance_from_wall_d", a.radial, radialReason), profileJson("height_d", a.axial, ""),
      radialReason.empty() ? "" : fmt::format("\"reason\": {}, ", io::quoted(radialReason)),
      o.minOrderBinParticles, orderKindName(a.radialOrderKind),
      jsonList(a.orderRadial,
               [](const OrderBin& b) {
                 return fmt::format("{{ \"x\": {}, \"particles\": {}, \"sparse\": {}, \"p2_vertical\": {}, "
                                    "\"p2_vertical_error\": {}, \"p2_wall\": {}, \"p2_wall_error\": {}, "
                                    "\"order\": {}, \"order_error\": {}, \"mechanical_coordination\": {}, "
                                    "\"mechanical_coordination_error\": {}, \"contacts\": {}, "
                                    "\"fabric_anisotropy\": {}, \"fabric_anisotropy_error\": {} }}",
                                    jsonNumber(b.x), b.particles, b.sparse ? "true" : "false",
                                    jsonArray(b.vertical), jsonArray(b.verticalError), jsonArray(b.wall),
                                    jsonArray(b.wallError), jsonNumber(b.order), jsonNumber(b.orderError),
                                    jsonNumber(b.mechanicalCoordination), jsonNumber(b.mechanicalCoordinationError),
                                    b.contacts, jsonNumber(b.anisotropy), jsonNumber(b.anisotropyError));
               }),
      jsonList(a.coordinationHistogram, [](int k) { return std::to_string(k); }),
      jsonList(a.fabric.forceBins, jsonNumber), jsonList(a.fabric.forceDensity, jsonNumber));
}

}  // namespace cdem::analysis
