#include "run_log.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cdem/common.h"
#include "cdem/io/atomic_file.h"

namespace cdem::app {

double residentMegabytes() {
  std::ifstream in("/proc/self/statm");
  long pagesTotal = 0, pagesResident = 0;
  if (!(in >> pagesTotal >> pagesResident)) return 0.0;
  return static_cast<double>(pagesResident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peakMegabytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  double kB = 0.0;
  while (in >> key) {
    if (key == "VmHWM:") {
      in >> kB;
      return kB / 1024.0;
    }
    in.ignore(4096, '\n');
  }
  return 0.0;
}

RunLog::RunLog(const std::string& path, std::int64_t every) : path_(path), every_(every) {
  if (every_ <= 0) return;
  out_.open(path_, std::ios::trunc);
  if (!out_)
    throw io::WriteError(path_, fmt::format("cannot write the run log '{}': {}", path_, std::strerror(errno)));
  out_ << "step,time_s,particles,pending,touching_contacts,stored_pairs,broad_phase_pairs,"
          "kinetic_energy_J,potential_energy_J,max_overlap_fraction,rss_MB,wall_s\n";
}

void RunLog::maybeWrite(const World& world, double wallSeconds) {
  if (every_ > 0 && world.stepCount() % every_ == 0) write(world, wallSeconds);
}

void RunLog::write(const World& world, double wallSeconds) {
  if (every_ <= 0 || world.stepCount() == lastStep_) return;
  lastStep_ = world.stepCount();
  out_ << fmt::format("{},{:.9g},{},{},{},{},{},{:.9g},{:.9g},{:.6g},{:.1f},{:.3f}\n", world.stepCount(),
                      world.time(), world.particles().size(), world.pendingInsertions(),
                      world.contacts().size(), world.storedPairs(), world.broadPhasePairs(),
                      world.kineticEnergy(), world.potentialEnergy(), world.maxOverlapRatio(),
                      residentMegabytes(), wallSeconds);
  out_.flush();
  // The rows before stay: the file is appended to, never rewritten.
  if (!out_)
    throw io::WriteError(path_, fmt::format("cannot write a row of the run log '{}' (the rows "
                                            "before it are kept): {}", path_, std::strerror(errno)));
}

}  // namespace cdem::app
