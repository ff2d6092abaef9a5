// The integrator alone, against closed-form rigid-body motion.
#include <gtest/gtest.h>

#include <cmath>

#include "cdem/dynamics/integrator.h"
#include "cdem/random.h"

namespace cdem {
namespace {

Particles singleBody(const Vec3& moments, const Vec3& omegaBody) {
  Particles p;
  p.add(0, 0, 1.0, moments, 1.0, Vec3::Zero(), Quat::Identity(), Vec3::Zero(), omegaBody);
  return p;
}

void stepTorqueFree(Particles& p, double dt) {
  kickDrift(p, dt, 0, 1);
  kick(p, dt, 0, 1);  // no forces or torques
}

double energy(const Particles& p) {
  return 0.5 * p.omegaBody[0].dot(p.inertiaBody[0].cwiseProduct(p.omegaBody[0]));
}
Vec3 angularMomentumWorld(const Particles& p) {
  return p.orientation[0] * p.inertiaBody[0].cwiseProduct(p.omegaBody[0]);
}

TEST(Integrator, FreeFallIsExact) {
  // Leapfrog integrates a constant acceleration exactly: x = x0 + v0 t + g t^2 / 2.
  Particles p;
  const Vec3 g(0, 0, -9.81), x0(0.1, -0.2, 3.0), v0(0.5, 0.25, 2.0);
  p.add(0, 0, 2.0, Vec3::Ones(), 1.0, x0, Quat::Identity(), v0, Vec3::Zero());
  const double dt = 1e-3;
  p.force[0] = 2.0 * g;
  initialiseHalfStep(p, dt);
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    kickDrift(p, dt, 0, 1);
    kick(p, dt, 0, 1);
  }
  const double t = n * dt;
  const Vec3 x = x0 + v0 * t + 0.5 * g * t * t;
  EXPECT_LT((p.position[0] - x).norm(), 1e-12 * x.norm());
  EXPECT_LT((p.velocity[0] - (v0 + g * t)).norm(), 1e-12 * v0.norm());
}

// Maximum relative drift of energy and |L| over `steps` torque-free steps.
std::pair<double, double> torqueFreeDrift(double dt, int steps) {
  const Vec3 moments(1.0, 2.0, 3.0);
  // |omega| = 1 rad/s, away from every principal axis.
  Particles p = singleBody(moments, Vec3(0.6, 0.48, 0.64));
  initialiseHalfStep(p, dt);
  const double e0 = energy(p);
  const double l0 = angularMomentumWorld(p).norm();
  double de = 0, dl = 0;
  for (int k = 0; k < steps; ++k) {
    stepTorqueFree(p, dt);
    de = std::max(de, std::abs(energy(p) / e0 - 1));
    dl = std::max(dl, std::abs(angularMomentumWorld(p).norm() / l0 - 1));
  }
  EXPECT_LT(std::abs(p.orientation[0].norm() - 1), 1e-12) << "unit quaternion drifted";
  return {de, dl};
}

TEST(Integrator, AsymmetricTopConservesEnergyAndAngularMomentum) {
  // omega dt = 0.01 over 10 000 steps (about 16 rotations).
  const auto [de, dl] = torqueFreeDrift(0.01, 10000);
  EXPECT_LT(de, 1e-5);
  EXPECT_LT(dl, 1e-5);
}

TEST(Integrator, AsymmetricTopIsSecondOrder) {
  // Same simulated time with half the step: a second-order scheme cuts the error by ~4.
  const auto [de1, dl1] = torqueFreeDrift(0.01, 10000);
  const auto [de2, dl2] = torqueFreeDrift(0.005, 20000);
  EXPECT_NEAR(de1 / de2, 4.0, 1.0);
  EXPECT_NEAR(dl1 / dl2, 4.0, 1.0);
}

TEST(Integrator, AngularMomentumVectorIsFixedInSpace) {
  const double dt = 0.01;
  Particles p = singleBody(Vec3(1.0, 2.0, 3.0), Vec3(0.6, 0.48, 0.64));
  initialiseHalfStep(p, dt);
  const Vec3 l0 = angularMomentumWorld(p);
  double worst = 0;
  for (int k = 0; k < 10000; ++k) {
    stepTorqueFree(p, dt);
    worst = std::max(worst, (angularMomentumWorld(p) - l0).norm() / l0.norm());
  }
  EXPECT_LT(worst, 1e-4);
}

/// Complete elliptic integral of the first kind K(k), by the arithmetic-geometric mean.
double ellipticK(double k) {
  double a = 1, b = std::sqrt(1 - k * k);
  for (int i = 0; i < 40; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return kPi / (2 * a);
}

TEST(Integrator, IntermediateAxisFlipsWithTheEllipticPeriod) {
  // Dzhanibekov effect. Spin near the intermediate axis of I1 < I2 < I3. With
  // L^2 > 2 E I2 the solution is omega_2 ~ sn(tau, k), tau = omega_p t (Landau & Lifshitz,
  // Mechanics, sec. 37): omega_p^2 = (I3 - I2)(L^2 - 2 E I1) / (I1 I2 I3),
  // k^2 = (I2 - I1)(2 E I3 - L^2) / ((I3 - I2)(L^2 - 2 E I1)). sn changes sign every
  // 2 K(k) / omega_p: that is the time between flips.
  const Vec3 I(1.0, 2.0, 3.0);
  const Vec3 w0(0.01, 1.0, 0.02);
  const double E2 = w0.dot(I.cwiseProduct(w0));  // 2E
  const double L2 = I.cwiseProduct(w0).squaredNorm();
  ASSERT_GT(L2, E2 * I[1]);
  const double wp = std::sqrt((I[2] - I[1]) * (L2 - E2 * I[0]) / (I[0] * I[1] * I[2]));
  const double k2 = (I[1] - I[0]) * (E2 * I[2] - L2) / ((I[2] - I[1]) * (L2 - E2 * I[0]));
  const double flip = 2 * ellipticK(std::sqrt(k2)) / wp;

  const double dt = 1e-3;
  Particles p = singleBody(I, w0);
  initialiseHalfStep(p, dt);
  std::vector<double> crossings;
  double prev = p.omegaBody[0].y(), t = 0;
  while (crossings.size() < 5 && t < 20 * flip) {
    stepTorqueFree(p, dt);
    t += dt;
    const double now = p.omegaBody[0].y();
    if ((prev > 0) != (now > 0)) crossings.push_back(t - dt * now / (now - prev));
    prev = now;
  }
  ASSERT_EQ(crossings.size(), 5u) << "the body did not flip";
  const double measured = (crossings.back() - crossings.front()) / 4.0;
  // The flip period depends only logarithmically on the energy error, which is ~1e-8 here.
  EXPECT_NEAR(measured / flip, 1.0, 1e-3);
}

// The two fast paths of the rotation update against their brute-force twins.

// The small-angle series against Eigen's angle-axis (sin and cos from the library), on
// both sides of the series' limit of 0.02 rad. Both are within a few rounding steps of the
// exact quaternion, so they agree to 1e-15.
TEST(Integrator, RotationSeriesMatchesAngleAxis) {
  EXPECT_EQ(rotationVectorToQuat(Vec3::Zero()).coeffs(), Quat::Identity().coeffs());
  Random rng(3);
  for (double angle : {1e-9, 1e-5, 1e-3, 0.0199, 0.02, 0.0201, 0.3, 2.5}) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 axis = rng.rotation() * Vec3::UnitX();
      const Quat exact(Eigen::AngleAxisd(angle, axis));
      const Quat q = rotationVectorToQuat(angle * axis);
      EXPECT_LT((q.coeffs() - exact.coeffs()).cwiseAbs().maxCoeff(), 1e-15) << "angle " << angle;
    }
  }
}

// Equal moments skip the gyroscopic term and the fixed point. The general path with the
// moments 1e-12 apart (relative) must give the same answer up to the gyroscopic term that
// the spread leaves, |w x (dI w)| / I <= 2e-12 |w|^2, and the quotient's 1e-12 |tau / I|;
// a wrong factor in the shortcut would show at order 1.
TEST(Integrator, EqualMomentsGiveTheGeneralPathsAnswer) {
  Random rng(5);
  for (int k = 0; k < 50; ++k) {
    const double I = 1e-9 * (1.0 + k);
    const Vec3 w = 50.0 * (rng.rotation() * Vec3::UnitX());
    const Vec3 torque = 1e-7 * (rng.rotation() * Vec3::UnitX());
    const Vec3 equal = Vec3::Constant(I), near(I, I * (1 + 1e-12), I * (1 - 1e-12));
    const double dt = 1e-5;
    const Vec3 fast = fullStepOmega(w, torque, equal, dt);
    const Vec3 general = fullStepOmega(w, torque, near, dt);
    const Vec3 a = eulerAcceleration(w, torque, equal);
    const double bound = 2e-12 * w.squaredNorm() + 2e-12 * a.norm();
    EXPECT_LT((a - eulerAcceleration(w, torque, near)).norm(), 2 * bound);
    EXPECT_LT((fast - general).norm(), dt * bound + 1e-15 * fast.norm());
  }
}

}  // namespace
}  // namespace cdem
