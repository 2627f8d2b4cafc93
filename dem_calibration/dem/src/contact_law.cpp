#include "suffusion/dem/contact_law.hpp"

#include <cmath>

namespace suffusion::dem {

double ContactLaw::friction_coefficient() const {
  return std::tan(friction_deg * 3.14159265358979323846 / 180.0);
}

void evaluate_pair(const ContactLaw& law, double friction_coefficient, const Particles& particles, double time_step,
                   const PairState& pair, PairResult& result) {
  const std::size_t i = pair.first;
  const std::size_t j = pair.second;
  const Vector3 branch = particles.position[j] - particles.position[i];
  const double distance = branch.norm();
  const double ri = particles.radius[i];
  const double rj = particles.radius[j];
  const double overlap = ri + rj - distance;
  if (overlap <= 0.0 || distance <= 0.0) {
    result = PairResult{};
    return;
  }
  const Vector3 normal = branch / distance;
  const Vector3 previous_normal = pair.touching ? pair.normal : normal;
  const Vector3& wi = particles.angular_velocity[i];
  const Vector3& wj = particles.angular_velocity[j];
  // Rotate the stored shear force with the contact frame: tilt of the normal, then twist about it.
  Vector3 shear = pair.touching ? pair.shear_force : Vector3::Zero();
  const Vector3 tilt = previous_normal.cross(normal);
  shear -= shear.cross(tilt);
  const double twist = 0.5 * time_step * (wi + wj).dot(normal);
  shear -= shear.cross(twist * normal);

  const double branch_i = ri - 0.5 * overlap;
  const double branch_j = rj - 0.5 * overlap;
  const Vector3 velocity_i = particles.velocity[i] + wi.cross(branch_i * normal);
  const Vector3 velocity_j = particles.velocity[j] + wj.cross(-branch_j * normal);
  const Vector3 relative = velocity_j - velocity_i;
  const Vector3 tangential_velocity = relative - relative.dot(normal) * normal;

  const double kn = law.normal_stiffness(ri, rj);
  const double kt = law.stiffness_ratio * kn;
  shear += kt * time_step * tangential_velocity;
  shear -= shear.dot(normal) * normal;
  const double normal_force = kn * overlap;
  const double limit = normal_force * friction_coefficient;
  const double shear_norm = shear.norm();
  if (shear_norm > limit) shear *= (shear_norm > 0.0 ? limit / shear_norm : 0.0);
  result.touching = true;
  result.normal = normal;
  result.shear_force = shear;

  const Vector3 force = -normal_force * normal + shear;
  result.force_on_first = force;
  result.torque_on_first = (branch_i * normal).cross(force);
  result.torque_on_second = (branch_j * normal).cross(force);
  result.normal_force = normal_force;
  result.branch_first = branch_i;
  result.branch_second = branch_j;
}

}  // namespace suffusion::dem
