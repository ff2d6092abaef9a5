#pragma once
// The particle store: contiguous hot state indexed by ParticleId, per-particle info apart.
#include <cstdint>
#include <vector>

#include "cdem/common.h"

namespace cdem {

struct Particles {
  // Hot state, one entry per particle, all in world frame unless stated.
  std::vector<Vec3> position;      ///< centre of mass (m)
  std::vector<Vec3> velocity;      ///< at the full step (m/s)
  std::vector<Vec3> velocityHalf;  ///< at the half step, leapfrog state (m/s)
  std::vector<Quat> orientation;   ///< unit quaternion, principal (body) frame -> world
  std::vector<Vec3> omegaBody;     ///< angular velocity in the body frame at the full step (rad/s)
  std::vector<Vec3> omegaBodyHalf; ///< body-frame angular velocity at the half step (rad/s)
  std::vector<Vec3> force;         ///< total force (N)
  std::vector<Vec3> torque;        ///< total torque about the centre of mass, world frame (N m)

  // Per-particle constants.
  std::vector<ShapeId> shape;
  std::vector<MaterialId> material;
  std::vector<double> mass;           ///< kg
  std::vector<Vec3> inertiaBody;      ///< principal moments (kg m^2)
  std::vector<double> boundingRadius; ///< m
  /// 1: held in place (an obstacle or a support): it feels forces but does not move.
  std::vector<std::uint8_t> fixed;

  std::size_t size() const { return position.size(); }

  /// Mass of the pair as a two-body problem (kg); a fixed partner counts as infinitely heavy.
  double reducedMass(ParticleId a, ParticleId b) const {
    if (fixed[a]) return mass[b];
    if (fixed[b]) return mass[a];
    return mass[a] * mass[b] / (mass[a] + mass[b]);
  }
  /// Angular velocity in the world frame at the full step (rad/s).
  Vec3 omegaWorld(ParticleId i) const { return orientation[i] * omegaBody[i]; }

  /// FNV-1a of the bits of every position, velocity, orientation and angular velocity:
  /// equal for two runs exactly when their trajectories agree to the last bit (in practice).
  std::uint64_t stateHash() const;

  /// Room for n particles in every array: adding up to n never moves their storage.
  void reserve(std::size_t n);
  /// Makes this store hold `other`'s particles, in the storage it has where there is room
  /// (World::restoreState keeps views of the arrays valid so).
  void copyFrom(const Particles& other);

  /// Appends a particle at rest-free state; returns its id.
  ParticleId add(ShapeId s, MaterialId m, double massKg, const Vec3& moments, double rBound,
                 const Vec3& x, const Quat& q, const Vec3& v, const Vec3& omegaWorldInit);
};

}  // namespace cdem
