// cdem: the command-line app. Exit codes: 0 success, 1 usage, 2 bad input, 3 run stopped,
// 4 interrupted by SIGINT or SIGTERM (the state is saved).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <utility>

#include <unistd.h>

#include "cdem/io/checkpoint_file.h"
#include "cdem/io/packing_file.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/vtk_output.h"
#include "cdem/validation/validation.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"
#include "bench_command.h"
#include "packing_output.h"
#include "report.h"
#include "shapes_command.h"
#include "stability_command.h"
#include "run_log.h"

namespace {

// Set by SIGINT and SIGTERM: the run loop stops after the current step and saves its state.
volatile std::sig_atomic_t g_stopSignal = 0;
extern "C" void onStopSignal(int sig) { g_stopSignal = sig; }

struct RunArgs {
  std::string scenePath;
  std::string outOverride;
  int threads = -1;  ///< -1: the scene's
  bool quiet = false;
  std::int64_t checkpointEvery = 0;  // steps; 0: only at the end and when stopped
  std::int64_t logEvery = 0;         // steps between rows of log.csv; 0: no log
  std::string restartPath;
  double endTime = 0;  // s; 0: the scene's simulation.end_time
};

// What a run keeps on disk besides its frames: the packing, the checkpoint, the report.
struct RunFiles {
  std::string scenePath, checkpointScenePath, sceneText, directory;
  std::string packing() const { return (std::filesystem::path(directory) / "packing.toml").string(); }
  std::string checkpoint() const { return (std::filesystem::path(directory) / "checkpoint.bin").string(); }
  void save(const cdem::World& world, const std::string& status) const {
    cdem::io::writeCheckpoint(world, checkpointScenePath, sceneText, checkpoint());
    cdem::io::writePacking(world, scenePath, sceneText, packing(), cdem::io::PackingMeta{status});
  }
};

int runCommand(const RunArgs& args) {
  using Clock = std::chrono::steady_clock;
  RunFiles files;
  cdem::io::Checkpoint restart;
  if (!args.restartPath.empty()) {
    restart = cdem::io::readCheckpoint(args.restartPath);
    files.scenePath = restart.scenePath;
    files.checkpointScenePath = restart.scenePath;
    files.sceneText = restart.sceneText;
  } else {
    std::error_code ec;
    if (std::filesystem::is_directory(args.scenePath, ec))
      throw cdem::InputError(args.scenePath, 0, 0, "is a directory, not a scene file");
    files.scenePath = args.scenePath;
    files.sceneText = cdem::io::readTextFile(args.scenePath);
    // Meshes are found relative to the scene: a checkpoint keeps its absolute path, so that
    // a restart works from any folder.
    files.checkpointScenePath = std::filesystem::absolute(args.scenePath).lexically_normal().string();
  }
  const std::string& scenePath = files.scenePath;
  // Set-up: the scene compiled (its shapes built once), then the world made from it.
  const auto t0 = Clock::now();
  cdem::Model model = cdem::io::compileScene(files.sceneText, scenePath);
  if (!args.outOverride.empty()) model.scene.outputDirectory = args.outOverride;
  if (args.threads >= 0) model.scene.threads = args.threads;
  if (args.endTime > 0) model.scene.endTime = args.endTime;
  std::filesystem::create_directories(model.scene.outputDirectory);
  files.directory = model.scene.outputDirectory;

  cdem::World world(std::move(model));
  const cdem::SceneDef& scene = world.scene();
  world.setThreads(scene.threads);
  if (!args.restartPath.empty()) world.restoreState(restart.state);
  // A restart keeps the end time its scene had; --end-time continues past it.
  if (world.time() >= scene.endTime - 0.5 * world.timeStep())
    throw cdem::InputError(args.restartPath.empty() ? scenePath : args.restartPath, 0, 0,
                           fmt::format("the run is at t = {:.6g} s, not before its end time {:g} s; "
                                       "give a later one with --end-time",
                                       world.time(), scene.endTime));
  for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
  for (const std::string& w : world.warnings()) std::cerr << "warning: " << w << "\n";
  const double setupSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::size_t pending = world.pendingInsertions();
  std::cerr << fmt::format("{}: {} particles{}, {} shapes, dt = {:.3g} s (t_c,min = {:.3g} s), "
                           "{}end at {:g} s\n",
                           scenePath, world.particles().size(),
                           pending ? fmt::format(" (and {} to insert)", pending) : "",
                           world.shapes().size(), world.timeStep(), world.minCollisionTime(),
                           args.restartPath.empty() ? "" : fmt::format("restarted at t = {:.6g} s (step {}), ", world.time(), world.stepCount()),
                           scene.endTime);

  // A restarted run writes its own series beside the first one's, which stays valid.
  cdem::io::VtkSeriesWriter writer(scene.outputDirectory,
                                   args.restartPath.empty() ? "series"
                                                            : fmt::format("series_from_step_{}", world.stepCount()));
  writer.writeFrame(world);
  const double interval = scene.outputInterval > 0 ? scene.outputInterval : scene.endTime;
  double nextFrame = (std::floor(world.time() / interval + 1e-9) + 1) * interval;
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  // The last good state, to save if a step fails: at every checkpoint, else every 1000 steps.
  const std::int64_t keepEvery = args.checkpointEvery > 0 ? args.checkpointEvery : 1000;
  std::string lastGood = world.saveState();
  const auto tRun = Clock::now();
  auto tLast = tRun;
  std::int64_t stepsLast = world.stepCount();
  const std::int64_t stepsAtStart = world.stepCount();
  double settledAt = -1;
  cdem::app::RunExtremes extremes;
  std::string status = "end_time";
  std::int64_t lastGoodStep = world.stepCount();  // the state before the step under way
  auto runSeconds = [&] { return std::chrono::duration<double>(Clock::now() - tRun).count(); };
  cdem::app::RunLog log((std::filesystem::path(scene.outputDirectory) /
                         (args.restartPath.empty() ? std::string("log.csv")
                                                   : fmt::format("log_from_step_{}.csv", world.stepCount())))
                            .string(),
                        args.logEvery);
  log.write(world, 0.0);
  cdem::RunHooks hooks;
  hooks.beforeStep = [&] {
    if (g_stopSignal) return false;
    lastGoodStep = world.stepCount();
    return true;
  };
  hooks.afterStep = [&] {
    extremes.maxOverlap = std::max(extremes.maxOverlap, world.maxOverlapRatio());
    log.maybeWrite(world, runSeconds());
    if (world.time() >= nextFrame - 0.5 * world.timeStep()) {
      writer.writeFrame(world);
      nextFrame += interval;
    }
    if (world.stepCount() % keepEvery == 0) {
      lastGood = world.saveState();
      if (args.checkpointEvery > 0)
        cdem::io::writeCheckpoint(world, files.checkpointScenePath, files.sceneText, files.checkpoint());
    }
    const auto now = Clock::now();
    if (!args.quiet && now - tLast > std::chrono::milliseconds(500)) {
      const double rate = static_cast<double>(world.stepCount() - stepsLast) /
                          std::chrono::duration<double>(now - tLast).count();
      std::cerr << fmt::format("\r  t = {:.4f} s  {:>8.0f} steps/s  E_kin = {:.3e} J  contacts {:>6}   ",
                               world.time(), rate, world.kineticEnergy(), world.contacts().size())
                << std::flush;
      tLast = now;
      stepsLast = world.stepCount();
    }
  };
  try {
    switch (cdem::runWorld(world, {scene.endTime, 0, true}, hooks)) {
      case cdem::RunEnd::Settled:
        settledAt = world.time();
        status = "settled";
        break;
      case cdem::RunEnd::Interrupted:
        status = g_stopSignal == SIGINT ? "interrupted (SIGINT)" : "interrupted (SIGTERM)";
        break;
      case cdem::RunEnd::EndTime:
      case cdem::RunEnd::StepLimit:
        break;
    }
  } catch (const std::exception& e) {
    if (!args.quiet) std::cerr << "\n";
    std::cerr << "error: " << e.what() << "\n";
    // Back to the last good state, which the checkpoint and packing then hold. Every frame
    // already written came from a step that passed its checks; the last good state gets a
    // frame only if it is newer than the last one.
    const double lastFrame = writer.framesWritten() > 0 ? writer.lastFrameTime() : -1.0;
    world.restoreState(lastGood);
    // The saved state may be up to keepEvery steps old; replaying from it to the step before
    // the failure is exact (the run is deterministic), so the files hold the last good step.
    try {
      while (world.stepCount() < lastGoodStep) world.step();
    } catch (const std::exception&) {
      world.restoreState(lastGood);
    }
    const std::string why = "stopped: " + std::string(e.what());
    // Each save on its own: one that fails (a full disk) must not stop the others.
    auto attempt = [](const char* what, auto&& save) {
      try {
        save();
      } catch (const std::exception& x) {
        std::cerr << "error: could not write the " << what << ": " << x.what() << "\n";
      }
    };
    if (world.time() > lastFrame) attempt("last frame", [&] { writer.writeFrame(world); });
    attempt("checkpoint and packing", [&] { files.save(world, why); });
    attempt("report", [&] {
      cdem::app::writeRunReport(world, scene, scenePath, why, setupSeconds, runSeconds(), settledAt, extremes);
    });
    std::cerr << fmt::format("  the last good state (t = {:.6g} s, step {}) is in {} and {}; "
                             "the frames up to the stop in {}\n",
                             world.time(), world.stepCount(), files.checkpoint(), files.packing(),
                             writer.pvdPath());
    return 3;
  }
  if (world.stepCount() > stepsAtStart) writer.writeFrame(world);
  const double wall = runSeconds();
  log.write(world, wall);
  if (!args.quiet) std::cerr << "\n";
  try {
    files.save(world, status);
  } catch (const std::exception& e) {
    std::cerr << "error: could not write the checkpoint and packing: " << e.what() << "\n";
  }
  const std::string reportPath = cdem::app::writeRunReport(world, scene, scenePath, status,
                                                           setupSeconds, wall, settledAt, extremes);
  const double particleSteps = static_cast<double>(world.particles().size()) *
                               static_cast<double>(world.stepCount() - stepsAtStart);
  const cdem::NarrowPhaseStats& np = world.narrowPhaseStats();
  std::cerr << fmt::format(
      "done: {} ({}), t = {:.4f} s, {} steps in {:.1f} s wall, {:.3g} particle-steps/s\n"
      "  narrow phase: {} kept-axis answers, {} GJK calls, {} EPA fallbacks ({} corrected by a separating axis), "
      "{} failures, {} face-centroid fallbacks\n"
      "  ParaView: {}\n  report:   {}\n  packing:  {} (cdem analyze {})\n  checkpoint: {} (cdem run --restart {})\n",
      status, settledAt >= 0 ? fmt::format("settled at {:.3f} s", settledAt) : "not settled",
      world.time(), world.stepCount() - stepsAtStart, wall, particleSteps / wall, np.keptAxisAnswers, np.gjkCalls,
      np.epaFallbacks, np.epaCorrected, np.failures, np.centroidFallbacks, writer.pvdPath(),
      reportPath, files.packing(), files.packing(), files.checkpoint(), files.checkpoint());
  if (log.enabled()) std::cerr << "  log:      " << log.path() << "\n";
  if (world.pendingInsertions() > 0)
    std::cerr << fmt::format("warning: {} particles of the insertions were never placed: their region "
                             "stayed full to the end (did the bed grow into it?); raise the region or "
                             "the end time\n",
                             world.pendingInsertions());
  return g_stopSignal ? 4 : 0;
}

int validateCommand(int samples, std::uint64_t seed, const std::string& outDir) {
  const auto t0 = std::chrono::steady_clock::now();
  cdem::collision::ValidationOptions options;
  options.samples = samples;
  options.seed = seed;
  // Millimetre grains: the units where Bullet's absolute defaults would fail.
  const auto rows = cdem::collision::validateDetection(cdem::collision::validationShapes(0.005), options);
  std::filesystem::create_directories(outDir);
  const std::string csv = (std::filesystem::path(outDir) / "detection_validation.csv").string();
  cdem::io::writeFileAtomic(csv, cdem::collision::validationCsv(rows));
  std::cout << fmt::format("{:<28} {:<6} {:>5} {:>8} {:>11} {:>11} {:>9} {:>9} {:>5} {:>5}\n",
                           "pair", "ref", "n", "disagree", "depth p50", "depth p99", "ang p50",
                           "ang p99", "epa", "fail");
  for (const auto& r : rows) {
    if (r.compared == 0) continue;
    std::cout << fmt::format("{:<28} {:<6} {:>5} {:>8} {:>11.2e} {:>11.2e} {:>8.3f}° {:>8.3f}° {:>5} {:>5}\n",
                             r.pair, r.reference, r.compared, r.overlapDisagree, r.depthErrorMedian,
                             r.depthErrorP99, r.angleMedianDeg, r.angleP99Deg, r.epaFallbacks,
                             r.failures);
  }
  std::cerr << fmt::format("{} pair types, {} poses each, {:.1f} s; depth errors relative to the "
                           "particle size\n  CSV: {}\n",
                           rows.size() / 2, samples,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), csv);
  return 0;
}

// OpenMP's threads spin while they wait between parallel regions, and libgomp reads its wait
// policy once, as the program loads: beside other jobs, a waiting thread spins on the core
// its partner needs, and a two-thread run crawls (docs/performance.md). Unless the user chose
// a policy, cdem runs itself again with passive waiting.
void waitPassivelyUnlessTold(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("OMP_WAIT_POLICY", "PASSIVE", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Could not run again (no /proc): go on with the default policy.
}

}  // namespace

int main(int argc, char** argv) {
  waitPassivelyUnlessTold(argv);
  CLI::App app{"convex-dem: granular DEM for convex particles"};
  app.require_subcommand(1);

  RunArgs runArgs;
  CLI::App* run = app.add_subcommand("run", "Run a scene; write a ParaView series, a report, "
                                            "the final packing and a checkpoint");
  run->add_option("scene", runArgs.scenePath, "Scene file (TOML)");
  run->add_option("--out", runArgs.outOverride, "Output folder (overrides output.directory)");
  run->add_option("--threads", runArgs.threads, "Threads (overrides simulation.threads, default 1; 0 = all cores)")
      ->check(CLI::Range(0, 1024));
  run->add_flag("--quiet", runArgs.quiet, "No progress line");
  run->add_option("--log-every", runArgs.logEvery,
                  "Steps between rows of log.csv (memory, contact store, energy); 0: no log")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--checkpoint-every", runArgs.checkpointEvery,
                  "Write checkpoint.bin every N steps (always at the end and when stopped)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--restart", runArgs.restartPath,
                  "Continue from a checkpoint (the scene comes from it), bit for bit");
  run->add_option("--end-time", runArgs.endTime,
                  "Simulated time to stop at (s; overrides simulation.end_time, e.g. to run a "
                  "restart on past the end it had)")
      ->check(CLI::PositiveNumber);

  int samples = 500;
  std::uint64_t seed = 1;
  std::string validateOut = "docs/validation";
  CLI::App* validate = app.add_subcommand(
      "validate-detection", "Compare the narrow phase with exact answers and with Bullet's pipeline");
  validate->add_option("--samples", samples, "Poses per pair type")->check(CLI::Range(1, 1000000));
  validate->add_option("--seed", seed, "Random seed");
  validate->add_option("--out", validateOut, "Output folder for the CSV");

  cdem::app::StabilityOptions stabilityOptions;
  CLI::App* stability = app.add_subcommand(
      "stability", "Run the stability suites with every contact-point method; write CSVs");
  stability->add_option("--scenes", stabilityOptions.sceneDir, "Folder of the comfortable suite's scenes");
  stability->add_option("--out", stabilityOptions.outDir, "Output folder for the CSVs");
  stability->add_option("--suite", stabilityOptions.suite,
                        "comfortable (data/scenes/stability), limits (near the thresholds of "
                        "statics), or all")
      ->check(CLI::IsMember({"comfortable", "limits", "all"}));
  stability->add_option("--collision-times", stabilityOptions.collisionTimes,
                        "The near-limit suite's collision times (s)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  stability->add_option("--methods", stabilityOptions.methods,
                        "Contact-point methods to run (default: all)")
      ->delimiter(',');
  stability->add_option("--cases", stabilityOptions.cases,
                        "Cases to run, by name or name prefix (default: all; e.g. energy,block_1)")
      ->delimiter(',');
  stability->add_option("--jobs", stabilityOptions.jobs, "Cases run at once, one thread each")
      ->check(CLI::Range(1, 64));

  std::string packingPath, analyzeOut;
  cdem::app::AnalyzeOptions analyzeOptions;
  bool noPlots = false;
  CLI::App* analyze = app.add_subcommand(
      "analyze", "Measure a packing: solid fraction, profiles, order, coordination");
  analyze->add_option("packing", packingPath, "Packing file (packing.toml from a run) or scene")
      ->required();
  analyze->add_option("--out", analyzeOut, "Output folder (default: analysis/ beside the packing)");
  analyze->add_option("--bottom", analyzeOptions.packing.bottomExclusion,
                      "Core: diameters left out at the bottom")->check(CLI::NonNegativeNumber);
  analyze->add_option("--wall", analyzeOptions.packing.wallExclusion,
                      "Core: diameters left out at the wall")->check(CLI::NonNegativeNumber);
  analyze->add_option("--top", analyzeOptions.packing.topExclusion,
                      "Core: diameters left out below the bed's top")->check(CLI::NonNegativeNumber);
  analyze->add_option("--samples", analyzeOptions.packing.samples,
                      "Sample points per solid-fraction estimate (standard error <= 0.5/sqrt(N))")
      ->check(CLI::Range(1000, 100000000));
  analyze->add_option("--seed", analyzeOptions.packing.seed, "Seed of the sample points");
  analyze->add_flag("--no-plots", noPlots, "CSV, JSON and ParaView files only");

  cdem::app::BenchOptions benchOptions;
  CLI::App* bench = app.add_subcommand(
      "bench", "Time whole scenes (data/scenes/bench by default) from start to a settled "
               "packing on 1 and 2 threads; results as JSON in bench/results");
  bench->add_option("scenes", benchOptions.scenes, "Scene files (default: data/scenes/bench/*.toml)");
  bench->add_option("--threads", benchOptions.threads, "Thread counts to run each scene on")
      ->delimiter(',')
      ->check(CLI::Range(1, 1024));
  bench->add_option("--steps", benchOptions.maxSteps,
                    "Stop each run after this many steps (0: until settled or end_time)")
      ->check(CLI::NonNegativeNumber);
  bench->add_option("--out", benchOptions.outDir, "Folder for the results file");
  bench->add_flag("--quiet", benchOptions.quiet, "No progress line");

  cdem::app::ShapesOptions shapesOptions;
  CLI::App* shapes = cdem::app::addShapesCommand(app, shapesOptions);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) {
      if (runArgs.scenePath.empty() == runArgs.restartPath.empty())
        throw cdem::InputError("cdem run", 0, 0, "give a scene file or --restart CHECKPOINT (one of them)");
      return runCommand(runArgs);
    }
    if (*validate) return validateCommand(samples, seed, validateOut);
    if (*stability) return cdem::app::stabilityCommand(stabilityOptions);
    if (*bench) return cdem::app::benchCommand(benchOptions);
    if (*shapes) return cdem::app::shapesCommand(shapesOptions);
    if (*analyze) {
      analyzeOptions.plots = !noPlots;
      if (analyzeOut.empty())
        analyzeOut = (std::filesystem::path(packingPath).parent_path() / "analysis").string();
      return cdem::app::analyzeCommand(packingPath, analyzeOut, analyzeOptions);
    }
  } catch (const cdem::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const cdem::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 1;
}
