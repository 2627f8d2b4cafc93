#pragma once
// Verlet neighbour list built on a cell grid. Candidate pairs are those closer than r_i + r_j + skin;
// the list is rebuilt when a displacement or a radius growth could have used up half the skin.
// Pairs are sorted by (first, second) and each particle's adjacency is sorted by partner, so the
// per-particle force sums do not depend on when the list was built or on the thread count.
#include <cstdint>
#include <vector>

#include "suffusion/dem/contact_law.hpp"
#include "suffusion/dem/particles.hpp"

namespace suffusion::dem {

class NeighbourList {
 public:
  double skin = 0.0;
  std::vector<PairState> pairs;
  // Adjacency in compressed rows: entries of particle k are [offset[k], offset[k+1]).
  std::vector<std::uint32_t> offset;
  std::vector<std::uint32_t> entry_pair;
  std::vector<std::uint8_t> entry_is_first;
  std::uint64_t builds = 0;

  bool needs_rebuild(const Particles& particles) const;
  // Rebuilds the candidate pairs; the contact state (normal, shear spring) of touching pairs is
  // carried over through the particles' persistent identifiers.
  void build(const Particles& particles);

 private:
  std::vector<Vector3> reference_position_;
  std::vector<double> reference_radius_;
  std::vector<std::uint32_t> reference_identifier_;
};

}  // namespace suffusion::dem
