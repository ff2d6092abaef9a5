#pragma once
// Every file cdem writes goes through writeFileAtomic: in full under its final name, or not
// at all, whatever happens to the disk or the process.
#include <string>

#include "cdem/common.h"

namespace cdem::io {

/// A file could not be written (a full disk, a read-only folder). `path` is the file that
/// was to be written; it holds what it held before, or does not exist.
class WriteError : public Error {
 public:
  WriteError(std::string path, const std::string& message) : Error(message), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Writes `text` to `path` atomically: to a temporary file in the same folder, synced to
/// the disk, then renamed over `path`. On failure the temporary is removed, `path` keeps
/// its former content, and WriteError names `path` and the reason.
///
/// For tests of the failure paths: CDEM_FAIL_WRITES, a comma-separated list of file-name
/// prefixes, makes the write of every file whose name starts with one of them fail as on
/// a full disk, half-way through.
void writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace cdem::io
