#include "cdem/collision/coherent_axis.h"

#include <cmath>

namespace cdem::collision {

CoherentHull::CoherentHull(const geometry::ConvexPolyhedron& core) {
  const std::vector<Vec3>& v = core.vertices();
  rimStart_.push_back(0);
  for (const geometry::Face& f : core.faces()) {
    const std::size_t n = f.vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = v[static_cast<std::size_t>(f.vertices[i])];
      const Vec3& q = v[static_cast<std::size_t>(f.vertices[(i + 1) % n])];
      // Counter-clockwise seen from outside: the face lies to the left of p -> q.
      const Vec3 m = f.normal.cross(q - p).normalized();
      rimNormal_.push_back(m);
      rimOffset_.push_back(m.dot(p));
    }
    rimStart_.push_back(static_cast<int>(rimNormal_.size()));
  }
}

bool CoherentHull::insideFace(int face, const Vec3& local, double tol) const {
  const auto f = static_cast<std::size_t>(face);
  for (int k = rimStart_[f]; k < rimStart_[f + 1]; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (rimNormal_[i].dot(local) < rimOffset_[i] - tol) return false;
  }
  return true;
}

namespace {

// The largest of d . v over the core's vertices (body frame), climbing from vertex `start`:
// one vertex's neighbours when it is the top.
double supportValueFrom(const geometry::ConvexPolyhedron& core, const Vec3& d, int start) {
  return d.dot(core.vertices()[static_cast<std::size_t>(core.supportIndexFrom(d, start))]);
}

// Face `face` of one body against a vertex of the other: along the face's outward normal m,
// the gap from the face's plane to the other body's lowest vertex, which must stand over the
// face. Sets the gap and both points (on the face, on the vertex). `vertex` is where the
// search for that vertex starts (-1: anywhere), and becomes the vertex found.
bool checkFace(const Pose& owner, const CoherentHull& hull, int face, const Pose& other, double tol,
               std::int32_t& vertex, double& gap, Vec3& m, Vec3& onFace, Vec3& onVertex) {
  const geometry::Face& f = owner.shape->core.faces()[static_cast<std::size_t>(face)];
  m = owner.orientation * f.normal;
  const double high = m.dot(owner.position) + f.offset;  // the face's plane, along m
  const Vec3 d = other.orientation.conjugate() * (-m);
  const geometry::ConvexPolyhedron& core = other.shape->core;
  const std::vector<Vec3>& verts = core.vertices();
  const int topIndex = vertex >= 0 && static_cast<std::size_t>(vertex) < verts.size()
                           ? core.supportIndexFrom(d, vertex)
                           : core.supportIndex(d);
  vertex = topIndex;
  const double top = d.dot(verts[static_cast<std::size_t>(topIndex)]);
  gap = (m.dot(other.position) - top) - high;
  if (!(gap > tol)) return false;  // touching or overlapping cores: not this check's case
  // Every vertex on the other's support plane (a whole face for parallel faces), lowest
  // index first: the first whose foot lies on the face certifies the distance.
  auto certifies = [&](int k) {
    onVertex = other.position + other.orientation * verts[static_cast<std::size_t>(k)];
    onFace = onVertex - gap * m;
    return hull.insideFace(face, owner.orientation.conjugate() * (onFace - owner.position), tol);
  };
  constexpr int kPlane = 64;
  int onPlane[kPlane];
  const int n = verts.size() > geometry::ConvexPolyhedron::kScannedFromVertices
                    ? core.verticesAbove(d, topIndex, top - tol, onPlane, kPlane)
                    : -1;  // a few vertices: the scan below is cheaper
  if (n >= 0) {
    for (int i = 0; i < n; ++i)
      if (certifies(onPlane[i])) return true;
    return false;
  }
  for (std::size_t k = 0; k < verts.size(); ++k)
    if (d.dot(verts[k]) >= top - tol && certifies(static_cast<int>(k))) return true;
  return false;
}

bool checkFaceOfA(const Pose& a, const CoherentHull& ha, const Pose& b, int face, double tol,
                  std::int32_t& vertexB, CoreDistance& out) {
  double gap;
  Vec3 m, pA, pB;
  if (!checkFace(a, ha, face, b, tol, vertexB, gap, m, pA, pB)) return false;
  out = CoreDistance{gap, m, pA, pB};
  return true;
}

bool checkFaceOfB(const Pose& a, const Pose& b, const CoherentHull& hb, int face, double tol,
                  std::int32_t& vertexA, CoreDistance& out) {
  double gap;
  Vec3 m, pB, pA;
  if (!checkFace(b, hb, face, a, tol, vertexA, gap, m, pB, pA)) return false;
  out = CoreDistance{gap, -m, pA, pB};
  return true;
}

// Edge `ea` of A across edge `eb` of B.
bool checkEdges(const Pose& a, const Pose& b, int ea, int eb, double tol, CoreDistance& out) {
  const geometry::ConvexPolyhedron& coreA = a.shape->core;
  const geometry::ConvexPolyhedron& coreB = b.shape->core;
  const auto& edgeA = coreA.edges()[static_cast<std::size_t>(ea)];
  const auto& edgeB = coreB.edges()[static_cast<std::size_t>(eb)];
  const std::vector<Vec3>& va = coreA.vertices();
  const std::vector<Vec3>& vb = coreB.vertices();
  const Vec3 a0 = a.position + a.orientation * va[static_cast<std::size_t>(edgeA.a)];
  const Vec3 a1 = a.position + a.orientation * va[static_cast<std::size_t>(edgeA.b)];
  const Vec3 b0 = b.position + b.orientation * vb[static_cast<std::size_t>(edgeB.a)];
  const Vec3 b1 = b.position + b.orientation * vb[static_cast<std::size_t>(edgeB.b)];
  const Vec3 u = a1 - a0, v = b1 - b0;
  Vec3 n = u.cross(v);
  const double uu = u.squaredNorm(), vv = v.squaredNorm(), uv = u.dot(v);
  // Nearly parallel edges make the axis ill-conditioned; a face check covers them.
  if (!(n.squaredNorm() > 1e-12 * uu * vv)) return false;
  n.normalize();
  const Vec3 w = b0 - a0;
  if (n.dot(w) < 0) n = -n;
  const double gap = n.dot(w);
  if (!(gap > tol)) return false;
  // The lines' closest points, which must lie within both edges.
  const double den = uu * vv - uv * uv;
  const double s = (vv * u.dot(w) - uv * v.dot(w)) / den;
  const double t = (uv * u.dot(w) - uu * v.dot(w)) / den;
  if (s < 0 || s > 1 || t < 0 || t > 1) return false;
  // The edges must be the support features along n: no vertex of A beyond a0's plane, none
  // of B below b0's.
  if (supportValueFrom(coreA, a.orientation.conjugate() * n, edgeA.a) > n.dot(a0 - a.position) + tol) return false;
  if (supportValueFrom(coreB, b.orientation.conjugate() * (-n), edgeB.a) > -n.dot(b0 - b.position) + tol)
    return false;
  out = CoreDistance{gap, n, a0 + s * u, b0 + t * v};
  return true;
}

// The edges of a body's core at its support vertex along world direction n, as indices into
// core.edges(), at most kMaxEdgesAtVertex: a closest edge ends there.
constexpr int kMaxEdgesAtVertex = 16;
int edgesAtSupport(const Pose& p, const Vec3& n, int (&out)[kMaxEdgesAtVertex]) {
  const geometry::ConvexPolyhedron& core = p.shape->core;
  const int top = core.supportIndex(p.orientation.conjugate() * n);
  int count = 0;
  for (int k : core.edgesAt(top)) {
    if (count == kMaxEdgesAtVertex) break;
    out[count++] = k;
  }
  return count;
}

// Proposals need the answer's normal only roughly: the check decides.
constexpr double kProposalCos = 0.999;

}  // namespace

bool checkKeptAxis(const Pose& a, const CoherentHull& ha, const Pose& b, const CoherentHull& hb,
                   KeptAxis& kept, double tol, CoreDistance& out) {
  switch (kept.kind) {
    case KeptAxisKind::None: return false;
    case KeptAxisKind::FaceA: return checkFaceOfA(a, ha, b, kept.a, tol, kept.b, out);
    case KeptAxisKind::FaceB: return checkFaceOfB(a, b, hb, kept.b, tol, kept.a, out);
    case KeptAxisKind::EdgeEdge: return checkEdges(a, b, kept.a, kept.b, tol, out);
  }
  return false;
}

KeptAxis findKeptAxis(const Pose& a, const CoherentHull& ha, const Pose& b, const CoherentHull& hb,
                      const Vec3& n, double tol, CoreDistance& out) {
  KeptAxis k;
  std::int32_t vertex = -1;
  const int faceB = b.shape->core.alignedFace(b.orientation.conjugate() * (-n), kProposalCos);
  if (faceB >= 0 && checkFaceOfB(a, b, hb, faceB, tol, vertex, out)) return {KeptAxisKind::FaceB, vertex, faceB};
  vertex = -1;
  const int faceA = a.shape->core.alignedFace(a.orientation.conjugate() * n, kProposalCos);
  if (faceA >= 0 && checkFaceOfA(a, ha, b, faceA, tol, vertex, out)) return {KeptAxisKind::FaceA, faceA, vertex};
  // GJK's normal is least sure between two edges (it can be off by 1e-3 where they are
  // nearly parallel): every edge at one support vertex against every edge at the other.
  int edgesA[kMaxEdgesAtVertex], edgesB[kMaxEdgesAtVertex];
  const int na = edgesAtSupport(a, n, edgesA), nb = edgesAtSupport(b, -n, edgesB);
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      if (checkEdges(a, b, edgesA[i], edgesB[j], tol, out)) return {KeptAxisKind::EdgeEdge, edgesA[i], edgesB[j]};
  return k;
}

}  // namespace cdem::collision
