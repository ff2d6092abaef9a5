#include "stability_command.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <mutex>
#include <thread>

#include "cdem/analysis/limit_suite.h"
#include "cdem/analysis/stability.h"
#include "cdem/common.h"
#include "cdem/io/atomic_file.h"

namespace cdem::app {

namespace {

using namespace cdem::analysis;

const char* expectationName(Expectation e) {
  switch (e) {
    case Expectation::Rest: return "rest";
    case Expectation::Slide: return "slide";
    case Expectation::Stop: return "stop";
    case Expectation::Tip: return "tip";
  }
  return "?";
}

const char* expectationName(LimitExpectation e) {
  switch (e) {
    case LimitExpectation::Stand: return "stand";
    case LimitExpectation::Tip: return "tip";
    case LimitExpectation::Slide: return "slide";
    case LimitExpectation::Settle: return "settle";
    case LimitExpectation::Conserve: return "conserve";
    case LimitExpectation::Rest: return "rest";
  }
  return "?";
}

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

// The near-limit suite, its towers and, charted beside them, the hard landings.
std::vector<LimitCase> limitCases() {
  std::vector<LimitCase> cases = limitSuite();
  for (LimitCase& c : towerCases()) cases.push_back(std::move(c));
  for (LimitCase& c : impactCases()) cases.push_back(std::move(c));
  return cases;
}

bool selected(const std::vector<std::string>& cases, const std::string& name) {
  if (cases.empty()) return true;
  return std::any_of(cases.begin(), cases.end(),
                     [&](const std::string& c) { return name.compare(0, c.size(), c) == 0; });
}

// Every --cases entry must name (or begin) a case of a suite that runs.
void checkCases(const StabilityOptions& o) {
  std::vector<std::string> names;
  if (o.suite != "limits")
    for (const StabilityCase& c : stabilitySuite()) names.push_back(c.name);
  if (o.suite != "comfortable")
    for (const LimitCase& c : limitCases()) names.push_back(c.name);
  for (const std::string& c : o.cases) {
    if (std::any_of(names.begin(), names.end(), [&](const std::string& n) { return selected({c}, n); }))
      continue;
    std::string valid;
    for (const std::string& n : names) valid += (valid.empty() ? "" : ", ") + n;
    throw InputError("cdem stability --cases", 0, 0,
                     fmt::format("no case of suite '{}' is or begins with '{}' (valid: {})", o.suite, c, valid));
  }
}

// Runs job(k) for k in [0, count) on `jobs` threads; each job writes its own slot, so the
// results come out in order whatever the threads.
void forEachJob(std::size_t count, int jobs, const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k = next++; k < count; k = next++) job(k);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < jobs; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

void writeCsv(const std::string& outDir, const std::string& name, const std::string& csv) {
  std::filesystem::create_directories(outDir);
  const std::string path = (std::filesystem::path(outDir) / name).string();
  io::writeFileAtomic(path, csv);
  std::cerr << "  CSV: " << path << "\n";
}

int comfortableSuite(const StabilityOptions& o, const std::vector<ContactPointOptions>& methods) {
  struct Job {
    StabilityCase c;
    ContactPointOptions method;
    StabilityResult r;
  };
  std::vector<Job> jobs;
  for (const StabilityCase& c : stabilitySuite())
    if (selected(o.cases, c.name))
      for (const ContactPointOptions& m : methods) jobs.push_back({c, m, {}});
  if (jobs.empty()) return 0;  // --cases names none of this suite's: its CSV stays
  std::mutex print;
  std::cout << fmt::format("{:<16} {:<19} {:>4} {:>9} {:>8} {:>8} {:>8} {:>7}  {}\n", "case",
                           "method", "ok", "drift", "tilt°", "motion", "line", "us/c", "why");
  forEachJob(jobs.size(), o.jobs, [&](std::size_t k) {
    Job& j = jobs[k];
    j.r = runStabilityCase(j.c, o.sceneDir, j.method);
    const std::lock_guard<std::mutex> lock(print);
    std::cout << fmt::format("{:<16} {:<19} {:>4} {:>9.2e} {:>8.3f} {:>8.2e} {:>8.2e} {:>7.2f}  {}\n",
                             j.c.name, methodName(j.method), j.r.passed ? "yes" : "NO", j.r.drift,
                             j.r.tiltDegrees, j.r.motionError, j.r.lineOffset, j.r.microsPerContact,
                             j.r.failure)
              << std::flush;
  });
  std::string csv =
      "case,method,expectation,passed,drift,tilt_deg,motion_error,force_error,line_offset,"
      "largest_overlap,us_per_contact,wall_s,centroid_fallbacks,failure\n";
  int passed = 0;
  for (const Job& j : jobs) {
    const StabilityResult& r = j.r;
    csv += fmt::format("{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4g},{},{}\n",
                       j.c.name, methodName(j.method), expectationName(j.c.expectation), r.passed ? 1 : 0,
                       r.drift, r.tiltDegrees, r.motionError, r.forceError, r.lineOffset,
                       r.largestOverlap, r.microsPerContact, r.wallSeconds, r.centroidFallbacks,
                       csvText(r.failure));
    passed += r.passed ? 1 : 0;
  }
  std::cerr << fmt::format("comfortable suite: {} of {} runs passed\n", passed, jobs.size());
  writeCsv(o.outDir, "stability.csv", csv);
  std::cerr << fmt::format("  chart: /usr/bin/python3 docs/plot_stability.py {}\n",
                           (std::filesystem::path(o.outDir) / "stability.csv").string());
  return 0;
}

int limitSuiteRuns(const StabilityOptions& o, const std::vector<ContactPointOptions>& methods) {
  struct Job {
    LimitCase c;
    ContactPointOptions method;
    double tc;
    LimitResult r;
  };
  std::vector<Job> jobs;
  for (double tc : o.collisionTimes)
    for (const ContactPointOptions& m : methods)
      for (const LimitCase& c : limitCases())
        if (selected(o.cases, c.name)) jobs.push_back({c, m, tc, {}});
  if (jobs.empty()) return 0;
  std::mutex print;
  std::cout << fmt::format("{:<20} {:<19} {:>7} {:>4} {:>9} {:>8} {:>8} {:>8} {:>7}  {}\n", "case",
                           "method", "t_c", "ok", "drift", "tilt°", "motion", "energy", "us/c", "why");
  forEachJob(jobs.size(), o.jobs, [&](std::size_t k) {
    Job& j = jobs[k];
    j.r = runLimitCase(j.c, j.method, j.tc, o.stepsPerCollision);
    const std::lock_guard<std::mutex> lock(print);
    std::cout << fmt::format("{:<20} {:<19} {:>7.1e} {:>4} {:>9.2e} {:>8.3f} {:>8.2e} {:>8.2e} {:>7.2f}  {}\n",
                             j.c.name, methodName(j.method), j.tc, j.r.passed ? "yes" : "NO", j.r.drift,
                             j.r.tiltDegrees, j.r.motionError, j.r.energyError, j.r.microsPerContact,
                             j.r.failure)
              << std::flush;
  });
  std::string csv =
      "case,family,method,collision_time,expectation,value,threshold,quantity,passed,drift,"
      "tilt_deg,motion_error,force_error,line_offset,energy_error,us_per_contact,steps,wall_s,"
      "failure\n";
  int passed = 0;
  for (const Job& j : jobs) {
    const LimitResult& r = j.r;
    csv += fmt::format("{},{},{},{:g},{},{:.6g},{:.6g},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{},{:.4g},{}\n",
                       j.c.name, j.c.family, methodName(j.method), j.tc, expectationName(j.c.expectation),
                       j.c.value, j.c.threshold, csvText(j.c.quantity), r.passed ? 1 : 0, r.drift,
                       r.tiltDegrees, r.motionError, r.forceError, r.lineOffset, r.energyError,
                       r.microsPerContact, r.steps, r.wallSeconds, csvText(r.failure));
    passed += r.passed ? 1 : 0;
  }
  std::cerr << fmt::format("near-limit suite and impacts: {} of {} runs passed\n", passed, jobs.size());
  writeCsv(o.outDir, "limits.csv", csv);
  return 0;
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
  checkCases(o);
  if (o.suite != "limits") comfortableSuite(o, methods);
  if (o.suite != "comfortable") limitSuiteRuns(o, methods);
  std::cerr << fmt::format("{:.0f} s\n",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace cdem::app
