#include "suffusion/material/chang_hicher_material.hpp"

#include "suffusion/material/plane_rule.hpp"

namespace suffusion::material
{
ChangHicherMaterial::ChangHicherMaterial(const ChangHicherParameters &parameters) : law_(parameters)
{
  PlaneRule rule;
  make_plane_rule(parameters.planes, rule);  // the law's constructor has accepted the name
  for (int plane = 0; plane < law_.n_planes(); ++plane)
    sliding_weights_[plane] = 2.0 * rule.weights[plane] / parameters.branch_length;
  options_.max_substeps = 4096;
}

double ChangHicherMaterial::plastic_measure(const ChangHicherState &point) const
{
  double measure = 0;
  for (int plane = 0; plane < law_.n_planes(); ++plane)
    measure += sliding_weights_[plane] * point.sliding[plane];
  return measure;
}

std::unique_ptr<MaterialState> ChangHicherMaterial::create_state(const Vector6 &stress) const
{
  auto state = std::make_unique<ChangHicherMaterialState>();
  state->point_ = law_.initial_state(stress, law_.parameters().e0);
  state->plastic_measure_ = plastic_measure(state->point_);
  return state;
}

BatchReport ChangHicherMaterial::integrate(const PointBatch &batch) const
{
  return integrate_batch<ChangHicherMaterialState>(
      batch, [this](const ChangHicherMaterialState &start, const Vector6 &increment, const double *eroded_fraction,
                    ChangHicherMaterialState &end, Matrix6 *tangent) {
        // A batch without eroded fractions keeps each point's.
        const double fe = eroded_fraction ? *eroded_fraction : start.point_.eroded_fraction;
        const IntegrationReport report =
            law_.integrate_substepped(start.point_, increment, fe, end.point_, tangent, options_);
        if (report.status == IntegrationStatus::ok)
          end.plastic_measure_ = plastic_measure(end.point_);
        return report;
      });
}

Matrix6 ChangHicherMaterial::elastic_tangent(const MaterialState &state) const
{
  const ChangHicherState &point = ChangHicherMaterialState::of(state).point_;
  return law_.elastic_tangent(point.stress, point.void_ratio);
}

std::unique_ptr<MaterialLaw> ChangHicherMaterial::with_strength_reduced(double factor) const
{
  ChangHicherParameters reduced = law_.parameters();
  reduced.phi_mu_deg = reduced_angle_deg(reduced.phi_mu_deg, factor);
  reduced.phi_0_deg = reduced_angle_deg(reduced.phi_0_deg, factor);
  return std::make_unique<ChangHicherMaterial>(reduced);
}
}  // namespace suffusion::material
