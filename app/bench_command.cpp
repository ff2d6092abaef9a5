#include "bench_command.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>
#include <utility>

#include "build_info.h"
#include "cdem/io/json.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/atomic_file.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"
#include "report.h"

namespace cdem::app {

namespace {

struct BenchRun {
  std::string scene;
  int threads = 1;
  std::string status;  // settled, end_time, step_limit, or the error
  std::size_t particles = 0;
  std::int64_t steps = 0;
  double particleSteps = 0;  // summed over steps: batches change the count as they come
  double simulatedSeconds = 0;
  double settledAt = -1;
  double setupSeconds = 0;
  double runSeconds = 0;
  std::size_t contacts = 0;
  std::uint64_t hash = 0;
  StepProfile profile;
  NarrowPhaseStats narrowPhase;
  double peakRssMegabytes = 0;  // of the whole bench process so far
};

double peakRssMegabytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

BenchRun runOne(const std::string& path, int threads, std::int64_t maxSteps, bool quiet) {
  using Clock = std::chrono::steady_clock;
  BenchRun r;
  // Named as given, or relative to the working folder when it lies below it, so that the
  // results file does not hold this machine's paths.
  const std::filesystem::path below = std::filesystem::path(path).lexically_proximate(std::filesystem::current_path());
  r.scene = below.empty() || *below.begin() == ".." ? path : below.generic_string();
  r.threads = threads;
  const auto t0 = Clock::now();
  Model model = io::loadModel(path);
  model.scene.threads = threads;
  World world(std::move(model));
  const SceneDef& scene = world.scene();
  world.setThreads(threads);
  r.setupSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto tRun = Clock::now();
  auto tLast = tRun;
  r.status = "end_time";
  cdem::RunHooks hooks;
  hooks.afterStep = [&] {
    r.particleSteps += static_cast<double>(world.particles().size());
    if (!quiet && Clock::now() - tLast > std::chrono::seconds(2)) {
      tLast = Clock::now();
      std::cerr << fmt::format("\r  {} ({} thread{}): t = {:.4f} s, {} steps   ", path, threads,
                               threads == 1 ? "" : "s", world.time(), world.stepCount())
                << std::flush;
    }
  };
  try {
    switch (runWorld(world, {scene.endTime, maxSteps, true}, hooks)) {
      case RunEnd::Settled:
        r.settledAt = world.time();
        r.status = "settled";
        break;
      case RunEnd::StepLimit:
        r.status = "step_limit";
        break;
      case RunEnd::EndTime:
      case RunEnd::Interrupted:
        break;
    }
  } catch (const std::exception& e) {
    r.status = std::string("stopped: ") + e.what();
  }
  r.runSeconds = std::chrono::duration<double>(Clock::now() - tRun).count();
  if (!quiet) std::cerr << "\r" << std::string(100, ' ') << "\r";
  r.particles = world.particles().size();
  r.steps = world.stepCount();
  r.simulatedSeconds = world.time();
  r.contacts = world.contacts().size();
  r.hash = world.particles().stateHash();
  r.profile = world.profile();
  r.narrowPhase = world.narrowPhaseStats();
  r.peakRssMegabytes = peakRssMegabytes();
  return r;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

std::string utcNow(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

// "" when the build found no git checkout.
std::string commitName() { return CDEM_COMMIT[0] ? CDEM_COMMIT : "unknown"; }

std::string compilerName() {
#ifdef __clang__
  return std::string("clang ") + __clang_version__;
#else
  return std::string("gcc ") + __VERSION__;
#endif
}

io::Json runJson(const BenchRun& r) {
  const double rate = r.runSeconds > 0 ? r.particleSteps / r.runSeconds : 0.0;
  return {{"scene", r.scene},
          {"threads", r.threads},
          {"status", r.status},
          {"particles", r.particles},
          {"steps", r.steps},
          {"particle_steps", io::jsonDecimals(r.particleSteps, 0)},
          {"simulated_s", io::jsonNumber(r.simulatedSeconds)},
          {"settled_at_s", r.settledAt >= 0 ? io::jsonNumber(r.settledAt) : io::Json()},
          {"setup_wall_s", io::jsonNumber(r.setupSeconds, 4)},
          {"run_wall_s", io::jsonNumber(r.runSeconds, 4)},
          {"particle_steps_per_s", io::jsonNumber(rate)},
          {"contacts_at_end", r.contacts},
          {"gjk_calls", r.narrowPhase.gjkCalls},
          {"epa_fallbacks", r.narrowPhase.epaFallbacks},
          {"state_hash", fmt::format("{:016x}", r.hash)},
          {"peak_rss_MB", io::jsonDecimals(r.peakRssMegabytes, 1)},
          {"stage_seconds", stageSecondsJson(r.profile)}};
}

}  // namespace

CLI::App* addBenchCommand(CLI::App& app, BenchOptions& options) {
  CLI::App* bench = app.add_subcommand(
      "bench", "Time whole scenes (data/scenes/bench by default) from start to a settled "
               "packing on 1 and 2 threads; results as JSON in bench/results");
  bench->add_option("scenes", options.scenes, "Scene files (default: data/scenes/bench/*.toml)");
  bench->add_option("--threads", options.threads, "Thread counts to run each scene on")
      ->delimiter(',')
      ->check(CLI::Range(1, 1024));
  bench->add_option("--steps", options.maxSteps,
                    "Stop each run after this many steps (0: until settled or end_time)")
      ->check(CLI::NonNegativeNumber);
  bench->add_option("--out", options.outDir, "Folder for the results file");
  bench->add_flag("--quiet", options.quiet, "No progress line");
  return bench;
}

int benchCommand(const BenchOptions& options) {
  std::vector<std::string> scenes = options.scenes;
  if (scenes.empty()) {
    const std::filesystem::path dir = "data/scenes/bench";
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().extension() == ".toml") scenes.push_back(e.path().string());
    if (ec || scenes.empty())
      throw InputError(dir.string(), 0, 0,
                       "holds no benchmark scenes; run from the project root or name the scenes");
    std::sort(scenes.begin(), scenes.end());
  }
  // Refuse a bad scene before the first long run, not after it.
  for (const std::string& s : scenes) io::loadScene(s);

  std::cout << fmt::format("{:<36} {:>3} {:>7} {:>9} {:>10} {:>9} {:>11}  {}\n", "scene", "thr",
                           "N", "steps", "settled s", "wall s", "p-steps/s", "status");
  std::vector<BenchRun> runs;
  int exitCode = 0;
  for (const std::string& s : scenes)
    for (int t : options.threads) {
      runs.push_back(runOne(s, t, options.maxSteps, options.quiet));
      const BenchRun& r = runs.back();
      std::cout << fmt::format("{:<36} {:>3} {:>7} {:>9} {:>10} {:>9.1f} {:>11.4g}  {}\n", r.scene,
                               r.threads, r.particles, r.steps,
                               r.settledAt >= 0 ? fmt::format("{:.4f}", r.settledAt) : "-",
                               r.runSeconds, r.runSeconds > 0 ? r.particleSteps / r.runSeconds : 0.0,
                               r.status)
                << std::flush;
      if (r.status.rfind("stopped", 0) == 0) exitCode = 3;
    }
  // The physics does not depend on the thread count: a benchmark that saw otherwise says so.
  std::map<std::string, const BenchRun*> first;
  for (const BenchRun& r : runs) {
    auto [it, fresh] = first.emplace(r.scene, &r);
    if (!fresh && (it->second->hash != r.hash || it->second->steps != r.steps)) {
      std::cerr << fmt::format("error: {} gave different results on {} and {} threads\n", r.scene,
                               it->second->threads, r.threads);
      exitCode = 3;
    }
  }

  utsname un{};
  uname(&un);
  io::Json runList = io::Json::array();
  for (const BenchRun& r : runs) runList.push_back(runJson(r));
  const io::Json results = {
      {"commit", commitName()},
      {"build_type", CDEM_BUILD_TYPE},
      {"compiler", compilerName()},
      {"date_utc", utcNow("%Y-%m-%dT%H:%M:%SZ")},
      {"machine",
       {{"cpu", cpuModel()},
        {"hardware_threads", std::thread::hardware_concurrency()},
        {"kernel", std::string(un.sysname) + " " + un.release}}},
      {"step_limit", options.maxSteps},
      {"runs", runList}};
  std::filesystem::create_directories(options.outDir);
  const std::string path = (std::filesystem::path(options.outDir) /
                            fmt::format("scenes-{}-{}.json", utcNow("%Y%m%dT%H%M%S"), commitName()))
                               .string();
  io::writeFileAtomic(path, io::jsonText(results));
  std::cerr << "results: " << path << "\n";
  return exitCode;
}

}  // namespace cdem::app
