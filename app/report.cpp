#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <filesystem>

#include "cdem/analysis/packing.h"
#include "cdem/analysis/packing_json.h"
#include "cdem/io/json.h"
#include "cdem/io/atomic_file.h"
#include "cdem/world/model.h"
#include "packing_output.h"
#include "run_log.h"
#include "shapes_command.h"

namespace cdem::app {

namespace {

using io::Json;
using io::jsonNumber;

// The packing's measures (analysis/packing.h) in a vessel or [[wall]]s; otherwise the
// contacts only.
Json packingJson(const World& world, const SceneDef& scene) {
  if ((!scene.vessel.present && scene.meshWalls.empty()) || world.particles().size() == 0) {
    int wallContacts = 0;
    for (const ContactRecord& c : world.contacts()) wallContacts += isWall(c.b) ? 1 : 0;
    return {{"particle_contacts", static_cast<int>(world.contacts().size()) - wallContacts},
            {"wall_contacts", wallContacts}};
  }
  analysis::PackingOptions options;
  options.threads = scene.threads;  // the run's own
  return analysis::packingSummary(world, analysis::analyzePacking(world, options), options);
}

// The energy ledger's terms (J), as world.energy() gives them; nine digits, for the residual.
Json energyJson(const EnergyLedger& e) {
  const ContactEnergy& c = e.contacts;
  Json out = Json::object();
  const std::pair<const char*, double> terms[] = {
      {"kinetic", e.kinetic},          {"potential", e.potential},        {"elastic_normal", c.normalElastic},
      {"elastic_tangential", c.tangentialElastic}, {"elastic_rolling", c.rollingElastic},
      {"normal_dashpot", c.normalDashpot}, {"tangential_dashpot", c.tangentialDashpot}, {"friction", c.friction},
      {"rocking_dashpot", c.rocking},  {"rolling", c.rolling},            {"local_damping", e.localDamping},
      {"external_work", e.externalWork}, {"inserted", e.inserted},        {"residual", e.residual}};
  for (const auto& [name, x] : terms) out[name] = jsonNumber(x, 9);
  return out;
}

Json narrowPhaseJson(const NarrowPhaseStats& np) {
  return {{"pairs_tested", np.pairsTested},         {"pairs_skipped", np.pairsSkipped},
          {"wall_pairs_skipped", np.wallsSkipped},  {"axis_rejections", np.axisRejections},
          {"kept_axis_answers", np.keptAxisAnswers}, {"gjk_calls", np.gjkCalls},
          {"gjk_rejected", np.gjkRejected},         {"epa_fallbacks", np.epaFallbacks},
          {"epa_corrected", np.epaCorrected},       {"failures", np.failures},
          {"centroid_fallbacks", np.centroidFallbacks}};
}

// The [[wall]] meshes: each one's file and its triangles, patches and features.
Json meshWallsJson(const World& world) {
  Json out = Json::array();
  const std::vector<WallDef>& defs = world.scene().meshWalls;
  for (std::size_t k = 0; k < defs.size() && k < world.meshWalls().size(); ++k) {
    const MeshWallInfo& w = *world.meshWalls()[k];
    out.push_back({{"file", defs[k].sourceFile},
                   {"triangles", w.mesh.triangles.size()},
                   {"patches", w.mesh.patches.size()},
                   {"features", w.mesh.featureCount()},
                   {"moving", w.motion.moving()},
                   {"until_s", std::isfinite(w.until) ? jsonNumber(w.until) : Json()}});
  }
  return out;
}

Json processesJson(const StepProfile& prof) {
  const double perStep = prof.steps > 0 ? static_cast<double>(prof.sharedBytes) / static_cast<double>(prof.steps) : 0.0;
  return {{"count", prof.processes},
          {"share_bytes_per_step", jsonNumber(perStep)},
          {"rebalances", prof.rebalances},
          {"work_imbalance", jsonNumber(prof.workImbalance, 4)}};
}

}  // namespace

double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

io::Json stageSecondsJson(const StepProfile& profile) {
  Json out = Json::object();
  for (int s = 0; s < static_cast<int>(Stage::Count); ++s)
    out[stageName(static_cast<Stage>(s))] = jsonNumber(profile.seconds[static_cast<std::size_t>(s)]);
  return out;
}

std::string writeRunReport(const World& world, const SceneDef& scene, const std::string& scenePath,
                           const std::string& status, const RunTimes& times, double settledAt,
                           const RunExtremes& extremes) {
  const auto n = world.particles().size();
  const StepProfile& prof = world.profile();
  // The steps this run took (a restart's world count also holds the steps before it).
  const std::int64_t runSteps = prof.steps;
  const double particleSteps = static_cast<double>(n) * static_cast<double>(runSteps);
  const Json report = {
      {"scene", scenePath},
      {"status", status},
      {"particles", n},
      {"pending_insertions", world.pendingInsertions()},
      {"time_s", jsonNumber(world.time())},
      {"steps", world.stepCount()},
      {"run_steps", runSteps},
      {"time_step_s", jsonNumber(world.timeStep())},
      {"settled_at_s", settledAt >= 0 ? jsonNumber(settledAt) : Json()},
      {"kinetic_energy_J", jsonNumber(world.kineticEnergy())},
      {"setup_wall_s", jsonNumber(times.setupWall, 4)},
      {"run_wall_s", jsonNumber(times.runWall, 4)},
      {"run_cpu_s", jsonNumber(times.runCpu, 4)},
      {"particle_steps_per_s", jsonNumber(times.runWall > 0 ? particleSteps / times.runWall : 0.0)},
      {"peak_memory_MB", io::jsonDecimals(peakMegabytes(), 1)},
      {"largest_overlap_fraction", io::jsonDecimals(extremes.maxOverlap, 5)},
      {"energy_J", energyJson(world.energy())},
      {"packing", packingJson(world, scene)},
      {"mesh_walls", meshWallsJson(world)},
      {"shapes", shapeTableJson(analysis::shapeTable(scene, world.shapes()))},
      {"narrow_phase", narrowPhaseJson(world.narrowPhaseStats())},
      {"processes", processesJson(prof)},
      {"stage_seconds", stageSecondsJson(prof)}};
  const std::string path = (std::filesystem::path(scene.outputDirectory) / "report.json").string();
  io::writeFileAtomic(path, io::jsonText(report));
  return path;
}

}  // namespace cdem::app
