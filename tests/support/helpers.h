#pragma once
// Shared by the tests: errors that must be thrown and what they must say, and text and
// files to search.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "cdem/common.h"

namespace cdem::test {

/// f must throw a cdem::Error whose message holds `text`.
inline void expectThrowsWith(const std::function<void()>& f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one containing '" << text << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos)
        << "message '" << e.what() << "' lacks '" << text << "'";
  }
}

/// An input error must name `file` and `line` (and a column), lead with "file:line:", and
/// hold each of `parts`.
inline void checkError(const InputError& e, const std::string& file, int line,
                       std::initializer_list<std::string> parts) {
  const std::string what = e.what();
  EXPECT_EQ(e.file(), file);
  EXPECT_EQ(e.line(), line) << what;
  EXPECT_GT(e.column(), 0) << what;
  EXPECT_EQ(what.rfind(file + ":" + std::to_string(line) + ":", 0), 0u) << what;
  for (const std::string& p : parts) EXPECT_NE(what.find(p), std::string::npos) << what;
}

/// 1-based line of the first occurrence of `needle`.
inline int lineOf(const std::string& text, const std::string& needle) {
  const std::size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  int line = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

/// `text` with the first occurrence of `from` replaced by `to`.
inline std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  std::string out = text;
  if (pos != std::string::npos) out.replace(pos, from.size(), to);
  return out;
}

/// How many times `needle` occurs in `text`, not overlapping.
inline std::size_t countOf(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + needle.size()))
    ++n;
  return n;
}

/// The angle between two vectors (rad), accurate near 0 and pi.
inline double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// The 8 corners of the cube [lo, hi]^3.
inline std::vector<Vec3> cubeCorners(double lo, double hi) {
  std::vector<Vec3> c;
  for (double x : {lo, hi})
    for (double y : {lo, hi})
      for (double z : {lo, hi}) c.emplace_back(x, y, z);
  return c;
}

/// A file's bytes.
inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace cdem::test
