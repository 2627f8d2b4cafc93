#pragma once
// Step 2: isotropic compaction by radius expansion inside fixed walls, with a compaction friction,
// until the wall stress reaches the target; then friction set to its testing value and the sample
// stabilised under servo-controlled walls at the target stress.
#include <cstdint>

#include "suffusion/dem/protocol.hpp"

namespace suffusion::dem {

struct CompactionParameters {
  double target_stress = 100e3;
  double compaction_friction_deg = 5.0;
  double friction_deg = 35.0;
  // Radius growth per step: g - 1 = rate * (1 - sigma / target), rate = gas_rate while the mean wall
  // stress is below 1 % of the target, then rate = rate_near_target (quasi-static servo on radii).
  double gas_rate = 1e-4;
  double rate_near_target = 2e-6;
  double expansion_tolerance = 0.02;  // |sigma / target - 1| to end the expansion
  EquilibriumCriteria equilibrium{};
  std::uint64_t max_steps = 5'000'000;
};

struct CompactionResult {
  bool converged = false;
  std::uint64_t expansion_steps = 0;
  std::uint64_t stabilisation_steps = 0;
};

CompactionResult compact(Scene& scene, const CompactionParameters& parameters, const Hooks& hooks = {});

}  // namespace suffusion::dem
