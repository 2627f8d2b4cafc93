#pragma once
// Isotropic linear elasticity behind the MaterialLaw interface: the elastic validation cases
// (the gravity column) and the elastic part of the Mohr–Coulomb law.

#include "suffusion/material/card_schema.hpp"
#include "suffusion/material/law_base.hpp"

namespace suffusion::material
{
struct LinearElasticParameters
{
  double young = 0, poisson = 0;
};

/// The isotropic stiffness (Voigt, engineering shears) of Young's modulus E and Poisson's ratio ν.
/// Throws std::invalid_argument unless E > 0 and −1 < ν < 0.5.
Matrix6 isotropic_elastic_tangent(double young, double poisson);

class LinearElasticState final : public LawState<LinearElasticState>
{
public:
  explicit LinearElasticState(const Vector6 &stress = Vector6::Zero()) : stress_(stress) {}
  const Vector6 &stress() const override { return stress_; }
  double plastic_measure() const override { return 0.0; }

private:
  friend class LinearElasticLaw;
  Vector6 stress_;
};

class LinearElasticLaw final : public MaterialLaw
{
public:
  using Parameters = LinearElasticParameters;
  /// The card's keys (law_registry.hpp).
  static const CardSchema<Parameters> &card_schema();

  /// Throws std::invalid_argument for elastic constants out of range.
  explicit LinearElasticLaw(const LinearElasticParameters &parameters);
  const LinearElasticParameters &parameters() const { return parameters_; }

  std::string model() const override { return "linear-elastic"; }
  std::unique_ptr<MaterialState> create_state(const Vector6 &stress) const override;
  BatchReport integrate(const PointBatch &batch) const override;
  Matrix6 elastic_tangent(const MaterialState &) const override { return stiffness_; }
  /// A copy: an elastic law has no strength to reduce.
  std::unique_ptr<MaterialLaw> with_strength_reduced(double factor) const override;

  /// One point of integrate; failed (end untouched) on a non-finite start or increment.
  IntegrationReport integrate_point(const LinearElasticState &start, const Vector6 &strain_increment,
                                    LinearElasticState &end, Matrix6 *tangent) const;

private:
  LinearElasticParameters parameters_;
  Matrix6 stiffness_;
};
}  // namespace suffusion::material
