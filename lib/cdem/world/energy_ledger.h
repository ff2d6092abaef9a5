#pragma once
// The terms of a run's energy balance (docs/method.md, "The energy ledger").
#include <cstdint>

#include "cdem/common.h"
#include "cdem/contact/force_law.h"

namespace cdem {

/// A run's energy balance at a step (J). What the bodies hold (kinetic, potential, the
/// springs' elastic energy) plus what was dissipated since the start, less the work done on
/// them from outside and the energy of the particles inserted since, is constant; the
/// residual is its change since the start. It stays near zero (round-off for linear
/// springs that stay closed; the step's O(dt^2) error otherwise) when the contacts'
/// forces derive from their springs' potentials, and grows when a contact does work it
/// does not draw from its springs.
struct EnergyLedger {
  double kinetic = 0.0;     ///< translation + rotation, at the step
  double potential = 0.0;   ///< gravity's: -sum m g . x, g as it is now
  /// elastic fields: what the contacts' springs hold now; dissipated fields: summed over
  /// the run (normal dashpot, tangential dashpot, friction, rocking dashpot, rolling)
  ContactEnergy contacts;
  double localDamping = 0.0;  ///< dissipated by Cundall's local damping, summed over the run
  /// Work done on the bodies from outside, summed over the run: by gravity while it changes
  /// (`gravity_ramp`).
  double externalWork = 0.0;
  double inserted = 0.0;  ///< kinetic and potential energy of the particles inserted since the start
  /// kinetic + potential + elastic + dissipated - external - inserted, less its value at the
  /// start. The kinetic energy it uses is the leapfrog's own, m v(t - dt/2) . v(t + dt/2) / 2
  /// (and the same of the rotation), which the step changes by exactly the work its forces do;
  /// it differs from `kinetic` by |F|^2 dt^2 / (8 m) a body.
  double residual = 0.0;
  double elastic() const { return contacts.elastic(); }
  double dissipated() const { return contacts.dissipated() + localDamping; }
};

/// One contact's energy over a window of the contact-work diagnostic (J): the work its forces
/// and torques did on the two bodies (trapezoidal over each step, as the leapfrog's own
/// kinetic energy sees it), the change of the energy its springs hold, and what its dashpots
/// and friction dissipated. A contact whose forces derive from its springs has
/// work + held + dissipated = 0 to the step's error; `injected` is that sum, the energy it put
/// into the bodies from nowhere.
struct ContactWork {
  ParticleId a = 0;
  std::int32_t b = 0;  ///< a particle, or kWallBase + wall
  double work = 0.0;
  double held = 0.0;
  double dissipated = 0.0;
  double injected() const { return work + held + dissipated; }
};

}  // namespace cdem
