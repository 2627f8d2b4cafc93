#include "suffusion/dem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace suffusion::dem {

double Scene::critical_time_step() const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < particles.size(); ++i)
    best = std::min(best, std::sqrt(particles.mass[i] / law.wall_stiffness(particles.radius[i])));
  return best;
}

void Scene::set_reference() {
  for (int a = 0; a < 3; ++a) reference_lengths[a] = walls.length(a);
  initial_mass = particles.total_mass();
  initial_count = particles.size();
  extracted_mass = 0.0;
}

void Scene::rebuild_neighbours() {
  neighbours.skin = skin_fraction * particles.mean_radius();
  neighbours.build(particles);
}

void Scene::compute_forces() {
  if (forces_valid_) return;
  if (neighbours.skin <= 0.0 || neighbours.needs_rebuild(particles)) rebuild_neighbours();
  const long long pair_count = static_cast<long long>(neighbours.pairs.size());
  pair_results.resize(neighbours.pairs.size());
  const double dt = time_step;
  const double mu = law.friction_coefficient();
#pragma omp parallel for schedule(static)
  for (long long p = 0; p < pair_count; ++p) {
    const PairState& pair = neighbours.pairs[p];
    const Vector3& xi = particles.position[pair.first];
    const Vector3& xj = particles.position[pair.second];
    const double reach = particles.radius[pair.first] + particles.radius[pair.second];
    if (!pair.touching && (xj - xi).squaredNorm() >= reach * reach) {
      pair_results[p].touching = false;
      continue;
    }
    evaluate_pair(law, mu, particles, dt, pair, pair_results[p]);
  }
  const long long n = static_cast<long long>(particles.size());
#pragma omp parallel for schedule(static)
  for (long long ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    Vector3 force = Vector3::Zero();
    Vector3 torque = Vector3::Zero();
    for (std::uint32_t e = neighbours.offset[i]; e < neighbours.offset[i + 1]; ++e) {
      const std::uint32_t p = neighbours.entry_pair[e];
      const PairResult& r = pair_results[p];
      if (!r.touching) continue;
      if (neighbours.entry_is_first[e]) {
        force += r.force_on_first;
        torque += r.torque_on_first;
      } else {
        force -= r.force_on_first;
        torque += r.torque_on_second;
      }
    }
    particles.force[i] = force;
    particles.torque[i] = torque;
  }
  walls.apply(law, particles);
  forces_valid_ = true;
}

void Scene::step() {
  compute_forces();
  const long long pair_count = static_cast<long long>(neighbours.pairs.size());
#pragma omp parallel for schedule(static)
  for (long long p = 0; p < pair_count; ++p) {
    PairState& pair = neighbours.pairs[p];
    const PairResult& r = pair_results[p];
    pair.touching = r.touching;
    if (r.touching) {
      pair.normal = r.normal;
      pair.shear_force = r.shear_force;
    }
  }
  integrator.step(particles, time_step);
  walls.move(time_step);
  forces_valid_ = false;
  time += time_step;
  ++step_count;
  particle_steps += static_cast<double>(particles.size());
}

void Scene::remove_particles(const std::vector<std::size_t>& requested) {
  std::vector<std::size_t> indices = requested;
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  for (std::size_t i : indices)
    if (i < particles.size()) extracted_mass += particles.mass[i];
  particles.remove(indices);
  rebuild_neighbours();
  pair_results.assign(neighbours.pairs.size(), PairResult{});
  forces_valid_ = false;
}

}  // namespace suffusion::dem
