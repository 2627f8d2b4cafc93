#include "suffusion/dem/integrator.hpp"

namespace suffusion::dem {

void Integrator::step(Particles& particles, double time_step) const {
  const long long n = static_cast<long long>(particles.size());
  const double lambda = damping;
  const double dt = time_step;
  // Damping factor 1 - lambda sign(x) for sign = -1, 0, +1 (the same products and differences as
  // evaluating it per component), looked up without a branch.
  const double factor[3] = {1.0 - lambda * -1.0, 1.0 - lambda * 0.0, 1.0 - lambda * 1.0};
  const double* const mass = particles.mass.data();
  const double* const inertia = particles.inertia.data();
  const Vector3* const force = particles.force.data();
  const Vector3* const torque = particles.torque.data();
  Vector3* const velocity = particles.velocity.data();
  Vector3* const spin = particles.angular_velocity.data();
  Vector3* const position = particles.position.data();
#pragma omp parallel for schedule(static)
  for (long long ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double inverse_mass = 1.0 / mass[i];
    const double inverse_inertia = 1.0 / inertia[i];
    double* v = velocity[i].data();
    double* w = spin[i].data();
    const double* f = force[i].data();
    const double* t = torque[i].data();
    for (int k = 0; k < 3; ++k) {
      double a = f[k] * inverse_mass;
      // Velocity estimate at t: v(t - dt/2) + a dt/2 (as Yade's NewtonIntegrator).
      const double x = a * (v[k] + 0.5 * dt * a);
      a *= factor[1 + (x > 0.0) - (x < 0.0)];
      v[k] += a * dt;
      double alpha = t[k] * inverse_inertia;
      const double y = alpha * (w[k] + 0.5 * dt * alpha);
      alpha *= factor[1 + (y > 0.0) - (y < 0.0)];
      w[k] += alpha * dt;
    }
    position[i] += velocity[i] * dt;
  }
}

}  // namespace suffusion::dem
