#pragma once
// The Mohr–Coulomb law for the validation slopes: isotropic linear elasticity, a Mohr–Coulomb
// yield surface (cohesion c, friction φ), non-associated flow with dilatancy ψ ≤ φ, perfectly
// plastic, and an optional tension cut-off (a Rankine surface on the most tensile principal stress).
//
// Integration: the exact return mapping in principal stresses of de Souza Neto, Perić & Owen,
// "Computational Methods for Plasticity" (2008), §8.2 (Boxes 8.4–8.5): the elastic trial stress is
// decomposed spectrally and returned to the main plane, to the right or left edge, or to the apex,
// chosen by the book's checks. Linear elasticity and planar surfaces make every return a closed
// form, so there is no iteration and no step-size limit. The consistent tangent is the principal
// one transformed back with the eigenprojections and the spin terms. The book is tension
// positive, the library compression positive: MohrCoulombLaw::integrate_point converts, once.

#include "suffusion/material/card_schema.hpp"
#include "suffusion/material/law_base.hpp"

#include <array>
#include <cmath>

namespace suffusion::material
{
struct MohrCoulombParameters
{
  double young = 0, poisson = 0, cohesion = 0, phi_deg = 0, psi_deg = 0;
  /// Tensile strength [Pa]: the most tensile principal stress is limited to it (a Rankine surface
  /// with the Mohr–Coulomb one). Optional; infinite (the card key absent) means no cut-off.
  double tension_cutoff = HUGE_VAL;
};

/// Which return produced a state (elastic in a virgin state).
enum class MohrCoulombReturn
{
  elastic,
  main_plane,      ///< the smooth face: one plane active
  right_edge,      ///< the edge where the two smaller tensile principal stresses are equal
  left_edge,       ///< the edge where the two larger tensile principal stresses are equal
  apex,            ///< the vertex σ = c cot φ (zero stress for c = 0)
  tension_cutoff   ///< the tension cut-off is active, alone or with Mohr–Coulomb planes
};

class MohrCoulombState final : public LawState<MohrCoulombState>
{
public:
  explicit MohrCoulombState(const Vector6 &stress = Vector6::Zero()) : stress_(stress) {}
  const Vector6 &stress() const override { return stress_; }
  /// The accumulated equivalent plastic strain, Σ over steps of √(2/3 Δε^p : Δε^p).
  double plastic_measure() const override { return equivalent_plastic_strain_; }
  /// The return of the step that ended here.
  MohrCoulombReturn last_return() const { return last_return_; }
  /// √(2/3 Δε^p : Δε^p) of the step that ended here: the plastic multiplier's increment in
  /// strain units, zero where the step was elastic.
  double plastic_strain_increment() const { return plastic_strain_increment_; }

private:
  friend class MohrCoulombLaw;
  Vector6 stress_;
  double equivalent_plastic_strain_ = 0;
  double plastic_strain_increment_ = 0;
  MohrCoulombReturn last_return_ = MohrCoulombReturn::elastic;
};

class MohrCoulombLaw final : public MaterialLaw
{
public:
  using Parameters = MohrCoulombParameters;
  /// The card's keys (law_registry.hpp).
  static const CardSchema<Parameters> &card_schema();

  /// Throws std::invalid_argument for parameters outside the card's ranges.
  explicit MohrCoulombLaw(const MohrCoulombParameters &parameters);
  const MohrCoulombParameters &parameters() const { return parameters_; }

  /// Where the return fixes the stress (the apex; the tension cut-off's vertices) its exact
  /// tangent has no principal part; this fraction of the elastic stiffness is added there so that
  /// a global Newton iteration never meets a singular material (as the Chang–Hicher law's tension
  /// cut-off).
  static constexpr double vertex_stiffness_fraction = 1e-3;

  std::string model() const override { return "mohr-coulomb"; }
  std::unique_ptr<MaterialState> create_state(const Vector6 &stress) const override;
  BatchReport integrate(const PointBatch &batch) const override;
  Matrix6 elastic_tangent(const MaterialState &) const override { return elastic_stiffness_; }
  /// c/F, φ_r = atan(tan φ / F), ψ_r = min(atan(tan ψ / F), φ_r); the tension cut-off is kept
  /// (the apex c cot φ does not move under this reduction).
  std::unique_ptr<MaterialLaw> with_strength_reduced(double factor) const override;
  /// The equivalent plastic strain, its increment in the last step, and that step's return
  /// (0 elastic, 1 main plane, 2 right edge, 3 left edge, 4 apex, 5 tension cut-off).
  std::vector<std::string> internal_variable_names() const override;
  void internal_variables(const MaterialState &state, double *values) const override;

  /// One point of integrate: always ok for finite input (the return is exact), failed on a
  /// non-finite start or increment (end untouched).
  IntegrationReport integrate_point(const MohrCoulombState &start, const Vector6 &strain_increment,
                                    MohrCoulombState &end, Matrix6 *tangent) const;

  /// The Mohr–Coulomb yield function at a stress (compression positive) [Pa]:
  /// (σ1 − σ3) + (σ1 + σ3) sin φ − 2 c cos φ with σ1 ≥ σ3 the extreme tensile principal stresses.
  double yield_function(const Vector6 &stress) const;

private:
  /// A plane of the surface in principal stresses, tension positive as the book:
  /// Φ = normal · σ − limit ≤ 0, plastic flow along `flow`.
  struct YieldPlane
  {
    Vector3 normal, flow;
    double limit;
  };
  struct PrincipalReturn;
  /// The book's return of a trial (tension positive, sorted descending).
  void return_mohr_coulomb(const Vector3 &trial, PrincipalReturn &result) const;
  /// The return with the tension cut-off active; false if no active set satisfies the
  /// Kuhn–Tucker conditions (not met in the tests; reported as failed).
  bool return_with_tension_cutoff(const Vector3 &trial, PrincipalReturn &result) const;
  /// The return onto the intersection of `count` planes; false if they are dependent.
  bool return_to_planes(const YieldPlane *const *planes, int count, const Vector3 &trial,
                        PrincipalReturn &result, Vector3 &multipliers) const;
  /// dσ/dε from a principal return: the principal part along the trial's axes and the spin terms.
  Matrix6 consistent_tangent(const Matrix3 &axes, const Vector3 &trial, const PrincipalReturn &result) const;

  MohrCoulombParameters parameters_;
  Matrix6 elastic_stiffness_;
  Matrix3 principal_stiffness_, principal_compliance_;
  double shear_modulus_;
  double sin_psi_;
  double apex_;                  ///< c cot φ (tension positive), infinite for φ = 0
  bool tension_cutoff_active_;   ///< the cut-off lies below the apex, so it can bind
  /// The planes of the sorted principal space: the Mohr–Coulomb main plane (σ1, σ3), the right
  /// edge's (σ1, σ2) and the left edge's (σ2, σ3); then the cut-off on σ1, σ2 and σ3.
  std::array<YieldPlane, 6> planes_;
};
}  // namespace suffusion::material
