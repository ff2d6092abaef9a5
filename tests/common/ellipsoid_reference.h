#pragma once
// Reference geometry shared by the test suites.
#include "cdem/common.h"

namespace cdem::reference {

/// Closest point to local q on the solid ellipsoid with semi-axes a (q itself when inside):
/// y_i = a_i^2 q_i / (a_i^2 + t), t >= 0 the root of sum (a_i q_i / (a_i^2 + t))^2 = 1, a
/// decreasing convex function of t, so Newton from t = 0 rises monotonically to the root.
inline Vec3 closestOnEllipsoid(const Vec3& a, const Vec3& q) {
  double inside = 0;
  for (int i = 0; i < 3; ++i) inside += q[i] * q[i] / (a[i] * a[i]);
  if (inside <= 1) return q;
  double t = 0;
  for (int it = 0; it < 200; ++it) {
    double v = -1, dv = 0;
    for (int i = 0; i < 3; ++i) {
      const double e = a[i] * q[i] / (a[i] * a[i] + t);
      v += e * e;
      dv -= 2 * e * e / (a[i] * a[i] + t);
    }
    if (v <= 0) break;
    const double next = t - v / dv;
    if (!(next > t)) break;
    t = next;
  }
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = a[i] * a[i] * q[i] / (a[i] * a[i] + t);
  return y;
}

}  // namespace cdem::reference
