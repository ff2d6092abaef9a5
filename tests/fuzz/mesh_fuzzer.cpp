// libFuzzer target: any bytes as a mesh file. The first byte picks the format (OBJ, STL,
// PLY, OFF), since assimp chooses its reader by the file's extension; the rest is the file.
// Reading and taking the convex hull must either succeed or throw cdem::Error.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "cdem/io/mesh_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kExtensions[] = {".obj", ".stl", ".ply", ".off"};
  const std::string path = "/tmp/cdem_mesh_fuzz_" + std::to_string(getpid()) + kExtensions[data[0] % 4];
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const cdem::io::MeshData mesh = cdem::io::loadMesh(path);
    (void)cdem::io::convexHullOf(mesh);
  } catch (const cdem::Error&) {
  }
  std::remove(path.c_str());
  return 0;
}
