#pragma once
// The law-agnostic material interface (MGIS's behaviour integration and ASPECT's material models
// are the models). A caller — the FE application at a cell's quadrature points, the point driver —
// hands a law a batch of points: start states, strain increments and end eroded fractions; the law
// fills end states, consistent tangents and one report for the batch. The caller never knows which
// law it drives: each law owns its state type, and the caller keeps states behind MaterialState.
//
// Conventions are those of voigt.hpp: compression positive, Voigt order 11 22 33 12 13 23,
// engineering shears. A caller with other conventions converts in exactly one place.

#include "suffusion/material/card.hpp"
#include "suffusion/material/integration_status.hpp"
#include "suffusion/material/voigt.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace suffusion::material
{
/// One material point's state, created and advanced only by its law.
class MaterialState
{
public:
  virtual ~MaterialState() = default;
  virtual std::unique_ptr<MaterialState> clone() const = 0;
  /// Copies a state of the same law into this one, without allocating.
  virtual void assign(const MaterialState &other) = 0;

  /// Effective stress [Pa], compression positive.
  virtual const Vector6 &stress() const = 0;
  /// Void ratio e; 0 for a law without one.
  virtual double void_ratio() const { return 0.0; }
  /// A scalar measure of plastic deformation for output (dimensionless, 0 while elastic):
  /// the accumulated equivalent plastic strain, or the law's nearest equivalent.
  virtual double plastic_measure() const = 0;
};

/// The batch's verdict: the worst status of its points, the smallest suggested step factor, the
/// summed iterations, and which point decided (for messages; -1 when all were ok).
struct BatchReport
{
  IntegrationStatus status = IntegrationStatus::ok;
  double suggested_step_factor = 1.0;
  int newton_iterations = 0;
  int decisive_point = -1;
  int tension_cutoff_points = 0;  ///< points that opened (carry no stress at the end)
};

/// The arrays of one batch of `size` points. `start`, `strain_increment`, `eroded_fraction_end`
/// are read; `end` is written where the point's status is ok; `tangent` (optional, may be null)
/// receives dσ/dε at the end of each increment.
struct PointBatch
{
  std::size_t size = 0;
  const MaterialState *const *start = nullptr;
  const Vector6 *strain_increment = nullptr;
  const double *eroded_fraction_end = nullptr;
  MaterialState *const *end = nullptr;
  Matrix6 *tangent = nullptr;
};

class MaterialLaw
{
public:
  virtual ~MaterialLaw() = default;

  /// The card's model name ("linear-elastic", "mohr-coulomb", "chang-hicher").
  virtual std::string model() const = 0;

  /// A virgin state at a stress (compression positive); e.g. zero before gravity loading.
  virtual std::unique_ptr<MaterialState> create_state(const Vector6 &stress) const = 0;

  /// Integrates every point of the batch. No exceptions, no allocation in the laws' hot paths;
  /// safe to call from many threads at once on different points. A point that reports
  /// needs_smaller_step or failed leaves its end state untouched; the caller cuts its step.
  virtual BatchReport integrate(const PointBatch &batch) const = 0;

  /// The elastic tangent at a state (for a first predictor and for finite-difference checks).
  virtual Matrix6 elastic_tangent(const MaterialState &state) const = 0;

  /// The same law with its strength divided by `factor` (> 0), for strength reduction:
  /// Mohr–Coulomb divides c, tan φ and tan ψ (ψ never above the reduced φ); Chang–Hicher divides
  /// tan Φ_μ and tan Φ_0; a linear-elastic law returns a copy of itself.
  virtual std::unique_ptr<MaterialLaw> with_strength_reduced(double factor) const = 0;

  /// Whether the law hardens towards a strength asymptote: a state it reached may then lie
  /// outside the admissible set of its strength-reduced copy (a plane mobilised beyond the
  /// reduced asymptote), and strength reduction must rebuild the state with the reduced law
  /// instead of continuing from it.
  virtual bool hardens_to_asymptote() const { return false; }

  /// What one update with its tangent costs, in units of a finite-element code's assembly work
  /// for one quadrature point (0: negligible). A parallel code balances its partition by it: the
  /// cells of an expensive law must not all land on one rank.
  virtual double relative_update_cost() const { return 0.0; }

  /// The names of the law's internal variables (MGIS): scalars per point that a caller writes
  /// to its output without knowing what they mean (snake_case, as VTU field names).
  virtual std::vector<std::string> internal_variable_names() const { return {}; }
  /// Their values at a state of this law, in the order of the names, into `values`.
  virtual void internal_variables(const MaterialState & /*state*/, double * /*values*/) const {}
};

/// The law a card describes. Throws CardError if its parameters cannot make one.
std::unique_ptr<MaterialLaw> make_law(const MaterialCard &card);

/// Folds one point's report into a batch report (for the laws' batch loops).
void fold_report(BatchReport &batch, int point, const IntegrationReport &report);
}  // namespace suffusion::material
