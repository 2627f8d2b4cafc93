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

PairState Scene::contact_state(std::size_t p) const {
  PairState state = neighbours.pairs[p];
  if (commit_pending_) {
    const PairResult& r = pair_results[p];
    state.touching = r.touching;
    if (r.touching) {
      state.normal = r.normal;
      state.shear_force = r.shear_force;
    }
  }
  return state;
}

void Scene::commit_contacts() {
  if (!commit_pending_) return;
  commit_pending_ = false;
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
}

void Scene::rebuild_neighbours() {
  commit_contacts();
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
  // A step taken since the last evaluation left its contact states in pair_results: commit them
  // here, pair by pair, in the same pass (each pair is read and written by one iteration only).
  const bool commit = commit_pending_;
  commit_pending_ = false;
  PairState* const pairs = neighbours.pairs.data();
  PairResult* const results = pair_results.data();
  const Vector3* const position = particles.position.data();
  const double* const radius = particles.radius.data();
#pragma omp parallel for schedule(static)
  for (long long p = 0; p < pair_count; ++p) {
    PairState& pair = pairs[p];
    PairResult& r = results[p];
    if (commit) {
      pair.touching = r.touching;
      if (r.touching) {
        pair.normal = r.normal;
        pair.shear_force = r.shear_force;
      }
    }
    const double* xi = position[pair.first].data();
    const double* xj = position[pair.second].data();
    const double b[3] = {xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
    const double distance2 = (b[0] * b[0] + b[1] * b[1]) + b[2] * b[2];
    const double reach = radius[pair.first] + radius[pair.second];
    if (!pair.touching && distance2 >= reach * reach) {
      // Keep "not touching => all forces zero" for every slot, so the reduction needs no test.
      if (r.touching) r = PairResult{};
      continue;
    }
    detail::evaluate_pair_at(law, mu, particles, dt, pair, b, distance2, r);
  }
  const long long n = static_cast<long long>(particles.size());
  const std::uint32_t* const offset = neighbours.offset.data();
  const std::uint32_t* const entry_pair = neighbours.entry_pair.data();
  const std::uint8_t* const entry_is_first = neighbours.entry_is_first.data();
  Vector3* const force_out = particles.force.data();
  Vector3* const torque_out = particles.torque.data();
#pragma omp parallel for schedule(static)
  for (long long ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    // Slots of pairs that are not touching hold exact zeros: adding +-0 to a sum that starts at +0
    // changes no bit, so this equals skipping them (same order, same sums).
    double f0 = 0.0, f1 = 0.0, f2 = 0.0, t0 = 0.0, t1 = 0.0, t2 = 0.0;
    for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e) {
      const PairResult& r = results[entry_pair[e]];
      const bool first = entry_is_first[e] != 0;
      const double* f = r.force_on_first.data();
      const double* t = first ? r.torque_on_first.data() : r.torque_on_second.data();
      // a - b == a + (-b) exactly.
      const double sign = first ? 1.0 : -1.0;
      f0 += sign * f[0];
      f1 += sign * f[1];
      f2 += sign * f[2];
      t0 += t[0];
      t1 += t[1];
      t2 += t[2];
    }
    force_out[i] = Vector3(f0, f1, f2);
    torque_out[i] = Vector3(t0, t1, t2);
  }
  walls.apply(law, particles);
  forces_valid_ = true;
}

void Scene::step() {
  compute_forces();
  // The new contact states are committed by the next evaluation (see contact_state()).
  commit_pending_ = true;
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
