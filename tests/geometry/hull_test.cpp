// Convex hull construction: topology, merged faces, tolerances and error paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>

#include "cdem/geometry/convex_polyhedron.h"

#include "support/helpers.h"

namespace cdem::geometry {
namespace {

using namespace cdem::test;

// Structural invariants every hull must satisfy: faces are planar, strictly convex and
// counter-clockwise about their outward unit normal; the edge table matches the face loops
// (faceLeft runs a -> b); V - E + F = 2; each vertex has at least three faces.
void expectValidPolyhedron(const ConvexPolyhedron& p, double tol) {
  const auto& vs = p.vertices();
  const auto& fs = p.faces();
  std::map<std::pair<int, int>, int> directed;
  std::vector<int> degree(vs.size(), 0);
  for (int f = 0; f < static_cast<int>(fs.size()); ++f) {
    const Face& face = fs[f];
    const std::size_t k = face.vertices.size();
    ASSERT_GE(k, 3u);
    EXPECT_NEAR(face.normal.norm(), 1.0, 1e-12);
    for (std::size_t i = 0; i < k; ++i) {
      const Vec3& a = vs[face.vertices[i]];
      const Vec3& b = vs[face.vertices[(i + 1) % k]];
      const Vec3& c = vs[face.vertices[(i + 2) % k]];
      EXPECT_NEAR(face.normal.dot(a), face.offset, tol) << "face " << f << " not planar";
      // Strictly convex, counter-clockwise turn seen from outside.
      EXPECT_GT((b - a).cross(c - b).dot(face.normal), 0.0) << "face " << f;
      directed[{face.vertices[i], face.vertices[(i + 1) % k]}] = f;
      ++degree[face.vertices[i]];
    }
    // Every vertex lies on or below every face plane.
    for (const Vec3& v : vs) EXPECT_LE(face.normal.dot(v) - face.offset, tol);
  }
  for (int d : degree) EXPECT_GE(d, 3);
  EXPECT_EQ(directed.size(), 2 * p.edges().size());
  for (const auto& e : p.edges()) {
    EXPECT_LT(e.a, e.b);
    ASSERT_TRUE(directed.count({e.a, e.b}));
    ASSERT_TRUE(directed.count({e.b, e.a}));
    EXPECT_EQ(directed[std::make_pair(e.a, e.b)], e.faceLeft);
    EXPECT_EQ(directed[std::make_pair(e.b, e.a)], e.faceRight);
  }
  EXPECT_EQ(static_cast<long>(vs.size()) - static_cast<long>(p.edges().size()) +
                static_cast<long>(fs.size()),
            2);
}

TEST(Hull, CubeWithInteriorDuplicateAndEdgePoints) {
  std::vector<Vec3> pts = cubeCorners(0.0, 1.0);
  pts.emplace_back(0.5, 0.5, 0.5);          // centre
  pts.emplace_back(0.0, 0.0, 0.0);          // exact duplicate
  pts.emplace_back(1.0, 1.0, 1.0 + 1e-13);  // near duplicate, inside the weld tolerance
  for (int axis = 0; axis < 3; ++axis)      // the 12 edge midpoints and 6 face centres
    for (double a : {0.0, 1.0})
      for (double b : {0.0, 1.0}) {
        Vec3 m;
        m[axis] = 0.5;
        m[(axis + 1) % 3] = a;
        m[(axis + 2) % 3] = b;
        pts.push_back(m);
        Vec3 c = Vec3::Constant(0.5);
        c[axis] = a;
        pts.push_back(c);
      }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int i = 0; i < 40; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  std::shuffle(pts.begin(), pts.end(), rng);

  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(pts);
  EXPECT_EQ(h.vertices().size(), 8u);
  EXPECT_EQ(h.faces().size(), 6u);
  EXPECT_EQ(h.edges().size(), 12u);
  for (const Face& f : h.faces()) {
    EXPECT_EQ(f.vertices.size(), 4u);
    // Axis-aligned unit normal, offset 0 (min faces) or 1 (max faces).
    EXPECT_NEAR(f.normal.cwiseAbs().maxCoeff(), 1.0, 1e-15);
    const double o = f.normal.sum() > 0.0 ? 1.0 : 0.0;
    EXPECT_NEAR(f.offset, o, 1e-15);
  }
  for (const Vec3& v : h.vertices())
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(v[k] == 0.0 || std::abs(v[k] - 1.0) < 1e-12);
  expectValidPolyhedron(h, 1e-12);
  EXPECT_NEAR(h.surfaceArea(), 6.0, 1e-14);
  // M = sum of length * exterior angle / 2 = 12 * (pi/2) / 2.
  EXPECT_NEAR(h.meanCurvatureIntegral(), 3.0 * kPi, 1e-13);
}

TEST(Hull, GridPointsGiveTheCube) {
  // 125 points with massive exact coplanarity and collinearity.
  std::vector<Vec3> pts;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) pts.emplace_back(0.25 * i, 0.25 * j, 0.25 * k);
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(pts);
  EXPECT_EQ(h.vertices().size(), 8u);
  EXPECT_EQ(h.faces().size(), 6u);
  expectValidPolyhedron(h, 1e-12);
}

TEST(Hull, RotatedCubeMergesNearlyCoplanarTriangles) {
  // After a generic rotation the four corners of a face are coplanar only to rounding.
  const Mat3 rot = Quat(Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, -0.5).normalized())).matrix();
  std::vector<Vec3> pts;
  for (const Vec3& c : cubeCorners(-0.5, 0.5)) pts.push_back(rot * c + Vec3(3.0, -2.0, 1.0));
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(pts);
  EXPECT_EQ(h.vertices().size(), 8u);
  EXPECT_EQ(h.faces().size(), 6u);
  expectValidPolyhedron(h, 1e-12);
}

TEST(Hull, OctahedronHasDegreeFourVertices) {
  const std::vector<Vec3> pts{Vec3(1, 0, 0),  Vec3(-1, 0, 0), Vec3(0, 1, 0),
                              Vec3(0, -1, 0), Vec3(0, 0, 1),  Vec3(0, 0, -1)};
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(pts);
  EXPECT_EQ(h.vertices().size(), 6u);
  EXPECT_EQ(h.faces().size(), 8u);
  EXPECT_EQ(h.edges().size(), 12u);
  expectValidPolyhedron(h, 1e-14);
  for (int v = 0; v < 6; ++v) EXPECT_EQ(h.facesAround(v).size(), 4u);
}

TEST(Hull, RandomPointsEulerAndContainment) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 400; ++i) pts.emplace_back(2.0 * g(rng), g(rng), 0.5 * g(rng));
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(pts);
  double extent = 0.0;
  for (const Vec3& a : pts) extent = std::max(extent, a.norm());
  const double tol = 1e-9 * 2.0 * extent;
  expectValidPolyhedron(h, tol);
  for (const Face& f : h.faces())
    for (const Vec3& q : pts) EXPECT_LE(f.normal.dot(q) - f.offset, tol);
  // Vertices are input points, in input order.
  std::size_t next = 0;
  for (const Vec3& v : h.vertices()) {
    while (next < pts.size() && pts[next] != v) ++next;
    ASSERT_LT(next, pts.size()) << "vertex not an input point or out of order";
  }
  // facesAround is counter-clockwise seen from outside: consecutive normals turn positively
  // about the vertex's mean normal.
  for (int v = 0; v < static_cast<int>(h.vertices().size()); ++v) {
    const std::vector<int> around = h.facesAround(v);
    Vec3 mean = Vec3::Zero();
    for (int f : around) mean += h.faces()[f].normal;
    for (std::size_t i = 0; i < around.size(); ++i)
      EXPECT_GT(h.faces()[around[i]]
                    .normal.cross(h.faces()[around[(i + 1) % around.size()]].normal)
                    .dot(mean),
                0.0);
  }
}

TEST(Hull, PointsOnASphereAreAllExtreme) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 600; ++i) pts.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(pts);
  EXPECT_EQ(h.vertices().size(), pts.size());
  // Generic points: every face is a triangle, so F = 2V - 4 and E = 3V - 6.
  EXPECT_EQ(h.faces().size(), 2 * pts.size() - 4);
  EXPECT_EQ(h.edges().size(), 3 * pts.size() - 6);
  expectValidPolyhedron(h, 1e-9);
}

TEST(Hull, IsDeterministicAndOrderIndependentInShape) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 100; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const ConvexPolyhedron a = ConvexPolyhedron::fromPoints(pts);
  const ConvexPolyhedron b = ConvexPolyhedron::fromPoints(pts);
  ASSERT_EQ(a.vertices().size(), b.vertices().size());
  ASSERT_EQ(a.faces().size(), b.faces().size());
  for (std::size_t i = 0; i < a.vertices().size(); ++i) EXPECT_EQ(a.vertices()[i], b.vertices()[i]);
  for (std::size_t f = 0; f < a.faces().size(); ++f)
    EXPECT_EQ(a.faces()[f].vertices, b.faces()[f].vertices);
  // A permutation of the input gives the same vertex set.
  std::vector<Vec3> shuffled = pts;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const ConvexPolyhedron c = ConvexPolyhedron::fromPoints(shuffled);
  auto key = [](const Vec3& v) { return std::array<double, 3>{v.x(), v.y(), v.z()}; };
  std::set<std::array<double, 3>> sa, sc;
  for (const Vec3& v : a.vertices()) sa.insert(key(v));
  for (const Vec3& v : c.vertices()) sc.insert(key(v));
  EXPECT_EQ(sa, sc);
  EXPECT_EQ(a.faces().size(), c.faces().size());
}

TEST(Hull, ThinButValidTetrahedron) {
  // Height 1e-6 of the extent: well above the 1e-9 relative tolerance.
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(
      {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.3, 0.3, 1e-6)});
  EXPECT_EQ(h.vertices().size(), 4u);
  EXPECT_EQ(h.faces().size(), 4u);
  expectValidPolyhedron(h, 1e-15);
}

TEST(Hull, SupportIndexAndTransform) {
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(cubeCorners(0.0, 1.0));
  EXPECT_EQ(h.support(Vec3(1.0, 1.0, 1.0)), Vec3(1.0, 1.0, 1.0));
  EXPECT_EQ(h.support(Vec3(-1.0, -2.0, -3.0)), Vec3(0.0, 0.0, 0.0));
  // Ties go to the lowest index.
  const int tie = h.supportIndex(Vec3(1.0, 0.0, 0.0));
  for (int i = 0; i < tie; ++i) EXPECT_LT(h.vertices()[i].x(), 1.0);
  EXPECT_NEAR(h.boundingRadius(Vec3::Constant(0.5)), 0.5 * std::sqrt(3.0), 1e-15);

  const Mat3 rot = Quat(Eigen::AngleAxisd(1.1, Vec3(0.3, -1.0, 0.2).normalized())).matrix();
  const Vec3 shift(1.0, 2.0, 3.0);
  const ConvexPolyhedron t = h.transformed(rot, shift);
  expectValidPolyhedron(t, 1e-12);
  for (std::size_t f = 0; f < h.faces().size(); ++f) {
    EXPECT_LT((t.faces()[f].normal - rot * h.faces()[f].normal).norm(), 1e-15);
    EXPECT_NEAR(t.faces()[f].offset, h.faces()[f].offset + t.faces()[f].normal.dot(shift), 1e-12);
  }
  // A mirror keeps faces counter-clockwise from outside.
  const ConvexPolyhedron m = h.transformed(Vec3(-1.0, 1.0, 1.0).asDiagonal(), Vec3::Zero());
  expectValidPolyhedron(m, 1e-12);
}

TEST(Hull, DegenerateInputsThrow) {
  expectThrowsWith(
      [] {
        ConvexPolyhedron::fromPoints({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)});
      },
      "fewer than 4 non-coplanar points");
  expectThrowsWith(
      [] {
        ConvexPolyhedron::fromPoints(
            {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0)});
      },
      "fewer than 4 non-coplanar points");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expectThrowsWith(
      [&] {
        ConvexPolyhedron::fromPoints(
            {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, nan, 0), Vec3(0, 0, 1)});
      },
      "NaN or Inf in vertex 2");
  expectThrowsWith(
      [&] {
        ConvexPolyhedron::fromPoints(
            {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(inf, 0, 1)});
      },
      "NaN or Inf in vertex 3");
  std::vector<Vec3> line, plane;
  for (int i = 0; i < 10; ++i) {
    line.emplace_back(i, 2.0 * i, -1.0 * i);
    plane.emplace_back(i % 3, i / 3, 1e-12 * (i % 2));  // flat to 1e-12 of a 4-unit extent
  }
  expectThrowsWith([&] { ConvexPolyhedron::fromPoints(line); }, "collinear");
  expectThrowsWith([&] { ConvexPolyhedron::fromPoints(plane); }, "coplanar");
  expectThrowsWith([] { ConvexPolyhedron::fromPoints(cubeCorners(0, 1), 0.0); }, "tolerance");
}

// The climb over the edges against its brute-force twin, the scan of every vertex: the same
// index (the lowest of a flat top) for random directions on hulls of 30 to 400 points on a
// sphere, and for the exact axes of a 40-sided prism, whose caps and sides are flat tops.
int scannedSupport(const ConvexPolyhedron& h, const Vec3& d) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(h.vertices().size()); ++i)
    if (h.vertices()[static_cast<std::size_t>(i)].dot(d) > h.vertices()[static_cast<std::size_t>(best)].dot(d)) best = i;
  return best;
}

TEST(Hull, ClimbFindsTheScansSupportVertex) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g;
  auto randomUnit = [&] { return Vec3(g(rng), g(rng), g(rng)).normalized(); };
  for (int n : {30, 76, 400}) {
    std::vector<Vec3> points;
    for (int i = 0; i < n; ++i) points.push_back(randomUnit());
    const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(points);
    std::uniform_int_distribution<int> vertex(0, static_cast<int>(h.vertices().size()) - 1);
    for (int k = 0; k < 2000; ++k) {
      const Vec3 d = randomUnit();
      const int scanned = scannedSupport(h, d);
      ASSERT_EQ(h.supportIndex(d), scanned) << n << " points";  // 400: beyond the scan, a climb
      ASSERT_EQ(h.supportIndexFrom(d, vertex(rng)), scanned) << n << " points";
      ASSERT_EQ(h.supportIndexFrom(d, scanned), scanned) << n << " points";
    }
  }
  ASSERT_GT(400u, ConvexPolyhedron::kScannedVertices);
  std::vector<Vec3> prism;
  for (int i = 0; i < 40; ++i) {
    const double a = 2 * 3.141592653589793 * i / 40;
    for (double z : {-0.5, 0.5}) prism.emplace_back(std::cos(a), std::sin(a), z);
  }
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(prism);
  ASSERT_EQ(h.vertices().size(), 80u);
  for (const Vec3& d : {Vec3(Vec3::UnitZ()), Vec3(-Vec3::UnitZ()), Vec3(Vec3::UnitX()), Vec3(-Vec3::UnitY())})
    for (int start : {0, 17, 79}) EXPECT_EQ(h.supportIndexFrom(d, start), scannedSupport(h, d)) << d.transpose();
}

// The hulls the fast paths serve: sand-like (76 points on a sphere), an elongated grain, a
// thin plate, a 40-sided prism (flat tops) and a cube (few vertices, the scans themselves).
std::vector<ConvexPolyhedron> testHulls() {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> g;
  std::vector<ConvexPolyhedron> hulls;
  std::vector<Vec3> round, long_, plate, prism;
  for (int i = 0; i < 76; ++i) round.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  for (int i = 0; i < 60; ++i) long_.push_back(Vec3(g(rng), g(rng), g(rng)).normalized().cwiseProduct(Vec3(3, 1, 0.8)));
  for (int i = 0; i < 50; ++i) plate.push_back(Vec3(g(rng), g(rng), g(rng)).normalized().cwiseProduct(Vec3(1, 1, 0.1)));
  for (int i = 0; i < 40; ++i) {
    const double a = 2 * kPi * i / 40;
    for (double z : {-0.5, 0.5}) prism.emplace_back(std::cos(a), std::sin(a), z);
  }
  for (const auto* points : {&round, &long_, &plate, &prism}) hulls.push_back(ConvexPolyhedron::fromPoints(*points));
  hulls.push_back(ConvexPolyhedron::fromPoints(cubeCorners(-1, 1)));
  return hulls;
}

// Directions at random and within small angles of each face normal, where faces are found.
std::vector<Vec3> testDirections(const ConvexPolyhedron& h, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> angle(0.0, 0.1);
  std::vector<Vec3> ds;
  for (int k = 0; k < 500; ++k) ds.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  for (const Face& f : h.faces()) {
    ds.push_back(f.normal);
    for (int k = 0; k < 8; ++k) {
      const Vec3 side = f.normal.cross(Vec3(g(rng), g(rng), g(rng))).normalized();
      const double a = angle(rng);
      ds.push_back((std::cos(a) * f.normal + std::sin(a) * side).normalized());
    }
  }
  return ds;
}

// alignedFaceAt searches only the faces near the support vertex's cone: the same face as
// the scan of every face, for feature angles within its bound and beyond (where it scans).
TEST(Hull, AlignedFaceAtTheSupportVertexIsTheScansFace) {
  std::mt19937_64 rng(3);
  long faces = 0, total = 0;
  for (const ConvexPolyhedron& h : testHulls())
    for (const Vec3& d : testDirections(h, rng)) {
      const int top = h.supportIndex(d);
      for (double a : {0.001, 0.01, 0.03, ConvexPolyhedron::kNearFaceAngle, 0.08}) {
        const int scanned = h.alignedFace(d, std::cos(a));
        ASSERT_EQ(h.alignedFaceAt(d, std::cos(a), top), scanned) << h.vertices().size() << " vertices, angle " << a;
        faces += scanned >= 0;
        ++total;
      }
    }
  // Not vacuous: about half the trials end on a face.
  EXPECT_GT(faces, total / 4);
  EXPECT_LT(faces, total);
}

// The walk over the edges finds every vertex at or above the floor, as a scan does.
TEST(Hull, VerticesAboveAreTheScansVertices) {
  std::mt19937_64 rng(4);
  for (const ConvexPolyhedron& h : testHulls())
    for (const Vec3& d : testDirections(h, rng)) {
      const int top = h.supportIndex(d);
      const double high = h.vertices()[static_cast<std::size_t>(top)].dot(d);
      for (double below : {0.0, 1e-9, 1e-3, 0.1, 0.6}) {
        std::vector<int> scanned;
        for (int v = 0; v < static_cast<int>(h.vertices().size()); ++v)
          if (h.vertices()[static_cast<std::size_t>(v)].dot(d) >= high - below) scanned.push_back(v);
        int found[256];
        const int n = h.verticesAbove(d, top, high - below, found, 256);
        ASSERT_GE(n, 1);
        EXPECT_EQ(std::vector<int>(found, found + n), scanned) << h.vertices().size() << " vertices, " << below;
        if (n > 1) {
          EXPECT_EQ(h.verticesAbove(d, top, high - below, found, n - 1), -1);
        }
      }
    }
}

// edgesAt lists what a scan of every edge for the vertex would, in the same order.
TEST(Hull, EdgesAtAVertexAreTheScansEdges) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  std::vector<Vec3> points;
  for (int i = 0; i < 60; ++i) points.push_back(Vec3(g(rng), g(rng), g(rng)).normalized());
  const ConvexPolyhedron h = ConvexPolyhedron::fromPoints(points);
  std::size_t total = 0;
  for (int v = 0; v < static_cast<int>(h.vertices().size()); ++v) {
    std::vector<int> scanned, listed;
    for (int k = 0; k < static_cast<int>(h.edges().size()); ++k)
      if (h.edges()[static_cast<std::size_t>(k)].a == v || h.edges()[static_cast<std::size_t>(k)].b == v) scanned.push_back(k);
    for (int k : h.edgesAt(v)) listed.push_back(k);
    EXPECT_EQ(listed, scanned) << "vertex " << v;
    total += listed.size();
  }
  EXPECT_EQ(total, 2 * h.edges().size());
}

}  // namespace
}  // namespace cdem::geometry
