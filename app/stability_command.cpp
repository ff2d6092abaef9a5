#include "stability_command.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <mutex>
#include <thread>

#include "cdem/common.h"
#include "cdem/io/atomic_file.h"
#include "cdem/validation/statics.h"

namespace cdem::app {

namespace {

using namespace cdem::validation;

std::string csvText(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return "\"" + s + "\"";
}

std::vector<ContactPointOptions> selectedMethods(const std::vector<std::string>& names) {
  std::vector<ContactPointOptions> all = comparedMethods(), out;
  if (names.empty()) return all;
  for (const std::string& name : names) {
    const auto it = std::find_if(all.begin(), all.end(),
                                 [&](const ContactPointOptions& o) { return methodName(o) == name; });
    if (it == all.end()) {
      std::string valid;
      for (const ContactPointOptions& o : all) valid += (valid.empty() ? "" : ", ") + methodName(o);
      throw InputError("cdem stability --methods", 0, 0,
                       fmt::format("unknown method '{}' (valid: {})", name, valid));
    }
    out.push_back(*it);
  }
  return out;
}

// The cases of the suites asked for: the comfortable scene files, and the near-limit cases,
// their towers and, charted beside them, the hard landings.
std::vector<StaticsCase> suiteCases(const StabilityOptions& o) {
  std::vector<StaticsCase> cases;
  auto add = [&](std::vector<StaticsCase> more) {
    for (StaticsCase& c : more) cases.push_back(std::move(c));
  };
  if (o.suite != "limits") add(comfortableCases(o.sceneDir));
  if (o.suite != "comfortable") {
    add(limitCases());
    add(towerCases());
    add(impactCases());
  }
  return cases;
}

bool selected(const std::vector<std::string>& cases, const std::string& name) {
  if (cases.empty()) return true;
  return std::any_of(cases.begin(), cases.end(),
                     [&](const std::string& c) { return name.compare(0, c.size(), c) == 0; });
}

// Every --cases entry must name (or begin) a case of a suite that runs, and every scene file
// of the comfortable suite must be there.
void checkCases(const StabilityOptions& o, const std::vector<StaticsCase>& cases) {
  std::error_code unreadable;
  for (const StaticsCase& c : cases)
    if (c.family == "scene" && selected(o.cases, c.name) && !std::filesystem::is_regular_file(c.sceneFile, unreadable))
      throw InputError("cdem stability --scenes", 0, 0,
                       fmt::format("no scene file {} (--scenes names the folder of the comfortable suite's "
                                   "scenes, data/scenes/stability in the project)",
                                   c.sceneFile));
  for (const std::string& c : o.cases) {
    if (std::any_of(cases.begin(), cases.end(), [&](const StaticsCase& k) { return selected({c}, k.name); }))
      continue;
    std::string valid;
    for (const StaticsCase& k : cases) valid += (valid.empty() ? "" : ", ") + k.name;
    throw InputError("cdem stability --cases", 0, 0,
                     fmt::format("no case of suite '{}' is or begins with '{}' (valid: {})", o.suite, c, valid));
  }
}

struct Job {
  StaticsCase c;
  StaticsRun run;
  StaticsResult r;
};

// Each selected case with each method; a built case at each collision time, a scene file at
// its own.
std::vector<Job> jobsOf(const StabilityOptions& o, const std::vector<StaticsCase>& cases,
                        const std::vector<ContactPointOptions>& methods) {
  std::vector<Job> jobs;
  for (const StaticsCase& c : cases) {
    if (!selected(o.cases, c.name)) continue;
    const std::vector<double> times = c.family == "scene" ? std::vector<double>{0.0} : o.collisionTimes;
    for (double tc : times)
      for (const ContactPointOptions& m : methods) jobs.push_back({c, {m, tc, o.stepsPerCollision}, {}});
  }
  return jobs;
}

// Runs job(k) for k in [0, count) on `jobs` threads; each job writes its own slot, so the
// results come out in order whatever the threads. The first error a job throws stops the
// others from starting and is thrown again here, once every thread has ended.
void forEachJob(std::size_t count, int jobs, const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex errorLock;
  auto worker = [&] {
    for (std::size_t k = next++; k < count; k = next++) {
      try {
        job(k);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(errorLock);
        if (!error) error = std::current_exception();
        next = count;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < jobs; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

void runJobs(std::vector<Job>& jobs, int threads) {
  std::mutex print;
  std::cout << fmt::format("{:<20} {:<19} {:>7} {:>4} {:>9} {:>8} {:>8} {:>8} {:>8} {:>7}  {}\n", "case",
                           "method", "t_c", "ok", "drift", "tilt°", "motion", "line", "energy", "us/c", "why");
  forEachJob(jobs.size(), threads, [&](std::size_t k) {
    Job& j = jobs[k];
    j.r = runStaticsCase(j.c, j.run);
    const std::lock_guard<std::mutex> lock(print);
    std::cout << fmt::format("{:<20} {:<19} {:>7.1e} {:>4} {:>9.2e} {:>8.3f} {:>8.2e} {:>8.2e} {:>8.2e} {:>7.2f}  {}\n",
                             j.c.name, methodName(j.r.options), j.r.collisionTime, j.r.passed ? "yes" : "NO",
                             j.r.drift, j.r.tiltDegrees, j.r.motionError, j.r.lineOffset, j.r.energyError,
                             j.r.microsPerContact, j.r.failure)
              << std::flush;
  });
}

// One CSV of the jobs `pick` keeps, with the count that passed. Nothing is written when
// it keeps none (--cases named none of its suite's): an earlier CSV stays.
void writeCsv(const StabilityOptions& o, const std::vector<Job>& jobs, const std::string& name,
              const std::string& label, const std::function<bool(const Job&)>& pick) {
  std::string csv =
      "case,family,method,collision_time,outcome,value,threshold,quantity,passed,drift,tilt_deg,"
      "motion_error,force_error,line_offset,energy_error,largest_overlap,us_per_contact,steps,wall_s,"
      "centroid_fallbacks,failure\n";
  int passed = 0, kept = 0;
  for (const Job& j : jobs) {
    if (!pick(j)) continue;
    const StaticsResult& r = j.r;
    csv += fmt::format(
        "{},{},{},{:g},{},{:.6g},{:.6g},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{},{:.4g},{},{}\n",
        j.c.name, j.c.family, methodName(r.options), r.collisionTime, outcomeName(j.c.outcome), j.c.value,
        j.c.threshold, csvText(j.c.quantity), r.passed ? 1 : 0, r.drift, r.tiltDegrees, r.motionError,
        r.forceError, r.lineOffset, r.energyError, r.largestOverlap, r.microsPerContact, r.steps, r.wallSeconds,
        r.centroidFallbacks, csvText(r.failure));
    passed += r.passed ? 1 : 0;
    ++kept;
  }
  if (kept == 0) return;
  std::cerr << fmt::format("{}: {} of {} runs passed\n", label, passed, kept);
  std::filesystem::create_directories(o.outDir);
  const std::string path = (std::filesystem::path(o.outDir) / name).string();
  io::writeFileAtomic(path, csv);
  std::cerr << "  CSV: " << path << "\n";
}

}  // namespace

CLI::App* addStabilityCommand(CLI::App& app, StabilityOptions& options) {
  CLI::App* stability = app.add_subcommand(
      "stability", "Run the stability suites with every contact-point method; write CSVs");
  stability->add_option("--scenes", options.sceneDir, "Folder of the comfortable suite's scenes");
  stability->add_option("--out", options.outDir, "Output folder for the CSVs");
  stability->add_option("--suite", options.suite,
                        "comfortable (data/scenes/stability), limits (near the thresholds of "
                        "statics), or all")
      ->check(CLI::IsMember({"comfortable", "limits", "all"}));
  stability->add_option("--collision-times", options.collisionTimes,
                        "The near-limit suite's collision times (s)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  stability->add_option("--steps-per-collision", options.stepsPerCollision,
                        "The near-limit suite's step is t_c / N (default: t_c / 50, the towers the "
                        "automatic step)")
      ->check(CLI::Range(1, 100000));
  stability->add_option("--methods", options.methods,
                        "Contact-point methods to run (default: all)")
      ->delimiter(',');
  stability->add_option("--cases", options.cases,
                        "Cases to run, by name or name prefix (default: all; e.g. energy,block_1)")
      ->delimiter(',');
  stability->add_option("--jobs", options.jobs, "Cases run at once, one thread each")
      ->check(CLI::Range(1, 64));
  return stability;
}

int stabilityCommand(const StabilityOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ContactPointOptions> methods = selectedMethods(o.methods);
  const std::vector<StaticsCase> cases = suiteCases(o);
  checkCases(o, cases);
  std::vector<Job> jobs = jobsOf(o, cases, methods);
  runJobs(jobs, o.jobs);
  auto comfortable = [](const Job& j) { return j.c.family == "scene"; };
  writeCsv(o, jobs, "stability.csv", "comfortable suite", comfortable);
  writeCsv(o, jobs, "limits.csv", "near-limit suite and impacts", [&](const Job& j) { return !comfortable(j); });
  if (std::any_of(jobs.begin(), jobs.end(), comfortable))
    std::cerr << fmt::format("  chart: /usr/bin/python3 docs/plot_stability.py {}\n",
                             (std::filesystem::path(o.outDir) / "stability.csv").string());
  std::cerr << fmt::format("{:.0f} s\n",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace cdem::app
