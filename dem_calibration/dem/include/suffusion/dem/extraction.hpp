#pragma once
// Step 4: particle extraction at constant stress from a state at a given eta = q/p.
// The state is reached by triaxial loading from the isotropic state, then held by servo-controlling
// all six walls at the current stresses. Criteria: "size" removes the smallest remaining particle;
// "size-load" removes, among the candidate fines (the smallest particles making up the first 5 % of
// the initial mass), the one with the lowest m^p = tr(M^p). After each removal the sample is run to
// equilibrium. Stops at fe_max or at failure (axial strain beyond the failure strain, or no
// equilibrium within the step budget).
// Floating candidates (m^p = 0: no contact at all) are removed together: removing a particle that
// carries no force changes no force, so this is exactly one-at-a-time removal without idle checks.
#include <cstdint>
#include <string>

#include "suffusion/dem/protocol.hpp"
#include "suffusion/dem/triaxial.hpp"

namespace suffusion::dem {

enum class ExtractionCriterion { size, size_load };

struct ExtractionParameters {
  double eta = 0.0;
  ExtractionCriterion criterion = ExtractionCriterion::size_load;
  double fe_max = 0.05;
  double candidate_fraction = 0.05;  // mass fraction defining the candidate fines
  double batch_fe = 0.0;             // > 0: remove this much mass per equilibrium (speed option)
  double failure_axial_strain = 0.2;
  std::uint64_t equilibrium_budget = 200'000;  // steps allowed to find equilibrium after a removal
  EquilibriumCriteria equilibrium{};
  TriaxialParameters loading{};  // used to reach eta (confining stress, rate)
  double continue_axial_strain = 0.0;  // > 0: continued triaxial of the degraded sample to this strain
};

struct ExtractionResult {
  bool reached_eta = false;
  bool failed = false;
  double fe_at_failure = -1.0;  // < 0: none
  std::string failure_reason;
  double eta_hold = 0.0;
  std::size_t removed = 0;
  std::size_t removed_floating = 0;
  double fe = 0.0;
  double peak_eta = 0.0;  // over loading and continued triaxial
  double final_eta = 0.0;
  std::uint64_t steps = 0;
};

ExtractionResult extract(Scene& scene, const ExtractionParameters& parameters, const Hooks& hooks = {});

}  // namespace suffusion::dem
