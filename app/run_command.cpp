#include "run_command.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "cdem/io/atomic_file.h"
#include "cdem/io/checkpoint_file.h"
#include "cdem/io/packing_file.h"
#include "cdem/io/scene_file.h"
#include "cdem/io/vtk_output.h"
#include "cdem/world/run_driver.h"
#include "cdem/world/world.h"
#include "report.h"
#include "run_log.h"

namespace cdem::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Set by SIGINT and SIGTERM: the run loop stops after the current step and saves its state.
volatile std::sig_atomic_t g_stopSignal = 0;
extern "C" void onStopSignal(int sig) { g_stopSignal = sig; }

// ---------------------------------------------------------------------------------------
// The output folder

// The files that say a folder holds a run's results.
constexpr const char* kResultFiles[] = {"packing.toml", "checkpoint.bin", "report.json", "series.pvd"};

bool startsWith(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }
bool endsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

// A file that `cdem run` writes, by its name: what --overwrite clears, and nothing else.
bool isRunOutput(std::string name) {
  if (endsWith(name, ".tmp")) name.resize(name.size() - 4);
  for (const char* f : kResultFiles)
    if (name == f) return true;
  if (name == "walls.vtp" || name == "shapes.vtp" || name == "log.csv" || name == "view.py" ||
      name == "contact_work.csv")
    return true;
  if (startsWith(name, "series_from_step_") && (endsWith(name, ".pvd") || endsWith(name, "_view.py"))) return true;
  if ((startsWith(name, "log_from_step_") || startsWith(name, "contact_work_from_step_")) && endsWith(name, ".csv"))
    return true;
  return endsWith(name, ".vtp") &&
         (name.find("particles_") != std::string::npos || name.find("contacts_") != std::string::npos);
}

std::vector<std::string> resultsIn(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const char* f : kResultFiles)
    if (fs::exists(dir / f, ec)) found.emplace_back(f);
  return found;
}

bool sameFolder(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec);
}

std::string folderOf(const std::string& file) {
  const fs::path parent = fs::path(file).parent_path();
  return parent.empty() ? "." : parent.string();
}

// A restart continues its own run beside its checkpoint, unless told otherwise.
std::string outputFolderFor(const RunArgs& args, const std::string& sceneFolder) {
  if (!args.outOverride.empty()) return args.outOverride;
  if (!args.restartPath.empty()) return folderOf(args.restartPath);
  return sceneFolder;
}

// Makes the output folder if need be. A run refuses a folder that holds another run's
// results unless told to replace them; a restart beside its checkpoint is the same run.
void claimOutputFolder(const fs::path& dir, const RunArgs& args) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(fmt::format("the output folder '{}' is a file; give --out a folder", dir.string()));
  const bool ownRun = !args.restartPath.empty() && sameFolder(dir, folderOf(args.restartPath));
  const std::vector<std::string> found = resultsIn(dir);
  if (!found.empty() && !ownRun) {
    std::string list;
    for (const std::string& f : found) list += (list.empty() ? "" : ", ") + f;
    if (!args.overwrite)
      throw Error(fmt::format("the output folder '{}' holds another run's results ({}); give "
                              "--overwrite to replace them, or --out another folder",
                              dir.string(), list));
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file(ec) && isRunOutput(e.path().filename().string())) fs::remove(e.path(), ec);
    // cdem analyze's default folder measured the packing that is being replaced.
    fs::remove_all(dir / "analysis", ec);
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("cannot make the output folder '{}': {}", dir.string(), ec.message()));
}

// ---------------------------------------------------------------------------------------
// What a run keeps besides its frames

std::string stateText(const World& world) {
  return fmt::format("t = {:.6g} s, step {}", world.time(), world.stepCount());
}

// The checkpoint, the packing and the report, each with the state it holds on disk now.
class RunFiles {
 public:
  std::string scenePath, checkpointScenePath, sceneText, directory;

  std::string path(const char* file) const { return (fs::path(directory) / file).string(); }
  std::string checkpoint() const { return path("checkpoint.bin"); }
  std::string packing() const { return path("packing.toml"); }

  /// Files already in the folder (a restart beside its run) hold what that run left.
  void noteEarlier() {
    std::error_code ec;
    for (Kept& k : kept_)
      if (fs::exists(path(k.file), ec)) k.state = "as the run before the restart left it";
  }
  void saveCheckpoint(const World& world) {
    io::writeCheckpoint(world, checkpointScenePath, sceneText, checkpoint());
    kept_[0].state = stateText(world);
  }
  void savePacking(const World& world, const std::string& status) {
    io::writePacking(world, scenePath, sceneText, packing(), io::PackingMeta{status});
    kept_[1].state = stateText(world);
  }
  void noteReport(const World& world) { kept_[2].state = stateText(world); }

  /// One line per file, naming only files that are there.
  std::string keptText() const {
    std::string out;
    std::error_code ec;
    for (const Kept& k : kept_) {
      if (!k.state.empty() && fs::exists(path(k.file), ec))
        out += fmt::format("  {}: {}\n", path(k.file), k.state);
      else
        out += fmt::format("  no {} could be written\n", k.what);
    }
    return out;
  }

 private:
  struct Kept {
    const char* file;
    const char* what;
    std::string state;  // empty: nothing of this run's on disk
  };
  std::vector<Kept> kept_ = {{"checkpoint.bin", "checkpoint", ""},
                             {"packing.toml", "packing", ""},
                             {"report.json", "report", ""}};
};

// Runs `save`; a failure is reported, and the other saves still go ahead.
template <typename Save>
bool attempt(const char* what, Save&& save) {
  try {
    save();
    return true;
  } catch (const std::exception& x) {
    std::cerr << "error: could not write the " << what << ": " << x.what() << "\n";
    return false;
  }
}

// ---------------------------------------------------------------------------------------
// The progress line

std::string clockText(double seconds) {
  const auto s = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

// On a terminal, one line rewritten in place twice a second; into a file or a pipe, a line
// of its own every ten seconds, so that a batch job's log stays readable.
class Progress {
 public:
  Progress(bool quiet, double every, const World& world, double endTime)
      : quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1),
        every_(std::chrono::duration<double>(every > 0 ? every : tty_ ? 0.5 : 10.0)), endTime_(endTime),
        last_(Clock::now()), stepsLast_(world.stepCount()) {}

  void maybeShow(const World& world) {
    if (quiet_) return;
    const auto now = Clock::now();
    if (now - last_ < every_) return;
    const double rate = static_cast<double>(world.stepCount() - stepsLast_) /
                        std::chrono::duration<double>(now - last_).count();
    // From the latest rate: a pour slows as its contacts grow, so the mean rate so far
    // promises too early an end. A run that settles ends before it.
    const double stepsLeft = (endTime_ - world.time()) / world.timeStep();
    const std::string eta = rate > 0 ? clockText(stepsLeft / rate) : "?";
    std::cerr << fmt::format("{}  t = {:.4f} of {:g} s ({:4.1f} %)  {:>8.0f} steps/s  ETA {}  "
                             "E_kin = {:.3e} J  contacts {:>6}{}",
                             tty_ ? "\r" : "", world.time(), endTime_, 100.0 * world.time() / endTime_,
                             rate, eta, world.kineticEnergy(), world.touchingContacts(),
                             tty_ ? "   " : "\n")
              << std::flush;
    shown_ = true;
    last_ = now;
    stepsLast_ = world.stepCount();
  }
  /// Ends the rewritten line before other output.
  void finish() {
    if (shown_ && tty_) std::cerr << "\n";
    shown_ = false;
  }

 private:
  bool quiet_, tty_;
  std::chrono::duration<double> every_;
  double endTime_;
  Clock::time_point last_;
  std::int64_t stepsLast_;
  bool shown_ = false;
};

// ---------------------------------------------------------------------------------------
// The run

struct RunSetup {
  RunFiles files;
  io::Checkpoint restart;
};

RunSetup readInput(const RunArgs& args) {
  RunSetup s;
  if (!args.restartPath.empty()) {
    s.restart = io::readCheckpoint(args.restartPath);
    s.files.scenePath = s.restart.scenePath;
    s.files.checkpointScenePath = s.restart.scenePath;
    s.files.sceneText = s.restart.sceneText;
    return s;
  }
  std::error_code ec;
  if (fs::is_directory(args.scenePath, ec))
    throw InputError(args.scenePath, 0, 0, "is a directory, not a scene file");
  s.files.scenePath = args.scenePath;
  s.files.sceneText = io::readTextFile(args.scenePath);
  // Meshes are found relative to the scene: a checkpoint keeps its absolute path, so that
  // a restart works from any folder.
  s.files.checkpointScenePath = fs::absolute(args.scenePath).lexically_normal().string();
  return s;
}

// What a packing given as the scene does with its clock, said before the run.
void notePackingClock(const SceneDef& scene, const std::string& scenePath) {
  if (!scene.packing.present) return;
  std::string how = "give its run's checkpoint to --restart, with --end-time";
  const fs::path beside = fs::path(scenePath).parent_path() / "checkpoint.bin";
  std::error_code ec;
  if (fs::exists(beside, ec)) how = fmt::format("cdem run --restart {} --end-time T", beside.string());
  std::cerr << fmt::format("note: {} is a packing (written at t = {:.6g} s, step {}); this run starts "
                           "from its particles and contacts at t = 0, and end_time and [settle] "
                           "count from there. To continue that run's clock instead: {}\n",
                           scenePath, scene.packing.time, scene.packing.steps, how);
}

// What a failed step says; an insertion that found no room, at its line in the scene.
std::string stepError(const std::exception& e, const RunFiles& files) {
  if (const auto* scene = dynamic_cast<const SceneError*>(&e)) {
    try {
      io::throwAtKey(*scene, files.sceneText, files.scenePath);
    } catch (const InputError& located) {
      return located.what();
    }
  }
  return e.what();
}

// One `cdem run` from its set-up to its summary. With several processes all step the run,
// rank 0 (the lead) writes its files (World::share gathers the contacts for them), and they
// agree at each step whether to go on.
class RunSession {
 public:
  RunSession(const RunArgs& args, std::shared_ptr<Communicator> processes)
      : args_(args), processes_(std::move(processes)), lead_(!processes_ || processes_->rank() == 0),
        restarted_(!args.restartPath.empty()) {}

  int run() {
    if (processes_ && args_.contactWorkWindow > 0)
      throw Error("--contact-work runs on one process: run without mpirun");
    setUp();
    if (!claimFolder()) return 3;
    announce();
    openOutputs();
    try {
      writeFiles([&] {
        writer_->writeFrame(*world_);
        log_->write(*world_, 0.0);
      });
    } catch (const io::WriteError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return keepWhatFits(e.what(), false);
    }
    if (agree(!writeFault_.empty())) {
      std::cerr << "error: " << writeFault_ << "\n";
      return keepWhatFits(writeFault_, false);
    }
    const int stopped = stepToTheEnd();
    return stopped >= 0 ? stopped : finish();
  }

 private:
  bool agree(bool mine) const { return processes_ ? processes_->anyTrue(mine) : mine; }
  double runSeconds() const { return std::chrono::duration<double>(Clock::now() - tRun_).count(); }
  RunTimes times() const { return {setupSeconds_, runSeconds(), processCpuSeconds() - cpuAtRun_}; }

  // The scene compiled (its shapes built once), the world made from it, restored, checked.
  void setUp() {
    input_ = readInput(args_);
    const auto t0 = Clock::now();
    Model model = io::compileScene(files().sceneText, files().scenePath);
    if (args_.threads >= 0) model.scene.threads = args_.threads;
    if (args_.endTime > 0) model.scene.endTime = args_.endTime;
    model.scene.outputDirectory = outputFolderFor(args_, model.scene.outputDirectory);
    makeWorld(std::move(model));
    const SceneDef& scene = world_->scene();
    // A process of several takes one thread unless told: its cores are its neighbours'.
    world_->setThreads(processes_ && scene.threads == 0 && !std::getenv("OMP_NUM_THREADS") ? 1 : scene.threads);
    if (restarted_) world_->restoreState(input_.restart.state);
    const std::string inputPath = restarted_ ? args_.restartPath : files().scenePath;
    if (world_->particles().size() == 0 && world_->pendingInsertions() == 0)
      throw InputError(inputPath, 0, 0, "the scene has no particles: add [[particle]] tables or an "
                                        "[[insertion]] with count > 0");
    // A restart keeps the end time its scene had; --end-time continues past it.
    if (world_->time() >= scene.endTime - 0.5 * world_->timeStep())
      throw InputError(inputPath, 0, 0,
                       fmt::format("the run is at t = {:.6g} s, not before its end time {:g} s; "
                                   "give a later one with --end-time",
                                   world_->time(), scene.endTime));
    files().directory = scene.outputDirectory;
    setupSeconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // The world, with an insertion that finds no room at the start reported at its line.
  void makeWorld(Model model) {
    try {
      world_ = std::make_unique<World>(std::move(model), processes_);
    } catch (const SceneError& e) {
      io::throwAtKey(e, files().sceneText, files().scenePath);
    }
  }

  // Only rank 0 makes the folder: the others wait for its answer. False: another process
  // could not.
  bool claimFolder() {
    std::exception_ptr folderFault;
    if (lead_) {
      try {
        claimOutputFolder(files().directory, args_);
      } catch (...) {
        folderFault = std::current_exception();
      }
    }
    if (agree(folderFault != nullptr)) {
      if (folderFault) std::rethrow_exception(folderFault);
      return false;
    }
    if (restarted_) files().noteEarlier();
    return true;
  }

  void announce() const {
    const World& world = *world_;
    const SceneDef& scene = world.scene();
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    for (const std::string& w : world.warnings()) std::cerr << "warning: " << w << "\n";
    if (!restarted_) notePackingClock(scene, files().scenePath);
    const std::size_t pending = world.pendingInsertions();
    std::cerr << fmt::format("{}: {} particles{}, {} shapes, dt = {:.3g} s (t_c,min = {:.3g} s), "
                             "{}end at {:g} s, output in {}\n",
                             files().scenePath, world.particles().size(),
                             pending ? fmt::format(" (and {} to insert)", pending) : "",
                             world.shapes().size(), world.timeStep(), world.minCollisionTime(),
                             restarted_ ? fmt::format("restarted at t = {:.6g} s (step {}), ", world.time(),
                                                      world.stepCount())
                                        : "",
                             scene.endTime, files().directory);
  }

  // A restarted run writes its own series and logs beside the first one's, which stay valid.
  std::string named(const char* first, const char* restart, const char* extension) const {
    const std::string name = restarted_ ? fmt::format("{}{}{}", restart, world_->stepCount(), extension)
                                        : fmt::format("{}{}", first, extension);
    return (fs::path(files().directory) / name).string();
  }

  void openOutputs() {
    World& world = *world_;
    const SceneDef& scene = world.scene();
    writer_.emplace(lead_ ? files().directory : std::string(),
                    restarted_ ? fmt::format("series_from_step_{}", world.stepCount()) : "series");
    log_.emplace(named("log", "log_from_step_", ".csv"), lead_ ? args_.logEvery : 0);
    workLog_.emplace(named("contact_work", "contact_work_from_step_", ".csv"), args_.contactWorkWindow);
    if (args_.contactWorkWindow > 0) world.watchContactWork(args_.contactWorkWindow);
    interval_ = scene.outputInterval > 0 ? scene.outputInterval : scene.endTime;
    nextFrame_ = (std::floor(world.time() / interval_ + 1e-9) + 1) * interval_;
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);
    // The last good state, to save if a step fails: at every checkpoint, else every 1000 steps.
    keepEvery_ = args_.checkpointEvery > 0 ? args_.checkpointEvery : 1000;
    lastGood_ = world.saveState();
    tRun_ = Clock::now();
    cpuAtRun_ = processCpuSeconds();
    stepsAtStart_ = lastGoodStep_ = world.stepCount();
    progress_.emplace(args_.quiet, args_.progressEvery, world, scene.endTime);
  }

  // Several processes: a file rank 0 could not write stops them all at the next step.
  template <class Job>
  void writeFiles(Job&& job) {
    if (!lead_) return;
    if (!processes_) return job();
    try {
      job();
    } catch (const io::WriteError& e) {
      if (writeFault_.empty()) writeFault_ = e.what();
    }
  }

  RunHooks hooks() {
    RunHooks h;
    h.beforeStep = [this] {
      if (agree(g_stopSignal != 0 || !writeFault_.empty())) {
        faulted_ = agree(!writeFault_.empty());
        return false;
      }
      lastGoodStep_ = world_->stepCount();
      return true;
    };
    h.afterStep = [this] { afterStep(); };
    return h;
  }

  void afterStep() {
    World& world = *world_;
    extremes_.maxOverlap = std::max(extremes_.maxOverlap, world.maxOverlapRatio());
    // The due files, decided from the state every process has alike.
    const bool frameDue = world.time() >= nextFrame_ - 0.5 * world.timeStep();
    const bool keepDue = world.stepCount() % keepEvery_ == 0;
    const bool logDue = args_.logEvery > 0 && world.stepCount() % args_.logEvery == 0;
    if (frameDue || keepDue || logDue) world.share();
    if (frameDue) nextFrame_ += interval_;
    if (keepDue) lastGood_ = world.saveState();
    writeFiles([&] {
      log_->maybeWrite(world, runSeconds());
      workLog_->maybeWrite(world);
      if (frameDue) writer_->writeFrame(world);
      if (keepDue && args_.checkpointEvery > 0) files().saveCheckpoint(world);
      progress_->maybeShow(world);
    });
  }

  // The steps to the end, a stop or a failure: -1 when the run reached its end (or a
  // signal), else the exit code of a run that stopped.
  int stepToTheEnd() {
    try {
      const RunEnd end = runWorld(*world_, {world_->scene().endTime, 0, true}, hooks());
      if (faulted_) {
        progress_->finish();
        std::cerr << "error: " << writeFault_ << "\n";
        return keepWhatFits(writeFault_, false);
      }
      switch (end) {
        case RunEnd::Settled:
          settledAt_ = world_->time();
          status_ = "settled";
          break;
        case RunEnd::Interrupted:
          status_ = g_stopSignal == SIGINT ? "interrupted (SIGINT)" : "interrupted (SIGTERM)";
          break;
        case RunEnd::EndTime:
        case RunEnd::StepLimit:
          break;
      }
    } catch (const io::WriteError& e) {
      // The step itself went well: the world holds a good state that only could not be written.
      progress_->finish();
      std::cerr << "error: " << e.what() << "\n";
      return keepWhatFits(e.what(), false);
    } catch (const std::exception& e) {
      progress_->finish();
      const std::string why = stepError(e, files());
      std::cerr << "error: " << why << "\n";
      backToTheLastGoodStep();
      return keepWhatFits(why, true);
    }
    progress_->finish();
    return -1;
  }

  // The last good state may be up to keepEvery steps old; replaying from it to the step
  // before the failure is exact (the run is deterministic), so the files hold the last good
  // step. Every frame already written came from a step that passed its checks.
  void backToTheLastGoodStep() {
    world_->restoreState(lastGood_);
    try {
      while (world_->stepCount() < lastGoodStep_) world_->step();
    } catch (const std::exception&) {
      world_->restoreState(lastGood_);
    }
  }

  // The end of a run that stopped: the report (a few kB, and it says why), the checkpoint
  // (what a restart needs), then the packing, each on its own so that one the disk refuses
  // does not stop the others; then a list of what is on disk.
  int keepWhatFits(const std::string& why, bool lastFrame) {
    World& world = *world_;
    world.share();
    if (!lead_) return 3;
    const std::string stopped = "stopped: " + why;
    attempt("report", [&] {
      writeRunReport(world, world.scene(), files().scenePath, stopped, times(), settledAt_, extremes_);
      files().noteReport(world);
    });
    attempt("checkpoint", [&] { files().saveCheckpoint(world); });
    attempt("packing", [&] { files().savePacking(world, stopped); });
    if (lastFrame && world.time() > writer_->lastFrameTime())
      attempt("last frame", [&] { writer_->writeFrame(world); });
    std::cerr << fmt::format("  the run stopped at {}; on disk:\n{}", stateText(world), files().keptText());
    if (writer_->framesWritten() > 0)
      std::cerr << fmt::format("  {}: {} frame{}, to t = {:.6g} s\n", writer_->pvdPath(), writer_->framesWritten(),
                               writer_->framesWritten() == 1 ? "" : "s", writer_->lastFrameTime());
    return 3;
  }

  // A run that reached its end: the last frame, the log's row, the checkpoint, the packing
  // and the report, then the summary.
  int finish() {
    World& world = *world_;
    const RunTimes spent = times();
    const double wall = spent.runWall;
    world.share();
    if (!lead_) return g_stopSignal ? 4 : 0;
    std::string reportPath;
    try {
      if (world.time() > writer_->lastFrameTime()) writer_->writeFrame(world);
      log_->write(world, wall);
      files().saveCheckpoint(world);
      files().savePacking(world, status_);
      reportPath = writeRunReport(world, world.scene(), files().scenePath, status_, spent, settledAt_, extremes_);
      files().noteReport(world);
    } catch (const io::WriteError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return keepWhatFits(e.what(), false);
    }
    printSummary(reportPath, wall);
    return g_stopSignal ? 4 : 0;
  }

  void printSummary(const std::string& reportPath, double wall) const {
    const World& world = *world_;
    const RunFiles& f = input_.files;
    const double particleSteps = static_cast<double>(world.particles().size()) *
                                 static_cast<double>(world.stepCount() - stepsAtStart_);
    const NarrowPhaseStats& np = world.narrowPhaseStats();
    std::cerr << fmt::format(
        "done: {} ({}), t = {:.4f} s, {} steps in {:.1f} s wall, {:.3g} particle-steps/s\n"
        "  narrow phase: {} pairs skipped, {} kept-axis answers, {} GJK calls, {} EPA fallbacks ({} corrected by a "
        "separating axis), {} failures, {} face-centroid fallbacks\n"
        "  ParaView: {}\n  report:   {}\n  packing:  {} (cdem analyze {})\n  checkpoint: {} (cdem run --restart {})\n",
        status_, settledAt_ >= 0 ? fmt::format("settled at {:.3f} s", settledAt_) : "not settled", world.time(),
        world.stepCount() - stepsAtStart_, wall, particleSteps / wall, np.pairsSkipped, np.keptAxisAnswers,
        np.gjkCalls, np.epaFallbacks, np.epaCorrected, np.failures, np.centroidFallbacks, writer_->pvdPath(),
        reportPath, f.packing(), f.packing(), f.checkpoint(), f.checkpoint());
    if (log_->enabled()) std::cerr << "  log:      " << log_->path() << "\n";
    if (world.pendingInsertions() > 0)
      std::cerr << fmt::format("warning: {} particles of the insertions were never placed: their region "
                               "stayed full to the end (did the bed grow into it?); raise the region or "
                               "the end time\n",
                               world.pendingInsertions());
  }

  RunFiles& files() { return input_.files; }
  const RunFiles& files() const { return input_.files; }

  const RunArgs& args_;
  std::shared_ptr<Communicator> processes_;
  const bool lead_, restarted_;
  RunSetup input_;
  std::unique_ptr<World> world_;
  double setupSeconds_ = 0;
  std::optional<io::VtkSeriesWriter> writer_;
  std::optional<RunLog> log_;
  std::optional<ContactWorkLog> workLog_;
  std::optional<Progress> progress_;
  double interval_ = 0, nextFrame_ = 0;
  std::int64_t keepEvery_ = 1000, stepsAtStart_ = 0;
  std::int64_t lastGoodStep_ = 0;  // the state before the step under way
  std::string lastGood_;
  Clock::time_point tRun_;
  double cpuAtRun_ = 0;  ///< s: processCpuSeconds() when the run loop began
  double settledAt_ = -1;
  RunExtremes extremes_;
  std::string status_ = "end_time";
  std::string writeFault_;
  bool faulted_ = false;
};

}  // namespace

CLI::App* addRunCommand(CLI::App& app, RunArgs& args) {
  CLI::App* run = app.add_subcommand("run", "Run a scene; write a ParaView series, a report, "
                                            "the final packing and a checkpoint");
  run->add_option("scene", args.scenePath, "Scene file (TOML)");
  run->add_option("--out", args.outOverride, "Output folder (overrides output.directory)");
  run->add_option("--threads", args.threads, "Threads (overrides simulation.threads, default 1; 0 = all cores)")
      ->check(CLI::Range(0, 1024));
  run->add_flag("--quiet", args.quiet, "No progress line");
  run->add_option("--progress-every", args.progressEvery,
                  "Seconds between progress lines (default 0.5 on a terminal, where the line is "
                  "rewritten in place; 10 into a file or pipe, a line each)")
      ->check(CLI::PositiveNumber);
  run->add_flag("--overwrite", args.overwrite,
                "Replace the results of another run in the output folder (refused without it)");
  run->add_option("--log-every", args.logEvery,
                  "Steps between rows of log.csv (memory, contact store, the energy ledger); 0: no log")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--contact-work", args.contactWorkWindow,
                  "Seconds of each window of the contact-work diagnostic: contact_work.csv lists the "
                  "contacts that put energy into the bodies over each window; 0: off")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--checkpoint-every", args.checkpointEvery,
                  "Write checkpoint.bin every N steps (always at the end and when stopped)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--restart", args.restartPath,
                  "Continue from a checkpoint (the scene comes from it), bit for bit, in its folder "
                  "unless --out is given");
  run->add_option("--end-time", args.endTime,
                  "Simulated time to stop at (s; overrides simulation.end_time, e.g. to run a "
                  "restart on past the end it had)")
      ->check(CLI::PositiveNumber);
  return run;
}

int runCommand(const RunArgs& args, std::shared_ptr<Communicator> processes) {
  return RunSession(args, std::move(processes)).run();
}

}  // namespace cdem::app
