#include "cdem/contact/law_table.h"

namespace cdem {

BuiltLaw buildLaw(const LawSpec& d, const ReferencePair& ref) {
  BuiltLaw out;
  ContactLaw& law = out.law;
  const double contactMass = ref.contactMass > 0 ? ref.contactMass : ref.mass;
  law.tangentialDampingRatio = d.tangentialDampingRatio;
  law.mu = d.friction;
  law.muRolling = d.rollingFriction;
  law.rollingDampingRatio = d.rollingDampingRatio;
  if (d.model == ContactModel::Linear) {
    law.beta = dampingRatioFromRestitution(d.restitution);
    law.kn = d.stiffness > 0 ? d.stiffness : stiffnessFromCollisionTime(d.collisionTime, ref.mass, d.restitution);
    law.kt = d.tangentialStiffnessRatio * law.kn;
    out.collisionTime = collisionTime(law.kn, ref.mass, law.beta);
    out.shortestCollisionTime = collisionTime(law.kn, contactMass, law.beta);
    return out;
  }
  // 1/E* and 1/G*; an infinite modulus (a rigid wall) adds nothing.
  auto compliance = [](double youngs, double factor) { return factor / youngs; };
  const double nuA = d.poissonA, nuB = d.poissonB;
  law.model = ContactModel::HertzMindlin;
  law.eStar = 1.0 / (compliance(d.youngsA, 1 - nuA * nuA) + compliance(d.youngsB, 1 - nuB * nuB));
  law.gStar = 1.0 / (compliance(d.youngsA, 2 * (2 - nuA) * (1 + nuA)) +
                     compliance(d.youngsB, 2 * (2 - nuB) * (1 + nuB)));
  law.alpha = hertzDampingFromRestitution(d.restitution);
  out.collisionTime = hertzCollisionTime(law.eStar, ref.radius, ref.mass, d.impactSpeed);
  out.shortestCollisionTime = hertzCollisionTime(law.eStar, ref.radius, contactMass, d.impactSpeed);
  return out;
}

}  // namespace cdem
