// Mesh files -> welded triangles -> the convex hull that a particle uses.
//
// assimp reads the file (our own readers take OFF and PLY, see mesh_readers.h); everything
// after that is done here, because what a reader calls one vertex depends on the format
// (STL repeats each corner for every facet, OBJ may not) and because a particle needs
// checks that no reader makes: a closed, oriented surface that encloses a volume.
#include "cdem/io/mesh_file.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "cdem/geometry/convex_polyhedron.h"
#include "cdem/geometry/mass_properties.h"
#include "cdem/geometry/triangle_edges.h"
#include "cdem/io/mesh_readers.h"

namespace cdem::io {
namespace {

namespace fs = std::filesystem;

/// Relative tolerances, as fractions of the bounding-box diagonal. Mesh files mostly hold
/// single-precision coordinates (about 6e-8 relative), so anything finer than 1e-7 is
/// noise; a millionth of the size is far below any feature a particle could have.
constexpr double kWeldRel = 1e-6;
constexpr double kFlatRel = 1e-6;
constexpr double kHullRel = 1e-7;
/// A hull larger than the mesh by less than this fraction counts as the mesh itself.
constexpr double kConvexRel = 1e-6;
/// Past this many hull vertices, contact detection (linear support scans) gets slow.
constexpr std::size_t kManyHullVertices = 1000;

using detail::fail;
using detail::tooManyTriangles;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// "*.3ds;*.obj;..." -> a short reminder of the common formats and the total count.
std::string formatHint(const Assimp::Importer& importer) {
  std::string list;
  importer.GetExtensionList(list);
  const std::size_t count = static_cast<std::size_t>(std::count(list.begin(), list.end(), ';')) + 1;
  return fmt::format("readable formats include .obj, .stl (ASCII or binary), .ply, .off, "
                     ".gltf/.glb, .dae, .fbx and .3ds ({} extensions in all)",
                     list.empty() ? 0 : count);
}

std::string vecText(const Vec3& v) { return fmt::format("({}, {}, {})", v.x(), v.y(), v.z()); }

/// Points and triangles as read, before welding.
struct RawMesh {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
  std::size_t skippedPrimitives = 0;  ///< points and lines, which bound no surface
};

/// Appends every mesh of the node tree, placed by the accumulated node transforms (formats
/// like glTF and COLLADA position their meshes through nodes; OBJ and STL use identity).
void collect(const std::string& path, const aiScene& scene, const aiNode& node,
             const Eigen::Matrix4d& parent, RawMesh& out) {
  Eigen::Matrix4d local;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      local(r, c) = static_cast<double>(node.mTransformation[static_cast<unsigned>(r)]
                                                            [static_cast<unsigned>(c)]);
  const Eigen::Matrix4d m = parent * local;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    const int base = static_cast<int>(out.points.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Eigen::Vector4d x(static_cast<double>(p.x), static_cast<double>(p.y),
                              static_cast<double>(p.z), 1.0);
      out.points.push_back((m * x).head<3>());
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) {
        ++out.skippedPrimitives;
        continue;
      }
      for (unsigned c = 0; c < 3; ++c)
        if (face.mIndices[c] >= mesh.mNumVertices)
          fail(path, fmt::format("a face refers to vertex {} of a mesh that has {}",
                                 face.mIndices[c] + 1, mesh.mNumVertices));
      out.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                               base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned k = 0; k < node.mNumChildren; ++k)
    collect(path, scene, *node.mChildren[k], m, out);
}

/// Triangles the file will have once polygons are split (n-gons give n - 2).
std::size_t triangleEstimate(const aiScene& scene) {
  std::size_t n = 0;
  for (unsigned k = 0; k < scene.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[k];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f)
      if (mesh.mFaces[f].mNumIndices >= 3) n += mesh.mFaces[f].mNumIndices - 2;
  }
  return n;
}

/// A binary STL says in its header how many triangles follow, so an oversized one can be
/// refused before it is read. (ASCII STL and other formats are counted after reading; the
/// file-size limit bounds that work.)
void refuseHugeBinaryStl(const std::string& path, std::uintmax_t bytes) {
  std::ifstream in(path, std::ios::binary);
  unsigned char header[84] = {};
  if (!in.read(reinterpret_cast<char*>(header), sizeof header)) return;
  const std::uint32_t count = static_cast<std::uint32_t>(header[80]) |
                              static_cast<std::uint32_t>(header[81]) << 8 |
                              static_cast<std::uint32_t>(header[82]) << 16 |
                              static_cast<std::uint32_t>(header[83]) << 24;
  // Only when the length matches: otherwise it is ASCII (or broken, which assimp reports).
  if (84 + 50 * static_cast<std::uintmax_t>(count) == bytes && count > kMaxMeshTriangles)
    fail(path, tooManyTriangles(count));
}

/// assimp's OBJ reader turns "nan" or "inf" into a finite number and goes on, so the
/// vertex lines are checked here first: each coordinate must read as a finite number.
void refuseNonFiniteObjVertices(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t lineNo = 0, vertex = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.size() < 2 || line[0] != 'v' || (line[1] != ' ' && line[1] != '\t')) continue;
    ++vertex;
    std::istringstream fields(line.substr(2));
    std::string token;
    for (int axis = 0; axis < 3 && fields >> token; ++axis) {
      char* end = nullptr;
      const double x = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0' || !std::isfinite(x))
        fail(path, fmt::format("line {}: vertex {} has the coordinate '{}', not a finite number",
                               lineNo, vertex, token));
    }
  }
}

/// OFF and PLY polygons from our own readers, split into fans (as aiProcess_Triangulate
/// does; a particle's faces are convex, where a fan is exact).
RawMesh fromPolygons(detail::PolygonMesh&& polygons) {
  RawMesh raw;
  raw.points = std::move(polygons.points);
  std::size_t first = 0;
  for (const std::uint32_t n : polygons.sizes) {
    if (n < 3) {
      ++raw.skippedPrimitives;
    } else {
      const int* c = polygons.corners.data() + first;
      for (std::uint32_t k = 1; k + 1 < n; ++k) raw.triangles.push_back({c[0], c[k], c[k + 1]});
    }
    first += n;
  }
  return raw;
}

/// Every other format, through assimp.
RawMesh readWithAssimp(const std::string& path, const std::string& ext, const std::string& format,
                       std::uintmax_t bytes, Assimp::Importer& importer) {
  if (ext == ".stl") refuseHugeBinaryStl(path, bytes);
  if (ext == ".obj") refuseNonFiniteObjVertices(path);
  // Read without post-processing first, so that a file with millions of triangles is
  // refused before welding and triangulation spend time and memory on it.
  const aiScene* scene = importer.ReadFile(path, 0);
  if (!scene)
    fail(path, fmt::format("is not a readable {} file: {}", format, importer.GetErrorString()));
  const std::size_t estimate = triangleEstimate(*scene);
  if (estimate > kMaxMeshTriangles) fail(path, tooManyTriangles(estimate));
  // Validation first: assimp's other steps assume a consistent scene, and a malformed file
  // (face indices past the vertex list, say) made them abort the process (found by fuzzing).
  // A file with no meshes (blank, or comments only) is said so plainly, before validation
  // would call it invalid.
  if (scene->mNumMeshes == 0)
    fail(path, fmt::format("contains no vertices; expected a closed triangle mesh in {} "
                           "format", format));
  scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure);
  if (!scene)
    fail(path, fmt::format("is not a valid {} file: {}", format, importer.GetErrorString()));
  scene = importer.ApplyPostProcessing(aiProcess_JoinIdenticalVertices | aiProcess_Triangulate);
  if (!scene)
    fail(path, fmt::format("could not be processed: {}", importer.GetErrorString()));
  RawMesh raw;
  if (scene->mRootNode)
    collect(path, *scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), raw);
  return raw;
}

RawMesh readRaw(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status))
    fail(path, "no such file (relative paths in a scene are taken from the scene file's "
               "folder)");
  if (fs::is_directory(status)) fail(path, "is a directory, not a mesh file");
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (ec) fail(path, fmt::format("cannot read the file size ({})", ec.message()));
  if (bytes == 0) fail(path, "the file is empty (0 bytes); expected a triangle mesh");
  if (bytes > kMaxMeshFileBytes)
    fail(path, fmt::format("the file is {:.0f} MB, more than the {} MB allowed for a particle "
                           "mesh; simplify it (a particle needs a few hundred to a few "
                           "thousand triangles) and try again",
                           static_cast<double>(bytes) / (1024.0 * 1024.0),
                           kMaxMeshFileBytes / (1024 * 1024)));
  if (!std::ifstream(path, std::ios::binary))
    fail(path, "cannot be opened for reading (check its permissions)");

  Assimp::Importer importer;
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext.empty() || !importer.IsExtensionSupported(ext.c_str()))
    fail(path, fmt::format("unknown mesh format{} (told by the file name's extension); {}",
                           ext.empty() ? std::string(" (no extension)") : " '" + ext + "'",
                           formatHint(importer)));

  const std::string format = upper(ext.substr(1));
  RawMesh raw = ext == ".ply"   ? fromPolygons(detail::readPly(path))
                : ext == ".off" ? fromPolygons(detail::readOff(path))
                                : readWithAssimp(path, ext, format, bytes, importer);
  if (raw.points.empty())
    fail(path, fmt::format("contains no vertices; expected a closed triangle mesh in {} "
                           "format", format));
  if (raw.triangles.empty())
    fail(path, fmt::format("contains no triangles ({} points or lines only); a particle needs "
                           "a closed surface of triangles or polygons",
                           raw.skippedPrimitives));
  if (raw.triangles.size() > kMaxMeshTriangles)  // after instancing through nodes
    fail(path, tooManyTriangles(raw.triangles.size()));
  return raw;
}

/// Grid cell of a point for welding; cells are one tolerance wide, so points within the
/// tolerance lie in the same or a neighbouring cell.
struct Cell {
  std::int64_t x, y, z;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  std::size_t operator()(const Cell& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(c.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(c.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

/// Welds the referenced points (first come, first kept, so the result is deterministic),
/// drops triangles that collapse, and keeps only vertices that some triangle uses.
void weld(const RawMesh& raw, double tol, MeshData& out) {
  const double cellSize = tol > 0.0 ? tol : 1.0;  // tol 0: all points coincide anyway
  auto cellOf = [&](const Vec3& p) {
    return Cell{static_cast<std::int64_t>(std::floor(p.x() / cellSize)),
                static_cast<std::int64_t>(std::floor(p.y() / cellSize)),
                static_cast<std::int64_t>(std::floor(p.z() / cellSize))};
  };
  std::vector<char> used(raw.points.size(), 0);
  for (const auto& t : raw.triangles)
    for (int k : t) used[static_cast<std::size_t>(k)] = 1;

  std::unordered_map<Cell, std::vector<int>, CellHash> grid;
  std::vector<int> mapTo(raw.points.size(), -1);
  std::vector<Vec3> welded;
  for (std::size_t i = 0; i < raw.points.size(); ++i) {
    if (!used[i]) continue;
    const Vec3& p = raw.points[i];
    const Cell c = cellOf(p);
    int found = -1;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(Cell{c.x + dx, c.y + dy, c.z + dz});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if ((welded[static_cast<std::size_t>(j)] - p).norm() <= tol &&
                (found < 0 || j < found))
              found = j;
        }
    if (found < 0) {
      found = static_cast<int>(welded.size());
      welded.push_back(p);
      grid[c].push_back(found);
    }
    mapTo[i] = found;
  }

  // Renumber so that only vertices of surviving triangles remain, in order of first use.
  std::vector<int> renumber(welded.size(), -1);
  for (std::size_t n = 0; n < raw.triangles.size(); ++n) {
    const std::array<int, 3>& t = raw.triangles[n];
    const std::array<int, 3> w = {mapTo[static_cast<std::size_t>(t[0])],
                                  mapTo[static_cast<std::size_t>(t[1])],
                                  mapTo[static_cast<std::size_t>(t[2])]};
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) {
      ++out.collapsedTriangles;
      continue;
    }
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      int& r = renumber[static_cast<std::size_t>(w[static_cast<std::size_t>(k)])];
      if (r < 0) {
        r = static_cast<int>(out.vertices.size());
        out.vertices.push_back(welded[static_cast<std::size_t>(w[static_cast<std::size_t>(k)])]);
      }
      tri[static_cast<std::size_t>(k)] = r;
    }
    out.triangles.push_back(tri);
    out.fileTriangle.push_back(n);
  }
}

using geometry::EdgeUse;
using geometry::forEachEdge;

int findRoot(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    int& p = parent[static_cast<std::size_t>(x)];
    p = parent[static_cast<std::size_t>(p)];
    x = p;
  }
  return x;
}

void computeTopology(MeshData& m) {
  m.boundaryEdges = m.nonManifoldEdges = m.misorientedEdges = 0;
  m.misorientedPair = {-1, -1};
  m.nonManifoldExample.clear();
  const std::vector<EdgeUse> edges = geometry::sortedEdgeUses(m.triangles);
  std::vector<int> parent(m.triangles.size());
  for (std::size_t t = 0; t < parent.size(); ++t) parent[t] = static_cast<int>(t);
  forEachEdge(edges, [&](std::size_t i, std::size_t j) {
    const std::size_t uses = j - i;
    if (uses == 1) ++m.boundaryEdges;
    if (uses > 2 && m.nonManifoldEdges++ == 0) {
      m.nonManifoldExample = {edges[i].lo, edges[i].hi};
      for (std::size_t k = i; k < j; ++k) m.nonManifoldExample.push_back(edges[k].triangle);
    }
    if (uses == 2 && edges[i].forward == edges[i + 1].forward && m.misorientedEdges++ == 0)
      m.misorientedPair = {edges[i].triangle, edges[i + 1].triangle};
    for (std::size_t k = i + 1; k < j; ++k)
      parent[static_cast<std::size_t>(findRoot(parent, edges[k].triangle))] =
          findRoot(parent, edges[i].triangle);
  });
  m.closed = m.boundaryEdges == 0 && m.nonManifoldEdges == 0;
  m.parts = 0;
  for (std::size_t t = 0; t < parent.size(); ++t)
    if (findRoot(parent, static_cast<int>(t)) == static_cast<int>(t)) ++m.parts;
}

/// Divergence theorem over the triangles, about the box centre so that a mesh far from
/// the origin loses no precision.
double signedVolume(const MeshData& m) {
  const Vec3 c = 0.5 * (m.boxMin + m.boxMax);
  double sixV = 0.0;
  for (const auto& t : m.triangles) {
    const Vec3 a = m.vertices[static_cast<std::size_t>(t[0])] - c;
    const Vec3 b = m.vertices[static_cast<std::size_t>(t[1])] - c;
    const Vec3 d = m.vertices[static_cast<std::size_t>(t[2])] - c;
    sixV += a.dot(b.cross(d));
  }
  return sixV / 6.0;
}

}  // namespace

std::string spanDeficiency(const std::vector<Vec3>& points, double tol) {
  if (points.empty()) return "it has no points";
  const Vec3 p0 = points[0];
  auto farthest = [&](const std::function<double(const Vec3&)>& distance) {
    std::size_t best = 0;
    double dBest = -1.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double dk = distance(points[k]);
      if (dk > dBest) {
        dBest = dk;
        best = k;
      }
    }
    return std::make_pair(best, dBest);
  };
  const auto [i1, extent] = farthest([&](const Vec3& p) { return (p - p0).norm(); });
  if (!(extent > tol)) return "all its points coincide";
  const Vec3 u = (points[i1] - p0) / extent;
  const auto [i2, dLine] =
      farthest([&](const Vec3& p) { return (p - p0 - (p - p0).dot(u) * u).norm(); });
  if (dLine <= tol) return "all its points lie on one line";
  const Vec3 n = u.cross(points[i2] - p0).normalized();
  const auto [i3, dPlane] = farthest([&](const Vec3& p) { return std::abs((p - p0).dot(n)); });
  (void)i3;
  if (dPlane <= tol)
    return fmt::format("it is flat: all its points lie in one plane (within {:.3g} m)", tol);
  return "";
}

namespace {

/// Turns triangles so that every edge is run both ways (breadth-first over shared edges);
/// in each part the orientation most triangles already have is kept. Returns how many
/// triangles were turned. Requires a closed mesh.
std::size_t orientConsistently(MeshData& m) {
  const std::size_t n = m.triangles.size();
  // Neighbour across each shared edge, and whether the two run it the same way.
  std::vector<std::vector<std::pair<int, bool>>> adjacent(n);
  const std::vector<EdgeUse> edges = geometry::sortedEdgeUses(m.triangles);
  forEachEdge(edges, [&](std::size_t i, std::size_t j) {
    if (j - i != 2) return;
    const EdgeUse& a = edges[i];
    const EdgeUse& b = edges[i + 1];
    const bool same = a.forward == b.forward;
    adjacent[static_cast<std::size_t>(a.triangle)].push_back({b.triangle, same});
    adjacent[static_cast<std::size_t>(b.triangle)].push_back({a.triangle, same});
  });
  std::vector<int> flip(n, -1);
  std::size_t turned = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (flip[seed] >= 0) continue;
    std::vector<int> part;
    std::queue<int> queue;
    flip[seed] = 0;
    queue.push(static_cast<int>(seed));
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop();
      part.push_back(t);
      for (const auto& [u, same] : adjacent[static_cast<std::size_t>(t)]) {
        const int want = flip[static_cast<std::size_t>(t)] ^ (same ? 1 : 0);
        int& fu = flip[static_cast<std::size_t>(u)];
        if (fu < 0) {
          fu = want;
          queue.push(u);
        } else if (fu != want) {
          fail(m.path, "its surface cannot be oriented (it is one-sided, like a Moebius "
                       "strip, or passes through itself); a particle needs a closed surface "
                       "with an inside and an outside");
        }
      }
    }
    std::size_t flipped = 0;
    for (int t : part) flipped += static_cast<std::size_t>(flip[static_cast<std::size_t>(t)]);
    const bool invert = 2 * flipped > part.size();
    for (int t : part) {
      const bool doFlip = (flip[static_cast<std::size_t>(t)] == 1) != invert;
      if (doFlip) {
        std::swap(m.triangles[static_cast<std::size_t>(t)][1],
                  m.triangles[static_cast<std::size_t>(t)][2]);
        ++turned;
      }
    }
  }
  return turned;
}

}  // namespace

MeshData readMesh(const std::string& path, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0))
    fail(path, fmt::format("the scale must be a finite number > 0 (got {})", scale));
  RawMesh raw = readRaw(path);

  // Before anything compares coordinates: NaN would poison the box and the weld grid.
  for (Vec3& p : raw.points) {
    if (!p.allFinite())
      fail(path, fmt::format("a vertex has a coordinate that is not a finite number {}; "
                             "every coordinate must be finite", vecText(p)));
    p *= scale;
    if (!p.allFinite())
      fail(path, fmt::format("a vertex overflows at scale {} {}", scale, vecText(p / scale)));
  }

  MeshData m;
  m.path = path;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double maxAbs = 0.0;
  for (const auto& t : raw.triangles)
    for (int k : t) {
      const Vec3& p = raw.points[static_cast<std::size_t>(k)];
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      maxAbs = std::max(maxAbs, p.cwiseAbs().maxCoeff());
    }
  // Welding is relative to the size, plus a few single-precision steps of the coordinates
  // themselves: a small part far from the origin has coarse coordinates.
  m.weldTolerance = kWeldRel * (hi - lo).norm() + 8.0 * FLT_EPSILON * maxAbs;
  weld(raw, m.weldTolerance, m);
  if (m.triangles.empty())
    fail(path, fmt::format("all {} triangles vanish when corners closer than {:.3g} m are "
                           "merged; the mesh has no extent", raw.triangles.size(),
                           m.weldTolerance));
  m.boxMin = Vec3::Constant(std::numeric_limits<double>::infinity());
  m.boxMax = -m.boxMin;
  for (const Vec3& p : m.vertices) {
    m.boxMin = m.boxMin.cwiseMin(p);
    m.boxMax = m.boxMax.cwiseMax(p);
  }
  computeTopology(m);
  m.volume = signedVolume(m);
  return m;
}

MeshData loadMesh(const std::string& path, double scale) {
  MeshData m = readMesh(path, scale);
  const double diagonal = m.size().norm();
  const std::string flat = spanDeficiency(m.vertices, kFlatRel * diagonal);
  if (!flat.empty())
    fail(path, fmt::format("degenerate mesh: {}; a particle needs at least 4 points that are "
                           "not in one plane, enclosing a volume", flat));
  if (!m.closed) {
    std::string what;
    if (m.boundaryEdges > 0)
      what = fmt::format("{} edge{} belong{} to only one triangle (the surface has holes)",
                         m.boundaryEdges, m.boundaryEdges == 1 ? "" : "s",
                         m.boundaryEdges == 1 ? "s" : "");
    if (m.nonManifoldEdges > 0)
      what += fmt::format("{}{} edge{} {} shared by more than two triangles",
                          what.empty() ? "" : ", and ", m.nonManifoldEdges,
                          m.nonManifoldEdges == 1 ? "" : "s",
                          m.nonManifoldEdges == 1 ? "is" : "are");
    fail(path, fmt::format("the mesh is not closed: {}; a particle needs a watertight surface "
                           "in which every edge joins exactly two triangles", what));
  }
  if (m.misorientedEdges > 0) {
    orientConsistently(m);
    m.volume = signedVolume(m);
  }
  // Inward-facing triangles (a mirrored export) enclose a negative volume.
  if (m.volume < 0.0) {
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    m.volume = -m.volume;
  }
  if (!(m.volume > 1e-9 * diagonal * diagonal * diagonal))
    fail(path, fmt::format("degenerate mesh: it encloses no volume ({:.3g} m^3 within a "
                           "bounding box {:.3g} x {:.3g} x {:.3g} m), as when the same "
                           "surface is stored twice, back to back",
                           m.volume, m.size().x(), m.size().y(), m.size().z()));
  return m;
}

MeshHull convexHullOf(const MeshData& mesh) {
  geometry::ConvexPolyhedron hull;
  try {
    hull = geometry::ConvexPolyhedron::fromPoints(mesh.vertices, kHullRel);
  } catch (const Error& e) {
    fail(mesh.path, fmt::format("its convex hull cannot be built: {}", e.what()));
  }
  MeshHull out;
  out.vertices = hull.vertices();
  const geometry::MassProperties mp = geometry::massProperties(hull);
  out.hullVolume = mp.volume;
  out.centroid = mp.centroid;
  out.meshVolume = std::abs(mesh.volume);
  const double ratio = out.hullVolume / out.meshVolume;
  if (!(out.meshVolume > 0.0)) {
    out.warnings.push_back(fmt::format("{}: the mesh encloses no volume (it is not a closed "
                                       "surface), so whether it is convex is unknown; using "
                                       "its convex hull", mesh.path));
  } else if (ratio > 1.0 + kConvexRel) {
    // Two decimals say how far from convex; a barely non-convex mesh needs more.
    const std::string r =
        ratio >= 1.005 ? fmt::format("{:.2f}", ratio) : fmt::format("{:.5f}", ratio);
    out.warnings.push_back(fmt::format("{}: not convex; using its convex hull, whose volume is "
                                       "{}x the mesh's", mesh.path, r));
  } else if (ratio < 1.0 - kConvexRel) {
    out.warnings.push_back(fmt::format(
        "{}: the mesh encloses {:.3g}x the volume of its own convex hull, which a single "
        "surface cannot; it probably holds overlapping or repeated shells. Using the hull",
        mesh.path, 1.0 / ratio));
  }
  if (mesh.parts > 1)
    out.warnings.push_back(fmt::format("{}: has {} separate parts; the particle is the convex "
                                       "hull around all of them", mesh.path, mesh.parts));
  if (out.vertices.size() > kManyHullVertices)
    out.warnings.push_back(fmt::format("{}: its convex hull has {} vertices; contact "
                                       "detection slows with the vertex count, so consider "
                                       "simplifying the mesh to a few hundred",
                                       mesh.path, out.vertices.size()));
  return out;
}

}  // namespace cdem::io
