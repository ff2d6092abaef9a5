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

// The world, with an insertion that finds no room at the start reported at its line.
World* makeWorld(Model model, const RunFiles& files, std::unique_ptr<World>& made,
                 std::shared_ptr<Communicator> processes) {
  try {
    made = std::make_unique<World>(std::move(model), std::move(processes));
  } catch (const SceneError& e) {
    io::throwAtKey(e, files.sceneText, files.scenePath);
  }
  return made.get();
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

}  // namespace

int runCommand(const RunArgs& args, std::shared_ptr<Communicator> processes) {
  // Several processes: all step the run, rank 0 writes its files (World::share gathers the
  // contacts for them), and they agree at each step whether to go on.
  const bool lead = !processes || processes->rank() == 0;
  auto agree = [&](bool mine) { return processes ? processes->anyTrue(mine) : mine; };
  if (processes && args.contactWorkWindow > 0)
    throw Error("--contact-work runs on one process: run without mpirun");
  RunSetup input = readInput(args);
  RunFiles& files = input.files;
  const std::string& scenePath = files.scenePath;
  // Set-up: the scene compiled (its shapes built once), then the world made from it.
  const auto t0 = Clock::now();
  Model model = io::compileScene(files.sceneText, scenePath);
  std::unique_ptr<World> made;
  if (args.threads >= 0) model.scene.threads = args.threads;
  if (args.endTime > 0) model.scene.endTime = args.endTime;
  model.scene.outputDirectory = outputFolderFor(args, model.scene.outputDirectory);
  World& world = *makeWorld(std::move(model), files, made, processes);
  const SceneDef& scene = world.scene();
  // A process of several takes one thread unless told: its cores are its neighbours'.
  world.setThreads(processes && scene.threads == 0 && !std::getenv("OMP_NUM_THREADS") ? 1 : scene.threads);
  if (!args.restartPath.empty()) world.restoreState(input.restart.state);
  const std::string inputPath = args.restartPath.empty() ? scenePath : args.restartPath;
  if (world.particles().size() == 0 && world.pendingInsertions() == 0)
    throw InputError(inputPath, 0, 0, "the scene has no particles: add [[particle]] tables or an "
                                      "[[insertion]] with count > 0");
  // A restart keeps the end time its scene had; --end-time continues past it.
  if (world.time() >= scene.endTime - 0.5 * world.timeStep())
    throw InputError(inputPath, 0, 0,
                     fmt::format("the run is at t = {:.6g} s, not before its end time {:g} s; "
                                 "give a later one with --end-time",
                                 world.time(), scene.endTime));
  files.directory = scene.outputDirectory;
  // Only rank 0 makes the folder: the others wait for its answer.
  std::exception_ptr folderFault;
  if (lead) {
    try {
      claimOutputFolder(files.directory, args);
    } catch (...) {
      folderFault = std::current_exception();
    }
  }
  if (agree(folderFault != nullptr)) {
    if (folderFault) std::rethrow_exception(folderFault);
    return 3;
  }
  if (!args.restartPath.empty()) files.noteEarlier();
  for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
  for (const std::string& w : world.warnings()) std::cerr << "warning: " << w << "\n";
  if (args.restartPath.empty()) notePackingClock(scene, scenePath);
  const double setupSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::size_t pending = world.pendingInsertions();
  std::cerr << fmt::format("{}: {} particles{}, {} shapes, dt = {:.3g} s (t_c,min = {:.3g} s), "
                           "{}end at {:g} s, output in {}\n",
                           scenePath, world.particles().size(),
                           pending ? fmt::format(" (and {} to insert)", pending) : "",
                           world.shapes().size(), world.timeStep(), world.minCollisionTime(),
                           args.restartPath.empty() ? "" : fmt::format("restarted at t = {:.6g} s (step {}), ", world.time(), world.stepCount()),
                           scene.endTime, files.directory);

  // A restarted run writes its own series beside the first one's, which stays valid.
  const bool restarted = !args.restartPath.empty();
  io::VtkSeriesWriter writer(lead ? files.directory : std::string(),
                             restarted ? fmt::format("series_from_step_{}", world.stepCount()) : "series");
  RunLog log((fs::path(files.directory) /
              (restarted ? fmt::format("log_from_step_{}.csv", world.stepCount()) : std::string("log.csv")))
                 .string(),
             lead ? args.logEvery : 0);
  ContactWorkLog workLog((fs::path(files.directory) / (restarted ? fmt::format("contact_work_from_step_{}.csv",
                                                                                world.stepCount())
                                                                    : std::string("contact_work.csv")))
                             .string(),
                         args.contactWorkWindow);
  if (args.contactWorkWindow > 0) world.watchContactWork(args.contactWorkWindow);
  const double interval = scene.outputInterval > 0 ? scene.outputInterval : scene.endTime;
  double nextFrame = (std::floor(world.time() / interval + 1e-9) + 1) * interval;
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  // The last good state, to save if a step fails: at every checkpoint, else every 1000 steps.
  const std::int64_t keepEvery = args.checkpointEvery > 0 ? args.checkpointEvery : 1000;
  std::string lastGood = world.saveState();
  const auto tRun = Clock::now();
  const std::int64_t stepsAtStart = world.stepCount();
  double settledAt = -1;
  RunExtremes extremes;
  std::string status = "end_time";
  std::int64_t lastGoodStep = world.stepCount();  // the state before the step under way
  auto runSeconds = [&] { return std::chrono::duration<double>(Clock::now() - tRun).count(); };
  Progress progress(args.quiet, args.progressEvery, world, scene.endTime);

  // The end of a run that stopped: the report (a few kB, and it says why), the checkpoint
  // (what a restart needs), then the packing, each on its own so that one the disk refuses
  // does not stop the others; then a list of what is on disk.
  auto keepWhatFits = [&](const std::string& why, bool lastFrame) {
    world.share();
    if (!lead) return 3;
    const std::string stopped = "stopped: " + why;
    attempt("report", [&] {
      writeRunReport(world, scene, scenePath, stopped, setupSeconds, runSeconds(),
                     settledAt, extremes);
      files.noteReport(world);
    });
    attempt("checkpoint", [&] { files.saveCheckpoint(world); });
    attempt("packing", [&] { files.savePacking(world, stopped); });
    if (lastFrame && world.time() > writer.lastFrameTime())
      attempt("last frame", [&] { writer.writeFrame(world); });
    std::cerr << fmt::format("  the run stopped at {}; on disk:\n{}", stateText(world), files.keptText());
    if (writer.framesWritten() > 0)
      std::cerr << fmt::format("  {}: {} frame{}, to t = {:.6g} s\n", writer.pvdPath(), writer.framesWritten(),
                               writer.framesWritten() == 1 ? "" : "s", writer.lastFrameTime());
    return 3;
  };

  // Several processes: a file rank 0 could not write stops them all at the next step.
  std::string writeFault;
  bool faulted = false;
  auto writeFiles = [&](auto&& job) {
    if (!lead) return;
    if (!processes) return job();
    try {
      job();
    } catch (const io::WriteError& e) {
      if (writeFault.empty()) writeFault = e.what();
    }
  };
  RunHooks hooks;
  hooks.beforeStep = [&] {
    if (agree(g_stopSignal != 0 || !writeFault.empty())) {
      faulted = agree(!writeFault.empty());
      return false;
    }
    lastGoodStep = world.stepCount();
    return true;
  };
  hooks.afterStep = [&] {
    extremes.maxOverlap = std::max(extremes.maxOverlap, world.maxOverlapRatio());
    // The due files, decided from the state every process has alike.
    const bool frameDue = world.time() >= nextFrame - 0.5 * world.timeStep();
    const bool keepDue = world.stepCount() % keepEvery == 0;
    const bool logDue = args.logEvery > 0 && world.stepCount() % args.logEvery == 0;
    if (frameDue || keepDue || logDue) world.share();
    if (frameDue) nextFrame += interval;
    if (keepDue) lastGood = world.saveState();
    writeFiles([&] {
      log.maybeWrite(world, runSeconds());
      workLog.maybeWrite(world);
      if (frameDue) writer.writeFrame(world);
      if (keepDue && args.checkpointEvery > 0) files.saveCheckpoint(world);
      progress.maybeShow(world);
    });
  };
  try {
    writeFiles([&] {
      writer.writeFrame(world);
      log.write(world, 0.0);
    });
  } catch (const io::WriteError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return keepWhatFits(e.what(), false);
  }
  if (agree(!writeFault.empty())) {
    std::cerr << "error: " << writeFault << "\n";
    return keepWhatFits(writeFault, false);
  }
  try {
    const RunEnd end = runWorld(world, {scene.endTime, 0, true}, hooks);
    if (faulted) {
      progress.finish();
      std::cerr << "error: " << writeFault << "\n";
      return keepWhatFits(writeFault, false);
    }
    switch (end) {
      case RunEnd::Settled:
        settledAt = world.time();
        status = "settled";
        break;
      case RunEnd::Interrupted:
        status = g_stopSignal == SIGINT ? "interrupted (SIGINT)" : "interrupted (SIGTERM)";
        break;
      case RunEnd::EndTime:
      case RunEnd::StepLimit:
        break;
    }
  } catch (const io::WriteError& e) {
    // The step itself went well: the world holds a good state that only could not be written.
    progress.finish();
    std::cerr << "error: " << e.what() << "\n";
    return keepWhatFits(e.what(), false);
  } catch (const std::exception& e) {
    progress.finish();
    const std::string why = stepError(e, files);
    std::cerr << "error: " << why << "\n";
    // Back to the last good state. It may be up to keepEvery steps old; replaying from it to
    // the step before the failure is exact (the run is deterministic), so the files hold the
    // last good step. Every frame already written came from a step that passed its checks.
    world.restoreState(lastGood);
    try {
      while (world.stepCount() < lastGoodStep) world.step();
    } catch (const std::exception&) {
      world.restoreState(lastGood);
    }
    return keepWhatFits(why, true);
  }
  progress.finish();
  const double wall = runSeconds();
  world.share();
  if (!lead) return g_stopSignal ? 4 : 0;
  std::string reportPath;
  try {
    if (world.time() > writer.lastFrameTime()) writer.writeFrame(world);
    log.write(world, wall);
    files.saveCheckpoint(world);
    files.savePacking(world, status);
    reportPath = writeRunReport(world, scene, scenePath, status, setupSeconds, wall,
                                settledAt, extremes);
    files.noteReport(world);
  } catch (const io::WriteError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return keepWhatFits(e.what(), false);
  }
  const double particleSteps = static_cast<double>(world.particles().size()) *
                               static_cast<double>(world.stepCount() - stepsAtStart);
  const NarrowPhaseStats& np = world.narrowPhaseStats();
  std::cerr << fmt::format(
      "done: {} ({}), t = {:.4f} s, {} steps in {:.1f} s wall, {:.3g} particle-steps/s\n"
      "  narrow phase: {} pairs skipped, {} kept-axis answers, {} GJK calls, {} EPA fallbacks ({} corrected by a separating axis), "
      "{} failures, {} face-centroid fallbacks\n"
      "  ParaView: {}\n  report:   {}\n  packing:  {} (cdem analyze {})\n  checkpoint: {} (cdem run --restart {})\n",
      status, settledAt >= 0 ? fmt::format("settled at {:.3f} s", settledAt) : "not settled",
      world.time(), world.stepCount() - stepsAtStart, wall, particleSteps / wall, np.pairsSkipped, np.keptAxisAnswers, np.gjkCalls,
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

}  // namespace cdem::app
