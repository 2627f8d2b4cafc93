#include "suffusion/dem/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace suffusion::dem {

bool in_equilibrium(const Scene& scene, const Measures& m, const EquilibriumCriteria& criteria) {
  if (!(m.unbalanced < criteria.unbalanced)) return false;
  for (int w = 0; w < 6; ++w) {
    const Wall& wall = scene.walls.wall[w];
    if (wall.control != WallControl::stress) continue;
    const double s = scene.walls.wall_stress(w);
    if (!(std::abs(s / wall.target_stress - 1.0) < criteria.stress_tolerance)) return false;
  }
  return true;
}

double strain_rate_for_inertial_number(const Scene& scene, double inertial_number, double pressure) {
  const double d = 2.0 * scene.particles.mean_radius();
  return inertial_number / (d * std::sqrt(scene.particles.density / pressure));
}

double inertial_number(const Scene& scene, double strain_rate, double pressure) {
  const double d = 2.0 * scene.particles.mean_radius();
  return strain_rate * d * std::sqrt(scene.particles.density / pressure);
}

ProgressClock::ProgressClock(double interval)
    : start_(std::chrono::steady_clock::now()), last_(start_), interval_(interval) {}

bool ProgressClock::due() {
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < interval_) return false;
  last_ = now;
  return true;
}

double ProgressClock::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

long long run_to_equilibrium(Scene& scene, const EquilibriumCriteria& criteria, std::uint64_t budget,
                             const Hooks& hooks, const std::string& stage,
                             const std::function<bool(const Measures&)>& abort,
                             std::uint64_t record_interval) {
  ProgressClock clock;
  scene.compute_forces();
  Measures m = measure(scene);
  std::uint64_t taken = 0;
  while (true) {
    if (in_equilibrium(scene, m, criteria)) return static_cast<long long>(taken);
    if (abort && abort(m)) return -1;
    if (taken >= budget) return -1;
    for (int k = 0; k < criteria.check_interval; ++k) {
      scene.step();
      ++taken;
      if (record_interval > 0 && hooks.record && taken % record_interval == 0) {
        scene.compute_forces();
        hooks.record(scene, measure(scene), stage);
      }
    }
    scene.compute_forces();
    m = measure(scene);
    if (!std::isfinite(m.unbalanced) || !std::isfinite(m.p))
      throw std::runtime_error("the simulation diverged (non-finite state) in stage " + stage);
    if (hooks.progress && clock.due()) {
      Progress pr;
      pr.stage = stage;
      pr.quantity = "unbalanced";
      pr.value = m.unbalanced;
      pr.target = criteria.unbalanced;
      pr.unbalanced = m.unbalanced;
      pr.steps_per_second = static_cast<double>(taken) / std::max(1e-9, clock.elapsed());
      pr.step = scene.step_count;
      hooks.progress(pr);
    }
  }
}

}  // namespace suffusion::dem
