#pragma once
// Basic types shared by every layer. All quantities are SI unless a name says otherwise.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cdem {

/// A programmer's error, never the input's: the library broke one of its own invariants.
/// User errors are cdem::Error; this one says where, and stops.
[[noreturn]] inline void invariantBroken(const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: cdem's invariant broken: %s\n", file, line, what);
  std::abort();
}

// Checked in debug and sanitizer builds (CDEM_CHECKS), where the tests run under ASan and
// UBSan; a release build leaves the check out and its cost with it.
#ifdef CDEM_CHECKS
#define CDEM_ASSERT(condition) \
  ((condition) ? static_cast<void>(0) : ::cdem::invariantBroken(#condition, __FILE__, __LINE__))
#else
#define CDEM_ASSERT(condition) static_cast<void>(0)
#endif

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = 3.14159265358979323846;

/// A user-facing error: bad input, a degenerate shape, a run that must stop.
/// The library throws it and never exits the process; the app maps it to an exit code.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An error in an input file. `what()` already holds "file:line:column: message".
class InputError : public Error {
 public:
  InputError(const std::string& file, int line, int column, const std::string& message)
      : Error(format(file, line, column, message)), file_(file), line_(line), column_(column) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  static std::string format(const std::string& file, int line, int column, const std::string& m) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
    return s + ": " + m;
  }
  std::string file_;
  int line_;
  int column_;
};

/// A problem of a scene found where it is compiled, at a key path such as
/// "insertion[0].count": a reader that holds the document maps the path to its line and
/// column (io::compileScene); without one the message names the file and the path.
class SceneError : public InputError {
 public:
  SceneError(const std::string& file, const std::string& path, const std::string& message)
      : InputError(file, 0, 0, path + ": " + message), path_(path), message_(path + ": " + message) {}
  const std::string& path() const { return path_; }
  /// The message without the file: "path: what is wrong".
  const std::string& message() const { return message_; }

 private:
  std::string path_;
  std::string message_;
};

/// A number for messages, with `digits` significant digits (%g style).
inline std::string formatNumber(double x, int digits = 6) {
  std::ostringstream s;
  s.precision(digits);
  s << x;
  return s.str();
}

/// sqrt(x^2 + y^2): the distance from the vessel's axis and the like. Not std::hypot, whose
/// guard against overflow costs tens of nanoseconds a call in glibc (a tenth of a sphere
/// scene's step, in the walls and the domain check) and is never needed for lengths in metres.
inline double planarLength(double x, double y) { return std::sqrt(x * x + y * y); }

/// Ids are indices into contiguous arrays.
using ParticleId = std::int32_t;
using ShapeId = std::int32_t;
using MaterialId = std::int32_t;

}  // namespace cdem
