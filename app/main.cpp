// cdem: the command-line app. Exit codes: 0 success, 1 usage, 2 bad input, 3 run stopped
// (a failed step, or a file that could not be written), 4 interrupted by SIGINT or SIGTERM
// (the state is saved).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <utility>

#include <unistd.h>

#include "build_info.h"
#ifdef CDEM_HAVE_MPI
#include "cdem/parallel/mpi_communicator.h"
#endif
#include "cdem/io/atomic_file.h"
#include "cdem/io/did_you_mean.h"
#include "cdem/validation/validation.h"
#include "bench_command.h"
#include "packing_output.h"
#include "run_command.h"
#include "report.h"
#include "shapes_command.h"
#include "stability_command.h"
#include "sweep_command.h"
#include "view_command.h"

namespace {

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

std::string versionText() {
  return fmt::format("cdem {} (commit {}, {} build)", CDEM_VERSION, CDEM_COMMIT[0] ? CDEM_COMMIT : "unknown",
                     CDEM_BUILD_TYPE[0] ? CDEM_BUILD_TYPE : "default");
}

// A misspelt command or option: the nearest one the command knows, as the scene reader does
// for a misspelt key.
bool suggestNearMiss(const CLI::App& app) {
  const CLI::App* command = nullptr;
  for (const CLI::App* sub : app.get_subcommands()) command = sub;
  std::vector<std::string> names;
  if (command) {
    for (const CLI::Option* o : command->get_options())
      for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
  } else {
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  }
  for (const std::string& w : app.remaining(true)) {
    if ((w.rfind("--", 0) == 0) != (command != nullptr)) continue;
    const std::string word = w.substr(0, w.find('='));
    const std::string hint = cdem::io::didYouMean(word, names);
    if (hint.empty()) continue;
    std::cerr << fmt::format("error: {} '{}' is not known{}\n",
                             command ? "cdem " + command->get_name() + ": the option" : "the command", word, hint);
    return true;
  }
  return false;
}

// The processes a launcher started (mpirun, srun), or null: one process, with no MPI.
std::shared_ptr<cdem::Communicator> launchedProcesses() {
#ifdef CDEM_HAVE_MPI
  return cdem::parallel::launchedProcesses();
#else
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (const char* n = std::getenv(name); n && std::atoi(n) > 1)
      throw cdem::Error("this cdem was built without MPI and cannot share one run between processes: "
                        "install libopenmpi-dev and openmpi-bin and build again, or run it without mpirun");
  return nullptr;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  waitPassivelyUnlessTold(argv);
  CLI::App app{"convex-dem: granular DEM for convex particles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", versionText());

  cdem::app::RunArgs runArgs;
  CLI::App* run = app.add_subcommand("run", "Run a scene; write a ParaView series, a report, "
                                            "the final packing and a checkpoint");
  run->add_option("scene", runArgs.scenePath, "Scene file (TOML)");
  run->add_option("--out", runArgs.outOverride, "Output folder (overrides output.directory)");
  run->add_option("--threads", runArgs.threads, "Threads (overrides simulation.threads, default 1; 0 = all cores)")
      ->check(CLI::Range(0, 1024));
  run->add_flag("--quiet", runArgs.quiet, "No progress line");
  run->add_option("--progress-every", runArgs.progressEvery,
                  "Seconds between progress lines (default 0.5 on a terminal, where the line is "
                  "rewritten in place; 10 into a file or pipe, a line each)")
      ->check(CLI::PositiveNumber);
  run->add_flag("--overwrite", runArgs.overwrite,
                "Replace the results of another run in the output folder (refused without it)");
  run->add_option("--log-every", runArgs.logEvery,
                  "Steps between rows of log.csv (memory, contact store, the energy ledger); 0: no log")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--contact-work", runArgs.contactWorkWindow,
                  "Seconds of each window of the contact-work diagnostic: contact_work.csv lists the "
                  "contacts that put energy into the bodies over each window; 0: off")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--checkpoint-every", runArgs.checkpointEvery,
                  "Write checkpoint.bin every N steps (always at the end and when stopped)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--restart", runArgs.restartPath,
                  "Continue from a checkpoint (the scene comes from it), bit for bit, in its folder "
                  "unless --out is given");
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
  stability->add_option("--steps-per-collision", stabilityOptions.stepsPerCollision,
                        "The near-limit suite's step is t_c / N (default: t_c / 50, the towers the "
                        "automatic step)")
      ->check(CLI::Range(1, 100000));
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
  analyze->add_option("--threads", analyzeOptions.packing.threads,
                      "Threads testing the sample points (default 1; 0 = all cores; the same answer on any)")
      ->check(CLI::Range(0, 1024));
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

  cdem::app::SweepOptions sweepOptions;
  CLI::App* sweep = cdem::app::addSweepCommand(app, sweepOptions);

  cdem::app::ViewOptions viewOptions;
  CLI::App* view = cdem::app::addViewCommand(app, viewOptions);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (suggestNearMiss(app)) {
      std::cerr << "Run with --help for more information.\n";
      return 1;
    }
    // CLI11's own codes (100 and up) are not the ones the README promises: 0 for --help, 1.
    return app.exit(e) == 0 ? 0 : 1;
  }
  try {
    const std::shared_ptr<cdem::Communicator> processes = launchedProcesses();
    if (processes && !*run)
      throw cdem::Error("only cdem run shares one run between processes: run cdem " +
                        app.get_subcommands().front()->get_name() + " without mpirun");
    // Rank 0 speaks for all: the others would repeat every message. The silent stream
    // outlives the exit's flush of std::cerr.
    static std::ofstream* const silent = new std::ofstream;
    if (processes && processes->rank() != 0) std::cerr.rdbuf(silent->rdbuf());
    if (*run) {
      if (runArgs.scenePath.empty() == runArgs.restartPath.empty()) {
        std::cerr << "error: cdem run: give a scene file or --restart CHECKPOINT (one of them)\n"
                  << run->help();
        return 1;
      }
      return cdem::app::runCommand(runArgs, processes);
    }
    if (*validate) return validateCommand(samples, seed, validateOut);
    if (*stability) return cdem::app::stabilityCommand(stabilityOptions);
    if (*bench) return cdem::app::benchCommand(benchOptions);
    if (*shapes) return cdem::app::shapesCommand(shapesOptions);
    if (*sweep) return cdem::app::sweepCommand(sweepOptions);
    if (*view) return cdem::app::viewCommand(viewOptions);
    if (*analyze) {
      analyzeOptions.plots = !noPlots;
      if (analyzeOut.empty())
        analyzeOut = (std::filesystem::path(packingPath).parent_path() / "analysis").string();
      return cdem::app::analyzeCommand(packingPath, analyzeOut, analyzeOptions);
    }
  } catch (const cdem::io::WriteError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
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
