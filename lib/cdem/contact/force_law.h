#pragma once
// Linear spring-dashpot normal force and incremental tangential spring with a Coulomb limit.
#include "cdem/common.h"
#include "cdem/contact/contact.h"

namespace cdem {

/// Parameters of one material pair, in SI units.
struct ContactLaw {
  double kn = 0.0;    ///< normal stiffness (N/m)
  double beta = 0.0;  ///< damping ratio from restitution: gamma_n = 2 beta sqrt(m_eff kn)
  double kt = 0.0;    ///< tangential stiffness (N/m)
  double tangentialDampingRatio = 0.0;  ///< gamma_t / gamma_n
  double mu = 0.0;    ///< Coulomb friction coefficient
};

/// Damping ratio beta of a linear spring-dashpot with restitution e in [0, 1]:
/// e = exp(-pi beta / sqrt(1 - beta^2))  <=>  beta = -ln e / sqrt(pi^2 + ln^2 e).
double dampingRatioFromRestitution(double e);

/// Stiffness that gives collision time tc (s) for reduced mass mEff (kg) and restitution e:
/// kn = mEff (pi^2 + ln^2 e) / tc^2 (the damped half-period equals tc).
double stiffnessFromCollisionTime(double tc, double mEff, double e);

/// Collision time of the damped oscillator: pi / (omega0 sqrt(1 - beta^2)). Infinite for
/// beta >= 1 (critically damped: the contact ends when the overlap's rate changes sign).
double collisionTime(double kn, double mEff, double beta);

/// Relative motion at the contact point, as the force stage needs it.
struct ContactKinematics {
  Vec3 relativeVelocity;  ///< velocity of B's material point minus A's, at the contact (m/s)
  double reducedMass;     ///< m_a m_b / (m_a + m_b) (kg); m_a for a wall
};

/// Fraction of the step's force interval [t - dt/2, t + dt/2] that the contact occupies,
/// for the dashpot: clamp(1/2 + delta / (|v_n| dt), 0, 1). The spring force vanishes at zero
/// overlap but the dashpot jumps there, so charging it for whole steps at a contact's first
/// and last step is a first-order error in restitution (8% at e = 0.1 and dt = t_c/50).
/// Locating the start and end linearly within the step makes it second order. It needs
/// the pairs that are about to touch or have just parted (delta > -|v_n| dt / 2) as well.
double dashpotFraction(double overlap, double vn, double dt);

/// Computes the force on B (A gets the opposite) and updates the tangential spring, which
/// is first rotated into the current tangent plane (the contact frame turns with the pair).
/// Normal: F_n = kn max(delta, 0) - phi gamma_n v_n (phi from dashpotFraction; delta is
/// g.springDepth for face contacts, else the overlap), not
/// clamped at zero, so that restitution is e. At delta <= 0 only the dashpot's share of the
/// step acts, and there is no tangential force and no tangential history.
/// Tangential: xi += v_t dt; F_t = -kt xi - gamma_t v_t, limited to mu max(F_n, 0); on
/// sliding the spring is reset to the value consistent with the limit.
Vec3 contactForce(const ContactLaw& law, const ContactGeometry& g, const ContactKinematics& k,
                  double dt, Vec3& tangentialSpring);

/// The dashpot's torque on B against rocking, -gamma_n K (omega_B - omega_A), for a touching
/// face or edge contact (K = g.rocking); zero otherwise.
Vec3 rockingTorque(const ContactLaw& law, const ContactGeometry& g, double reducedMass,
                   const Vec3& relativeOmega);

}  // namespace cdem
