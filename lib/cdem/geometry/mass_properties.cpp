#include "cdem/geometry/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace cdem::geometry {
namespace {

// Zeroth, first and second moments of a region about some reference point:
// m0 = int dV, m1 = int x dV, m2 = int x x^T dV.
struct Moments {
  double m0 = 0.0;
  Vec3 m1 = Vec3::Zero();
  Mat3 m2 = Mat3::Zero();
  Moments& operator+=(const Moments& o) {
    m0 += o.m0;
    m1 += o.m1;
    m2 += o.m2;
    return *this;
  }
};

Mat3 outer(const Vec3& a, const Vec3& b) { return a * b.transpose(); }
Mat3 symmetricOuter(const Vec3& a, const Vec3& b) { return a * b.transpose() + b * a.transpose(); }

MassProperties finish(const Moments& m, const Vec3& reference) {
  MassProperties out;
  out.volume = m.m0;
  const Vec3 g = m.m1 / m.m0;
  // Parallel-axis shift of the second moment to the centroid, then I = tr(C) 1 - C.
  const Mat3 c = m.m2 - m.m0 * outer(g, g);
  Mat3 inertia = c.trace() * Mat3::Identity() - c;
  out.inertia = 0.5 * (inertia + inertia.transpose());
  out.centroid = reference + g;
  return out;
}

Vec3 vertexMean(const ConvexPolyhedron& p) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : p.vertices()) mean += v;
  return mean / static_cast<double>(p.vertices().size());
}

// Solid polyhedron as signed tetrahedra (reference, a, b, c) over the fan triangles of every
// face (divergence theorem). For a tetrahedron with vertices v_1..v_4 and S = sum v_k:
// int x x^T dV = V/20 (sum v_k v_k^T + S S^T); here one vertex is the reference (zero).
Moments solidMoments(const ConvexPolyhedron& poly, const Vec3& ref) {
  Moments m;
  const auto& vs = poly.vertices();
  for (const Face& f : poly.faces()) {
    const Vec3 a = vs[f.vertices[0]] - ref;
    for (std::size_t k = 1; k + 1 < f.vertices.size(); ++k) {
      const Vec3 b = vs[f.vertices[k]] - ref;
      const Vec3 c = vs[f.vertices[k + 1]] - ref;
      const double volume = a.dot(b.cross(c)) / 6.0;
      const Vec3 s = a + b + c;
      m.m0 += volume;
      m.m1 += volume * s / 4.0;
      m.m2 += volume / 20.0 * (outer(a, a) + outer(b, b) + outer(c, c) + outer(s, s));
    }
  }
  return m;
}

// Face prism {x + t n : x in face, 0 <= t <= r}: with the planar moments A, F1 = int x dA,
// F2 = int x x^T dA (triangle: A/12 (sum v v^T + S S^T)) the prism integrals are
// r A,  r F1 + r^2/2 A n,  r F2 + r^2/2 (F1 n^T + n F1^T) + r^3/3 A n n^T.
Moments prismMoments(const ConvexPolyhedron& poly, const Face& f, double r, const Vec3& ref) {
  const auto& vs = poly.vertices();
  double area = 0.0;
  Vec3 f1 = Vec3::Zero();
  Mat3 f2 = Mat3::Zero();
  const Vec3 a = vs[f.vertices[0]] - ref;
  for (std::size_t k = 1; k + 1 < f.vertices.size(); ++k) {
    const Vec3 b = vs[f.vertices[k]] - ref;
    const Vec3 c = vs[f.vertices[k + 1]] - ref;
    const double t = 0.5 * (b - a).cross(c - a).norm();
    const Vec3 s = a + b + c;
    area += t;
    f1 += t * s / 3.0;
    f2 += t / 12.0 * (outer(a, a) + outer(b, b) + outer(c, c) + outer(s, s));
  }
  const Vec3& n = f.normal;
  Moments m;
  m.m0 = r * area;
  m.m1 = r * f1 + 0.5 * r * r * area * n;
  m.m2 = r * f2 + 0.5 * r * r * symmetricOuter(f1, n) + r * r * r / 3.0 * area * outer(n, n);
  return m;
}

// Edge wedge: x = a + s e + rho (cos(phi) p + sin(phi) q) for s in [0, l], rho in [0, r],
// phi in [0, theta], Jacobian rho; p, q span the plane normal to the edge, p and
// cos(theta) p + sin(theta) q being the two face normals. Integrating term by term:
//   int 1 = l theta r^2 / 2,
//   int x = theta r^2/2 (l a + l^2/2 e) + l W1,   W1 = r^3/3 (sin(theta) p + (1 - cos(theta)) q),
//   int x x^T = theta r^2/2 int_0^l c c^T ds + (c_l W1^T + W1 c_l^T) + l r^4/4 K,
// with c(s) = a + s e, c_l = int_0^l c ds and K = int (cos p + sin q)(cos p + sin q)^T dphi.
Moments wedgeMoments(const Vec3& a, const Vec3& b, const Vec3& n1, const Vec3& n2, double r) {
  Moments m;
  const double length = (b - a).norm();
  if (!(length > 0.0)) return m;
  const Vec3 e = (b - a) / length;
  const double theta = std::atan2(n1.cross(n2).norm(), n1.dot(n2));
  if (!(theta > 0.0)) return m;
  const Vec3& p = n1;
  Vec3 q = e.cross(p).normalized();
  if (q.dot(n2) < 0.0) q = -q;
  const double sinT = std::sin(theta);
  const double oneMinusCos = 2.0 * std::sin(0.5 * theta) * std::sin(0.5 * theta);
  const double sin2T = std::sin(2.0 * theta);
  const double icc = 0.5 * theta + 0.25 * sin2T;
  const double iss = 0.5 * theta - 0.25 * sin2T;
  const double ics = 0.5 * sinT * sinT;
  const double r2 = r * r, r3 = r2 * r, r4 = r3 * r;
  const Vec3 w1 = r3 / 3.0 * (sinT * p + oneMinusCos * q);
  const Mat3 k = icc * outer(p, p) + iss * outer(q, q) + ics * symmetricOuter(p, q);
  const Vec3 cl = length * a + 0.5 * length * length * e;
  const Mat3 cc = length * outer(a, a) + 0.5 * length * length * symmetricOuter(a, e) +
                  length * length * length / 3.0 * outer(e, e);
  m.m0 = 0.5 * length * theta * r2;
  m.m1 = 0.5 * theta * r2 * cl + length * w1;
  m.m2 = 0.5 * theta * r2 * cc + symmetricOuter(cl, w1) + 0.25 * length * r4 * k;
  return m;
}

// Integrals over the spherical polygon P bounded by great-circle arcs through the unit
// normals (counter-clockwise seen from outside the sphere). On the unit sphere the
// coordinate functions are eigenfunctions of the Laplace-Beltrami operator,
// Delta u_i = -2 u_i and Delta (u_i u_j - delta_ij / 3) = -6 (u_i u_j - delta_ij / 3),
// so Green's theorem turns the area integrals into arc integrals. On an arc from n_i to n_j
// of length theta the outward conormal is -m, m = n_i x n_j / |n_i x n_j|, and
// int_arc u ds = w = sin(theta) n_i + (1 - cos(theta)) (m x n_i). Hence
//   int_P u dA     = 1/2 sum theta m,
//   int_P u u^T dA = (area / 3) 1 + 1/6 sum (m w^T + w m^T).
struct ConeIntegrals {
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
};
ConeIntegrals coneIntegrals(const std::vector<Vec3>& normals, double area) {
  ConeIntegrals out;
  const std::size_t k = normals.size();
  Mat3 boundary = Mat3::Zero();
  for (std::size_t i = 0; i < k; ++i) {
    const Vec3& a = normals[i];
    const Vec3& b = normals[(i + 1) % k];
    const Vec3 c = a.cross(b);
    const double s = c.norm();
    if (!(s > 0.0)) continue;
    const double theta = std::atan2(s, a.dot(b));
    const Vec3 m = c / s;
    const Vec3 t = m.cross(a);
    const double oneMinusCos = 2.0 * std::sin(0.5 * theta) * std::sin(0.5 * theta);
    const Vec3 w = std::sin(theta) * a + oneMinusCos * t;
    out.first += 0.5 * theta * m;
    boundary += symmetricOuter(m, w);
  }
  out.second = area / 3.0 * Mat3::Identity() + boundary / 6.0;
  return out;
}

// Vertex sector {v + rho u : 0 <= rho <= r, u in the normal cone}: with the cone's solid
// angle Omega and the integrals U1, U2 above,
//   int 1 = Omega r^3/3,  int x = Omega r^3/3 v + r^4/4 U1,
//   int x x^T = Omega r^3/3 v v^T + r^4/4 (v U1^T + U1 v^T) + r^5/5 U2.
Moments sectorMoments(const Vec3& v, const std::vector<Vec3>& normals, double omega, double r) {
  const ConeIntegrals c = coneIntegrals(normals, omega);
  const double r3 = r * r * r, r4 = r3 * r, r5 = r4 * r;
  Moments m;
  m.m0 = omega * r3 / 3.0;
  m.m1 = m.m0 * v + 0.25 * r4 * c.first;
  m.m2 = m.m0 * outer(v, v) + 0.25 * r4 * symmetricOuter(v, c.first) + 0.2 * r5 * c.second;
  return m;
}

}  // namespace

MassProperties massProperties(const ConvexPolyhedron& polyhedron) {
  if (polyhedron.faces().empty()) throw Error("mass properties: empty polyhedron");
  const Vec3 ref = vertexMean(polyhedron);
  return finish(solidMoments(polyhedron, ref), ref);
}

MassProperties roundedMassProperties(const ConvexPolyhedron& core, double r) {
  if (!std::isfinite(r) || r < 0.0)
    throw Error("rounded mass properties: rounding radius must be finite and >= 0, got " + formatNumber(r));
  if (core.faces().empty()) throw Error("rounded mass properties: empty core polyhedron");
  const Vec3 ref = vertexMean(core);
  Moments total = solidMoments(core, ref);
  if (r == 0.0) return finish(total, ref);

  const auto& vs = core.vertices();
  const auto& faces = core.faces();
  for (const Face& f : faces) total += prismMoments(core, f, r, ref);
  for (const auto& e : core.edges())
    total += wedgeMoments(vs[e.a] - ref, vs[e.b] - ref, faces[e.faceLeft].normal,
                          faces[e.faceRight].normal, r);

  // The solid angle of each vertex's normal cone is the angle defect 2 pi - sum of face
  // angles (Gauss-Bonnet on the normal polygon, whose interior angles are pi minus the face
  // angles); the normals of the faces around the vertex, in order, are its corners.
  for (int v = 0; v < static_cast<int>(vs.size()); ++v) {
    const std::vector<int> around = core.facesAround(v);
    if (around.size() < 3) throw Error("rounded mass properties: vertex with fewer than 3 faces");
    double angleSum = 0.0;
    std::vector<Vec3> normals;
    Vec3 mean = Vec3::Zero();
    for (int fi : around) {
      const std::vector<int>& loop = faces[fi].vertices;
      const std::size_t k = loop.size();
      const std::size_t i =
          static_cast<std::size_t>(std::find(loop.begin(), loop.end(), v) - loop.begin());
      const Vec3 a = vs[loop[(i + k - 1) % k]] - vs[v];
      const Vec3 b = vs[loop[(i + 1) % k]] - vs[v];
      angleSum += std::atan2(a.cross(b).norm(), a.dot(b));
      normals.push_back(faces[fi].normal);
      mean += faces[fi].normal;
    }
    // facesAround() is counter-clockwise already; the turn test keeps the cone integrals
    // correctly oriented even so.
    double turn = 0.0;
    for (std::size_t i = 0; i < normals.size(); ++i)
      turn += normals[i].cross(normals[(i + 1) % normals.size()]).dot(mean);
    if (turn < 0.0) std::reverse(normals.begin(), normals.end());
    total += sectorMoments(vs[v] - ref, normals, 2.0 * kPi - angleSum, r);
  }
  return finish(total, ref);
}

MassProperties sphereMassProperties(double radius) {
  if (!std::isfinite(radius) || !(radius > 0.0))
    throw Error("sphere mass properties: radius must be finite and > 0, got " + formatNumber(radius));
  MassProperties out;
  out.volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  out.inertia = 0.4 * radius * radius * out.volume * Mat3::Identity();
  return out;
}

PrincipalFrame principalFrame(const Mat3& inertia) {
  if (!inertia.allFinite()) throw Error("principal frame: inertia tensor has NaN or Inf");
  const Mat3 sym = 0.5 * (inertia + inertia.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> solver(sym);
  if (solver.info() != Eigen::Success)
    throw Error("principal frame: eigen-decomposition did not converge");
  PrincipalFrame out;
  out.moments = solver.eigenvalues();
  Mat3 axes = solver.eigenvectors();

  // Within a (numerically) repeated eigenvalue any orthonormal basis is principal; choose
  // the one closest to the input axes so that, e.g., a cube or a square prism keeps its
  // orientation instead of inheriting rounding noise.
  const double scale = out.moments.cwiseAbs().maxCoeff();
  const double tol = 1e-10 * scale;
  int begin = 0;
  while (begin < 3) {
    int end = begin + 1;
    while (end < 3 && out.moments[end] - out.moments[end - 1] <= tol) ++end;
    const int size = end - begin;
    if (size > 1) {
      const Eigen::MatrixXd span = axes.middleCols(begin, size);
      const Mat3 projector = span * span.transpose();
      std::vector<Vec3> basis;
      std::vector<char> taken(3, 0);
      for (int slot = 0; slot < size; ++slot) {
        int bestAxis = -1;
        Vec3 bestVec = Vec3::Zero();
        double bestNorm = -1.0;
        for (int k = 0; k < 3; ++k) {
          if (taken[k]) continue;
          Vec3 c = projector.col(k);
          for (const Vec3& u : basis) c -= c.dot(u) * u;
          if (c.norm() > bestNorm + 1e-12) {
            bestNorm = c.norm();
            bestVec = c;
            bestAxis = k;
          }
        }
        taken[bestAxis] = 1;
        basis.push_back(bestVec.normalized());
      }
      for (int slot = 0; slot < size; ++slot) axes.col(begin + slot) = basis[slot];
    }
    begin = end;
  }

  // Signs: the largest component of the first two axes is positive (first such component on
  // ties); the third axis completes a right-handed frame.
  for (int c = 0; c < 2; ++c) {
    int big = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(axes(k, c)) > std::abs(axes(big, c)) + 1e-12) big = k;
    if (axes(big, c) < 0.0) axes.col(c) = -axes.col(c);
  }
  axes.col(2) = axes.col(0).cross(axes.col(1)).normalized();
  out.axes = axes;
  return out;
}

}  // namespace cdem::geometry
