#include "cdem/geometry/exact_orient.h"

#include <cmath>
#include <limits>
#include <vector>

namespace cdem::geometry::detail {
namespace {

// ---------------------------------------------------------------------------------------
// Exact orientation predicate.
//
// The triangle hull below decides visibility with the exact sign of
//   orient(a, b, c, d) = ((b - a) x (c - a)) . (d - a).
// With exact signs the incremental hull is always a valid convex polytope (every visible
// region is a topological disc and no degenerate triangle is ever created), whatever the
// coplanarity of the input; tolerances are applied only afterwards, when coplanar triangles
// are merged into faces. Exact signs come from floating-point expansions (J. R. Shewchuk,
// "Adaptive precision floating-point arithmetic and fast robust geometric predicates",
// Discrete Comput. Geom. 18, 1997): a number is held as a sum of doubles with
// non-overlapping bit ranges, kept in increasing order of magnitude. The exact path runs
// only when a forward error bound cannot certify the plain double result.

using Expansion = std::vector<double>;

// x + y == a + b exactly (Knuth's branch-free two-sum, round-to-nearest).
void twoSum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bVirtual = x - a;
  const double aVirtual = x - bVirtual;
  y = (a - aVirtual) + (b - bVirtual);
}

// x + y == a * b exactly; the fused multiply-add gives the rounding error of the product.
void twoProduct(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

// e + b for a non-overlapping expansion e sorted by increasing magnitude; the result has
// the same properties (zero components are dropped, which preserves them).
Expansion grow(const Expansion& e, double b) {
  Expansion h;
  h.reserve(e.size() + 1);
  double q = b;
  for (double ei : e) {
    double x = 0.0, y = 0.0;
    twoSum(q, ei, x, y);
    if (y != 0.0) h.push_back(y);
    q = x;
  }
  if (q != 0.0) h.push_back(q);
  return h;
}

Expansion add(const Expansion& e, const Expansion& f) {
  Expansion h = e;
  for (double fi : f) h = grow(h, fi);
  return h;
}

Expansion negate(Expansion e) {
  for (double& x : e) x = -x;
  return e;
}

// e * b, with the same invariants as grow().
Expansion scale(const Expansion& e, double b) {
  Expansion h;
  if (e.empty() || b == 0.0) return h;
  h.reserve(2 * e.size());
  double q = 0.0, low = 0.0;
  twoProduct(e[0], b, q, low);
  if (low != 0.0) h.push_back(low);
  for (std::size_t i = 1; i < e.size(); ++i) {
    double big = 0.0, small = 0.0;
    twoProduct(e[i], b, big, small);
    double s = 0.0, y = 0.0;
    twoSum(q, small, s, y);
    if (y != 0.0) h.push_back(y);
    twoSum(big, s, q, y);
    if (y != 0.0) h.push_back(y);
  }
  if (q != 0.0) h.push_back(q);
  return h;
}

Expansion multiply(const Expansion& e, const Expansion& f) {
  Expansion h;
  for (double fi : f) h = add(h, scale(e, fi));
  return h;
}

Expansion difference(double a, double b) {
  double x = 0.0, y = 0.0;
  twoSum(a, -b, x, y);
  Expansion e;
  if (y != 0.0) e.push_back(y);
  if (x != 0.0) e.push_back(x);
  return e;
}

// For a non-overlapping expansion the largest component exceeds the sum of all the others
// in magnitude, so it alone fixes the sign.
int sign(const Expansion& e) {
  double best = 0.0;
  for (double x : e)
    if (std::abs(x) > std::abs(best)) best = x;
  return (best > 0.0) - (best < 0.0);
}

int orientExact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Expansion ux = difference(b.x(), a.x()), uy = difference(b.y(), a.y()),
                  uz = difference(b.z(), a.z());
  const Expansion vx = difference(c.x(), a.x()), vy = difference(c.y(), a.y()),
                  vz = difference(c.z(), a.z());
  const Expansion wx = difference(d.x(), a.x()), wy = difference(d.y(), a.y()),
                  wz = difference(d.z(), a.z());
  const Expansion cx = add(multiply(vy, wz), negate(multiply(vz, wy)));
  const Expansion cy = add(multiply(vz, wx), negate(multiply(vx, wz)));
  const Expansion cz = add(multiply(vx, wy), negate(multiply(vy, wx)));
  return sign(add(add(multiply(ux, cx), multiply(uy, cy)), multiply(uz, cz)));
}

}  // namespace

// Sign of orient(a, b, c, d): > 0 when d lies on the side the normal (b-a) x (c-a) points to.
int orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = c - a, w = d - a;
  const double det = u.x() * (v.y() * w.z() - v.z() * w.y()) +
                     u.y() * (v.z() * w.x() - v.x() * w.z()) +
                     u.z() * (v.x() * w.y() - v.y() * w.x());
  const double permanent = std::abs(u.x()) * (std::abs(v.y() * w.z()) + std::abs(v.z() * w.y())) +
                           std::abs(u.y()) * (std::abs(v.z() * w.x()) + std::abs(v.x() * w.z())) +
                           std::abs(u.z()) * (std::abs(v.x() * w.y()) + std::abs(v.y() * w.x()));
  // Three rounded differences, two products and three sums per term: the rounding error is
  // below about 8 units of 2^-53 times the permanent; 16 leaves a safety factor of two.
  const double bound = 16.0 * std::numeric_limits<double>::epsilon() * 0.5 * permanent;
  if (det > bound) return 1;
  if (det < -bound) return -1;
  return orientExact(a, b, c, d);
}

}  // namespace cdem::geometry::detail
