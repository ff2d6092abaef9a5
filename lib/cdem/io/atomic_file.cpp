// writeFileAtomic, with POSIX calls: a stream hides the error of the write that filled the
// disk until its close, and fsync is the only way to learn that the data reached the disk.
#include "cdem/io/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

namespace cdem::io {
namespace {

std::vector<std::string> injectedFailures() {
  std::vector<std::string> names;
  const char* env = std::getenv("CDEM_FAIL_WRITES");
  if (!env) return names;
  std::string list = env;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    if (end > start) names.push_back(list.substr(start, end - start));
    start = end + 1;
  }
  return names;
}

bool failureInjected(const std::string& path) {
  static const std::vector<std::string> names = injectedFailures();
  if (names.empty()) return false;
  const std::string file = std::filesystem::path(path).filename().string();
  for (const std::string& n : names)
    if (file.compare(0, n.size(), n) == 0) return true;
  return false;
}

std::string folderOf(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// Writes all of `text` to `fd`, and syncs it; errno on failure, 0 on success.
int writeAll(int fd, const std::string& text, bool injectFailure) {
  std::size_t size = text.size();
  if (injectFailure) size /= 2;
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, text.data() + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  if (injectFailure) return ENOSPC;
  if (::fsync(fd) != 0) return errno;
  return 0;
}

}  // namespace

void writeFileAtomic(const std::string& path, const std::string& text) {
  // The temporary lives next to the target: rename() is only atomic within one file system.
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw WriteError(path, fmt::format("cannot write '{}': {} (in the folder '{}')", path,
                                       std::strerror(err), folderOf(path)));
  }
  int err = writeAll(fd, text, failureInjected(path));
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    std::remove(tmp.c_str());
    throw WriteError(path, fmt::format("cannot write '{}' ({} bytes): {}", path, text.size(),
                                       std::strerror(err)));
  }
}

}  // namespace cdem::io
