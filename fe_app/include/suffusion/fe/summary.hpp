#pragma once
// What a run reports in summary.json, as a type: the run's answers (the factors of safety, the
// verdict) apart from how they were found (the trials, the erosion's progress, the timings).

#include "suffusion/fe/equilibrium.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

namespace suffusion::fe
{
/// One strength reduction of the run.
struct FactorOfSafety
{
  double time = 0, fe_max = 0;
  std::string label;  ///< "before erosion", "t = 0.0500", "just before failure", ...
  StrengthReductionResult reduction;
};

/// Where the erosion stage ended.
struct ErosionSummary
{
  ErosionResult result;
  unsigned int dimension = 2;
  /// The path past the last converged step (Limit point/Method = continuation) when it stopped.
  std::optional<ErosionLimit> limit;
};

struct RunSummary
{
  std::string scene;
  unsigned int dimension = 2, element_degree = 1, ranks = 1, threads_per_rank = 1;
  unsigned long cells = 0, dofs = 0;
  nlohmann::json partition;  ///< cells and weight per rank

  std::optional<std::vector<double>> monitor_displacement_gravity;  ///< none: gravity failed
  std::vector<FactorOfSafety> factors_of_safety;
  std::optional<std::size_t> initial_reduction;  ///< which of them is before erosion
  std::optional<ErosionSummary> erosion;

  /// The verdict: gravity failed, or the erosion failed the dike (by a runaway monitor or with no
  /// margin left), at fe and t.
  bool failed = false;
  std::optional<std::string> failure_stage, failure_evidence;
  std::optional<double> fe_at_failure, t_at_failure, fos_before_failure;

  unsigned int newton_iterations_total = 0, linear_iterations_total = 0;
  std::string linear_solver;
  double wall_seconds = 0;
  Timings timings;

  nlohmann::json to_json() const;
  /// Whether a factor of safety or the erosion was found along a continuation path.
  bool followed_a_path() const
  {
    return (erosion && erosion->limit) || std::any_of(factors_of_safety.begin(), factors_of_safety.end(),
                                                     [](const FactorOfSafety &entry) { return entry.reduction.path; });
  }
};
}  // namespace suffusion::fe
