#include "suffusion/dem/integrator.hpp"

namespace suffusion::dem {

namespace {
inline double sign(double x) { return (x > 0.0) - (x < 0.0); }
}  // namespace

void Integrator::step(Particles& particles, double time_step) const {
  const long long n = static_cast<long long>(particles.size());
  const double lambda = damping;
  const double dt = time_step;
#pragma omp parallel for schedule(static)
  for (long long ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double inverse_mass = 1.0 / particles.mass[i];
    const double inverse_inertia = 1.0 / particles.inertia[i];
    Vector3& v = particles.velocity[i];
    Vector3& w = particles.angular_velocity[i];
    for (int k = 0; k < 3; ++k) {
      double a = particles.force[i][k] * inverse_mass;
      // Velocity estimate at t: v(t - dt/2) + a dt/2 (as Yade's NewtonIntegrator).
      a *= 1.0 - lambda * sign(a * (v[k] + 0.5 * dt * a));
      v[k] += a * dt;
      double alpha = particles.torque[i][k] * inverse_inertia;
      alpha *= 1.0 - lambda * sign(alpha * (w[k] + 0.5 * dt * alpha));
      w[k] += alpha * dt;
    }
    particles.position[i] += v * dt;
  }
}

}  // namespace suffusion::dem
