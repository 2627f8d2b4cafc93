#include "suffusion/material/linear_elastic.hpp"

#include "suffusion/material/law_registry.hpp"

#include <cmath>
#include <stdexcept>

namespace suffusion::material
{
Matrix6 isotropic_elastic_tangent(double young, double poisson)
{
  if (!(young > 0) || !std::isfinite(young) || !(poisson > -1 && poisson < 0.5))
    throw std::invalid_argument("elastic constants out of range (E > 0, -1 < nu < 0.5)");
  const double shear_modulus = young / (2.0 * (1.0 + poisson));
  const double lame = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
  Matrix6 stiffness = Matrix6::Zero();
  stiffness.topLeftCorner<3, 3>().setConstant(lame);
  for (int i = 0; i < 3; ++i)
  {
    stiffness(i, i) += 2.0 * shear_modulus;
    stiffness(3 + i, 3 + i) = shear_modulus;  // engineering shears: τ = G γ
  }
  return stiffness;
}

LinearElasticLaw::LinearElasticLaw(const LinearElasticParameters &parameters)
    : parameters_(parameters), stiffness_(isotropic_elastic_tangent(parameters.young, parameters.poisson))
{
}

std::unique_ptr<MaterialState> LinearElasticLaw::create_state(const Vector6 &stress) const
{
  return std::make_unique<LinearElasticState>(stress);
}

IntegrationReport LinearElasticLaw::integrate_point(const LinearElasticState &start,
                                                    const Vector6 &strain_increment,
                                                    LinearElasticState &end, Matrix6 *tangent) const
{
  IntegrationReport report;
  if (!start.stress_.allFinite() || !strain_increment.allFinite())
  {
    report.status = IntegrationStatus::failed;
    return report;
  }
  end.stress_ = start.stress_ + stiffness_ * strain_increment;
  if (tangent)
    *tangent = stiffness_;
  return report;
}

BatchReport LinearElasticLaw::integrate(const PointBatch &batch) const
{
  return integrate_batch<LinearElasticState>(
      batch, [this](const LinearElasticState &start, const Vector6 &increment, const double *,
                    LinearElasticState &end, Matrix6 *tangent) {
        return integrate_point(start, increment, end, tangent);
      });
}

std::unique_ptr<MaterialLaw> LinearElasticLaw::with_strength_reduced(double) const
{
  return std::make_unique<LinearElasticLaw>(*this);
}
const CardSchema<LinearElasticParameters> &LinearElasticLaw::card_schema()
{
  using P = LinearElasticParameters;
  static const CardSchema<P> schema =
    CardSchema<P>()
      .number("young", &P::young, tools::closed(1e3, 1e12, "Pa"), true, "Young's modulus E")
      .number("poisson", &P::poisson, tools::open(-1, 0.5), true, "Poisson's ratio ν");
  return schema;
}

LawRegistration linear_elastic_registration()
{
  return make_registration<LinearElasticLaw>("linear-elastic", "isotropic linear elasticity");
}
}  // namespace suffusion::material
