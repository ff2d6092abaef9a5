#include "run_log.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cdem/common.h"
#include "cdem/io/atomic_file.h"

namespace cdem::app {

ContactWorkLog::ContactWorkLog(const std::string& path, double window) : path_(path), window_(window) {
  if (!(window_ > 0)) return;
  out_.open(path_, std::ios::trunc);
  if (!out_)
    throw io::WriteError(path_, fmt::format("cannot write the contact-work log '{}': {}", path_, std::strerror(errno)));
  out_ << "window_start_s,window_end_s,a,b,wall,work_J,held_J,dissipated_J,injected_J\n";
}

void ContactWorkLog::maybeWrite(const World& world) {
  if (!(window_ > 0)) return;
  const World::ContactWorkWindow& w = world.contactWork();
  if (w.contacts.empty() && w.end == 0.0) return;
  if (w.end == lastEnd_) return;
  lastEnd_ = w.end;
  std::size_t rows = 0;
  for (const ContactWork& c : w.contacts) {
    if (!(c.injected() > 0) || rows == kRows) break;
    const bool wall = isWall(c.b);
    out_ << fmt::format("{:.9g},{:.9g},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g}\n", w.start, w.end, c.a,
                        wall ? -1 : c.b, wall ? c.b - kWallBase : -1, c.work, c.held, c.dissipated, c.injected());
    ++rows;
  }
  out_.flush();
  if (!out_)
    throw io::WriteError(path_, fmt::format("cannot write a row of the contact-work log '{}' (the rows "
                                            "before it are kept): {}", path_, std::strerror(errno)));
}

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
          "kinetic_energy_J,potential_energy_J,elastic_energy_J,dissipated_energy_J,external_work_J,"
          "energy_residual_J,max_overlap_fraction,outside_walls,rss_MB,wall_s\n";
}

void RunLog::maybeWrite(const World& world, double wallSeconds) {
  if (every_ > 0 && world.stepCount() % every_ == 0) write(world, wallSeconds);
}

void RunLog::write(const World& world, double wallSeconds) {
  if (every_ <= 0 || world.stepCount() == lastStep_) return;
  lastStep_ = world.stepCount();
  const EnergyLedger e = world.energy();
  out_ << fmt::format("{},{:.9g},{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{},{:.1f},{:.3f}\n",
                      world.stepCount(), world.time(), world.particles().size(), world.pendingInsertions(),
                      world.contacts().size(), world.storedPairs(), world.broadPhasePairs(), e.kinetic,
                      e.potential, e.elastic(), e.dissipated(), e.externalWork + e.inserted, e.residual,
                      world.maxOverlapRatio(), world.outsideMeshWalls(), residentMegabytes(), wallSeconds);
  out_.flush();
  // The rows before stay: the file is appended to, never rewritten.
  if (!out_)
    throw io::WriteError(path_, fmt::format("cannot write a row of the run log '{}' (the rows "
                                            "before it are kept): {}", path_, std::strerror(errno)));
}

}  // namespace cdem::app
