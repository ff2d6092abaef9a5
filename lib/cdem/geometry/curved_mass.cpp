#include "cdem/geometry/curved_mass.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <sstream>
#include <string>
#include <vector>

namespace cdem::geometry {
namespace {

void checkRounding(const char* what, double r) {
  if (!std::isfinite(r) || r < 0.0)
    throw Error(std::string(what) + ": rounding radius must be finite and >= 0 (m), got " + formatNumber(r));
}

// P_n(x) and P_n'(x) by the three-term recurrence (j P_j = (2j-1) x P_{j-1} - (j-1) P_{j-2}).
std::pair<double, double> legendre(int n, double x) {
  double p = 1.0, pPrev = 0.0;
  for (int j = 1; j <= n; ++j) {
    const double pNext = ((2.0 * j - 1.0) * x * p - (j - 1.0) * pPrev) / j;
    pPrev = p;
    p = pNext;
  }
  return {p, n * (x * p - pPrev) / (x * x - 1.0)};
}

// Gauss-Legendre nodes and weights on [0, 1]: Newton on the Legendre polynomial from the
// Tricomi estimate of each root, the polynomial and its derivative from the three-term recurrence.
void gaussLegendreUnit(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.assign(static_cast<std::size_t>(n), 0.0);
  weights.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      const auto [p, slope] = legendre(n, x);
      dp = slope;
      const double step = p / dp;
      x -= step;
      if (std::abs(step) <= 1e-16) break;
    }
    // Recompute the derivative at the converged root for the weight.
    dp = legendre(n, x).second;
    const double w = 2.0 / ((1.0 - x * x) * dp * dp);
    // Map [-1, 1] to [0, 1]; roots come in pairs +-x.
    const auto lo = static_cast<std::size_t>(i), hi = static_cast<std::size_t>(n - 1 - i);
    nodes[lo] = 0.5 * (1.0 - x);
    nodes[hi] = 0.5 * (1.0 + x);
    weights[lo] = weights[hi] = 0.5 * w;
  }
}

// Volume and the three integrals of x_k^2 over the rounded ellipsoid, by the product rule of
// order n: over the sphere of directions u, int rho^3 / 3 and int u_k^2 rho^5 / 5. The
// directions are taken as u = A w / |A w| for w on the unit sphere (A = diag(a)), whose solid
// angle element is dOmega_u = a b c / |A w|^3 dOmega_w: the radial projection of the core
// ellipsoid. In w the integrands are smooth on the scale of the rounding relative to the
// smallest semi-axis instead of the scale of the aspect ratio (a flat ellipsoid's rim, seen
// from the centre, subtends an angle of order c / a), and without rounding they are
// polynomials of degree 2 that the rule integrates exactly. w: Gauss-Legendre in its
// component along the shortest semi-axis times the midpoint rule in azimuth (spectrally
// accurate for a smooth function even about both ends of [0, pi/2]), on one octant: the body
// is symmetric in the coordinate planes.
std::array<double, 4> ellipsoidIntegrals(const Vec3& a, double r, int n, int pole) {
  std::vector<double> z, wz;
  gaussLegendreUnit(n, z, wz);
  const int e1 = (pole + 1) % 3, e2 = (pole + 2) % 3;
  const double dphi = 0.5 * kPi / n;
  const double abc = a.prod();
  std::array<double, 4> sum{0.0, 0.0, 0.0, 0.0};
  std::vector<double> cosPhi(static_cast<std::size_t>(n)), sinPhi(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    cosPhi[static_cast<std::size_t>(j)] = std::cos((j + 0.5) * dphi);
    sinPhi[static_cast<std::size_t>(j)] = std::sin((j + 0.5) * dphi);
  }
  for (std::size_t i = 0; i < z.size(); ++i) {
    const double s = std::sqrt(std::max(0.0, 1.0 - z[i] * z[i]));
    std::array<double, 4> row{0.0, 0.0, 0.0, 0.0};
    for (std::size_t j = 0; j < cosPhi.size(); ++j) {
      Vec3 w;
      w[pole] = z[i];
      w[e1] = s * cosPhi[j];
      w[e2] = s * sinPhi[j];
      const Vec3 aw = a.cwiseProduct(w);
      const double len = aw.norm();
      const Vec3 u = aw / len;
      const double jacobian = abc / (len * len * len);
      const double rho = roundedEllipsoidRadius(a, r, u);
      const double rho3 = rho * rho * rho, rho5 = rho3 * rho * rho;
      row[0] += jacobian * rho3 / 3.0;
      for (int k = 0; k < 3; ++k)
        row[static_cast<std::size_t>(k + 1)] += jacobian * u[k] * u[k] * rho5 / 5.0;
    }
    for (std::size_t k = 0; k < 4; ++k) sum[k] += wz[i] * row[k];
  }
  for (double& v : sum) v *= 8.0 * dphi;  // eight octants
  return sum;
}

}  // namespace

double roundedEllipsoidRadius(const Vec3& a, double r, const Vec3& u) {
  // The boundary point x = t u lies at distance r from its closest core point y, and x - y is
  // along the core's outward normal at y: x_i = y_i (a_i^2 + lambda) / a_i^2 for some lambda >= 0.
  // With w_i = u_i^2 / (a_i^2 + lambda)^2, S0 = sum w_i and S2 = sum w_i a_i^2, y on the core
  // reads t^2 S2 = 1 and |x - y| = r reads D(lambda) = lambda sqrt(S0 / S2) = r. D increases
  // from 0 (each lambda gives one point of the ray) and S0 / S2 lies in [1/a_max^2, 1/a_min^2],
  // so the root lies in [r a_min, r a_max]: Newton kept inside that bracket.
  auto sums = [&](double lambda, double& s0, double& s2, double& ds0, double& ds2) {
    s0 = s2 = ds0 = ds2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double q = a[i] * a[i] + lambda;
      const double w = u[i] * u[i] / (q * q);
      s0 += w;
      s2 += w * a[i] * a[i];
      ds0 -= 2.0 * w / q;
      ds2 -= 2.0 * w * a[i] * a[i] / q;
    }
  };
  double lambda = 0.0;
  if (r > 0.0) {
    double lo = r * a.minCoeff(), hi = r * a.maxCoeff();
    // Start from the normal at the core's own radial point: lambda = r / |grad|, grad = y / a^2.
    double q2 = 0.0, q4 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double t = u[i] * u[i] / (a[i] * a[i]);
      q2 += t;
      q4 += t / (a[i] * a[i]);
    }
    lambda = std::clamp(r * std::sqrt(q2 / q4), lo, hi);
    for (int it = 0; it < 60 && hi > lo; ++it) {
      double s0, s2, ds0, ds2;
      sums(lambda, s0, s2, ds0, ds2);
      const double ratio = std::sqrt(s0 / s2);
      const double f = lambda * ratio - r;
      if (f == 0.0) break;
      (f > 0.0 ? hi : lo) = lambda;
      const double df = ratio + lambda * 0.5 / ratio * (ds0 * s2 - s0 * ds2) / (s2 * s2);
      double next = lambda - f / df;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool done = std::abs(next - lambda) <= 1e-15 * lambda;
      lambda = next;
      if (done) break;
    }
  }
  double s0, s2, ds0, ds2;
  sums(lambda, s0, s2, ds0, ds2);
  return 1.0 / std::sqrt(s2);
}

MassProperties roundedEllipsoidMassProperties(const Vec3& a, double r, double* relativeChange) {
  if (!a.allFinite() || !(a.minCoeff() > 0.0))
    throw Error("rounded ellipsoid: core semi-axes must be finite and > 0 (m), got (" + formatNumber(a.x()) +
                ", " + formatNumber(a.y()) + ", " + formatNumber(a.z()) + ")");
  checkRounding("rounded ellipsoid", r);
  int pole = 0;
  a.minCoeff(&pole);
  std::array<double, 4> prev = ellipsoidIntegrals(a, r, 16, pole);
  double change = 1.0;
  for (int n = 32; n <= 1024; n *= 2) {
    const std::array<double, 4> next = ellipsoidIntegrals(a, r, n, pole);
    change = 0.0;
    for (std::size_t k = 0; k < 4; ++k)
      change = std::max(change, std::abs(next[k] - prev[k]) / next[k]);
    prev = next;
    if (change < 1e-10) break;
  }
  if (!(change < 1e-10))
    throw Error("rounded ellipsoid with core semi-axes (" + formatNumber(a.x()) + ", " + formatNumber(a.y()) + ", " +
                formatNumber(a.z()) + ") m and rounding " + formatNumber(r) +
                " m: the volume quadrature did not converge (too slender for its rounding; use a"
                " larger rounding or a smaller aspect ratio)");
  if (relativeChange) *relativeChange = change;
  MassProperties mp;
  mp.volume = prev[0];
  const double xx = prev[1], yy = prev[2], zz = prev[3];
  mp.inertia = Vec3(yy + zz, xx + zz, xx + yy).asDiagonal();
  return mp;
}

MassProperties roundedCylinderMassProperties(double a, double h, double r) {
  if (!std::isfinite(a) || !(a > 0.0) || !std::isfinite(h) || !(h > 0.0))
    throw Error("rounded cylinder: core radius and half-length must be finite and > 0 (m), got " +
                formatNumber(a) + " and " + formatNumber(h));
  checkRounding("rounded cylinder", r);
  const double pi = kPi;
  const double R = a + r;
  // Each part: volume V, J = int (x^2 + y^2) dV and K = int z^2 dV.
  // The cylinder of radius R over |z| <= h (the core and its side shell).
  double V = 2.0 * pi * R * R * h;
  double J = pi * R * R * R * R * h;
  double K = 2.0 * pi * R * R * h * h * h / 3.0;
  // Two end discs of radius a over h <= |z| <= h + r.
  const double hr = h + r;
  V += 2.0 * pi * a * a * r;
  J += pi * a * a * a * a * r;
  K += 2.0 * pi * a * a * (hr * hr * hr - h * h * h) / 3.0;
  // Two rims: the quarter disc Q = {s, w >= 0, s^2 + w^2 <= r^2} at rho = a + s, |z| = h + w,
  // revolved (dV = 2 pi rho dA). Moments of Q: int 1 = pi r^2 / 4, int s = int w = r^3 / 3,
  // int s^2 = int w^2 = pi r^4 / 16, int s w = r^4 / 8, int s^3 = 2 r^5 / 15, int s w^2 = r^5 / 15.
  const double r2 = r * r, r3 = r2 * r, r4 = r3 * r, r5 = r4 * r;
  const double q0 = pi * r2 / 4.0, q1 = r3 / 3.0, q2 = pi * r4 / 16.0, qsw = r4 / 8.0,
               q3 = 2.0 * r5 / 15.0, qsww = r5 / 15.0;
  // V: 2 pi int (a + s); J: 2 pi int (a + s)^3; K: 2 pi int (a + s)(h + w)^2.
  const double rimV = 2.0 * pi * (a * q0 + q1);
  const double rimJ = 2.0 * pi * (a * a * a * q0 + 3.0 * a * a * q1 + 3.0 * a * q2 + q3);
  const double rimK =
      2.0 * pi * (a * (h * h * q0 + 2.0 * h * q1 + q2) + (h * h * q1 + 2.0 * h * qsw + qsww));
  V += 2.0 * rimV;
  J += 2.0 * rimJ;
  K += 2.0 * rimK;
  MassProperties mp;
  mp.volume = V;
  // int x^2 = int y^2 = J / 2 by symmetry about the axis.
  mp.inertia = Vec3(0.5 * J + K, 0.5 * J + K, J).asDiagonal();
  return mp;
}

}  // namespace cdem::geometry
