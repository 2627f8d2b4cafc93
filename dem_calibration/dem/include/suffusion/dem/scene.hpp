#pragma once
// The simulated scene: particles, walls, contact law, neighbour list and integrator, and one step.
// Forces: pair forces are evaluated in parallel (one result per pair), then reduced per particle in
// the fixed order of its adjacency; walls are summed serially. Hence the trajectory does not depend
// on the number of threads nor on their order.
#include <cstdint>
#include <vector>

#include "suffusion/dem/contact_law.hpp"
#include "suffusion/dem/integrator.hpp"
#include "suffusion/dem/neighbour_list.hpp"
#include "suffusion/dem/particles.hpp"
#include "suffusion/dem/walls.hpp"

namespace suffusion::dem {

class Scene {
 public:
  Particles particles;
  Walls walls;
  ContactLaw law;
  Integrator integrator;
  NeighbourList neighbours;
  std::vector<PairResult> pair_results;

  double time = 0.0;
  double time_step = 0.0;
  std::uint64_t step_count = 0;
  double particle_steps = 0.0;  // sum over steps of the particle count (for timings; not saved)
  double time_step_fraction = 0.3;  // dt = fraction * sqrt(m_min / k_n,max)
  double skin_fraction = 0.2;       // Verlet skin as a fraction of the mean radius

  // Reference state for strains and the eroded fraction.
  Vector3 reference_lengths = Vector3::Ones();
  double initial_mass = 0.0;
  std::size_t initial_count = 0;
  double extracted_mass = 0.0;

  // sqrt(m_min / k_n,max) over the particles (own-diameter stiffness), the collision time scale.
  double critical_time_step() const;
  void update_time_step() { time_step = time_step_fraction * critical_time_step(); }
  void set_reference();  // reference lengths, initial mass and count = current

  // Evaluates all forces at the current positions (rebuilds the neighbour list if needed). Does
  // nothing if they are already current: evaluating updates the shear springs, so it must happen
  // exactly once per configuration.
  void compute_forces();
  // To be called after changing positions or radii from outside step().
  void invalidate_forces() { forces_valid_ = false; }
  bool forces_valid() const { return forces_valid_; }
  // One full step: forces, integration, wall motion.
  void step();
  // Removes particles (indices into the current arrays), adds their mass to the extracted mass.
  void remove_particles(const std::vector<std::size_t>& indices);
  void rebuild_neighbours();
  // The committed contact state of pair p. step() commits lazily: the new states stay in
  // pair_results and are copied into neighbours.pairs by the next force evaluation (in the same
  // pass over the pairs) or before the neighbour list is rebuilt; until then, read the state here.
  PairState contact_state(std::size_t p) const;

 private:
  void commit_contacts();  // copies pending contact states into neighbours.pairs (if any)
  bool forces_valid_ = false;
  bool commit_pending_ = false;
};

}  // namespace suffusion::dem
