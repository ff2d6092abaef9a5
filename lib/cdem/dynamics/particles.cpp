#include "cdem/dynamics/particles.h"

#include "cdem/hash.h"

namespace cdem {

ParticleId Particles::add(ShapeId s, MaterialId m, double massKg, const Vec3& moments,
                          double rBound, const Vec3& x, const Quat& q, const Vec3& v,
                          const Vec3& omegaWorldInit) {
  const auto id = static_cast<ParticleId>(position.size());
  position.push_back(x);
  velocity.push_back(v);
  velocityHalf.push_back(v);
  orientation.push_back(q.normalized());
  const Vec3 wb = q.normalized().conjugate() * omegaWorldInit;
  omegaBody.push_back(wb);
  omegaBodyHalf.push_back(wb);
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  shape.push_back(s);
  material.push_back(m);
  mass.push_back(massKg);
  inertiaBody.push_back(moments);
  boundingRadius.push_back(rBound);
  fixed.push_back(0);
  return id;
}

std::uint64_t Particles::stateHash() const {
  Fnv1a h;
  for (std::size_t i = 0; i < size(); ++i) {
    h.add(position[i].data(), sizeof(double) * 3);
    h.add(velocity[i].data(), sizeof(double) * 3);
    h.add(orientation[i].coeffs().data(), sizeof(double) * 4);
    h.add(omegaBody[i].data(), sizeof(double) * 3);
  }
  return h.value();
}

}  // namespace cdem
