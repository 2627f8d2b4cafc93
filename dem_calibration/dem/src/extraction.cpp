#include "suffusion/dem/extraction.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_set>
#include <vector>

namespace suffusion::dem {

namespace {
// Candidate fines: smallest particles (ties by identifier) making up `fraction` of the mass.
std::unordered_set<std::uint32_t> candidate_fines(const Scene& scene, double fraction) {
  const Particles& p = scene.particles;
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return p.radius[a] < p.radius[b] || (p.radius[a] == p.radius[b] && p.identifier[a] < p.identifier[b]);
  });
  std::unordered_set<std::uint32_t> out;
  double mass = 0.0;
  const double limit = fraction * scene.initial_mass;
  for (std::size_t i : order) {
    if (mass >= limit) break;
    out.insert(p.identifier[i]);
    mass += p.mass[i];
  }
  return out;
}
}  // namespace

ExtractionResult extract(Scene& scene, const ExtractionParameters& parameters, const Hooks& hooks) {
  ExtractionResult result;
  const double sigma3 = parameters.loading.confining_stress;
  // 1. Loading to eta.
  if (parameters.eta > 0.0) {
    TriaxialParameters loading = parameters.loading;
    loading.stop_at_eta = parameters.eta;
    loading.axial_strain = parameters.failure_axial_strain;
    const TriaxialResult t = triaxial(scene, loading, hooks);
    result.peak_eta = t.peak_eta;
    result.steps += t.steps;
    if (!t.reached_eta) {
      result.failed = true;
      result.failure_reason = "eta not reached by triaxial loading (peak " + std::to_string(t.peak_eta) + ")";
      result.final_eta = t.final_eta;
      return result;
    }
  }
  result.reached_eta = true;
  // 2. Hold: all walls servo at the stresses of this eta.
  const double eta = parameters.eta;
  const double sigma1 = sigma3 * (3.0 + 2.0 * eta) / (3.0 - eta);
  Walls& walls = scene.walls;
  for (int w = 0; w < 4; ++w) {
    walls.wall[w].control = WallControl::stress;
    walls.wall[w].target_stress = sigma3;
  }
  for (int w = 4; w < 6; ++w) {
    walls.wall[w].control = WallControl::stress;
    walls.wall[w].target_stress = sigma1;
  }
  const double reference_rate = strain_rate_for_inertial_number(scene, parameters.loading.inertial_number, sigma3);
  walls.servo_max_strain_rate = parameters.loading.servo_rate_factor *
                                (parameters.loading.strain_rate > 0 ? parameters.loading.strain_rate : reference_rate);
  const std::uint64_t start = scene.step_count;
  const auto abort = [&](const Measures& m) { return m.strain[2] > parameters.failure_axial_strain; };
  long long taken = run_to_equilibrium(scene, parameters.equilibrium, parameters.equilibrium_budget, hooks, "hold", abort);
  scene.compute_forces();
  Measures m = measure(scene);
  result.eta_hold = m.eta;
  if (hooks.record) hooks.record(scene, m, "hold");
  if (taken < 0) {
    result.failed = true;
    result.fe_at_failure = 0.0;
    result.failure_reason = "no equilibrium at the initial state";
  }
  // 3. Removals.
  std::unordered_set<std::uint32_t> candidates = candidate_fines(scene, parameters.candidate_fraction);
  ProgressClock clock;
  while (!result.failed && scene.extracted_mass < parameters.fe_max * scene.initial_mass * (1.0 - 1e-12)) {
    scene.compute_forces();
    const Particles& p = scene.particles;
    std::vector<std::size_t> pool;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (parameters.criterion == ExtractionCriterion::size || candidates.count(p.identifier[i])) pool.push_back(i);
    if (pool.empty()) break;
    const std::vector<double> moment = internal_moment_traces(scene);
    double mean_moment = 0.0;
    for (std::size_t i : pool) mean_moment += moment[i];
    mean_moment /= static_cast<double>(pool.size());
    auto by_size = [&](std::size_t a, std::size_t b) {
      return p.radius[a] < p.radius[b] || (p.radius[a] == p.radius[b] && p.identifier[a] < p.identifier[b]);
    };
    if (parameters.criterion == ExtractionCriterion::size)
      std::sort(pool.begin(), pool.end(), by_size);
    else
      std::sort(pool.begin(), pool.end(), [&](std::size_t a, std::size_t b) {
        return moment[a] < moment[b] || (moment[a] == moment[b] && by_size(a, b));
      });
    std::vector<std::size_t> batch;
    double batch_mass = 0.0;
    const double remaining = parameters.fe_max * scene.initial_mass - scene.extracted_mass;
    bool floating_batch = false;
    for (std::size_t i : pool) {
      if (batch_mass >= remaining) break;
      const bool floating = parameters.criterion == ExtractionCriterion::size_load && moment[i] == 0.0;
      if (!batch.empty() && !floating_batch && !floating && batch_mass >= parameters.batch_fe * scene.initial_mass) break;
      if (!batch.empty() && floating_batch && !floating) break;
      if (batch.empty()) floating_batch = floating;
      batch.push_back(i);
      batch_mass += p.mass[i];
    }
    // Report the removals before the arrays change.
    double running_mass = scene.extracted_mass;
    for (std::size_t i : batch) {
      const double normalised = mean_moment > 0.0 ? moment[i] / mean_moment : 0.0;
      running_mass += p.mass[i];
      if (hooks.removed) hooks.removed(p.identifier[i], p.radius[i], normalised, running_mass / scene.initial_mass);
      candidates.erase(p.identifier[i]);
      if (floating_batch) ++result.removed_floating;
    }
    result.removed += batch.size();
    scene.remove_particles(batch);
    taken = run_to_equilibrium(scene, parameters.equilibrium, parameters.equilibrium_budget, hooks,
                               "extraction", abort, 2000);
    scene.compute_forces();
    m = measure(scene);
    if (hooks.record) hooks.record(scene, m, "extraction");
    if (taken < 0) {
      result.failed = true;
      result.fe_at_failure = m.fe;
      result.failure_reason = m.strain[2] > parameters.failure_axial_strain
                                  ? "axial strain beyond the failure strain"
                                  : "no equilibrium within the step budget";
    }
    if (hooks.progress && clock.due()) {
      Progress pr;
      pr.stage = "extraction";
      pr.quantity = "fe";
      pr.value = m.fe;
      pr.target = parameters.fe_max;
      pr.unbalanced = m.unbalanced;
      pr.steps_per_second = static_cast<double>(scene.step_count - start) / std::max(1e-9, clock.elapsed());
      const double fe_rate = m.fe / std::max(1e-9, clock.elapsed());
      pr.seconds_left = fe_rate > 0.0 ? (parameters.fe_max - m.fe) / fe_rate : -1.0;
      pr.step = scene.step_count;
      hooks.progress(pr);
    }
  }
  result.fe = scene.initial_mass > 0 ? scene.extracted_mass / scene.initial_mass : 0.0;
  result.steps += scene.step_count - start;
  result.final_eta = m.eta;
  result.peak_eta = std::max(result.peak_eta, m.eta);
  if (hooks.snapshot) hooks.snapshot(scene, "after_extraction");
  // 5. Continued triaxial of a sample that stayed stable.
  if (!result.failed && parameters.continue_axial_strain > 0.0) {
    TriaxialParameters continued = parameters.loading;
    continued.stop_at_eta = 0.0;
    continued.axial_strain = parameters.continue_axial_strain;
    const TriaxialResult t = triaxial(scene, continued, hooks);
    result.peak_eta = std::max(result.peak_eta, t.peak_eta);
    result.final_eta = t.final_eta;
    result.steps += t.steps;
  }
  return result;
}

}  // namespace suffusion::dem
