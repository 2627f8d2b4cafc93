#pragma once
// Linear spring + Coulomb slider (the "pair style"): f_n = k_n u_n, df_t = -k_t du_t, |f_t| <= f_n tan(phi).
// Incremental tangential spring, rotated with the contact frame (tilt and twist), spins included.
#include <cmath>

#include "suffusion/dem/particles.hpp"

namespace suffusion::dem {

struct ContactLaw {
  double stiffness_per_diameter = 250e6;  // k_n / D (N/m/m), Yade FrictMat young = 500 MPa
  double stiffness_ratio = 0.5;           // k_t / k_n
  double friction_deg = 35.0;             // interparticle friction angle

  // k_n = (k_n/D) * D_pair, D_pair = 2 D1 D2 / (D1 + D2).
  double normal_stiffness(double radius1, double radius2) const {
    return stiffness_per_diameter * 4.0 * radius1 * radius2 / (radius1 + radius2);
  }
  // Wall contacts use the sphere's own diameter.
  double wall_stiffness(double radius) const { return stiffness_per_diameter * 2.0 * radius; }
  double friction_coefficient() const;
};

// Persistent state of one candidate pair (first < second, particle indices).
struct PairState {
  std::uint32_t first = 0;
  std::uint32_t second = 0;
  bool touching = false;
  Vector3 normal = Vector3::Zero();       // unit normal first -> second at the last evaluation
  Vector3 shear_force = Vector3::Zero();  // tangential force on `first`
};

// What one evaluation produces: forces to be reduced per particle, and the new contact state that
// Scene::step commits once the step is taken (so that evaluating twice changes nothing).
struct PairResult {
  bool touching = false;
  Vector3 normal = Vector3::Zero();
  Vector3 shear_force = Vector3::Zero();
  Vector3 force_on_first = Vector3::Zero();
  Vector3 torque_on_first = Vector3::Zero();
  Vector3 torque_on_second = Vector3::Zero();
  double normal_force = 0.0;  // >= 0
  double branch_first = 0.0;  // centre of first -> contact point distance
  double branch_second = 0.0;
};

// Evaluates a pair at the current positions and half-step velocities (pure: `pair` is not changed).
// `friction_coefficient` is law.friction_coefficient(), passed in to be computed once per step.
void evaluate_pair(const ContactLaw& law, double friction_coefficient, const Particles& particles, double time_step,
                   const PairState& pair, PairResult& result);

namespace detail {
// s -= s x v, component by component in the order of Eigen's cross product (bit-identical): how
// the shear spring follows the contact frame, once for its tilt and once for its twist.
inline void subtract_cross(double& s0, double& s1, double& s2, double v0, double v1, double v2) {
  const double c0 = s1 * v2 - s2 * v1;
  const double c1 = s2 * v0 - s0 * v2;
  const double c2 = s0 * v1 - s1 * v0;
  s0 -= c0;
  s1 -= c1;
  s2 -= c2;
}

// The body of evaluate_pair, inline for the per-step pair loop. Written out per component with
// exactly the operations (and their order) of the Eigen expressions it replaces, so the results
// are bit-identical: branch b = x_j - x_i with squared length `distance2`, both supplied by the
// caller (which has computed them for its cut-off test).
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline void evaluate_pair_at(const ContactLaw& law, double friction_coefficient, const Particles& particles,
                             double time_step, const PairState& pair, const double* b, double distance2,
                             PairResult& result) {
  const std::size_t i = pair.first;
  const std::size_t j = pair.second;
  const double distance = std::sqrt(distance2);
  const double ri = particles.radius[i];
  const double rj = particles.radius[j];
  const double overlap = ri + rj - distance;
  if (overlap <= 0.0 || distance <= 0.0) {
    result = PairResult{};
    return;
  }
  const double n0 = b[0] / distance, n1 = b[1] / distance, n2 = b[2] / distance;
  const double* wi = particles.angular_velocity[i].data();
  const double* wj = particles.angular_velocity[j].data();
  // Rotate the stored shear force with the contact frame: tilt of the normal, then twist about it.
  double s0, s1, s2;
  if (pair.touching) {
    const double p0 = pair.normal[0], p1 = pair.normal[1], p2 = pair.normal[2];
    s0 = pair.shear_force[0];
    s1 = pair.shear_force[1];
    s2 = pair.shear_force[2];
    // tilt = previous_normal x normal; shear -= shear x tilt.
    subtract_cross(s0, s1, s2, p1 * n2 - p2 * n1, p2 * n0 - p0 * n2, p0 * n1 - p1 * n0);
  } else {
    // Fresh contact: previous normal = normal, so the tilt is exactly zero; shear x 0 = 0 leaves +0.
    s0 = s1 = s2 = 0.0;
  }
  const double twist =
      0.5 * time_step * (((wi[0] + wj[0]) * n0 + (wi[1] + wj[1]) * n1) + (wi[2] + wj[2]) * n2);
  subtract_cross(s0, s1, s2, twist * n0, twist * n1, twist * n2);

  const double branch_i = ri - 0.5 * overlap;
  const double branch_j = rj - 0.5 * overlap;
  const double* vi = particles.velocity[i].data();
  const double* vj = particles.velocity[j].data();
  // velocity_i = v_i + w_i x (branch_i n); velocity_j = v_j + w_j x (-branch_j n).
  const double ai0 = branch_i * n0, ai1 = branch_i * n1, ai2 = branch_i * n2;
  const double mbj = -branch_j;
  const double aj0 = mbj * n0, aj1 = mbj * n1, aj2 = mbj * n2;
  const double ui0 = vi[0] + (wi[1] * ai2 - wi[2] * ai1);
  const double ui1 = vi[1] + (wi[2] * ai0 - wi[0] * ai2);
  const double ui2 = vi[2] + (wi[0] * ai1 - wi[1] * ai0);
  const double uj0 = vj[0] + (wj[1] * aj2 - wj[2] * aj1);
  const double uj1 = vj[1] + (wj[2] * aj0 - wj[0] * aj2);
  const double uj2 = vj[2] + (wj[0] * aj1 - wj[1] * aj0);
  const double r0 = uj0 - ui0, r1 = uj1 - ui1, r2 = uj2 - ui2;
  const double rn = (r0 * n0 + r1 * n1) + r2 * n2;
  const double tv0 = r0 - rn * n0, tv1 = r1 - rn * n1, tv2 = r2 - rn * n2;

  const double kn = law.normal_stiffness(ri, rj);
  const double kt = law.stiffness_ratio * kn;
  const double ktdt = kt * time_step;
  s0 += ktdt * tv0;
  s1 += ktdt * tv1;
  s2 += ktdt * tv2;
  const double sn = (s0 * n0 + s1 * n1) + s2 * n2;
  s0 -= sn * n0;
  s1 -= sn * n1;
  s2 -= sn * n2;
  const double normal_force = kn * overlap;
  const double limit = normal_force * friction_coefficient;
  const double shear_norm = std::sqrt((s0 * s0 + s1 * s1) + s2 * s2);
  if (shear_norm > limit) {
    const double scale = shear_norm > 0.0 ? limit / shear_norm : 0.0;
    s0 *= scale;
    s1 *= scale;
    s2 *= scale;
  }
  result.touching = true;
  result.normal = Vector3(n0, n1, n2);
  result.shear_force = Vector3(s0, s1, s2);

  const double mfn = -normal_force;
  const double f0 = mfn * n0 + s0, f1 = mfn * n1 + s1, f2 = mfn * n2 + s2;
  result.force_on_first = Vector3(f0, f1, f2);
  // (branch_i n) x force, (branch_j n) x force.
  const double bj0 = branch_j * n0, bj1 = branch_j * n1, bj2 = branch_j * n2;
  result.torque_on_first = Vector3(ai1 * f2 - ai2 * f1, ai2 * f0 - ai0 * f2, ai0 * f1 - ai1 * f0);
  result.torque_on_second = Vector3(bj1 * f2 - bj2 * f1, bj2 * f0 - bj0 * f2, bj0 * f1 - bj1 * f0);
  result.normal_force = normal_force;
  result.branch_first = branch_i;
  result.branch_second = branch_j;
}
}  // namespace detail

}  // namespace suffusion::dem
