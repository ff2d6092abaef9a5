#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include "cdem/analysis/packing.h"
#include "cdem/analysis/packing_json.h"
#include "cdem/io/quoted.h"
#include "cdem/io/atomic_file.h"
#include "packing_output.h"
#include "run_log.h"
#include "shapes_command.h"

namespace cdem::app {

namespace {
// The packing's measures (analysis/packing.h) in a vessel; otherwise the contacts only.
std::string packingJson(const World& world, const SceneDef& scene) {
  if (!scene.vessel.present || world.particles().size() == 0) {
    int wallContacts = 0;
    for (const ContactRecord& c : world.contacts()) wallContacts += isWall(c.b) ? 1 : 0;
    return fmt::format("{{\n    \"particle_contacts\": {},\n    \"wall_contacts\": {}\n  }}",
                       static_cast<int>(world.contacts().size()) - wallContacts, wallContacts);
  }
  analysis::PackingOptions options;
  options.threads = scene.threads;  // the run's own
  return analysis::packingSummaryJson(world, analysis::analyzePacking(world, options), options, 2);
}

// The energy ledger's terms (J), as world.energy() gives them.
std::string energyJson(const EnergyLedger& e) {
  const ContactEnergy& c = e.contacts;
  return fmt::format(
      "{{\n    \"kinetic\": {:.9g},\n    \"potential\": {:.9g},\n    \"elastic_normal\": {:.9g},\n"
      "    \"elastic_tangential\": {:.9g},\n    \"elastic_rolling\": {:.9g},\n    \"normal_dashpot\": {:.9g},\n"
      "    \"tangential_dashpot\": {:.9g},\n    \"friction\": {:.9g},\n    \"rocking_dashpot\": {:.9g},\n"
      "    \"rolling\": {:.9g},\n    \"local_damping\": {:.9g},\n    \"external_work\": {:.9g},\n"
      "    \"inserted\": {:.9g},\n    \"residual\": {:.9g}\n  }}",
      e.kinetic, e.potential, c.normalElastic, c.tangentialElastic, c.rollingElastic, c.normalDashpot,
      c.tangentialDashpot, c.friction, c.rocking, c.rolling, e.localDamping, e.externalWork, e.inserted,
      e.residual);
}

}  // namespace

std::string stageSecondsJson(const StepProfile& profile, const std::string& indent) {
  std::string out;
  for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
    out += fmt::format("{}{}\"{}\": {:.6g}", s ? ",\n" : "", indent, stageName(static_cast<Stage>(s)),
                       profile.seconds[static_cast<std::size_t>(s)]);
  return out;
}

std::string writeRunReport(const World& world, const SceneDef& scene, const std::string& scenePath,
                           const std::string& status, double setupSeconds, double runSeconds,
                           double settledAt, const RunExtremes& extremes) {
  const Particles& p = world.particles();
  const auto n = p.size();
  const std::string packing = packingJson(world, scene);
  const std::string stages = stageSecondsJson(world.profile(), "    ");
  const NarrowPhaseStats& np = world.narrowPhaseStats();
  // The steps this run took (a restart's world count also holds the steps before it).
  const std::int64_t runSteps = world.profile().steps;
  const double particleSteps = static_cast<double>(n) * static_cast<double>(runSteps);

  const std::string json = fmt::format(
      "{{\n"
      "  \"scene\": {},\n  \"status\": {},\n  \"particles\": {},\n  \"pending_insertions\": {},\n  \"time_s\": {:.6g},\n"
      "  \"steps\": {},\n  \"run_steps\": {},\n  \"time_step_s\": {:.6g},\n  \"settled_at_s\": {},\n"
      "  \"kinetic_energy_J\": {:.6g},\n  \"setup_wall_s\": {:.4g},\n  \"run_wall_s\": {:.4g},\n"
      "  \"particle_steps_per_s\": {:.6g},\n  \"peak_memory_MB\": {:.1f},\n  \"largest_overlap_fraction\": {:.5f},\n"
      "  \"energy_J\": {},\n  \"packing\": {},\n  \"shapes\": {},\n"
      "  \"narrow_phase\": {{\n    \"pairs_tested\": {},\n    \"pairs_skipped\": {},\n    \"wall_pairs_skipped\": {},\n    \"axis_rejections\": {},\n    \"kept_axis_answers\": {},\n    \"gjk_calls\": {},\n    \"gjk_rejected\": {},\n"
      "    \"epa_fallbacks\": {},\n    \"epa_corrected\": {},\n    \"failures\": {},\n"
      "    \"centroid_fallbacks\": {}\n  }},\n"
      "  \"stage_seconds\": {{\n{}\n  }}\n}}\n",
      io::quoted(scenePath), io::quoted(status), n, world.pendingInsertions(), world.time(), world.stepCount(),
      runSteps, world.timeStep(), settledAt >= 0 ? fmt::format("{:.6g}", settledAt) : "null",
      world.kineticEnergy(), setupSeconds, runSeconds,
      runSeconds > 0 ? particleSteps / runSeconds : 0.0, peakMegabytes(), extremes.maxOverlap,
      energyJson(world.energy()), packing,
      shapeTableJson(analysis::shapeTable(scene, world.shapes()), 2),
      np.pairsTested, np.pairsSkipped, np.wallsSkipped, np.axisRejections, np.keptAxisAnswers, np.gjkCalls, np.gjkRejected, np.epaFallbacks, np.epaCorrected, np.failures,
      np.centroidFallbacks, stages);
  const std::string path = (std::filesystem::path(scene.outputDirectory) / "report.json").string();
  io::writeFileAtomic(path, json);
  return path;
}

}  // namespace cdem::app
