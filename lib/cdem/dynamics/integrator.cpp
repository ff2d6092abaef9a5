#include "cdem/dynamics/integrator.h"

#include <cmath>

namespace cdem {

namespace {

// Equal principal moments (spheres, cubes, regular tetrahedra): L = I w is parallel to w,
// so the gyroscopic term w x L is exactly zero and the implicit half step is explicit.
// Skipping it is exact, where evaluating it leaves rounding noise of order |w|^2 eps.
bool isotropic(const Vec3& moments) {
  return moments.x() == moments.y() && moments.y() == moments.z();
}

}  // namespace

Vec3 eulerAcceleration(const Vec3& w, const Vec3& torqueBody, const Vec3& moments) {
  if (isotropic(moments)) return torqueBody / moments.x();
  const Vec3 L = moments.cwiseProduct(w);
  return (torqueBody - w.cross(L)).cwiseQuotient(moments);
}

Vec3 fullStepOmega(const Vec3& omegaHalf, const Vec3& torqueBody, const Vec3& moments,
                   double dt) {
  // Fixed point of w = wh + dt/2 f(w). The map contracts by about |w| dt max(I)/min(I),
  // so a handful of passes reach rounding for the steps a DEM takes (|w| dt << 1).
  if (isotropic(moments)) return omegaHalf + (0.5 * dt / moments.x()) * torqueBody;
  Vec3 w = omegaHalf + 0.5 * dt * eulerAcceleration(omegaHalf, torqueBody, moments);
  for (int pass = 0; pass < 8; ++pass) {
    const Vec3 next = omegaHalf + 0.5 * dt * eulerAcceleration(w, torqueBody, moments);
    const double change = (next - w).squaredNorm();
    w = next;
    if (change <= 1e-30 * w.squaredNorm()) break;
  }
  return w;
}

Quat rotationVectorToQuat(const Vec3& phi) {
  const double a2 = phi.squaredNorm();
  // A step turns a particle by far less than 0.02 rad: there the series of cos(a/2) and
  // sin(a/2)/a to a^6 are exact to rounding (the next terms are below 1e-19), cheaper than
  // two library calls, and free of the quotient's cancellation at small a.
  if (a2 < 4e-4) {
    const double c = 1.0 - a2 / 8.0 * (1.0 - a2 / 48.0 * (1.0 - a2 / 120.0));
    const double s = 0.5 * (1.0 - a2 / 24.0 * (1.0 - a2 / 80.0 * (1.0 - a2 / 168.0)));
    return Quat(c, s * phi.x(), s * phi.y(), s * phi.z());
  }
  const double angle = std::sqrt(a2);
  const double half = 0.5 * angle;
  const double s = std::sin(half) / angle;
  return Quat(std::cos(half), s * phi.x(), s * phi.y(), s * phi.z());
}

void kickDrift(Particles& p, double dt, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    if (p.fixed[i]) continue;
    const double invM = 1.0 / p.mass[i];
    p.velocityHalf[i] += dt * invM * p.force[i];
    p.position[i] += dt * p.velocityHalf[i];
    p.velocity[i] = p.velocityHalf[i] + 0.5 * dt * invM * p.force[i];

    const Vec3& I = p.inertiaBody[i];
    const Vec3 torqueBody = p.orientation[i].conjugate() * p.torque[i];
    // w(t+dt/2) = w(t-dt/2) + dt f(w(t)) = 2 w(t) - w(t-dt/2), by the definition of w(t).
    p.omegaBodyHalf[i] = 2.0 * p.omegaBody[i] - p.omegaBodyHalf[i];
    const Vec3& wh = p.omegaBodyHalf[i];
    // Body-frame angular velocity: the increment multiplies on the right.
    p.orientation[i] = p.orientation[i] * rotationVectorToQuat(dt * wh);
    p.omegaBody[i] = wh + 0.5 * dt * eulerAcceleration(wh, torqueBody, I);
  }
}

void localDamping(Particles& p, double alpha, std::size_t begin, std::size_t end) {
  auto damp = [alpha](Vec3& f, const Vec3& v) {
    for (int k = 0; k < 3; ++k)
      if (v[k] != 0) f[k] -= alpha * std::abs(f[k]) * (v[k] > 0 ? 1.0 : -1.0);
  };
  for (std::size_t i = begin; i < end; ++i) {
    if (p.fixed[i]) continue;
    damp(p.force[i], p.velocity[i]);
    damp(p.torque[i], p.omegaWorld(static_cast<ParticleId>(i)));
  }
}

void kick(Particles& p, double dt, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    if (p.fixed[i]) continue;
    p.velocity[i] = p.velocityHalf[i] + 0.5 * dt / p.mass[i] * p.force[i];
    const Vec3 torqueBody = p.orientation[i].conjugate() * p.torque[i];
    const Vec3& wh = p.omegaBodyHalf[i];
    p.omegaBody[i] = fullStepOmega(wh, torqueBody, p.inertiaBody[i], dt);
  }
}

void initialiseHalfStep(Particles& p, double dt) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    p.velocityHalf[i] = p.velocity[i] - 0.5 * dt / p.mass[i] * p.force[i];
    const Vec3 torqueBody = p.orientation[i].conjugate() * p.torque[i];
    p.omegaBodyHalf[i] =
        p.omegaBody[i] - 0.5 * dt * eulerAcceleration(p.omegaBody[i], torqueBody, p.inertiaBody[i]);
  }
}

}  // namespace cdem
