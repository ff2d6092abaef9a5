#pragma once
// `cdem run --log-every N`: one CSV row every N steps with what a long run must keep
// bounded: memory, the contact store, the broad phase's pair cache, and energy. Rows are
// appended and flushed one by one, so a killed run keeps every row but perhaps the last.
#include <cstdint>
#include <fstream>
#include <string>

#include "cdem/world/world.h"

namespace cdem::app {

class RunLog {
 public:
  /// No file is opened when `every` is 0.
  RunLog(const std::string& path, std::int64_t every);
  /// Writes a row if the world's step count is a multiple of `every`.
  void maybeWrite(const World& world, double wallSeconds);
  /// Writes a row now (the first and the last state), unless this step has one.
  void write(const World& world, double wallSeconds);
  bool enabled() const { return every_ > 0; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::int64_t every_ = 0;
  std::int64_t lastStep_ = -1;
  std::ofstream out_;
};

/// `cdem run --contact-work S`: after every window of S seconds, a row for each contact that
/// put energy into the bodies over it (World::contactWork), the largest first, at most
/// kRows a window.
class ContactWorkLog {
 public:
  static constexpr std::size_t kRows = 50;
  /// No file is opened when `window` is 0.
  ContactWorkLog(const std::string& path, double window);
  /// Writes the rows of a window that closed since the last call.
  void maybeWrite(const World& world);

 private:
  std::string path_;
  double window_ = 0.0;
  double lastEnd_ = -1.0;
  std::ofstream out_;
};

/// Resident memory of this process now (MB), from /proc/self/statm; 0 if unreadable.
double residentMegabytes();

/// The most resident memory this process has had (MB), frames written included: VmHWM
/// from /proc/self/status; 0 if unreadable.
double peakMegabytes();

}  // namespace cdem::app
