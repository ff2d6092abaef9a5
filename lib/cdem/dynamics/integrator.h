#pragma once
// Leapfrog for translation and the quaternion leapfrog of Seelen, Padding & Kuipers
// (Acta Mech. 227, 2016) for rotation, laid out as kick-drift / forces / kick.
//
// Translation (velocity Verlet): v(t+dt/2) = v(t-dt/2) + dt F(t)/m, x += dt v(t+dt/2).
// Rotation, with w the body-frame angular velocity and f(w, T) = I^-1 (T - w x I w):
//   w(t)      = w(t-dt/2) + dt/2 f(w(t), T(t))      (solved by fixed-point iteration)
//   w(t+dt/2) = w(t-dt/2) + dt f(w(t), T(t))        (= 2 w(t) - w(t-dt/2))
//   q(t+dt)   = q(t) (x) exp(dt/2 w(t+dt/2))         (exact map: |q| = 1 to rounding)
// This is the leapfrog of Seelen et al. with the full-step angular velocity taken from the
// implicit relation instead of an explicit half step. Since w(t) is then the mean of the
// two half-step values, the update is the implicit midpoint rule for Euler's equations,
// which keeps every quadratic invariant: without torque, E and |L| at the half steps are
// conserved to rounding, and the full-step values err only by O(dt^2) without drift.
// Both translation and rotation are second order. During the force stage, `velocity` and `omegaBody` hold
// second-order predictions of the full-step values, so that dashpots see the velocity at
// the same time as the overlap.
#include "cdem/dynamics/particles.h"

namespace cdem {

/// f(w, T): body-frame angular acceleration from Euler's equations.
Vec3 eulerAcceleration(const Vec3& omegaBody, const Vec3& torqueBody, const Vec3& moments);

/// The full-step body angular velocity w solving w = omegaHalf + dt/2 f(w, T).
Vec3 fullStepOmega(const Vec3& omegaHalf, const Vec3& torqueBody, const Vec3& moments, double dt);

/// exp of the pure quaternion (0, theta/2 * axis) for the rotation vector `phi` (rad).
Quat rotationVectorToQuat(const Vec3& phi);

/// Stage 1. Uses force and torque at t. Particles in [begin, end).
void kickDrift(Particles& p, double dt, std::size_t begin, std::size_t end);
/// Cundall's local non-viscous damping, for quasi-static settling (Zhao et al. 2015 use it):
/// each component of the force and torque loses alpha times its magnitude against the
/// component of the (predicted) velocity, F_k -= alpha |F_k| sign(v_k). alpha in [0, 1).
void localDamping(Particles& p, double alpha, std::size_t begin, std::size_t end);
/// Stage 8. Uses force and torque at t+dt.
void kick(Particles& p, double dt, std::size_t begin, std::size_t end);
/// After the forces at t = 0 are known: sets the half-step state to t = -dt/2.
void initialiseHalfStep(Particles& p, double dt);

}  // namespace cdem
