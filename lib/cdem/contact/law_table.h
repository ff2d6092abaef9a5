#pragma once
// A material pair's law from what a scene gives: a collision time or a stiffness, the
// restitution and friction, and for Hertz-Mindlin the two materials' elastic constants.
#include "cdem/contact/force_law.h"

namespace cdem {

/// One material pair's interaction, in SI units.
struct LawSpec {
  ContactModel model = ContactModel::Linear;
  double stiffness = 0.0;       ///< linear k_n (N/m); 0: set from collisionTime
  double collisionTime = 1e-4;  ///< linear: t_c (s) of the reference pair
  double restitution = 0.5;     ///< e in [0, 1]
  double friction = 0.5;        ///< Coulomb mu
  double rollingFriction = 0.0;             ///< mu_r (0: no rolling resistance)
  double rollingDampingRatio = 0.3;         ///< eta_r
  double tangentialStiffnessRatio = 2.0 / 7.0;  ///< k_t / k_n
  double tangentialDampingRatio = 1.0;      ///< gamma_t / gamma_n
  double impactSpeed = 1.0;     ///< Hertz: the normal speed (m/s) whose impact sets t_c
  /// Hertz: Young's modulus (Pa, > 0; infinite for a rigid wall) and Poisson's ratio of the
  /// two materials.
  double youngsA = 0.0, poissonA = 0.25, youngsB = 0.0, poissonB = 0.25;
};

/// The pair whose binary collision t_c refers to: its reduced mass (kg) and, for Hertz, its
/// reduced radius (m).
struct ReferencePair {
  double mass = 1.0;
  double radius = 1.0;
  /// The least mass a contact of the pair meets (kg): a surface point far from the centres
  /// presents less than the body's mass (geometry::surfaceMassRatio). 0: `mass`.
  double contactMass = 0.0;
};

struct BuiltLaw {
  ContactLaw law;
  double collisionTime = 0.0;  ///< s: the duration of the reference pair's impact
  /// s: the duration of an impact at the least contact mass, the shortest the step resolves.
  double shortestCollisionTime = 0.0;
};

/// The law of `spec` and the collision time it gives the reference pair.
BuiltLaw buildLaw(const LawSpec& spec, const ReferencePair& reference);

}  // namespace cdem
