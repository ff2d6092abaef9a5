#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cdem/io/vtk_output.h"

namespace cdem::app {

namespace {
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
  double solidVolume = 0, top = 0;
  for (std::size_t i = 0; i < n; ++i) {
    solidVolume += world.shapes()[p.shape[i]].volume;
    top = std::max(top, p.position[i].z() + p.boundingRadius[i]);
  }
  const std::vector<int> z = world.coordinationNumbers();
  double zMean = 0;
  for (int k : z) zMean += k;
  zMean = n > 0 ? zMean / static_cast<double>(n) : 0.0;
  int wallContacts = 0;
  for (const ContactRecord& c : world.contacts()) wallContacts += isWall(c.b) ? 1 : 0;

  // A bulk estimate only: solid volume over the vessel volume up to the highest particle top.
  double bulk = 0;
  if (scene.vessel.present && top > 0) bulk = solidVolume / (M_PI * scene.vessel.radius * scene.vessel.radius * top);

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
      "  \"packing\": {{\n    \"bed_top_m\": {:.6g},\n    \"bulk_solid_fraction\": {:.5f},\n"
      "    \"mean_coordination\": {:.4f},\n    \"particle_contacts\": {},\n    \"wall_contacts\": {}\n  }},\n"
      "  \"narrow_phase\": {{\n    \"pairs_tested\": {},\n    \"axis_rejections\": {},\n    \"gjk_calls\": {},\n    \"gjk_rejected\": {},\n"
      "    \"epa_fallbacks\": {},\n    \"epa_corrected\": {},\n    \"failures\": {},\n"
      "    \"centroid_fallbacks\": {}\n  }},\n"
      "  \"stage_seconds\": {{\n{}\n  }}\n}}\n",
      jsonString(scenePath), jsonString(status), n, world.time(), world.stepCount(),
      world.timeStep(), settledAt >= 0 ? fmt::format("{:.6g}", settledAt) : "null",
      world.kineticEnergy(), setupSeconds, runSeconds,
      runSeconds > 0 ? particleSteps / runSeconds : 0.0, extremes.maxOverlap, top, bulk, zMean,
      world.contacts().size() - static_cast<std::size_t>(wallContacts), wallContacts,
      np.pairsTested, np.axisRejections, np.gjkCalls, np.gjkRejected, np.epaFallbacks, np.epaCorrected, np.failures,
      np.centroidFallbacks, stages);
  const std::string path = (std::filesystem::path(scene.outputDirectory) / "report.json").string();
  io::writeFileAtomic(path, json);
  return path;
}

}  // namespace cdem::app
