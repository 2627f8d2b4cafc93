#include "suffusion/material/law.hpp"

#include "suffusion/material/law_base.hpp"

#include "suffusion/material/chang_hicher_material.hpp"
#include "suffusion/material/linear_elastic.hpp"
#include "suffusion/material/mohr_coulomb.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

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

std::unique_ptr<MaterialLaw> make_law(const MaterialCard &card)
{
  try
  {
    return std::visit(
        [](const auto &parameters) -> std::unique_ptr<MaterialLaw> {
          using Parameters = std::decay_t<decltype(parameters)>;
          if constexpr (std::is_same_v<Parameters, ChangHicherParameters>)
            return std::make_unique<ChangHicherMaterial>(parameters);
          else if constexpr (std::is_same_v<Parameters, MohrCoulombParameters>)
            return std::make_unique<MohrCoulombLaw>(parameters);
          else
            return std::make_unique<LinearElasticLaw>(parameters);
        },
        card.parameters);
  }
  catch (const std::invalid_argument &error)
  {
    // A card that parsed but that a law's constructor refuses (parse_card checks ranges only).
    throw CardError(card.source + ": " + error.what());
  }
}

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
