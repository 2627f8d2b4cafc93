#pragma once
// Leapfrog (velocity Verlet with half-step velocities) with Cundall's local non-viscous damping,
// applied per component: F_k <- F_k (1 - lambda sign(F_k v_k)), v_k the velocity estimate at time t.
#include "suffusion/dem/particles.hpp"

namespace suffusion::dem {

struct Integrator {
  double damping = 0.2;
  // Advances velocities and positions (and spins) of all particles by one step; parallel over
  // particles, each particle independent (thread-order free).
  void step(Particles& particles, double time_step) const;
};

}  // namespace suffusion::dem
