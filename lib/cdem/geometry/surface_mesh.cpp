#include "cdem/geometry/surface_mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>

namespace cdem::geometry {
namespace {

// Fan triangulation of every (strictly convex, counter-clockwise) face.
TriangleMesh triangulate(const ConvexPolyhedron& poly) {
  TriangleMesh mesh;
  mesh.points = poly.vertices();
  for (const Face& f : poly.faces())
    for (std::size_t k = 1; k + 1 < f.vertices.size(); ++k)
      mesh.triangles.push_back({f.vertices[0], f.vertices[k], f.vertices[k + 1]});
  return mesh;
}

// Unit vector a fraction t of the way along the great-circle arc from unit a to unit b.
Vec3 slerp(const Vec3& a, const Vec3& b, double t) {
  const double theta = std::atan2(a.cross(b).norm(), a.dot(b));
  if (theta < 1e-12) return a;
  return ((std::sin((1.0 - t) * theta) * a + std::sin(t * theta) * b) / std::sin(theta))
      .normalized();
}

}  // namespace

TriangleMesh sphereMesh(double radius, int subdivisions) {
  if (!std::isfinite(radius) || !(radius > 0.0))
    throw Error("sphere mesh: radius must be finite and > 0, got " + formatNumber(radius));
  if (subdivisions < 0 || subdivisions > 7)
    throw Error("sphere mesh: subdivisions must be in 0..7, got " + std::to_string(subdivisions));
  // Icosahedron: the cyclic permutations of (0, +-1, +-phi); its hull gives the 20 triangles
  // already oriented counter-clockwise from outside.
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  std::vector<Vec3> ico;
  for (double s1 : {-1.0, 1.0})
    for (double s2 : {-phi, phi}) {
      ico.emplace_back(0.0, s1, s2);
      ico.emplace_back(s1, s2, 0.0);
      ico.emplace_back(s2, 0.0, s1);
    }
  TriangleMesh mesh = triangulate(ConvexPolyhedron::fromPoints(ico));
  for (Vec3& p : mesh.points) p.normalize();
  // Loop-style 1-to-4 split with the new midpoints pushed onto the sphere.
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      mesh.points.push_back((mesh.points[a] + mesh.points[b]).normalized());
      const int id = static_cast<int>(mesh.points.size()) - 1;
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(4 * mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    mesh.triangles.swap(next);
  }
  for (Vec3& p : mesh.points) p *= radius;
  return mesh;
}

namespace {

// Built directly on the topology of the core, so the surface is closed and consistently
// oriented by construction and costs O(output). All points lie on the rounded surface:
//  - each face, offset by r along its normal (points v + r n_f);
//  - each edge a-b, a strip of quads between the arcs a + r u_k and b + r u_k, where u_k
//    runs from the left face's normal to the right face's in m = arcSegments steps;
//  - each vertex, a cap on the sphere of radius r: the normal polygon (the normals of the
//    faces around the vertex, counter-clockwise) is split into triangles about its mean
//    direction, and each is refined into an m x m triangular grid whose outer row is the
//    edge arc and whose sides are shared with the neighbouring triangles.
class RoundedMesh {
 public:
  RoundedMesh(const ConvexPolyhedron& core, double r, int m)
      : vs_(core.vertices()), faces_(core.faces()), edges_(core.edges()), core_(core), r_(r), m_(m) {}

  TriangleMesh build() {
    offsetFaces();
    edgeStrips();
    for (int v = 0; v < static_cast<int>(vs_.size()); ++v) vertexCap(v);
    return std::move(mesh_);
  }

 private:
  int addPoint(const Vec3& x) {
    mesh_.points.push_back(x);
    return static_cast<int>(mesh_.points.size()) - 1;
  }

  // Offset faces. facePoint_[f][i] is the point of face f at its i-th vertex.
  void offsetFaces() {
    facePoint_.resize(faces_.size());
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      for (int v : faces_[f].vertices) facePoint_[f].push_back(addPoint(vs_[v] + r_ * faces_[f].normal));
      for (std::size_t k = 1; k + 1 < faces_[f].vertices.size(); ++k)
        mesh_.triangles.push_back({facePoint_[f][0], facePoint_[f][k], facePoint_[f][k + 1]});
    }
  }

  int pointOf(int f, int v) const {
    const std::vector<int>& loop = faces_[f].vertices;
    const auto i = std::find(loop.begin(), loop.end(), v) - loop.begin();
    return facePoint_[f][static_cast<std::size_t>(i)];
  }

  // Edge strips. arc_[e][end][k] is the point at vertex a (end 0) or b (end 1) in direction
  // u_k, k = 0..m, the ends being the face points.
  void edgeStrips() {
    arc_.resize(edges_.size());
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      const auto& ed = edges_[e];
      edgeIndex_[{ed.a, ed.b}] = static_cast<int>(e);
      const Vec3& n1 = faces_[ed.faceLeft].normal;
      const Vec3& n2 = faces_[ed.faceRight].normal;
      for (int end = 0; end < 2; ++end) {
        const int v = end == 0 ? ed.a : ed.b;
        std::vector<int>& line = arc_[e][end];
        line.push_back(pointOf(ed.faceLeft, v));
        for (int k = 1; k < m_; ++k) line.push_back(addPoint(vs_[v] + r_ * slerp(n1, n2, static_cast<double>(k) / m_)));
        line.push_back(pointOf(ed.faceRight, v));
      }
      // The left face runs a -> b along its offset edge, so the strip next to it runs b -> a.
      const std::vector<int>& A = arc_[e][0];
      const std::vector<int>& B = arc_[e][1];
      for (int k = 0; k < m_; ++k) {
        mesh_.triangles.push_back({A[k], A[k + 1], B[k + 1]});
        mesh_.triangles.push_back({A[k], B[k + 1], B[k]});
      }
    }
  }

  // The cap of vertex v: spoke[i][j], level j = 0..m from the apex towards the normal of
  // face around[i], and a grid between each two consecutive spokes.
  void vertexCap(int v) {
    const std::vector<int> around = core_.facesAround(v);
    const std::size_t d = around.size();
    Vec3 centre = Vec3::Zero();
    for (int f : around) centre += faces_[f].normal;
    centre.normalize();
    const int apex = addPoint(vs_[v] + r_ * centre);
    std::vector<std::vector<int>> spoke(d);
    for (std::size_t i = 0; i < d; ++i) {
      const Vec3& n = faces_[around[i]].normal;
      spoke[i].push_back(apex);
      for (int j = 1; j < m_; ++j) spoke[i].push_back(addPoint(capPoint(v, centre, m_ - j, j, n, 0.0, n)));
      spoke[i].push_back(pointOf(around[i], v));
    }
    for (std::size_t i = 0; i < d; ++i) capSector(v, centre, around[i], around[(i + 1) % d], spoke[i], spoke[(i + 1) % d]);
  }

  Vec3 capPoint(int v, const Vec3& centre, double wc, double wa, const Vec3& a, double wb, const Vec3& b) const {
    return vs_[v] + r_ * (wc * centre + wa * a + wb * b).normalized();
  }

  // The triangular grid of the cap between the spokes of faces fa and fb, consecutive
  // around v; its outer row is the arc of their shared edge.
  void capSector(int v, const Vec3& centre, int fa, int fb, const std::vector<int>& spokeA,
                 const std::vector<int>& spokeB) {
    const Vec3& na = faces_[fa].normal;
    const Vec3& nb = faces_[fb].normal;
    // Consecutive faces share the edge v-w, w being fa's vertex before v.
    const std::vector<int>& loop = faces_[fa].vertices;
    const std::size_t at = static_cast<std::size_t>(std::find(loop.begin(), loop.end(), v) - loop.begin());
    const int w = loop[(at + loop.size() - 1) % loop.size()];
    const int e = edgeIndex_.at({std::min(v, w), std::max(v, w)});
    const std::vector<int>& line = arc_[e][edges_[e].a == v ? 0 : 1];
    const bool forward = edges_[e].faceLeft == fa;  // the arc runs from na to nb
    // grid[j][s], s = 0..j: s = 0 on spoke a, s = j on spoke b, row m on the arc.
    std::vector<std::vector<int>> grid(m_ + 1);
    for (int j = 0; j <= m_; ++j)
      for (int s = 0; s <= j; ++s) {
        int id = -1;
        if (s == 0) {
          id = spokeA[j];
        } else if (s == j) {
          id = spokeB[j];
        } else if (j == m_) {
          id = line[forward ? s : m_ - s];
        } else {
          id = addPoint(capPoint(v, centre, m_ - j, j - s, na, s, nb));
        }
        grid[j].push_back(id);
      }
    for (int j = 0; j < m_; ++j)
      for (int s = 0; s <= j; ++s) {
        mesh_.triangles.push_back({grid[j][s], grid[j + 1][s], grid[j + 1][s + 1]});
        if (s < j) mesh_.triangles.push_back({grid[j][s], grid[j + 1][s + 1], grid[j][s + 1]});
      }
  }

  const std::vector<Vec3>& vs_;
  const std::vector<Face>& faces_;
  const std::vector<ConvexPolyhedron::Edge>& edges_;
  const ConvexPolyhedron& core_;
  const double r_;
  const int m_;
  TriangleMesh mesh_;
  std::vector<std::vector<int>> facePoint_;
  std::vector<std::array<std::vector<int>, 2>> arc_;
  std::map<std::pair<int, int>, int> edgeIndex_;
};

}  // namespace

TriangleMesh roundedPolyhedronMesh(const ConvexPolyhedron& core, double r, int arcSegments) {
  if (!std::isfinite(r) || r < 0.0)
    throw Error("rounded mesh: rounding radius must be finite and >= 0, got " + formatNumber(r));
  if (arcSegments < 1 || arcSegments > 64)
    throw Error("rounded mesh: arcSegments must be in 1..64, got " + std::to_string(arcSegments));
  if (core.faces().empty()) throw Error("rounded mesh: empty core polyhedron");
  if (r == 0.0) return triangulate(core);
  return RoundedMesh(core, r, arcSegments).build();
}

TriangleMesh roundedEllipsoidMesh(const Vec3& a, double r, int subdivisions) {
  if (!a.allFinite() || !(a.minCoeff() > 0.0))
    throw Error("ellipsoid mesh: semi-axes must be finite and > 0, got (" + formatNumber(a.x()) + ", " +
                formatNumber(a.y()) + ", " + formatNumber(a.z()) + ")");
  if (!std::isfinite(r) || r < 0.0)
    throw Error("ellipsoid mesh: rounding radius must be finite and >= 0, got " + formatNumber(r));
  TriangleMesh mesh = sphereMesh(1.0, subdivisions);
  // The icosphere's point w goes to the core point y = A w (A = diag(a)), whose outward normal
  // is A^-1 w normalised, then out by r along it. Both maps are orientation-preserving
  // bijections onto the surfaces, so the triangles stay counter-clockwise. The affine map
  // spaces the points like the sphere's over the core (its inscribed polyhedron keeps the
  // icosphere's volume fraction, 99.6% at 3 subdivisions); the support map of the icosphere
  // would crowd them into the tips of a needle and leave its sides coarse.
  for (Vec3& w : mesh.points) w = a.cwiseProduct(w) + r * w.cwiseQuotient(a).normalized();
  return mesh;
}

TriangleMesh roundedCylinderMesh(double coreRadius, double coreHalfLength, double r, int segments,
                                 int arcSegments) {
  if (!std::isfinite(coreRadius) || !(coreRadius > 0.0) || !std::isfinite(coreHalfLength) ||
      !(coreHalfLength > 0.0))
    throw Error("cylinder mesh: core radius and half-length must be finite and > 0, got " +
                formatNumber(coreRadius) + " and " + formatNumber(coreHalfLength));
  if (!std::isfinite(r) || r < 0.0)
    throw Error("cylinder mesh: rounding radius must be finite and >= 0, got " + formatNumber(r));
  if (segments < 3 || segments > 1024)
    throw Error("cylinder mesh: segments must be in 3..1024, got " + std::to_string(segments));
  if (arcSegments < 1 || arcSegments > 64)
    throw Error("cylinder mesh: arcSegments must be in 1..64, got " + std::to_string(arcSegments));
  const double a = coreRadius, h = coreHalfLength;
  const double pi = 3.14159265358979323846;
  // The profile (rho, z) from the top cap's rim down to the bottom cap's rim: the top rim's
  // quarter circle about (a, h), then the bottom one's about (a, -h); the straight side joins
  // them. Without rounding each rim is a single corner. The ends of each arc are set exactly,
  // so that the caps are flat and the side is straight to the last bit.
  std::vector<std::pair<double, double>> profile;
  const int m = r > 0.0 ? arcSegments : 0;
  auto arc = [&](double zCentre, double t0, double t1) {
    for (int k = 0; k <= m; ++k) {
      const double t = m > 0 ? t0 + (t1 - t0) * k / m : t0;
      profile.emplace_back(a + r * std::cos(t), zCentre + r * std::sin(t));
    }
  };
  arc(h, 0.5 * pi, 0.0);    // top rim: from the cap's edge (a, h + r) to the side (a + r, h)
  arc(-h, 0.0, -0.5 * pi);  // bottom rim: from the side (a + r, -h) to the cap's edge
  if (m > 0) {
    profile[0] = {a, h + r};
    profile[static_cast<std::size_t>(m)] = {a + r, h};
    profile[static_cast<std::size_t>(m + 1)] = {a + r, -h};
    profile.back() = {a, -h - r};
  }
  TriangleMesh mesh;
  const int top = 0;
  mesh.points.emplace_back(0.0, 0.0, h + r);
  std::vector<double> c(static_cast<std::size_t>(segments)), s(c.size());
  for (int j = 0; j < segments; ++j) {
    c[static_cast<std::size_t>(j)] = std::cos(2.0 * pi * j / segments);
    s[static_cast<std::size_t>(j)] = std::sin(2.0 * pi * j / segments);
  }
  // ring(i, j): the point of profile entry i at azimuth j (counter-clockwise seen from +z).
  const int rings = static_cast<int>(profile.size());
  for (const auto& [rho, z] : profile)
    for (int j = 0; j < segments; ++j)
      mesh.points.emplace_back(rho * c[static_cast<std::size_t>(j)],
                               rho * s[static_cast<std::size_t>(j)], z);
  const int bottom = static_cast<int>(mesh.points.size());
  mesh.points.emplace_back(0.0, 0.0, -h - r);
  auto ring = [segments](int i, int j) { return 1 + i * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.push_back({top, ring(0, j), ring(0, j + 1)});
    for (int i = 0; i + 1 < rings; ++i) {
      // Ring i lies above ring i + 1: this order makes the normal point away from the axis.
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
    mesh.triangles.push_back({bottom, ring(rings - 1, j + 1), ring(rings - 1, j)});
  }
  return mesh;
}

}  // namespace cdem::geometry
