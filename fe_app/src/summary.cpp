#include "suffusion/fe/summary.hpp"

namespace suffusion::fe
{
namespace
{
nlohmann::json optional_number(const std::optional<double> &value)
{
  return value ? nlohmann::json(*value) : nlohmann::json();
}

nlohmann::json trial_json(const StrengthReductionTrial &trial)
{
  return {{"factor", trial.factor},
          {"held", trial.held},
          {"reached", trial.reached},
          {"iterations", trial.iterations},
          {"monitor_motion", trial.monitor_motion},
          {"reason", trial.reason},
          {"failed_before", trial.failed_before},
          {"continued_from", optional_number(trial.continued_from)},
          {"time_reached", optional_number(trial.time_reached)},
          {"outlasted_by", optional_number(trial.outlasted_by)}};
}

/// A path's points as {omega, <name>} and its verdict.
void add_path(nlohmann::json &json, const LimitPath &path, const std::string &name)
{
  nlohmann::json points = nlohmann::json::array();
  for (const PathPoint &point : path.points)
    points.push_back({{"omega", point.work}, {name, point.parameter}, {"work_controlled", point.controlled}});
  json["limit_reached"] = path.verdict.reached;
  json["limit"] = path.verdict.how;
  json["path"] = points;
}

nlohmann::json factor_of_safety_json(const FactorOfSafety &entry)
{
  if (entry.reduction.path)
  {
    nlohmann::json json = {{"t", entry.time},
                           {"fe_max", entry.fe_max},
                           {"fos", entry.reduction.factor_of_safety()},
                           {"label", entry.label}};
    add_path(json, *entry.reduction.path, "lambda");
    return json;
  }
  nlohmann::json trials = nlohmann::json::array();
  for (const StrengthReductionTrial &trial : entry.reduction.trials)
    trials.push_back(trial_json(trial));
  return {{"t", entry.time},
          {"fe_max", entry.fe_max},
          {"fos", entry.reduction.factor_of_safety()},
          {"label", entry.label},
          {"bracket", {entry.reduction.lower, optional_number(entry.reduction.upper)}},
          {"trials", trials}};
}

nlohmann::json erosion_json(const ErosionSummary &erosion)
{
  const ErosionResult &result = erosion.result;
  nlohmann::json json = {{"completed", result.completed},
                         {"reason", result.reason},
                         {"t_reached", result.time},
                         {"fe_max_reached", result.fe_max},
                         {"steps", result.records.size()}};
  if (!result.records.empty())
    json["monitor_displacement"] = std::vector<double>(result.records.back().monitor.begin(),
                                                       result.records.back().monitor.begin() + erosion.dimension);
  if (!result.completed && !erosion.limit)
  {
    json["monitor_rate_ratio"] = result.rate_ratio;
    json["runaway"] = result.runaway;
  }
  if (erosion.limit)
    add_path(json, erosion.limit->path, "t");
  return json;
}
}  // namespace

nlohmann::json RunSummary::to_json() const
{
  nlohmann::json summary;
  summary["scene"] = scene;
  summary["dimension"] = dimension;
  summary["cells"] = cells;
  summary["dofs"] = dofs;
  summary["element_degree"] = element_degree;
  summary["ranks"] = ranks;
  summary["threads_per_rank"] = threads_per_rank;
  summary["partition"] = partition;
  summary["fos_at"] = nlohmann::json::array();
  for (const FactorOfSafety &entry : factors_of_safety)
    summary["fos_at"].push_back(factor_of_safety_json(entry));
  summary["fos_initial"] = nullptr;
  if (initial_reduction)
  {
    summary["fos_initial"] = factors_of_safety[*initial_reduction].reduction.factor_of_safety();
    if (!factors_of_safety[*initial_reduction].reduction.path)
      summary["fos_bracket"] = summary["fos_at"][*initial_reduction]["bracket"];
  }
  summary["failed"] = failed;
  summary["fe_at_failure"] = optional_number(fe_at_failure);
  summary["t_at_failure"] = optional_number(t_at_failure);
  if (failure_stage)
    summary["failure_stage"] = *failure_stage;
  if (failure_evidence)
    summary["failure_evidence"] = *failure_evidence;
  if (fos_before_failure)
    summary["fos_before_failure"] = *fos_before_failure;
  if (monitor_displacement_gravity)
    summary["monitor_displacement_gravity"] = *monitor_displacement_gravity;
  if (erosion)
    summary["erosion"] = erosion_json(*erosion);
  summary["newton_iterations_total"] = newton_iterations_total;
  summary["linear_solver"] = linear_solver;
  summary["linear_iterations_total"] = linear_iterations_total;
  summary["wall_seconds"] = wall_seconds;
  summary["timings"] = {{"material_updates", timings.material_updates},
                        {"assembly", timings.assembly},
                        {"linear_solve", timings.linear_solve},
                        {"output", timings.output}};
  return summary;
}
}  // namespace suffusion::fe
