#include "suffusion/dem/triaxial.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace suffusion::dem {

TriaxialResult triaxial(Scene& scene, const TriaxialParameters& parameters, const Hooks& hooks) {
  TriaxialResult result;
  const double rate = parameters.strain_rate > 0.0
                          ? parameters.strain_rate
                          : strain_rate_for_inertial_number(scene, parameters.inertial_number, parameters.confining_stress);
  result.strain_rate = rate;
  result.inertial_number = inertial_number(scene, rate, parameters.confining_stress);
  Walls& walls = scene.walls;
  for (int w = 0; w < 4; ++w) {
    walls.wall[w].control = WallControl::stress;
    walls.wall[w].target_stress = parameters.confining_stress;
  }
  walls.wall[4].control = WallControl::velocity;
  walls.wall[5].control = WallControl::velocity;
  walls.servo_max_strain_rate = parameters.servo_rate_factor * rate;
  ProgressClock clock;
  const std::uint64_t start = scene.step_count;
  scene.compute_forces();
  Measures m = measure(scene);
  result.peak_eta = m.eta;
  double next_record = m.strain[2];
  const double initial_strain = m.strain[2];
  while (true) {
    scene.compute_forces();
    const double axial = (scene.reference_lengths[2] - walls.length(2)) / scene.reference_lengths[2];
    const bool record_due = axial >= next_record;
    const bool check_eta = parameters.stop_at_eta > 0.0 && (scene.step_count - start) % 20 == 0;
    if (record_due || check_eta || axial >= parameters.axial_strain) {
      m = measure(scene);
      if (!std::isfinite(m.p) || !std::isfinite(m.unbalanced))
        throw std::runtime_error("the simulation diverged (non-finite state) in the triaxial");
      result.peak_eta = std::max(result.peak_eta, m.eta);
      if (record_due) {
        if (hooks.record) hooks.record(scene, m, "triaxial");
        next_record += parameters.record_strain_interval;
      }
      if (parameters.stop_at_eta > 0.0 && m.eta >= parameters.stop_at_eta) {
        result.reached_eta = true;
        break;
      }
      if (axial >= parameters.axial_strain) break;
    }
    const double half_speed = 0.5 * rate * walls.length(2);
    walls.wall[4].velocity = half_speed;
    walls.wall[5].velocity = -half_speed;
    scene.step();
    if (hooks.progress && clock.due()) {
      Progress pr;
      pr.stage = parameters.stop_at_eta > 0.0 ? "triaxial loading to eta" : "triaxial";
      pr.quantity = "axial strain";
      pr.value = axial;
      pr.target = parameters.axial_strain;
      pr.unbalanced = m.unbalanced;
      pr.steps_per_second = static_cast<double>(scene.step_count - start) / std::max(1e-9, clock.elapsed());
      const double strain_per_second = (axial - initial_strain) / std::max(1e-9, clock.elapsed());
      pr.seconds_left = strain_per_second > 0.0 ? (parameters.axial_strain - axial) / strain_per_second : -1.0;
      pr.step = scene.step_count;
      hooks.progress(pr);
    }
  }
  walls.wall[4].velocity = 0.0;
  walls.wall[5].velocity = 0.0;
  result.final_eta = m.eta;
  result.steps = scene.step_count - start;
  return result;
}

}  // namespace suffusion::dem
