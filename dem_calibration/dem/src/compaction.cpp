#include "suffusion/dem/compaction.hpp"

#include <algorithm>
#include <cmath>

namespace suffusion::dem {

CompactionResult compact(Scene& scene, const CompactionParameters& parameters, const Hooks& hooks) {
  CompactionResult result;
  const double target = parameters.target_stress;
  scene.law.friction_deg = parameters.compaction_friction_deg;
  for (Wall& w : scene.walls.wall) w.control = WallControl::fixed;
  ProgressClock clock;
  const std::uint64_t start = scene.step_count;
  // Expansion with fixed walls.
  while (scene.step_count - start < parameters.max_steps) {
    scene.compute_forces();
    const double sigma = (scene.walls.stress(0) + scene.walls.stress(1) + scene.walls.stress(2)) / 3.0;
    const double error = 1.0 - sigma / target;
    if ((scene.step_count - start) % parameters.equilibrium.check_interval == 0 &&
        std::abs(error) < parameters.expansion_tolerance) {
      const Measures m = measure(scene);
      if (m.unbalanced < parameters.equilibrium.unbalanced) break;
    }
    const double rate = sigma < 0.01 * target ? parameters.gas_rate : parameters.rate_near_target;
    const double growth = 1.0 + rate * std::clamp(error, -1.0, 1.0);
    scene.step();
    if (growth != 1.0) {
      for (std::size_t i = 0; i < scene.particles.size(); ++i)
        scene.particles.set_radius(i, scene.particles.radius[i] * growth);
      scene.invalidate_forces();
    }
    if ((scene.step_count - start) % 1000 == 0) scene.update_time_step();
    if (hooks.progress && clock.due()) {
      Progress pr;
      pr.stage = "compaction (radius expansion)";
      pr.quantity = "mean wall stress [kPa]";
      pr.value = sigma / 1e3;
      pr.target = target / 1e3;
      pr.steps_per_second = static_cast<double>(scene.step_count - start) / std::max(1e-9, clock.elapsed());
      pr.step = scene.step_count;
      hooks.progress(pr);
    }
  }
  result.expansion_steps = scene.step_count - start;
  scene.update_time_step();
  // Testing friction, servo walls, stabilisation.
  scene.law.friction_deg = parameters.friction_deg;
  scene.walls.set_all_stress(target);
  const std::uint64_t budget = parameters.max_steps > result.expansion_steps ? parameters.max_steps - result.expansion_steps : 0;
  const long long taken = run_to_equilibrium(scene, parameters.equilibrium, budget, hooks, "stabilisation");
  result.converged = taken >= 0 && result.expansion_steps < parameters.max_steps;
  result.stabilisation_steps = scene.step_count - start - result.expansion_steps;
  for (auto& p : scene.particles.velocity) p.setZero();
  for (auto& w : scene.particles.angular_velocity) w.setZero();
  scene.invalidate_forces();
  scene.set_reference();
  return result;
}

}  // namespace suffusion::dem
