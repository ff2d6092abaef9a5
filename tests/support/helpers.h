#pragma once
// Shared by the tests: errors that must be thrown and what they must say, and text and
// files to search.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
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

/// A cylinder about the z axis, from z0 to z1, cut into `facets` flat sides, with a floor
/// and a lid where asked, every triangle facing in (counter-clockwise seen from the axis).
struct CylinderMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};
inline CylinderMesh cylinderMesh(int facets, double radius, double z0, double z1, bool floor, bool lid) {
  CylinderMesh m;
  for (int k = 0; k < facets; ++k) {
    const double a = 2 * kPi * k / facets;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), z0);
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), z1);
  }
  const int centre = static_cast<int>(m.vertices.size());  // the floor's, then the lid's
  if (floor) m.vertices.emplace_back(0, 0, z0);
  if (lid) m.vertices.emplace_back(0, 0, z1);
  for (int k = 0; k < facets; ++k) {
    const int a0 = 2 * k, a1 = a0 + 1, b0 = 2 * ((k + 1) % facets), b1 = b0 + 1;
    m.triangles.push_back({a0, b1, b0});
    m.triangles.push_back({a0, a1, b1});
    if (floor) m.triangles.push_back({centre, a0, b0});
    if (lid) m.triangles.push_back({centre + (floor ? 1 : 0), b1, a1});
  }
  return m;
}

/// A file's bytes.
inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace cdem::test
