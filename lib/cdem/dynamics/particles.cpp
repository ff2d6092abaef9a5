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

namespace {

// Every array of two stores, once, side by side: reserve and copyFrom must not miss one.
template <class F>
void forEachArray(Particles& p, const Particles& q, F&& f) {
  f(p.position, q.position), f(p.velocity, q.velocity), f(p.velocityHalf, q.velocityHalf);
  f(p.orientation, q.orientation), f(p.omegaBody, q.omegaBody), f(p.omegaBodyHalf, q.omegaBodyHalf);
  f(p.force, q.force), f(p.torque, q.torque), f(p.shape, q.shape), f(p.material, q.material);
  f(p.mass, q.mass), f(p.inertiaBody, q.inertiaBody), f(p.boundingRadius, q.boundingRadius);
  f(p.fixed, q.fixed);
}
// A field added to Particles must be added to forEachArray too.
static_assert(sizeof(Particles) == 14 * sizeof(std::vector<double>), "forEachArray lists every array");

}  // namespace

void Particles::reserve(std::size_t n) {
  forEachArray(*this, *this, [n](auto& v, const auto&) { v.reserve(n); });
}

void Particles::copyFrom(const Particles& other) {
  forEachArray(*this, other, [](auto& v, const auto& o) { v.assign(o.begin(), o.end()); });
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
