#include "suffusion/material/law.hpp"

#include "suffusion/material/law_base.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace suffusion::material
{
namespace
{
/// Ranks the statuses so that the worst wins a batch.
int severity(IntegrationStatus status)
{
  switch (status)
  {
    case IntegrationStatus::ok: return 0;
    case IntegrationStatus::needs_smaller_step: return 1;
    case IntegrationStatus::failed: return 2;
  }
  return 2;
}
}  // namespace

double reduced_angle_deg(double angle_deg, double factor)
{
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw std::invalid_argument("the strength reduction factor must be finite and positive");
  const double degree = std::acos(-1.0) / 180.0;
  return std::atan(std::tan(angle_deg * degree) / factor) / degree;
}

void fold_report(BatchReport &batch, int point, const IntegrationReport &report)
{
  batch.newton_iterations += report.newton_iterations;
  batch.suggested_step_factor = std::min(batch.suggested_step_factor, report.suggested_step_factor);
  if (report.tension_cutoff)
    ++batch.tension_cutoff_points;
  if (severity(report.status) > severity(batch.status))
  {
    batch.status = report.status;
    batch.decisive_point = point;
  }
}
}  // namespace suffusion::material
