#include "cdem/contact/force_law.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cdem {

double dampingRatioFromRestitution(double e) {
  if (e <= 0) return 1.0;  // the limit of the formula: critical damping
  if (e >= 1) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

double stiffnessFromCollisionTime(double tc, double mEff, double e) {
  const double l = e > 0 ? std::log(e) : 0.0;
  // For e = 0 (beta = 1) there is no finite damped period; use the undamped one.
  return mEff * (M_PI * M_PI + (e > 0 ? l * l : 0.0)) / (tc * tc);
}

double collisionTime(double kn, double mEff, double beta) {
  if (beta >= 1) return std::numeric_limits<double>::infinity();
  return M_PI / (std::sqrt(kn / mEff) * std::sqrt(1 - beta * beta));
}

double dashpotFraction(double overlap, double vn, double dt) {
  const double speed = std::abs(vn) * dt;
  if (!(speed > 0)) return overlap > 0 ? 1.0 : 0.0;
  return std::clamp(0.5 + overlap / speed, 0.0, 1.0);
}

Vec3 contactForce(const ContactLaw& law, const ContactGeometry& g, const ContactKinematics& k,
                  double dt, Vec3& xi) {
  const Vec3& n = g.normal;
  const Vec3& v = k.relativeVelocity;
  const double vn = n.dot(v);  // > 0 when separating
  const Vec3 vt = v - vn * n;
  const double gammaN = 2.0 * law.beta * std::sqrt(k.reducedMass * law.kn);
  const double springDepth = g.springDepth >= 0 ? g.springDepth : g.overlap;
  const double fn =
      law.kn * std::max(springDepth, 0.0) - dashpotFraction(g.overlap, vn, dt) * gammaN * vn;
  if (g.overlap <= 0) {
    xi = Vec3::Zero();
    return fn * n;
  }

  // Rotate the spring into the new tangent plane, keeping its length.
  const double len = xi.norm();
  if (len > 0) {
    xi -= n.dot(xi) * n;
    const double projected = xi.norm();
    xi = projected > 0 ? Vec3(xi * (len / projected)) : Vec3(Vec3::Zero());
  }
  xi += vt * dt;
  const double gammaT = law.tangentialDampingRatio * gammaN;
  Vec3 ft = -law.kt * xi - gammaT * vt;
  const double limit = law.mu * std::max(fn, 0.0);
  const double ftNorm = ft.norm();
  if (ftNorm > limit) {
    ft *= ftNorm > 0 ? limit / ftNorm : 0.0;
    xi = law.kt > 0 ? Vec3(-(ft + gammaT * vt) / law.kt) : Vec3(Vec3::Zero());
  }
  return fn * n + ft;
}

Vec3 rockingTorque(const ContactLaw& law, const ContactGeometry& g, double reducedMass,
                   const Vec3& relativeOmega) {
  if (g.overlap <= 0) return Vec3::Zero();
  const double gammaN = 2.0 * law.beta * std::sqrt(reducedMass * law.kn);
  return -gammaN * (g.rocking * relativeOmega);
}

}  // namespace cdem
