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

struct ValidateArgs {
  int samples = 500;  // poses per pair type
  std::uint64_t seed = 1;
  std::string outDir = "docs/validation";
};

CLI::App* addValidateCommand(CLI::App& app, ValidateArgs& args) {
  CLI::App* validate = app.add_subcommand(
      "validate-detection", "Compare the narrow phase with exact answers and with Bullet's pipeline");
  validate->add_option("--samples", args.samples, "Poses per pair type")->check(CLI::Range(1, 1000000));
  validate->add_option("--seed", args.seed, "Random seed");
  validate->add_option("--out", args.outDir, "Output folder for the CSV");
  return validate;
}

int validateCommand(const ValidateArgs& args) {
  const int samples = args.samples;
  const std::string& outDir = args.outDir;
  const auto t0 = std::chrono::steady_clock::now();
  cdem::collision::ValidationOptions options;
  options.samples = samples;
  options.seed = args.seed;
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
  CLI::App* run = cdem::app::addRunCommand(app, runArgs);
  ValidateArgs validateArgs;
  CLI::App* validate = addValidateCommand(app, validateArgs);
  cdem::app::StabilityOptions stabilityOptions;
  CLI::App* stability = cdem::app::addStabilityCommand(app, stabilityOptions);
  cdem::app::AnalyzeArgs analyzeArgs;
  CLI::App* analyze = cdem::app::addAnalyzeCommand(app, analyzeArgs);
  cdem::app::BenchOptions benchOptions;
  CLI::App* bench = cdem::app::addBenchCommand(app, benchOptions);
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
    if (*validate) return validateCommand(validateArgs);
    if (*stability) return cdem::app::stabilityCommand(stabilityOptions);
    if (*bench) return cdem::app::benchCommand(benchOptions);
    if (*shapes) return cdem::app::shapesCommand(shapesOptions);
    if (*sweep) return cdem::app::sweepCommand(sweepOptions);
    if (*view) return cdem::app::viewCommand(viewOptions);
    if (*analyze) return cdem::app::analyzeCommand(analyzeArgs);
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
