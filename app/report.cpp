#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include "cdem/analysis/packing.h"
#include "cdem/io/vtk_output.h"

namespace cdem::app {

namespace {
std::string jsonNumber(double x) { return std::isfinite(x) ? fmt::format("{:.5f}", x) : "null"; }

std::string jsonArray(const std::array<double, 3>& v) {
  return fmt::format("[{:.5f}, {:.5f}, {:.5f}]", v[0], v[1], v[2]);
}

// The packing's measures (analysis/packing.h) in a vessel; otherwise the contacts only.
std::string packingJson(const World& world, const SceneDef& scene) {
  int wallContacts = 0;
  for (const ContactRecord& c : world.contacts()) wallContacts += isWall(c.b) ? 1 : 0;
  const int particleContacts = static_cast<int>(world.contacts().size()) - wallContacts;
  if (!scene.vessel.present || world.particles().size() == 0)
    return fmt::format("{{\n    \"particle_contacts\": {},\n    \"wall_contacts\": {}\n  }}",
                       particleContacts, wallContacts);
  const analysis::PackingOptions options;
  const analysis::PackingAnalysis a = analysis::analyzePacking(world, options);
  const analysis::ContactTypes& t = a.contactTypes;
  return fmt::format(
      "{{\n    \"bed_top_m\": {:.6g},\n    \"mean_diameter_m\": {:.6g},\n"
      "    \"overall_solid_fraction\": {:.5f},\n    \"core_solid_fraction\": {},\n"
      "    \"core_standard_error\": {},\n    \"core_excludes_diameters\": "
      "{{ \"bottom\": {:g}, \"wall\": {:g}, \"top\": {:g} }},\n"
      "    \"mean_coordination\": {:.4f},\n    \"wall_contacts_per_particle\": {:.4f},\n"
      "    \"particle_contacts\": {},\n    \"wall_contacts\": {},\n"
      "    \"contact_types\": {{ \"face_face\": {}, \"edge_face\": {}, \"edge_edge\": {}, "
      "\"point\": {} }},\n    \"p2_vertical\": {},\n    \"p2_wall\": {},\n"
      "    \"cubatic\": {:.5f}\n  }}",
      a.bedTop, a.meanDiameter, a.overallSolidFraction, jsonNumber(a.coreSolidFraction),
      jsonNumber(a.coreStandardError),
      options.bottomExclusion, options.wallExclusion, options.topExclusion, a.meanCoordination,
      a.wallContactsPerParticle, particleContacts, wallContacts, t.faceFace, t.edgeFace,
      t.edgeEdge, t.point, jsonArray(a.p2Vertical), jsonArray(a.p2Wall), a.cubatic);
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string writeRunReport(const World& world, const SceneDef& scene, const std::string& scenePath,
                           const std::string& status, double setupSeconds, double runSeconds,
                           double settledAt, const RunExtremes& extremes) {
  const Particles& p = world.particles();
  const auto n = p.size();
  const std::string packing = packingJson(world, scene);
  const StepProfile& prof = world.profile();
  std::string stages;
  for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
    stages += fmt::format("{}    \"{}\": {:.6g}", s ? ",\n" : "", stageName(static_cast<Stage>(s)),
                          prof.seconds[static_cast<std::size_t>(s)]);
  const NarrowPhaseStats& np = world.narrowPhaseStats();
  const double particleSteps = static_cast<double>(n) * static_cast<double>(world.stepCount());

  const std::string json = fmt::format(
      "{{\n"
      "  \"scene\": {},\n  \"status\": {},\n  \"particles\": {},\n  \"time_s\": {:.6g},\n"
      "  \"steps\": {},\n  \"time_step_s\": {:.6g},\n  \"settled_at_s\": {},\n"
      "  \"kinetic_energy_J\": {:.6g},\n  \"setup_wall_s\": {:.4g},\n  \"run_wall_s\": {:.4g},\n"
      "  \"particle_steps_per_s\": {:.6g},\n  \"largest_overlap_fraction\": {:.5f},\n"
      "  \"packing\": {},\n"
      "  \"narrow_phase\": {{\n    \"pairs_tested\": {},\n    \"axis_rejections\": {},\n    \"gjk_calls\": {},\n    \"gjk_rejected\": {},\n"
      "    \"epa_fallbacks\": {},\n    \"epa_corrected\": {},\n    \"failures\": {},\n"
      "    \"centroid_fallbacks\": {}\n  }},\n"
      "  \"stage_seconds\": {{\n{}\n  }}\n}}\n",
      jsonString(scenePath), jsonString(status), n, world.time(), world.stepCount(),
      world.timeStep(), settledAt >= 0 ? fmt::format("{:.6g}", settledAt) : "null",
      world.kineticEnergy(), setupSeconds, runSeconds,
      runSeconds > 0 ? particleSteps / runSeconds : 0.0, extremes.maxOverlap, packing,
      np.pairsTested, np.axisRejections, np.gjkCalls, np.gjkRejected, np.epaFallbacks, np.epaCorrected, np.failures,
      np.centroidFallbacks, stages);
  const std::string path = (std::filesystem::path(scene.outputDirectory) / "report.json").string();
  io::writeFileAtomic(path, json);
  return path;
}

}  // namespace cdem::app
