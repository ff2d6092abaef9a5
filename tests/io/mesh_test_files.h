#pragma once
// Small meshes and writers for OBJ, ASCII STL and binary STL, so that the mesh tests make
// every file they read and know its exact geometry.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "cdem/common.h"

namespace cdem::io::testing {

struct TestMesh {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise seen from outside
};

/// Splits each quad (counter-clockwise from outside) into two triangles.
inline void addQuad(TestMesh& m, int a, int b, int c, int d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}

/// A 2 x 1 floor of four triangles in z = 0, facing up.
inline TestMesh floor4() {
  TestMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
  addQuad(m, 0, 1, 4, 3);
  addQuad(m, 1, 2, 5, 4);
  return m;
}

/// Unit cube [0, 1]^3: volume 1.
inline TestMesh unitCube() {
  TestMesh m;
  for (int k = 0; k < 8; ++k) m.points.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  addQuad(m, 0, 2, 3, 1);  // z = 0
  addQuad(m, 4, 5, 7, 6);  // z = 1
  addQuad(m, 0, 1, 5, 4);  // y = 0
  addQuad(m, 2, 6, 7, 3);  // y = 1
  addQuad(m, 0, 4, 6, 2);  // x = 0
  addQuad(m, 1, 3, 7, 5);  // x = 1
  return m;
}

/// Regular tetrahedron of edge `a` on alternate corners of a cube: volume a^3 / (6 sqrt 2).
inline TestMesh regularTetrahedron(double a) {
  const double h = a / std::sqrt(8.0);
  TestMesh m;
  m.points = {Vec3(h, h, h), Vec3(h, -h, -h), Vec3(-h, h, -h), Vec3(-h, -h, h)};
  m.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return m;
}

/// An L of three unit squares ([0,2]x[0,1] and [0,1]x[1,2]) extruded to z in [0, 1].
/// Volume 3; its hull cuts the inner corner off the 2 x 2 square: volume 3.5, with 10
/// vertices (the reflex corner and the two mid-edge points are not on the hull).
inline TestMesh lShape() {
  // Outline counter-clockwise seen from +z, including the mid-edge points that the
  // three squares of the cap share.
  const double xy[8][2] = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}, {0, 1}};
  TestMesh m;
  for (int z = 0; z < 2; ++z)
    for (const auto& p : xy) m.points.emplace_back(p[0], p[1], z);
  const int top = 8;
  // Caps: squares (0,1,4,7), (1,2,3,4), (7,4,5,6).
  const int squares[3][4] = {{0, 1, 4, 7}, {1, 2, 3, 4}, {7, 4, 5, 6}};
  for (const auto& s : squares) {
    addQuad(m, top + s[0], top + s[1], top + s[2], top + s[3]);
    addQuad(m, s[0], s[3], s[2], s[1]);  // bottom faces -z
  }
  for (int k = 0; k < 8; ++k) {
    const int n = (k + 1) % 8;
    addQuad(m, k, n, top + n, top + k);
  }
  return m;
}

inline TestMesh flipped(TestMesh m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

inline TestMesh translated(TestMesh m, const Vec3& by) {
  for (Vec3& p : m.points) p += by;
  return m;
}

/// Both meshes as one file (two separate parts).
inline TestMesh merged(const TestMesh& a, const TestMesh& b) {
  TestMesh m = a;
  const int base = static_cast<int>(a.points.size());
  m.points.insert(m.points.end(), b.points.begin(), b.points.end());
  for (auto t : b.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return m;
}

enum class Format { Obj, AsciiStl, BinaryStl, Off, AsciiPly, BinaryPly, BigEndianPly };

inline const char* extension(Format f) {
  switch (f) {
    case Format::Obj: return ".obj";
    case Format::AsciiStl: case Format::BinaryStl: return ".stl";
    case Format::Off: return ".off";
    default: return ".ply";
  }
}
inline const char* formatName(Format f) {
  switch (f) {
    case Format::Obj: return "obj";
    case Format::AsciiStl: return "ascii_stl";
    case Format::BinaryStl: return "binary_stl";
    case Format::Off: return "off";
    case Format::AsciiPly: return "ascii_ply";
    case Format::BinaryPly: return "binary_ply";
    default: return "big_endian_ply";
  }
}

inline Vec3 normalOf(const TestMesh& m, const std::array<int, 3>& t) {
  const Vec3& a = m.points[static_cast<std::size_t>(t[0])];
  const Vec3 n = (m.points[static_cast<std::size_t>(t[1])] - a)
                     .cross(m.points[static_cast<std::size_t>(t[2])] - a);
  return n.norm() > 0 ? Vec3(n.normalized()) : Vec3(Vec3::Zero());
}

inline void writeObj(const TestMesh& m, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "# test mesh\n";
  for (const Vec3& p : m.points) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : m.triangles)  // OBJ indices start at 1
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

/// Every facet lists its own three corners, as STL always does.
inline void writeAsciiStl(const TestMesh& m, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(9);
  out << "solid test\n";
  for (const auto& t : m.triangles) {
    const Vec3 n = normalOf(m, t);
    out << "  facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n    outer loop\n";
    for (int k : t) {
      const Vec3& p = m.points[static_cast<std::size_t>(k)];
      out << "      vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid test\n";
}

inline void putU32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xffu));
}
inline void putF32(std::string& s, double x) {
  const float f = static_cast<float>(x);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof bits);
  putU32(s, bits);
}

/// 80-byte header, little-endian triangle count, then per facet the normal, three
/// corners (float32) and a 2-byte attribute count.
inline std::string binaryStl(const TestMesh& m) {
  std::string s(80, ' ');
  s.replace(0, 11, "binary test");  // must not start with "solid"
  putU32(s, static_cast<std::uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    const Vec3 n = normalOf(m, t);
    for (int k = 0; k < 3; ++k) putF32(s, n[k]);
    for (int v : t)
      for (int k = 0; k < 3; ++k) putF32(s, m.points[static_cast<std::size_t>(v)][k]);
    s.push_back('\0');
    s.push_back('\0');
  }
  return s;
}

inline void writeOff(const TestMesh& m, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "OFF\n# test mesh\n" << m.points.size() << ' ' << m.triangles.size() << " 0\n";
  for (const Vec3& p : m.points) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : m.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

/// ASCII PLY with an extra vertex property and an extra element, which readers must skip.
inline void writeAsciiPly(const TestMesh& m, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "ply\nformat ascii 1.0\ncomment test mesh\nelement vertex " << m.points.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
      << "element face " << m.triangles.size() << "\nproperty list uchar int vertex_indices\n"
      << "element note 1\nproperty list uchar float values\nend_header\n";
  for (const Vec3& p : m.points) out << p.x() << ' ' << p.y() << ' ' << p.z() << " 255\n";
  for (const auto& t : m.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  out << "2 0.5 -1e3\n";
}

/// Binary PLY: float coordinates in little-endian order, or doubles in big-endian order
/// (with an extra property before x, which readers must skip).
inline std::string binaryPly(const TestMesh& m, bool bigEndian) {
  std::string s = std::string("ply\nformat ") +
                  (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex " + std::to_string(m.points.size()) + "\n" +
                  (bigEndian ? "property short id\nproperty double x\nproperty double y\n"
                               "property double z\n"
                             : "property float x\nproperty float y\nproperty float z\n") +
                  "element face " + std::to_string(m.triangles.size()) +
                  "\nproperty list uchar uint vertex_indices\nend_header\n";
  const auto put = [&](std::uint64_t v, int bytes) {
    for (int k = 0; k < bytes; ++k) {
      const int shift = 8 * (bigEndian ? bytes - 1 - k : k);
      s.push_back(static_cast<char>((v >> shift) & 0xffu));
    }
  };
  for (const Vec3& p : m.points) {
    if (bigEndian) put(0x1234, 2);
    for (int k = 0; k < 3; ++k) {
      if (bigEndian) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &p[k], sizeof bits);
        put(bits, 8);
      } else {
        const float f = static_cast<float>(p[k]);
        std::uint32_t bits = 0;
        std::memcpy(&bits, &f, sizeof bits);
        put(bits, 4);
      }
    }
  }
  for (const auto& t : m.triangles) {
    put(3, 1);
    for (int v : t) put(static_cast<std::uint64_t>(v), 4);
  }
  return s;
}

inline void writeBytes(const std::string& bytes, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline void writeMesh(const TestMesh& m, Format f, const std::filesystem::path& path) {
  switch (f) {
    case Format::Obj: writeObj(m, path); break;
    case Format::AsciiStl: writeAsciiStl(m, path); break;
    case Format::BinaryStl: writeBytes(binaryStl(m), path); break;
    case Format::Off: writeOff(m, path); break;
    case Format::AsciiPly: writeAsciiPly(m, path); break;
    case Format::BinaryPly: writeBytes(binaryPly(m, false), path); break;
    case Format::BigEndianPly: writeBytes(binaryPly(m, true), path); break;
  }
}

/// read() must throw cdem::Error whose message starts with "path: " and holds every part.
inline void expectRefusedAs(const std::function<void()>& read, const std::string& path,
                            std::initializer_list<std::string> parts) {
  try {
    read();
    ADD_FAILURE() << "no error for " << path;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    for (const std::string& p : parts) EXPECT_NE(what.find(p), std::string::npos) << what;
  }
}

inline void writeText(const std::string& text, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// A fresh folder under the system's temporary directory, removed with its contents.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    for (int attempt = 0; attempt < 100; ++attempt) {
      path_ = std::filesystem::temp_directory_path() /
              ("cdem_mesh_test_" + std::to_string(stamp) + "_" + std::to_string(rd()));
      if (std::filesystem::create_directory(path_)) return;
    }
    ADD_FAILURE() << "cannot create a temporary folder";
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace cdem::io::testing
