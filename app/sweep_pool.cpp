// The cases run here: a pool of child processes of this executable, `jobs` at once.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

#include "sweep_cases.h"

extern char** environ;

namespace cdem::app::sweep {

namespace {

volatile std::sig_atomic_t g_stopSignal = 0;
extern "C" void onSweepStop(int sig) { g_stopSignal = sig; }

// The log's last "error:" line, else its last line: what a failed case reports.
std::string errorLine(const fs::path& log) {
  std::istringstream in(readText(log.string()));
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto cr = line.rfind('\r');  // a progress line rewritten in place
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (line.rfind("error:", 0) == 0) error = line;
    if (!line.empty()) last = line;
  }
  return !error.empty() ? error : last.empty() ? "(the log is empty)" : last;
}

pid_t spawnIn(const fs::path& dir, const std::vector<std::string>& args, const fs::path& log, bool append) {
  std::vector<std::string> words = {executable().string()};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error(fmt::format("cannot start {}: {}", words[0], std::strerror(rc)));
  return pid;
}

// SIGINT and SIGTERM set the stop flag while the pool runs.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = onSweepStop;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &oldInt_);
    sigaction(SIGTERM, &sa, &oldTerm_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &oldInt_, nullptr);
    sigaction(SIGTERM, &oldTerm_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction oldInt_ {}, oldTerm_ {};
};

class CasePool {
 public:
  CasePool(const io::Study& s, const fs::path& outDir, const std::vector<io::StudyCase>& cases)
      : s_(s), outDir_(outDir), cases_(cases) {}

  /// Sorts the cases by what is on disk and says what is left; the cases to run or analyse.
  std::vector<std::size_t> survey(Outcome& o) {
    std::vector<std::size_t> todo;
    int restarts = 0, analyses = 0;
    for (std::size_t k = 0; k < cases_.size(); ++k) {
      files_.push_back(caseFiles(outDir_, cases_[k], s_.run.analyze));
      const State st = files_.back().state;
      if (st == State::Done) ++o.done;
      if (st == State::Stopped) {
        ++o.stopped;
        std::cerr << fmt::format("{}: {} (not rerun: a run is deterministic; remove {} to run it again)\n",
                                 cases_[k].name, files_.back().status, (outDir_ / files_.back().dir).string());
      }
      if (st == State::Restart) ++restarts;
      if (st == State::Analyse) ++analyses;
      if (st != State::Done && st != State::Stopped) todo.push_back(k);
    }
    std::cerr << fmt::format("{}: {} of {} cases done, {} to run", s_.name, o.done + o.stopped, cases_.size(),
                             todo.size());
    if (restarts || analyses)
      std::cerr << fmt::format(" ({} continued from a checkpoint, {} to analyse only)", restarts, analyses);
    return todo;
  }

  /// Runs `todo`, `jobs` at once, until all have ended or a signal has stopped them.
  void run(const std::vector<std::size_t>& todo, int jobs, Outcome& o) {
    total_ = todo.size();
    std::size_t next = 0;
    bool forwarded = false;
    while (next < todo.size() || !running_.empty()) {
      if (g_stopSignal && !forwarded) {
        // The runs save their state and stop; the next call continues them.
        for (const Child& c : running_) kill(c.pid, SIGTERM);
        forwarded = true;
        o.interrupted = true;
      }
      while (!g_stopSignal && next < todo.size() && running_.size() < static_cast<std::size_t>(jobs))
        start(todo[next++]);
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid <= 0) {
        const timespec pause{0, 50'000'000};
        nanosleep(&pause, nullptr);
        continue;
      }
      const auto it = std::find_if(running_.begin(), running_.end(), [&](const Child& c) { return c.pid == pid; });
      if (it == running_.end()) continue;
      Child c = *it;
      running_.erase(it);
      const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (c.analysing)
        analysisEnded(c, rc, o);
      else
        runEnded(c, rc, o);
    }
  }

 private:
  struct Child {
    pid_t pid = 0;
    std::size_t index = 0;
    bool analysing = false;
  };

  void start(std::size_t index) {
    Child c;
    c.index = index;
    const CaseFiles& f = files_[index];
    std::error_code ec;
    fs::create_directories(outDir_ / f.dir, ec);
    if (f.state == State::Analyse) {
      startAnalysis(c);
    } else {
      const bool restart = f.state == State::Restart;
      c.pid = spawnIn(outDir_, s_.run.runArguments(f.dir.string(), restart), outDir_ / f.dir / "run.log", restart);
    }
    running_.push_back(c);
  }

  void startAnalysis(Child& c) {
    const CaseFiles& f = files_[c.index];
    c.pid = spawnIn(outDir_, s_.run.analyzeArguments(f.dir.string()), outDir_ / f.dir / "analysis.log", false);
    c.analysing = true;
  }

  void fail(std::size_t index, const std::string& what, const fs::path& log, Outcome& o) {
    ++o.failed;
    ++finished_;
    std::cerr << fmt::format("[{}/{}] {}: FAILED: {}\n    {}\n    log: {}\n", finished_, total_, cases_[index].name,
                             what, errorLine(log), log.string());
  }

  // A run that ends well, or stops with its last good state written, is analysed next.
  void runEnded(Child c, int rc, Outcome& o) {
    const fs::path dir = outDir_ / files_[c.index].dir;
    std::error_code ec;
    if (rc == 4 || (g_stopSignal && rc != 0)) {
      ++finished_;
      std::cerr << fmt::format("[{}/{}] {}: interrupted; its checkpoint is kept\n", finished_, total_,
                               cases_[c.index].name);
      return;
    }
    if (rc != 0 && !(rc == 3 && fs::exists(dir / "packing.toml", ec))) {
      fail(c.index, fmt::format("cdem run exited with {}", rc), dir / "run.log", o);
      return;
    }
    if (rc == 3)
      std::cerr << fmt::format("{}: the run stopped ({}){}\n", cases_[c.index].name, errorLine(dir / "run.log"),
                               s_.run.analyze ? "; analysing its last good state" : "");
    if (!s_.run.analyze) {
      ended(c.index, o);
      return;
    }
    if (g_stopSignal) return;
    startAnalysis(c);
    running_.push_back(c);
  }

  void analysisEnded(const Child& c, int rc, Outcome& o) {
    const fs::path dir = outDir_ / files_[c.index].dir;
    if (rc != 0 && g_stopSignal) {
      // Its JSON may be written before the rest: without it, the next call analyses anew.
      std::error_code ec;
      fs::remove(dir / "analysis" / "analysis.json", ec);
      ++finished_;
      std::cerr << fmt::format("[{}/{}] {}: interrupted while analysed; the next call analyses it\n", finished_,
                               total_, cases_[c.index].name);
      return;
    }
    if (rc != 0) {
      fail(c.index, fmt::format("cdem analyze exited with {}", rc), dir / "analysis.log", o);
      return;
    }
    ended(c.index, o);
  }

  // A case done: its run's status and cost, and the core's solid fraction if analysed.
  void ended(std::size_t index, Outcome& o) {
    const fs::path dir = outDir_ / files_[index].dir;
    ++finished_;
    const io::Json report = readJson(dir / "report.json");
    const io::Json analysis = readJson(dir / "analysis" / "analysis.json");
    const std::string status = textField(report, "status", "?");
    if (finishedStatus(status)) ++o.done;
    if (status.rfind("stopped", 0) == 0) ++o.stopped;
    const io::Json* summary = member(analysis, "summary");
    const io::Json* core = summary ? member(*summary, "core_solid_fraction") : nullptr;
    std::string measured = s_.run.analyze ? "core solid fraction not measured" : "not analysed";
    if (core && core->is_number()) measured = fmt::format("core solid fraction {:.4f}", core->get<double>());
    std::cerr << fmt::format("[{}/{}] {}: {}, {:.1f} s, {}\n", finished_, total_, cases_[index].name, status,
                             numberField(report, "run_wall_s", 0.0), measured);
  }

  const io::Study& s_;
  const fs::path& outDir_;
  const std::vector<io::StudyCase>& cases_;
  std::vector<CaseFiles> files_;
  std::vector<Child> running_;
  std::size_t total_ = 0, finished_ = 0;
};

}  // namespace

Outcome runCases(const io::Study& s, const fs::path& outDir, const std::vector<io::StudyCase>& cases, int jobs) {
  Outcome o;
  CasePool pool(s, outDir, cases);
  const std::vector<std::size_t> todo = pool.survey(o);
  if (todo.empty()) {
    std::cerr << "\n";
    return o;
  }
  std::cerr << fmt::format(", {} at once\n", std::min(static_cast<std::size_t>(jobs), todo.size()));
  const StopSignals signals;
  setenv("OMP_NUM_THREADS", std::to_string(s.run.threads).c_str(), 1);
  pool.run(todo, jobs, o);
  return o;
}

}  // namespace cdem::app::sweep
