#pragma once
// Linear spring-dashpot normal force and incremental tangential spring with a Coulomb limit.
#include "cdem/common.h"
#include "cdem/contact/contact.h"

namespace cdem {

enum class ContactModel { Linear, HertzMindlin };

/// Parameters of one material pair, in SI units.
struct ContactLaw {
  ContactModel model = ContactModel::Linear;
  double kn = 0.0;    ///< linear: normal stiffness (N/m)
  double beta = 0.0;  ///< linear: damping ratio, gamma_n = 2 beta sqrt(m_eff kn), from the restitution
  double kt = 0.0;    ///< linear: tangential stiffness (N/m)
  /// Hertz-Mindlin: effective moduli E* = 1 / sum (1 - nu_i^2) / E_i and
  /// G* = 1 / sum 2 (2 - nu_i)(1 + nu_i) / E_i (Pa), and Tsuji's damping coefficient alpha,
  /// set from the restitution by hertzDampingFromRestitution.
  double eStar = 0.0;
  double gStar = 0.0;
  double alpha = 0.0;
  double tangentialDampingRatio = 0.0;  ///< gamma_t / gamma_n
  double mu = 0.0;    ///< Coulomb friction coefficient
  double muRolling = 0.0;  ///< rolling friction coefficient mu_r (0: no rolling resistance)
  double rollingDampingRatio = 0.3;  ///< eta_r of the rolling spring's dashpot (Ai et al.)
};

/// The normal force is clamped at zero (no attraction), and both laws' damping is
/// calibrated for that: a restitution below this one is taken as this one, since a clamped
/// dashpot reaches e = 0 only with infinite damping.
constexpr double kMinimumRestitution = 1e-3;

/// Tsuji et al. (1992) damping for Hertz contacts: F_d = -alpha sqrt(m* k_h) delta^(1/4) v_n,
/// k_h = 4/3 E* sqrt(R*). The restitution then does not depend on the impact speed; alpha
/// is found for e in [0, 1] by bisection on the dimensionless impact
/// x'' = min(-x^(3/2) - alpha x^(1/4) x', 0) (to 1e-6 in e).
double hertzDampingFromRestitution(double e);

/// Duration of an undamped Hertz impact at normal speed v (s): 2.9432 delta_max / v with
/// delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
double hertzCollisionTime(double eStar, double rStar, double mEff, double v);

/// The linear spring-dashpot with its force clamped at zero, m x'' = -max(kn x + gamma_n x', 0),
/// gamma_n = 2 beta sqrt(m kn), omega0 = sqrt(kn / m). Its force ends before the overlap does,
/// at the dimensionless time tau = omega0 t_c returned here:
///   beta < 1: tau = (pi - 2 asin beta) / sqrt(1 - beta^2);
///   beta = 1: tau = 2;
///   beta > 1: tau = ln((beta + q) / (beta - q)) / q, q = sqrt(beta^2 - 1).
/// The bodies then part at exp(-beta tau) times the impact speed, and coast apart from the
/// overlap 2 beta e v / omega0 for a further 2 beta / omega0. (Schwager and Poeschel,
/// Granular Matter 9, 2007, discuss this clamped law.)
double linearContactDuration(double beta);

/// Restitution of the clamped linear law: e = exp(-beta linearContactDuration(beta)), from 1 at
/// beta = 0 falling monotonically to 0 (e^-2 at critical damping).
double restitutionFromDampingRatio(double beta);

/// Damping ratio beta that gives restitution e in [0, 1] under the clamped law: the inverse of
/// restitutionFromDampingRatio, by bisection to 1e-15 (e = 0.3 needs beta = 0.497; the
/// unclamped law's beta = -ln e / sqrt(pi^2 + ln^2 e) = 0.358 would give e = 0.40).
double dampingRatioFromRestitution(double e);

/// Stiffness that gives collision time tc (s), the duration of the force, for reduced mass
/// mEff (kg) and restitution e: kn = mEff (tau / tc)^2, tau = linearContactDuration(beta(e)).
double stiffnessFromCollisionTime(double tc, double mEff, double e);

/// Collision time of the clamped law, the duration of its force: tau(beta) sqrt(mEff / kn).
double collisionTime(double kn, double mEff, double beta);

/// Relative motion at the contact point, as the force stage needs it.
struct ContactKinematics {
  Vec3 relativeVelocity;  ///< velocity of B's material point minus A's, at the contact (m/s)
  /// The mass the normal force meets at the contact point (kg): 1 / sum of 1/m + (r x n)^T
  /// I^-1 (r x n) over the bodies; the reduced mass m_a m_b / (m_a + m_b) for spheres, m_a for
  /// a sphere on a wall. It sets the dashpots, so that e is the restitution at any point.
  double reducedMass;
  /// R* = R_a R_b / (R_a + R_b), R_a for a wall (m); R is a sphere's radius and, for other
  /// shapes, the radius of the sphere of equal volume. Used by Hertz-Mindlin.
  double effectiveRadius = 0.0;
};

/// Fraction of the step's force interval [t - dt/2, t + dt/2] that the contact occupies,
/// for the dashpot: clamp(1/2 + delta / (|v_n| dt), 0, 1). The spring force vanishes at zero
/// overlap but the dashpot jumps there, so charging it for whole steps at a contact's first
/// and last step is a first-order error in restitution (8% at e = 0.1 and dt = t_c/50).
/// Locating the start and end linearly within the step makes it second order. It needs
/// the pairs that are about to touch or have just parted (delta > -|v_n| dt / 2) as well.
double dashpotFraction(double overlap, double vn, double dt);

/// The overlap averaged over the step's force interval, as the spring kn delta needs it:
/// mean of max(delta, 0) over [t - dt/2, t + dt/2] for delta changing at -v_n (m). It is the
/// overlap itself away from a contact's first and last step; there, where the spring force
/// has its kink, the plain value at t charges the spring for the wrong share of the step, an
/// error of (omega dt)^2 / 8 in energy at every impact, always a gain (a sphere bouncing at
/// e = 1 with dt = t_c / 50 gained 2.5e-4 of its energy per bounce).
double springShare(double overlap, double vn, double dt);

/// One contact's terms of the energy ledger at a step (J): the energy its springs hold now,
/// and what its dashpots, friction and rolling resistance dissipated over the step (power at
/// the step's velocities times dt). The law functions add their terms when given one.
struct ContactEnergy {
  double normalElastic = 0.0;      ///< the normal spring's potential: kn D^2 / 2, or 2/5 k_h D^(5/2)
  double tangentialElastic = 0.0;  ///< kt |xi|^2 / 2
  double rollingElastic = 0.0;     ///< |M|^2 / (2 k_r)
  double normalDashpot = 0.0;      ///< the normal dashpot's work against the motion, >= 0
  double tangentialDashpot = 0.0;  ///< the tangential element's loss while it sticks
  double friction = 0.0;           ///< while it slides, and the spring's energy when it opens
  double rocking = 0.0;            ///< the dashpot against rocking
  double rolling = 0.0;            ///< rolling resistance: its dashpot and its plastic slip
  ContactEnergy& operator+=(const ContactEnergy& o) {
    normalElastic += o.normalElastic;
    tangentialElastic += o.tangentialElastic;
    rollingElastic += o.rollingElastic;
    normalDashpot += o.normalDashpot;
    tangentialDashpot += o.tangentialDashpot;
    friction += o.friction;
    rocking += o.rocking;
    rolling += o.rolling;
    return *this;
  }
  double elastic() const { return normalElastic + tangentialElastic + rollingElastic; }
  double dissipated() const { return normalDashpot + tangentialDashpot + friction + rocking + rolling; }
};

/// Computes the force on B (A gets the opposite) and updates the tangential spring, which
/// is first rotated into the current tangent plane (the contact frame turns with the pair).
/// Normal: F_n = max(kn max(delta, 0) - phi gamma_n v_n, 0) (phi from dashpotFraction; delta
/// is g.springDepth for face contacts, else the overlap): clamped at zero, so the dashpot
/// never pulls, and beta is calibrated for the clamp (dampingRatioFromRestitution). At
/// delta <= 0 only the dashpot's share of the step acts, and there is no tangential force
/// and no tangential history.
/// Tangential: xi += v_t dt; F_t = -kt xi - gamma_t v_t, limited to mu max(F_n, 0); on
/// sliding the spring is reset to hold the limit, xi = -F_t / kt.
/// Hertz-Mindlin: F_n = max(k_h delta^(3/2) - alpha sqrt(m* k_h) delta^(1/4) v_n, 0) (Tsuji), and the
/// tangential spring stiffens with the contact radius, kt = 8 G* sqrt(R* delta) (Mindlin's
/// no-slip stiffness), its damping tangentialDampingRatio times the normal coefficient.
/// The geometry enters by its normal (unit, A to B), overlap (m) and spring depth (m;
/// negative: the overlap), the fields of ContactGeometry of the same names.
/// The elastic part of the normal force is multiplied by `springScale` and acts along
/// normal + springTilt (ContactGeometry's); the dashpot acts along the normal. Clamped, the
/// normal force vanishes whole.
/// `energy`, if given, gets the normal and tangential terms of the ledger; `spring`, if given,
/// the spring's normal force as it acts (N, 0 when clamped).
Vec3 contactForce(const ContactLaw& law, const Vec3& normal, double overlap, double springDepth,
                  double springScale, const Vec3& springTilt, const ContactKinematics& k, double dt,
                  Vec3& tangentialSpring, ContactEnergy* energy = nullptr, double* spring = nullptr);
inline Vec3 contactForce(const ContactLaw& law, const ContactGeometry& g, const ContactKinematics& k,
                         double dt, Vec3& tangentialSpring, ContactEnergy* energy = nullptr) {
  return contactForce(law, g.normal, g.overlap, g.springDepth, g.springScale, g.springTilt, k, dt,
                      tangentialSpring, energy);
}

/// Rolling resistance, the elastic-plastic spring of Ai et al. (Powder Technol. 206, 2011,
/// "model C"), on A (B gets the opposite): the spring torque M is
/// turned into the tangent plane, loaded by M -= k_r omega_roll dt with omega_roll the part of
/// omega_A - omega_B in that plane, k_r = 2.25 k_n mu_r^2 R*^2 (k_n the normal tangent
/// stiffness), and capped at mu_r R* max(F_n, 0): a rolling body meets the constant torque
/// mu_r R* F_n. Below the cap a dashpot, eta_r 2 sqrt(I_r k_r) with I_r = 7/5 m* R*^2,
/// damps the spring. R* is the Hertz radius (kinematics), the equal-volume radius for
/// non-spheres. Zero, with the spring reset, when mu_r = 0 or the bodies do not overlap.
/// `energy`, if given, gets the rolling spring's energy and loss.
Vec3 rollingTorque(const ContactLaw& law, const Vec3& normal, double overlap, double springDepth,
                   const ContactKinematics& k, const Vec3& omegaAMinusB, double normalForce,
                   double dt, Vec3& spring, ContactEnergy* energy = nullptr);
inline Vec3 rollingTorque(const ContactLaw& law, const ContactGeometry& g, const ContactKinematics& k,
                          const Vec3& omegaAMinusB, double normalForce, double dt, Vec3& spring,
                          ContactEnergy* energy = nullptr) {
  return rollingTorque(law, g.normal, g.overlap, g.springDepth, k, omegaAMinusB, normalForce, dt,
                       spring, energy);
}

/// Torsional friction of a face or edge contact, on A (B gets the opposite): faces pressed
/// together resist turning about the normal, which a force at one point cannot, so that
/// without it a block on a block spins freely about the vertical once any impact set it
/// turning. The area's tangential springs and dashpots, summed about its centre, give the
/// stiffness kt J and damping gamma_t J, with J the touching area's polar moment per area,
/// mean |r|^2 (m^2, the trace of ContactGeometry::rocking; an edge's is its length^2 / 12);
/// the torque is capped at mu F_n 0.94 sqrt(J), the friction's moment under uniform pressure
/// (mean |r| is 0.94 sqrt(mean |r|^2) for discs and squares alike). The spring is the torque
/// about the normal, kept from step to step as the tangential spring is; zero, with the
/// spring reset, when J = 0 (a point) or the bodies do not overlap. `energy`, if given, gets
/// the spring's energy (into tangentialElastic) and loss (tangentialDashpot or friction).
Vec3 twistingTorque(const ContactLaw& law, const Vec3& normal, double overlap, double springDepth,
                    double polarMoment, const ContactKinematics& k, const Vec3& omegaAMinusB,
                    double normalForce, double dt, double& spring, ContactEnergy* energy = nullptr);

/// The dashpot's torque on B against rocking, for a touching face or edge contact (K =
/// g.rocking), zero otherwise: -c_r Khat (omega_B - omega_A), Khat = K over its largest
/// eigenvalue (the plane's two axes for a face, the axis a body rolls about along an edge).
/// A crowned contact (rockingRadius > 0) rocks on its crown with the stiffness
/// k_r = F_n rockingRadius (F_n its spring's normal force), and c_r = 2 zeta sqrt(k_r I) damps
/// that mode at the normal dashpot's damping ratio zeta = gamma_n / (2 sqrt(m kn)) (kn the
/// normal law's tangent stiffness), I the bodies' rocking inertia about the contact
/// (`rockingInertia`); otherwise c_r = gamma_n times K's largest eigenvalue, the normal
/// dashpot spread over the area. Under an impact's force on a nearly flat crown, k_r is so
/// stiff that the crowned c_r would turn the bodies back within a step: c_r is held to
/// `maxCoefficient` (WorldImpl::applyLaw: a tenth of the bodies' own rocking inertia about
/// their centres per step), which a body resting on its crown never reaches.
Vec3 rockingTorque(const ContactLaw& law, const Mat3& rocking, double rockingRadius, double rockingInertia,
                   double normalForce, double overlap, double springDepth, const ContactKinematics& k,
                   const Vec3& relativeOmega, double maxCoefficient);

}  // namespace cdem
