#include "cdem/contact/force_law.h"

#include <algorithm>
#include <cmath>

namespace cdem {

double linearContactDuration(double beta) {
  // The clamped force, kn x + gamma_n x', ends when x = -2 beta x' / omega0; in units of
  // 1/omega0 that happens at the time below (x(0) = 0, x'(0) = 1).
  if (beta <= 0) return kPi;
  // acos and atanh rather than pi - 2 asin and a log of a ratio: they keep their digits near
  // critical damping, where tau -> 2 from both sides (tau = 2 - 2/3 (beta - 1) + ...).
  if (std::abs(beta - 1) < 1e-12) return 2.0;
  if (beta < 1) return 2 * std::acos(beta) / std::sqrt((1 - beta) * (1 + beta));
  const double q = std::sqrt((beta - 1) * (beta + 1));
  return 2 * std::atanh(q / beta) / q;
}

double restitutionFromDampingRatio(double beta) {
  // The speed at the end of the force is exp(-beta tau) for either regime (see the header).
  return std::exp(-beta * linearContactDuration(beta));
}

namespace {
// The damping parameter that gives restitution e, for a law whose restitution falls
// monotonically from 1 at zero damping (restitutionOf): bisection to relTol of it.
template <class F>
double dampingForRestitution(F restitutionOf, double e, double relTol) {
  const double target = std::clamp(e, kMinimumRestitution, 1.0);
  if (target >= 1) return 0.0;
  double lo = 0, hi = 1;
  while (restitutionOf(hi) > target) hi *= 2;
  while (hi - lo > relTol * hi) {
    const double mid = 0.5 * (lo + hi);
    (restitutionOf(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

double dampingRatioFromRestitution(double e) {
  return dampingForRestitution(restitutionFromDampingRatio, e, 1e-15);
}

double stiffnessFromCollisionTime(double tc, double mEff, double e) {
  const double tau = linearContactDuration(dampingRatioFromRestitution(e));
  return mEff * tau * tau / (tc * tc);
}

double collisionTime(double kn, double mEff, double beta) {
  return linearContactDuration(beta) * std::sqrt(mEff / kn);
}

namespace {
// Restitution of the dimensionless Hertz-Tsuji impact x'' = min(-x^1.5 - alpha x^0.25 x', 0),
// x(0) = 0, x'(0) = 1, the force clamped at zero as contactForce clamps it: the speed when x
// returns to 0 (the body coasts from where the force ends). Classical RK4; the step is small against
// the impact's duration (about 3.2), and the end is located by linear interpolation.
double tsujiRestitution(double alpha) {
  auto acc = [alpha](double x, double v) {
    const double xp = std::max(x, 0.0);
    return std::min(-xp * std::sqrt(xp) - alpha * std::sqrt(std::sqrt(xp)) * v, 0.0);
  };
  const double h = 2e-4;
  double x = 0, v = 1;
  for (int i = 0; i < 1000000; ++i) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (i > 0 && xn <= 0) {
      const double f = x / (x - xn);
      return -(v + f * (vn - v));
    }
    if (vn >= 0 && xn < x) return 0.0;  // came to rest inside: no rebound
    x = xn;
    v = vn;
  }
  return 0.0;
}
}  // namespace

double hertzDampingFromRestitution(double e) { return dampingForRestitution(tsujiRestitution, e, 1e-9); }

double hertzCollisionTime(double eStar, double rStar, double mEff, double v) {
  const double deltaMax = std::pow(15 * mEff * v * v / (16 * eStar * std::sqrt(rStar)), 0.4);
  return 2.9432 * deltaMax / v;
}

namespace {
// The depth the normal spring sees (see ContactGeometry::springDepth), >= 0.
double springDepthOf(double overlap, double springDepth) {
  return std::max(springDepth >= 0 ? springDepth : overlap, 0.0);
}
// Hertz's normal stiffness coefficient: F = k_h delta^(3/2).
double hertzCoefficient(const ContactLaw& law, const ContactKinematics& k) {
  return 4.0 / 3.0 * law.eStar * std::sqrt(k.effectiveRadius);
}
// The normal dashpot's coefficient gamma_n (N s/m) at spring depth d.
double normalDamping(const ContactLaw& law, const ContactKinematics& k, double d) {
  if (law.model == ContactModel::Linear) return 2.0 * law.beta * std::sqrt(k.reducedMass * law.kn);
  return law.alpha * std::sqrt(k.reducedMass * hertzCoefficient(law, k)) * std::sqrt(std::sqrt(d));
}
}  // namespace

double dashpotFraction(double overlap, double vn, double dt) {
  const double speed = std::abs(vn) * dt;
  if (!(speed > 0)) return overlap > 0 ? 1.0 : 0.0;
  return std::clamp(0.5 + overlap / speed, 0.0, 1.0);
}

double springShare(double overlap, double vn, double dt) {
  const double speed = std::abs(vn) * dt;
  if (!(overlap < 0.5 * speed)) return std::max(overlap, 0.0);
  if (overlap <= -0.5 * speed) return 0.0;
  const double inside = overlap + 0.5 * speed;
  return inside * inside / (2.0 * speed);
}

Vec3 contactForce(const ContactLaw& law, const Vec3& n, double overlap, double springDepth,
                  double springScale, const Vec3& springTilt, const ContactKinematics& k, double dt, Vec3& xi,
                  ContactEnergy* energy, double* spring) {
  const Vec3& v = k.relativeVelocity;
  const double vn = n.dot(v);  // > 0 when separating
  const Vec3 vt = v - vn * n;
  const double d = springDepthOf(overlap, springDepth);
  const double gammaN = normalDamping(law, k, d);
  double fn, kt, elastic;
  if (law.model == ContactModel::Linear) {
    const double depth = springDepth >= 0 ? d : springShare(overlap, vn, dt);
    elastic = springScale * law.kn * depth;
    fn = elastic - dashpotFraction(overlap, vn, dt) * gammaN * vn;
    kt = law.kt;
  } else {
    // Tsuji's damping vanishes with the overlap, so it needs no share of a step.
    elastic = overlap > 0 ? springScale * hertzCoefficient(law, k) * d * std::sqrt(d) : 0.0;
    fn = overlap > 0 ? elastic - gammaN * vn : 0.0;
    kt = 8.0 * law.gStar * std::sqrt(k.effectiveRadius * d);
  }
  // No attraction: the dashpot may not pull the bodies together while they part. Unclamped,
  // a contact that switches between an edge's mean depth and a corner's full depth from one
  // step to the next pumps energy in through the pull (docs/papers.md, tall tetrahedra).
  fn = std::max(fn, 0.0);
  // The spring along the crowned surfaces' normal, the dashpot along n; clamped, neither.
  const Vec3 normalForce = fn > 0 ? Vec3(fn * n + elastic * springTilt) : Vec3(Vec3::Zero());
  if (spring) *spring = fn > 0 ? elastic : 0.0;
  if (energy) {
    // The spring's potential at its depth; the dashpot and the clamp took what the normal
    // force's power falls short of the spring's.
    const double depth = std::max(overlap > 0 || springDepth >= 0 ? d : 0.0, 0.0);
    energy->normalElastic += law.model == ContactModel::Linear
                                 ? 0.5 * law.kn * depth * depth
                                 : 0.4 * hertzCoefficient(law, k) * depth * depth * std::sqrt(depth);
    energy->normalDashpot += (elastic * (vn + springTilt.dot(v)) - normalForce.dot(v)) * dt;
  }
  const double heldBefore = energy ? 0.5 * kt * xi.squaredNorm() : 0.0;
  if (overlap <= 0) {
    if (energy) energy->friction += heldBefore;  // the spring lets go as the bodies part
    xi = Vec3::Zero();
    return normalForce;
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
  Vec3 ft = -kt * xi - gammaT * vt;
  const double limit = law.mu * fn;
  // Squares compared, so that a sticking contact (most of a bed's) does not wait for the
  // square root: `perf` put a quarter of this function's time on that wait. limit >= 0, so
  // the test is the same but where the two roundings part, within an ulp of the limit.
  const double ft2 = ft.squaredNorm();
  const bool slides = ft2 > limit * limit;
  if (slides) {
    // The spring is left holding the force it transmits, the Coulomb limit (Cundall and
    // Strack): kept with the dashpot's share too, as it was, it stored energy that no force
    // on the bodies held (a grain landing with a sideways speed stretched it by gamma_t v_t /
    // kt at once), and the energy ledger showed friction that gave energy back.
    const double ftNorm = std::sqrt(ft2);
    ft *= ftNorm > 0 ? limit / ftNorm : 0.0;
    xi = kt > 0 ? Vec3(-ft / kt) : Vec3(Vec3::Zero());
  }
  if (energy) {
    // What the tangential force took from the bodies, less what its spring holds more now.
    const double held = 0.5 * kt * xi.squaredNorm();
    energy->tangentialElastic += held;
    (slides ? energy->friction : energy->tangentialDashpot) += -ft.dot(vt) * dt - (held - heldBefore);
  }
  return normalForce + ft;
}

Vec3 rockingTorque(const ContactLaw& law, const Mat3& rocking, double rockingRadius, double rockingInertia,
                   double normalForce, double overlap, double springDepth, const ContactKinematics& k,
                   const Vec3& relativeOmega, double maxCoefficient) {
  if (overlap <= 0) return Vec3::Zero();
  // K's eigenvalues are 0 (along n) and the two of its in-plane block, whose sum is tr K and
  // product the second invariant (tr(K)^2 - tr(K K)) / 2.
  const double tr = rocking.trace();
  if (!(tr > 0)) return Vec3::Zero();
  const double product = 0.5 * (tr * tr - (rocking * rocking).trace());
  const double largest = 0.5 * tr + std::sqrt(std::max(0.25 * tr * tr - product, 0.0));
  const double d = springDepthOf(overlap, springDepth);
  const double gammaN = normalDamping(law, k, d);
  double c;
  if (rockingRadius > 0) {
    const double kn = law.model == ContactModel::Linear ? law.kn : 1.5 * hertzCoefficient(law, k) * std::sqrt(d);
    const double zeta = kn > 0 && k.reducedMass > 0 ? gammaN / (2.0 * std::sqrt(k.reducedMass * kn)) : 0.0;
    c = std::min(2.0 * zeta * std::sqrt(std::max(normalForce, 0.0) * rockingRadius * rockingInertia),
                 maxCoefficient);
  } else {
    c = gammaN * largest;
  }
  return -(c / largest) * (rocking * relativeOmega);
}

Vec3 twistingTorque(const ContactLaw& law, const Vec3& n, double overlap, double springDepth,
                    double polarMoment, const ContactKinematics& k, const Vec3& omegaAMinusB,
                    double normalForce, double dt, double& spring, ContactEnergy* energy) {
  const double d = springDepthOf(overlap, springDepth);
  const double kt = law.model == ContactModel::Linear ? law.kt : 8.0 * law.gStar * std::sqrt(k.effectiveRadius * d);
  const double stiffness = kt * polarMoment;
  if (overlap <= 0 || !(polarMoment > 0) || !(stiffness > 0)) {
    if (energy && stiffness > 0) energy->friction += 0.5 * spring * spring / stiffness;
    spring = 0.0;
    return Vec3::Zero();
  }
  const double heldBefore = 0.5 * spring * spring / stiffness;
  const double twist = n.dot(omegaAMinusB);  // A's turning about the normal, relative to B
  spring -= stiffness * twist * dt;
  const double damping = law.tangentialDampingRatio * normalDamping(law, k, d) * polarMoment;
  double torque = spring - damping * twist;
  constexpr double kMeanRadius = 0.94;  // mean |r| / sqrt(mean |r|^2) of a disc or a square
  const double limit = law.mu * std::max(normalForce, 0.0) * kMeanRadius * std::sqrt(polarMoment);
  const bool slides = std::abs(torque) > limit;
  if (slides) {  // the spring holds the limit, as the tangential one does
    torque = torque > 0 ? limit : -limit;
    spring = torque;
  }
  if (energy) {
    const double held = 0.5 * spring * spring / stiffness;
    energy->tangentialElastic += held;
    (slides ? energy->friction : energy->tangentialDashpot) += -torque * twist * dt - (held - heldBefore);
  }
  return torque * n;
}

Vec3 rollingTorque(const ContactLaw& law, const Vec3& n, double overlap, double springDepth,
                   const ContactKinematics& k, const Vec3& omegaAMinusB, double normalForce,
                   double dt, Vec3& spring, ContactEnergy* energy) {
  if (!(law.muRolling > 0) || overlap <= 0) {
    // The spring lets go as the bodies part; its energy (Hertz: no stiffness left) is lost.
    if (energy && law.model == ContactModel::Linear && law.muRolling > 0) {
      const double r = k.effectiveRadius;
      const double kr = 2.25 * law.kn * law.muRolling * law.muRolling * r * r;
      if (kr > 0) energy->rolling += 0.5 * spring.squaredNorm() / kr;
    }
    spring = Vec3::Zero();
    return spring;
  }
  const double len = spring.norm();
  if (len > 0) {  // into the current tangent plane, keeping its size
    spring -= n.dot(spring) * n;
    const double projected = spring.norm();
    spring = projected > 0 ? Vec3(spring * (len / projected)) : Vec3(Vec3::Zero());
  }
  const double d = springDepthOf(overlap, springDepth);
  const double kn = law.model == ContactModel::Linear ? law.kn
                                                      : 1.5 * hertzCoefficient(law, k) * std::sqrt(d);
  const double r = k.effectiveRadius;
  const Vec3 roll = omegaAMinusB - n.dot(omegaAMinusB) * n;
  const double kr = 2.25 * kn * law.muRolling * law.muRolling * r * r;
  const double heldBefore = energy && kr > 0 ? 0.5 * spring.squaredNorm() / kr : 0.0;
  spring -= kr * roll * dt;
  const double limit = law.muRolling * r * std::max(normalForce, 0.0);
  const double size = spring.norm();
  Vec3 torque;
  if (size > limit) {  // fully mobilised: the constant torque, no damping
    spring *= limit / size;
    torque = spring;
  } else {
    // Below the limit the spring is damped, C_r = eta_r 2 sqrt(I_r k_r), I_r = 7/5 m* R*^2
    // (a sphere about its contact point), so that a body at rest does not rock for ever.
    const double inertia = 1.4 * k.reducedMass * r * r;
    torque = spring - law.rollingDampingRatio * 2.0 * std::sqrt(inertia * kr) * roll;
  }
  if (energy && kr > 0) {
    // The torque acts on A, its opposite on B: its power on the bodies is torque . (wA - wB).
    const double held = 0.5 * spring.squaredNorm() / kr;
    energy->rollingElastic += held;
    energy->rolling += -torque.dot(omegaAMinusB) * dt - (held - heldBefore);
  }
  return torque;
}

}  // namespace cdem
