#pragma once
// The integrator of the erosion-aware Chang–Hicher micromechanical law at one material point
// (material/docs/model.md; seed paper §3). ChangHicherLaw puts it behind the MaterialLaw interface.
//
// The packing is a set of contact planes. Under the static hypothesis the local forces are an
// explicit function of the stress, f^α = σ A⁻¹ n^α / ((N/V) l), and the strain is the average of
// the local displacements, ε = (1/l) sym(A⁻¹ Σ w n ⊗ δ). Each plane is elastic–plastic with a
// hyperbolic hardening of its friction ratio, a stress–dilatancy rule and an interlocking friction
// that depends on the void ratio through the critical state line. Erosion enters only through e.
//
// Integration: implicit in the stress (material/docs/design.md). Within a strain-driven step the end
// void ratio is known from the strain, so every local quantity is a closed-form function of the
// trial stress; a Newton iteration on σ solves ε(σ) = Δε, and the inverse of its Jacobian gives the
// consistent tangent. The object is immutable after construction: one law serves all points and
// threads; all per-point data live in ChangHicherPointState.

#include "suffusion/material/chang_hicher_parameters.hpp"
#include "suffusion/material/integration_status.hpp"
#include "suffusion/material/plane_rule.hpp"
#include "suffusion/material/voigt.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <array>
#include <cmath>
#include <vector>

namespace suffusion::material
{
/// The most contact planes a rule may have (Bažant–Oh 2×37).
constexpr int max_planes = 37;

/// Everything that one material point carries from step to step.
struct ChangHicherPointState
{
  Vector6 stress = Vector6::Zero();  ///< effective stress [Pa], compression positive
  double void_ratio = 0;             ///< e
  double eroded_fraction = 0;        ///< fe = removed solid mass / initial solid mass
  /// V / V_s0 = (1+e)(1−fe): the volume per unit initial solid volume. It changes only with the
  /// volumetric strain, so e = v/(1−fe) − 1 holds exactly over any number of erosion steps.
  double specific_volume = 0;
  std::array<double, max_planes> sliding{};                ///< Δ^p per plane
  std::array<Vector3, max_planes> plastic_displacement{};  ///< δ^p per plane
  /// The consistent tangent dσ/dε of the step that ended here, zero in a virgin state. The next
  /// step starts its Newton iteration from σ + tangent Δε, which spares it the evaluation at
  /// the start stress that a virgin state needs.
  Matrix6 tangent = Matrix6::Zero();
  /// The last step's error estimate over |Δε|³ (the scheme is second order), zero when unknown:
  /// integrate_substepped predicts the next increment's error from it and, where one step would
  /// be rejected, starts sub-stepping at once.
  double error_coefficient = 0;
  /// tan Φ_μ and tan Φ_0 of the law that reached this state (0: none yet). A strength reduction
  /// integrates from a state reached at another strength: the frictions then move from these to
  /// the law's own over the increment's sub-steps, as fe does under erosion, so that a start
  /// mobilised beyond the reduced asymptote is relaxed gradually instead of refused.
  double tan_phi_mu = 0, tan_phi_0 = 0;
};

/// Options of one call; the defaults come from the card.
struct IntegrationOptions
{
  double tolerance = 0;        ///< relative stress error; 0 takes the card's
  int max_substeps = 100000;   ///< for integrate_substepped: the smallest sub-step is 1/max_substeps
};

class ChangHicherIntegrator
{
public:
  explicit ChangHicherIntegrator(const ChangHicherParameters &parameters);

  const ChangHicherParameters &parameters() const { return parameters_; }
  int n_planes() const { return plane_count_; }

  /// A virgin state at the given stress and void ratio (no sliding history).
  ChangHicherPointState initial_state(const Vector6 &stress, double void_ratio) const;

  /// One implicit step. On ok, `end` holds the state after the increment and, if requested,
  /// `tangent` the consistent tangent dσ/dε (engineering shears). Otherwise `end` is untouched.
  /// No allocation, no exceptions; safe to call from many threads at once.
  IntegrationReport integrate(const ChangHicherPointState &start, const Vector6 &strain_increment,
                              double eroded_fraction_end, ChangHicherPointState &end, Matrix6 *tangent,
                              const IntegrationOptions &options = {}) const;

  /// The same increment, split into error-controlled sub-steps where one step would exceed the
  /// tolerance or fail to converge. Each sub-step may err by its share of the tolerance, so the
  /// tolerance bounds the error of the whole increment. The tangent is the consistent one of the
  /// whole increment, the chain rule through its sub-steps (at their sizes). Reports failed when
  /// the sub-step would have to fall below 1/max_substeps.
  IntegrationReport integrate_substepped(const ChangHicherPointState &start,
                                         const Vector6 &strain_increment,
                                         double eroded_fraction_end, ChangHicherPointState &end,
                                         Matrix6 *tangent,
                                         const IntegrationOptions &options = {}) const;

  /// The continuum tangent dσ/dε at a state (the planes on their hardening curves taken as
  /// loading), for explicit schemes such as the benchmark's forward-Euler baseline; false where
  /// the state is outside the admissible set.
  bool continuum_tangent(const ChangHicherPointState &state, Matrix6 &tangent) const;
  /// The state after a strain increment whose end stress is given (the per-plane sliding and
  /// plastic displacements follow the stress); the tangent and error coefficient are not
  /// computed (zero). False where the stress is outside the step's admissible set.
  bool state_at_stress(const ChangHicherPointState &start, const Vector6 &strain_increment,
                       double eroded_fraction_end, const Vector6 &stress, ChangHicherPointState &end) const;

  /// Mobilised quantities of a state, for output: tan Φ_p, the critical void ratio and the largest
  /// ratio r/tan Φ_p over the planes (1 means a plane at its asymptote).
  double interlocking_friction(double void_ratio, double mean_stress) const;
  double critical_void_ratio(double mean_stress) const;
  double max_mobilised_ratio(const ChangHicherPointState &state) const;

  /// The elastic tangent at a stress and void ratio (with linear contacts it does not depend on
  /// the stress; with Hertz–Mindlin contacts it stiffens with the contact forces).
  Matrix6 elastic_tangent(const Vector6 &stress, double void_ratio) const;

private:
  /// Storage for the planes of the largest rule padded to a whole number of SSE2 packets (2
  /// doubles; padding planes have zero normal, dual and weight, so they carry no force and never
  /// slide). The per-plane loops and sums run over the rule's own `lane_count_` rows only.
  static constexpr int padded_planes = (max_planes + 1) / 2 * 2;
  using PlaneArray = Eigen::Array<double, padded_planes, 1>;
  using PlaneVectors = Eigen::Array<double, padded_planes, 3>;  ///< column i: component i per plane
  /// The same planes by column, so that the hot path works on all planes at once.
  struct PlaneColumns
  {
    PlaneVectors normal, dual;
    PlaneArray weight;
    Eigen::Array<double, padded_planes, 6> dual_products;  ///< m_p m_q in Voigt order of (p, q)
  };
  /// Normal force, shear force and its magnitude on every plane at one stress.
  struct LocalForces
  {
    PlaneArray normal, shear;
    PlaneVectors shear_force;
  };
  LocalForces local_forces(double scale, const Vector6 &stress) const;

  /// Hertz–Mindlin normal contacts at normal forces f_n: the compliance 1/k_n(f_n), the
  /// hyperelastic normal displacement ∫ df_n / k_n and d(1/k_n)/df_n, per plane.
  struct NormalCompliance
  {
    PlaneArray compliance, displacement, slope;
  };
  /// Only the first `lanes` planes are computed.
  void hertz_mindlin_normal(const PlaneArray &normal_force, int lanes, NormalCompliance &normal) const;
  /// The mean stress at the end of an isotropic elastic volume strain from a mean stress at the
  /// start (the force scales c at both ends); zero or below when the contacts open.
  double isotropic_mean_stress(double mean_stress_start, double scale_start, double volume_strain,
                               double scale_end) const;

  /// Scale of the static hypothesis c = 1 / ((N/V) l) at void ratio e, and d ln c / de.
  double force_scale(double void_ratio) const;
  double force_scale_log_derivative(double void_ratio) const;

  /// tan Φ_p (for the interparticle friction tan Φ_μ) and its derivatives with respect to p' and e.
  void interlocking(double void_ratio, double mean_stress, double tan_phi_mu, double &tan_phi_p,
                    double &d_tan_phi_p_d_mean_stress, double &d_tan_phi_p_d_void_ratio) const;
  double interlocking_friction(double void_ratio, double mean_stress, double tan_phi_mu) const;
  /// The frictions a step ends at: tan Φ_μ and tan Φ_0.
  struct Frictions
  {
    double interparticle, dilatancy;
  };
  Frictions own_frictions() const { return {tan_phi_mu_, tan_phi_0_}; }
  /// Those that reached a state (the law's own for a state that carries none).
  Frictions frictions_of(const ChangHicherPointState &state) const;

  struct StepContext;
  struct Evaluation;
  /// What a step needs of its start state, computed once per step.
  void prepare_step(const ChangHicherPointState &start, const Vector6 &strain_increment,
                    double void_ratio_end, const Frictions &frictions, StepContext &step) const;
  /// Residual (and Jacobian) of the step equations at a trial stress; false if inadmissible.
  /// The Jacobian is skipped when the residual norm is not below `residual_bound`.
  bool evaluate(const Vector6 &stress, const StepContext &step, bool first_iteration,
                bool want_jacobian, Evaluation &evaluation, double residual_bound = HUGE_VAL) const;
  /// Newton on σ from the given start, backtracking to stay admissible; false if it stalls.
  /// With want_tangent the converged evaluation carries a Jacobian (and `lu` its factors): its
  /// own, or the last iterate's when the final correction was below `keep_iterate`.
  /// When Newton stops, as relative stress corrections: below `converged` it has; after a
  /// correction below √converged (quadratic convergence) it applies that one and stops; below
  /// `keep_iterate` it keeps the iterate's history and Jacobian instead of evaluating again.
  struct NewtonTolerances
  {
    double converged, keep_iterate;
  };
  /// `from_start` says that the iteration starts at the start stress, where the planes that sit
  /// on their hardening curves are taken as loading so that the first step is a tangent predictor.
  bool solve_stress(const StepContext &context, const NewtonTolerances &tolerance, bool want_tangent, bool from_start,
                    Vector6 &stress, Evaluation &evaluation, Eigen::PartialPivLU<Matrix6> &lu,
                    int &iterations) const;
  /// The largest T/f_n over the planes at a stress; infinite where a plane is in tension or
  /// sheared without pressure.
  double largest_plane_ratio(const Vector6 &stress) const;
  /// A start for Newton when the start stress lies outside the step's admissible set: erosion (e
  /// rises) or a strength reduction lowered tan Φ_p below the ratio of a plane that sat near its
  /// asymptote. The start's deviator scaled down at its mean stress until the most loaded plane
  /// has the start's mobilisation under the end's tan Φ_p; false if the start is admissible.
  bool relaxed_start(const ChangHicherPointState &start, const StepContext &step, Vector6 &stress) const;
  /// Local error of the step's flow integration, as a strain.
  Vector6 flow_integration_error(const Vector6 &stress, const StepContext &step,
                                 const Evaluation &evaluation) const;

  /// How a sub-step's state depends on the strain Δε of the whole increment it is part of: what
  /// the chain rule through the sub-steps carries, zero at the increment's start. The plastic
  /// displacements never enter a step's equations, so they need no sensitivity.
  struct IncrementSensitivity
  {
    Matrix6 stress = Matrix6::Zero();                                               ///< dσ/dΔε
    Eigen::Array<double, padded_planes, 6> sliding = decltype(sliding)::Zero();    ///< dΔ^p/dΔε per plane
    Eigen::Matrix<double, 1, 6> void_ratio = Eigen::Matrix<double, 1, 6>::Zero();  ///< de/dΔε
  };
  /// One sub-step's link of the chain: its share of Δε, where its start's sensitivity is read
  /// and its end's written (on ok only). The first sub-step's start does not move with Δε, and
  /// the last one's planes' sensitivity is not needed: both are skipped.
  struct SubstepChain
  {
    double fraction = 1;
    bool start_moves = true, sliding_needed = true;
    const IncrementSensitivity *start = nullptr;
    IncrementSensitivity *end = nullptr;
  };
  /// One implicit step (integrate), with the chain carried on when one is given and a tangent
  /// is asked for.
  IntegrationReport integrate_step(const ChangHicherPointState &start, const Vector6 &strain_increment,
                                   double eroded_fraction_end, const Frictions &frictions_end,
                                   ChangHicherPointState &end, Matrix6 *tangent, const IntegrationOptions &options,
                                   const SubstepChain *chain) const;
  /// The end's sensitivity of a converged step: the step equations R(σ, e; σ_n, Δ^p_n, e_n,
  /// fraction Δε) = 0 differentiated in every argument, with J = ∂R/∂σ factored in `lu`.
  void propagate_sensitivity(const StepContext &step, const Evaluation &evaluation,
                             const Eigen::PartialPivLU<Matrix6> &lu, const Vector6 &stress,
                             const SubstepChain &chain) const;

  ChangHicherParameters parameters_;
  int plane_count_ = 0;
  /// The rule's planes rounded up to a whole SSE2 packet (22, 34, 38): the rows that every
  /// per-plane loop and sum runs over, so that a rule of fewer planes costs less. The rows from
  /// plane_count_ on are padding of zero weight; those from lane_count_ on are never computed.
  int lane_count_ = 0;
  PlaneColumns columns_;  ///< the planes by column (padded)
  double normal_stiffness_, tangential_stiffness_, plastic_stiffness_, inverse_plastic_stiffness_;
  double tan_phi_mu_, tan_phi_0_;
  bool hertz_mindlin_ = false;
  double hertz_exponent_ = 0, hertz_reference_force_ = 0;  ///< n and G_g l²
  /// Below the normal force of an isotropic p_floor (at e0) the Hertz–Mindlin stiffness is held.
  double floor_force_ = 0, floor_compliance_ = 0;
  Matrix6 elastic_compliance_unit_;  ///< Σ w Pᵀ C_e P: the linear elastic compliance is (c/l) times it
};
}  // namespace suffusion::material
