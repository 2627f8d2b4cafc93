#pragma once
// Step 3 (and 5): drained triaxial compression. Axial (z) walls move at an imposed true strain rate,
// lateral walls are servo-controlled at sigma_3.
#include <cstdint>
#include <functional>

#include "suffusion/dem/protocol.hpp"

namespace suffusion::dem {

struct TriaxialParameters {
  double confining_stress = 100e3;
  double axial_strain = 0.25;          // stop at this axial strain (from the scene's reference state)
  double inertial_number = 1e-3;       // sets the strain rate, unless strain_rate > 0
  double strain_rate = 0.0;
  double servo_rate_factor = 5.0;      // lateral servo speed cap, in multiples of the axial strain rate
  double record_strain_interval = 1e-3;  // one record per this much axial strain
  double stop_at_eta = 0.0;            // > 0: stop once q/p reaches it (loading before an extraction)
};

struct TriaxialResult {
  double peak_eta = 0.0;
  double final_eta = 0.0;
  double strain_rate = 0.0;
  double inertial_number = 0.0;
  bool reached_eta = false;
  std::uint64_t steps = 0;
};

TriaxialResult triaxial(Scene& scene, const TriaxialParameters& parameters, const Hooks& hooks = {});

}  // namespace suffusion::dem
