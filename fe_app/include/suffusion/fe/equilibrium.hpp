#pragma once
// Quasi-static equilibrium of the soil skeleton, one load step at a time (the data flow of deal.II's
// step-42 and step-44): the unknown of a step is the displacement increment Δu from the last
// converged state; at every Newton iterate each quadrature point's law integrates its increment
// ε(Δu) from the converged state, and the residual and the consistent tangent are assembled from
// the end states. A step either converges (then accept_step makes it the new start) or reports why
// not, and the stage that asked for it cuts its step back: nothing here aborts a run.

#include "suffusion/fe/fields.hpp"
#include "suffusion/fe/material_bridge.hpp"
#include "suffusion/fe/scene.hpp"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q_cache.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

class Amesos_BaseSolver;
class Epetra_LinearProblem;
class Epetra_MultiVector;
namespace dealii::TrilinosWrappers
{
class PreconditionAMG;
}

namespace suffusion::fe
{
/// Wall time spent per part of a run on this rank [s].
struct Timings
{
  double material_updates = 0, assembly = 0, linear_solve = 0, output = 0;
};

/// What a step is asked to reach.
struct StepRequest
{
  double gravity_factor = 1;         ///< fraction of the unit weights applied
  const MaterialSet *materials = nullptr;
};

struct StepOutcome
{
  bool converged = false;
  unsigned int iterations = 0;
  std::vector<double> residuals;  ///< relative residual norm at each iterate
  std::string reason;             ///< why not, when not converged
};

/// A step of a work-controlled continuation (Sysala et al. 2021): the work of the prescribed loads
/// f·u (f: the self weight and the water at full gravity) is prescribed, and a parameter of the
/// request — the strength reduction factor λ, or the erosion's time t — is an unknown beside the
/// displacement. Newton on the bordered system [K, −∂R/∂p; fᵀ, 0] goes through the limit point
/// where λ or t is largest, at which Newton with the parameter prescribed has no solution.
struct ControlledStep
{
  double work = 0;          ///< f·u the step must reach
  double parameter = 0;     ///< the parameter's first iterate; its converged value on return
  double perturbation = 0;  ///< the finite-difference step of ∂R/∂p
  /// The parameter's admissible range: an iterate outside it is refused like a point's refusal.
  double lowest = -HUGE_VAL, highest = HUGE_VAL;
  /// The load and materials at a parameter value (it may set the points' fe).
  std::function<StepRequest(double)> request_at;
};

template <int dim>
class Equilibrium
{
public:
  using Triangulation = dealii::parallel::distributed::Triangulation<dim>;
  using CellIterator = typename dealii::Triangulation<dim>::cell_iterator;
  using Vector = dealii::TrilinosWrappers::MPI::Vector;

  /// Distributes the degrees of freedom, builds the constraints and the matrix, and creates a
  /// state at zero stress at every quadrature point with the law of its cell's material id, its
  /// pore pressure and its unit weight (dry or saturated).
  Equilibrium(const Scene &scene, Triangulation &triangulation, const MaterialSet &materials,
              const PorePressureField<dim> &pore_pressure);
  ~Equilibrium();

  /// Newton iterations towards equilibrium at the requested load, from the converged state. The
  /// first iterate is `extrapolation` times the last accepted increment (0: no motion): near
  /// collapse the motion of one step predicts the next far better than the tangent does.
  StepOutcome solve_step(const StepRequest &request, double extrapolation = 0);
  /// Newton on the displacement and the step's parameter at the step's work, from the converged
  /// state; the first iterate is `extrapolation` times the last accepted increment.
  StepOutcome solve_controlled_step(ControlledStep &step, double extrapolation);
  /// f·u of the converged state: the work of the prescribed loads at full gravity (collective).
  double work() const;
  /// f·Δu of the last accepted step.
  double work_of_last_step() const;
  /// The last converged step becomes the start of the next one.
  void accept_step();
  /// Displacements back to zero, stresses and histories kept (after gravity loading).
  void reset_displacement();
  /// Every point back to its state before gravity loading, created by `materials` (a
  /// strength-reduced set rebuilds its history from scratch), fe zero, displacements zero.
  void return_to_initial_state(const MaterialSet &materials);
  /// Sets fe at every quadrature point for the next step from the field at time t; returns the
  /// largest fe in the mesh and whether every value lies in [0, 1) (collective).
  std::pair<double, bool> set_eroded_fraction(const ErodedFractionField<dim> &field, double time);
  /// Strength reduction's reference: remember the converged state, and return to it.
  void remember_reference();
  void return_to_reference();
  /// A second copy for what a whole strength reduction must leave as it found (the erosion goes
  /// on from there).
  void save();
  void restore();
  /// A copy of the converged state of every locally owned point, the displacement and the last
  /// accepted increment: where a rebuilt strength-reduction trial stopped, so that a later trial
  /// at the same factor goes on from there (TrialHistory).
  struct Snapshot
  {
    std::vector<std::unique_ptr<material::MaterialState>> states;
    Vector displacement, last_accepted_increment;
  };
  Snapshot take_snapshot() const;
  /// Every point's converged and trial states, and the displacements, from a snapshot.
  void resume_from(const Snapshot &snapshot);

  /// Displacement of the monitor vertex, with the current step's increment if asked (collective).
  dealii::Tensor<1, dim> monitor_displacement(bool with_increment = false) const;
  /// The monitor vertex (the mesh vertex nearest the scene's monitor point).
  const dealii::Point<dim> &monitor_vertex() const { return monitor_vertex_; }
  /// The displacement increment of the last accepted step.
  const Vector &last_accepted_increment() const { return last_accepted_increment_; }

  const dealii::DoFHandler<dim> &dof_handler() const { return dof_handler_; }
  const dealii::FESystem<dim> &finite_element() const { return fe_; }
  const dealii::QGauss<dim> &quadrature() const { return quadrature_; }
  /// The total displacement (ghosted).
  const Vector &displacement() const { return displacement_ghosted_; }
  std::vector<std::shared_ptr<const QuadraturePointData>> point_data(const CellIterator &cell) const
  {
    return point_data_.get_data(cell);
  }
  const MaterialSet &materials() const { return *materials_; }
  dealii::types::global_dof_index n_dofs() const { return dof_handler_.n_dofs(); }
  Timings &timings() { return timings_; }
  unsigned int newton_iterations_total() const { return newton_iterations_total_; }
  /// Krylov iterations summed over all solves (0 with the direct solver).
  unsigned int linear_iterations_total() const { return linear_iterations_total_; }
  /// Direct or GMRES-AMG: the scene's choice, with "auto" resolved.
  LinearSolver linear_solver() const { return linear_solver_; }
  MPI_Comm communicator() const { return communicator_; }

  /// Assembles the residual (as the unbalanced force F_ext − F_int) at a displacement increment and,
  /// with `tangent`, the consistent tangent. Returns false if a point's law did not accept its
  /// increment (collective). Public for the finite-difference test of the tangent.
  bool assemble(const StepRequest &request, const Vector &increment, bool tangent);
  const Vector &unbalanced_force() const { return system_rhs_; }
  const dealii::TrilinosWrappers::SparseMatrix &tangent_matrix() const { return system_matrix_; }
  /// Norm of the full gravity load: the scale of the residual tolerance.
  double load_scale() const { return load_scale_; }
  const dealii::AffineConstraints<double> &constraints() const { return constraints_; }
  const dealii::IndexSet &locally_owned_dofs() const { return locally_owned_; }
  const dealii::IndexSet &locally_relevant_dofs() const { return locally_relevant_; }

private:
  /// `action(point)` for every quadrature point of the locally owned cells of `self` (this
  /// equilibrium, const or not: the points are const where it is).
  template <typename Self, typename PointAction>
  static void for_each_point(Self &self, const PointAction &action);
  /// Converged and trial states from one of the copies, the displacement from `displacement`.
  void go_back_to(std::unique_ptr<material::MaterialState> QuadraturePointData::*copy, const Vector &displacement);
  void setup_constraints();
  void setup_states();
  /// The stress a point starts from: confined by its suction (the total stress σ' + u_w I is zero).
  static Vector6 initial_stress(const QuadraturePointData &point);
  void find_monitor();
  /// A step's first iterate, assembled with its tangent: `extrapolation` times the last accepted
  /// increment, or no motion where a point refuses that (false: it refuses no motion too).
  bool assemble_first_iterate(const StepRequest &request, double extrapolation);
  /// The line search of a Newton iteration from the current increment along `correction`: the
  /// damping taken (0: every trial refused), `trial` the iterate and `residual` its norm. The
  /// caller's `assemble_at(damping, iterate)` assembles there (false: a point refused).
  double line_search(const Vector &correction, double &residual, Vector &trial,
                     const std::function<bool(double, const Vector &)> &assemble_at);
  /// Solves K x = b with the assembled tangent; `factorise` false reuses the last factors.
  void solve_linear(const Vector &right_hand_side, Vector &solution, bool factorise = true);
  /// The pressures on the cell's boundary faces: a reservoir's water on the scene's reservoir
  /// boundaries, and the scene's surface pressures.
  void add_surface_loads(const typename dealii::DoFHandler<dim>::active_cell_iterator &cell, double gravity_factor,
                         dealii::FEFaceValues<dim> &face_values, dealii::Vector<double> &cell_rhs) const;
  dealii::Tensor<1, dim> body_force_direction() const;

  const Scene &scene_;
  MPI_Comm communicator_;
  Triangulation &triangulation_;
  dealii::FESystem<dim> fe_;
  dealii::QGauss<dim> quadrature_;
  /// The cells' geometry for every FEValues: the bilinear (trilinear) cells as a cached mapping
  /// of degree 2, not deal.II's MappingQ1. At degree 1 deal.II reuses a cell's mapping data for
  /// the next cell on the same FEValues when it is a translation of it; which cells follow each
  /// other on one FEValues depends on how many threads share the assembly, so the round-off, and
  /// near a limit state a trial's outcome, depended on the thread count. At degree 2 every cell
  /// is computed afresh; the cache spares recomputing its support points at each assembly.
  dealii::MappingQCache<dim> mapping_;
  dealii::DoFHandler<dim> dof_handler_;
  dealii::IndexSet locally_owned_, locally_relevant_;
  dealii::AffineConstraints<double> constraints_;
  dealii::TrilinosWrappers::SparseMatrix system_matrix_;
  Vector system_rhs_;
  /// f: the unbalanced force of the virgin states at full gravity (the work's load vector).
  Vector external_load_;
  Vector displacement_, displacement_ghosted_, increment_, increment_ghosted_, reference_displacement_,
    last_accepted_increment_, saved_displacement_, saved_increment_;
  dealii::CellDataStorage<CellIterator, QuadraturePointData> point_data_;
  const MaterialSet *materials_;
  const PorePressureField<dim> &pore_pressure_;
  double load_scale_ = 1;
  dealii::Point<dim> monitor_vertex_;
  /// The monitor's (component, dof) pairs that this rank owns.
  std::vector<std::pair<unsigned int, dealii::types::global_dof_index>> monitor_dofs_;
  Timings timings_;
  unsigned int newton_iterations_total_ = 0, linear_iterations_total_ = 0;
  LinearSolver linear_solver_ = LinearSolver::direct;
  /// MUMPS through Amesos, kept across Newton iterations: the sparsity pattern never changes, so
  /// the analysis (ordering, symbolic factorisation) is done once and each solve refactors only.
  std::unique_ptr<Epetra_LinearProblem> linear_problem_;
  std::unique_ptr<Amesos_BaseSolver> direct_solver_;
  /// GMRES's smoothed-aggregation preconditioner, built on the first tangent of a step and kept
  /// for its later Newton iterations (their tangents differ little; its setup costs several
  /// solves in 3D), unless a solve needs twice the iterations of the first one with it.
  std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> preconditioner_;
  std::unique_ptr<Epetra_MultiVector> rigid_body_modes_;
  bool new_step_ = true;
  unsigned int preconditioner_first_iterations_ = 0, last_linear_iterations_ = 0;
};

}  // namespace suffusion::fe
