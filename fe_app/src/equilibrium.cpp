#include "suffusion/fe/equilibrium.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parallel.h>
#include <deal.II/base/work_stream.h>
#include <deal.II/grid/filtered_iterator.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/numerics/vector_tools.h>

#include <Amesos.h>
#include <Amesos_BaseSolver.h>
#include <Epetra_LinearProblem.h>
#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

namespace suffusion::fe
{
namespace
{
double seconds_since(const std::chrono::steady_clock::time_point &start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The rigid-body motions of an elastic body (dim translations and dim(dim−1)/2 rotations about
/// the origin) at every locally owned dof, by column: the near-null space that smoothed
/// aggregation needs for elasticity. deal.II 9.4's AMG wrapper takes only 0/1 masks, enough for
/// translations but not for rotations, so the modes go to ML through its parameter list.
template <int dim>
std::unique_ptr<Epetra_MultiVector> rigid_body_modes(const dealii::DoFHandler<dim> &dof_handler,
                                                     const dealii::IndexSet &locally_owned,
                                                     const Epetra_Map &row_map)
{
  const unsigned int n_modes = dim == 2 ? 3 : 6;
  auto modes = std::make_unique<Epetra_MultiVector>(row_map, n_modes);
  std::map<dealii::types::global_dof_index, dealii::Point<dim>> points;
  dealii::DoFTools::map_dofs_to_support_points(dealii::MappingQ1<dim>(), dof_handler, points);
  std::vector<dealii::types::global_dof_index> dofs(dof_handler.get_fe().n_dofs_per_cell());
  for (const auto &cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      cell->get_dof_indices(dofs);
      for (unsigned int i = 0; i < dofs.size(); ++i)
      {
        if (!locally_owned.is_element(dofs[i]))
          continue;
        const int row = row_map.LID(static_cast<int>(dofs[i]));
        const unsigned int c = dof_handler.get_fe().system_to_component_index(i).first;
        const dealii::Point<dim> &x = points.at(dofs[i]);
        for (unsigned int d = 0; d < dim; ++d)
          (*modes)[d][row] = c == d ? 1.0 : 0.0;
        // Rotations: about z (x, y), and in 3D about x (y, z) and about y (z, x).
        (*modes)[dim][row] = c == 0 ? -x[1] : (c == 1 ? x[0] : 0.0);
        if (dim == 3)
        {
          (*modes)[4][row] = c == 1 ? -x[dim - 1] : (c == 2 ? x[1] : 0.0);
          (*modes)[5][row] = c == 2 ? -x[0] : (c == 0 ? x[dim - 1] : 0.0);
        }
      }
    }
  return modes;
}

/// The unit normal of a boundary face, which must lie along a coordinate axis for rollers.
template <int dim>
int axis_of_normal(const dealii::Tensor<1, dim> &normal)
{
  for (int d = 0; d < dim; ++d)
    if (std::abs(std::abs(normal[d]) - 1.0) < 1e-6)
      return d;
  return -1;
}
}  // namespace

template <int dim>
Equilibrium<dim>::Equilibrium(const Scene &scene, Triangulation &triangulation, const MaterialSet &materials,
                              const PorePressureField<dim> &pore_pressure)
  : scene_(scene)
  , communicator_(triangulation.get_communicator())
  , triangulation_(triangulation)
  , fe_(dealii::FE_Q<dim>(scene.element_degree), dim)
  , quadrature_(scene.element_degree + 1)
  , mapping_(2)
  , dof_handler_(triangulation)
  , materials_(&materials)
  , pore_pressure_(pore_pressure)
{
  linear_solver_ = scene.solver.linear_solver == LinearSolver::automatic
                     ? (dim == 2 ? LinearSolver::direct : LinearSolver::gmres_amg)
                     : scene.solver.linear_solver;
  mapping_.initialize(dealii::MappingQ1<dim>(), triangulation_);
  dof_handler_.distribute_dofs(fe_);
  locally_owned_ = dof_handler_.locally_owned_dofs();
  dealii::DoFTools::extract_locally_relevant_dofs(dof_handler_, locally_relevant_);
  setup_constraints();

  dealii::DynamicSparsityPattern pattern(locally_relevant_);
  dealii::DoFTools::make_sparsity_pattern(dof_handler_, pattern, constraints_, false);
  dealii::SparsityTools::distribute_sparsity_pattern(pattern, locally_owned_, communicator_, locally_relevant_);
  system_matrix_.reinit(locally_owned_, locally_owned_, pattern, communicator_);
  system_rhs_.reinit(locally_owned_, communicator_);
  displacement_.reinit(locally_owned_, communicator_);
  increment_.reinit(locally_owned_, communicator_);
  reference_displacement_.reinit(locally_owned_, communicator_);
  last_accepted_increment_.reinit(locally_owned_, communicator_);
  saved_displacement_.reinit(locally_owned_, communicator_);
  saved_increment_.reinit(locally_owned_, communicator_);
  displacement_ghosted_.reinit(locally_owned_, locally_relevant_, communicator_);
  increment_ghosted_.reinit(locally_owned_, locally_relevant_, communicator_);

  setup_states();
  find_monitor();

  // The scale of the residual: the full gravity load, assembled on the virgin states (elastic,
  // zero increment), where the unbalanced force is exactly the external load.
  assemble(StepRequest{1.0, materials_}, increment_, false);
  external_load_ = system_rhs_;
  load_scale_ = system_rhs_.l2_norm();
  if (!(load_scale_ > 0))
    load_scale_ = 1;
}

template <int dim>
Equilibrium<dim>::~Equilibrium() = default;

template <int dim>
void Equilibrium<dim>::setup_constraints()
{
  constraints_.clear();
  constraints_.reinit(locally_relevant_);
  dealii::DoFTools::make_hanging_node_constraints(dof_handler_, constraints_);
  if (scene_.boundaries.periodic_x.size() == 2)
    dealii::DoFTools::make_periodicity_constraints(dof_handler_, scene_.boundaries.periodic_x[0],
                                                   scene_.boundaries.periodic_x[1], 0, constraints_);
  // The unknown of every step is an increment, so every Dirichlet condition is homogeneous.
  for (const dealii::types::boundary_id id : scene_.boundaries.fixed)
    dealii::VectorTools::interpolate_boundary_values(dof_handler_, id, dealii::Functions::ZeroFunction<dim>(dim),
                                                     constraints_);
  // Rollers: the component along the face normal. The faces of one id may face different axes
  // (both sides of a dike), so each face is constrained by its own normal.
  if (!scene_.boundaries.rollers.empty())
  {
    dealii::FEFaceValues<dim> face_values(fe_, dealii::QGauss<dim - 1>(1), dealii::update_normal_vectors);
    std::vector<dealii::types::global_dof_index> face_dofs(fe_.n_dofs_per_face());
    for (const auto &cell : dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned() || cell->is_ghost())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() &&
              std::find(scene_.boundaries.rollers.begin(), scene_.boundaries.rollers.end(),
                        cell->face(f)->boundary_id()) != scene_.boundaries.rollers.end())
          {
            face_values.reinit(cell, f);
            const int axis = axis_of_normal<dim>(face_values.normal_vector(0));
            if (axis < 0)
              throw SceneError(scene_.file + ": Boundary conditions/Rollers: boundary id " +
                               std::to_string(cell->face(f)->boundary_id()) +
                               " has a face that is not normal to a coordinate axis");
            cell->face(f)->get_dof_indices(face_dofs);
            for (unsigned int i = 0; i < face_dofs.size(); ++i)
              if (fe_.face_system_to_component_index(i, f).first == static_cast<unsigned int>(axis) &&
                  !constraints_.is_constrained(face_dofs[i]))
                constraints_.add_line(face_dofs[i]);
          }
  }
  constraints_.close();
}

template <int dim>
void Equilibrium<dim>::setup_states()
{
  dealii::FEValues<dim> fe_values(mapping_, fe_, quadrature_, dealii::update_quadrature_points);
  for (const auto &cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      fe_values.reinit(cell);
      point_data_.initialize(cell, quadrature_.size());
      const material::MaterialLaw &law = materials_->law(cell->material_id());
      const auto data = point_data_.get_data(cell);
      for (unsigned int q = 0; q < data.size(); ++q)
      {
        const dealii::Point<dim> &x = fe_values.quadrature_point(q);
        data[q]->suction = pore_pressure_.suction(x);
        data[q]->hydrostatic_pressure = pore_pressure_.hydrostatic(x);
        data[q]->converged = law.create_state(initial_stress(*data[q]));
        data[q]->trial = data[q]->converged->clone();
        data[q]->reference = data[q]->converged->clone();
        data[q]->saved = data[q]->converged->clone();
        for (unsigned int d = 0; d < dim; ++d)
          data[q]->position[d] = x[d];
        data[q]->unit_weight = pore_pressure_.saturated(x)
                                 ? scene_.materials.saturated_unit_weight.at(cell->material_id())
                                 : scene_.materials.unit_weight.at(cell->material_id());
      }
    }
}

template <int dim>
Vector6 Equilibrium<dim>::initial_stress(const QuadraturePointData &point)
{
  return point.suction * (Vector6() << 1, 1, 1, 0, 0, 0).finished();
}

template <int dim>
void Equilibrium<dim>::return_to_initial_state(const MaterialSet &materials)
{
  for (const auto &cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const material::MaterialLaw &law = materials.law(cell->material_id());
      for (const auto &data : point_data_.get_data(cell))
      {
        const std::unique_ptr<material::MaterialState> initial = law.create_state(initial_stress(*data));
        data->converged->assign(*initial);
        data->trial->assign(*initial);
        data->eroded_fraction = 0;
      }
    }
  displacement_ = 0;
  displacement_ghosted_ = displacement_;
  increment_ = 0;
  last_accepted_increment_ = 0;
}

template <int dim>
std::pair<double, bool> Equilibrium<dim>::set_eroded_fraction(const ErodedFractionField<dim> &field, double time)
{
  double largest = 0;
  bool admissible = true;
  for (const auto &cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &data : point_data_.get_data(cell))
      {
        dealii::Point<dim> x;
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = data->position[d];
        const double fe = field.value(x, cell->material_id(), time);
        admissible = admissible && fe >= 0 && fe < 1;
        data->eroded_fraction = fe;
        largest = std::max(largest, fe);
      }
  return {dealii::Utilities::MPI::max(largest, communicator_),
          dealii::Utilities::MPI::min(admissible ? 1 : 0, communicator_) == 1};
}

template <int dim>
void Equilibrium<dim>::find_monitor()
{
  dealii::Point<dim> target;
  for (unsigned int d = 0; d < dim; ++d)
    target[d] = scene_.geometry.monitor_point[d];
  double best = std::numeric_limits<double>::max();
  dealii::Point<dim> vertex;
  std::vector<dealii::types::global_dof_index> dofs;
  for (const auto &cell : dof_handler_.active_cell_iterators())
    if (cell->is_locally_owned())
      for (const unsigned int v : cell->vertex_indices())
        if (cell->vertex(v).distance(target) < best)
        {
          best = cell->vertex(v).distance(target);
          vertex = cell->vertex(v);
          dofs.clear();
          for (unsigned int d = 0; d < dim; ++d)
            dofs.push_back(cell->vertex_dof_index(v, d));
        }
  // The rank with the nearest vertex (lowest rank on a tie) owns the monitor.
  const double global_best = dealii::Utilities::MPI::min(best, communicator_);
  const unsigned int rank = dealii::Utilities::MPI::this_mpi_process(communicator_);
  const unsigned int owner = dealii::Utilities::MPI::min(
    best == global_best ? rank : std::numeric_limits<unsigned int>::max(), communicator_);
  for (unsigned int d = 0; d < dim; ++d)
    monitor_vertex_[d] = dealii::Utilities::MPI::sum(rank == owner ? vertex[d] : 0.0, communicator_);
  // Every rank learns the monitor's dofs and reads those it owns.
  for (unsigned int d = 0; d < dim; ++d)
  {
    const auto dof = dealii::Utilities::MPI::sum<unsigned long long>(rank == owner ? dofs[d] : 0, communicator_);
    if (locally_owned_.is_element(dof))
      monitor_dofs_.emplace_back(d, dof);
  }
}

template <int dim>
dealii::Tensor<1, dim> Equilibrium<dim>::body_force_direction() const
{
  // Gravity along −y, tilted by the slope angle so that x runs down an infinite slope.
  const double angle = scene_.gravity.slope_angle_deg * M_PI / 180.0;
  dealii::Tensor<1, dim> direction;
  direction[0] = std::sin(angle);
  direction[1] = -std::cos(angle);
  return direction;
}

namespace
{
/// What one thread needs to assemble a cell: its FEValues and the arrays of the cell's points.
template <int dim>
struct AssemblyScratch
{
  AssemblyScratch(const dealii::Mapping<dim> &mapping, const dealii::FiniteElement<dim> &fe,
                  const dealii::Quadrature<dim> &quadrature)
    : fe_values(mapping, fe, quadrature, dealii::update_values | dealii::update_gradients | dealii::update_JxW_values)
    , face_values(mapping, fe, dealii::QGauss<dim - 1>(fe.degree + 1),
                  dealii::update_values | dealii::update_quadrature_points | dealii::update_normal_vectors |
                    dealii::update_JxW_values)
    , strain_increments(quadrature.size())
    , material_increments(quadrature.size())
    , eroded_fraction(quadrature.size())
    , start(quadrature.size())
    , end(quadrature.size())
    , tangents(quadrature.size())
    , point_status(quadrature.size())
    , shape_strain(StrainSpace<dim>::size, fe.n_dofs_per_cell())
    , tangent_shape_strain(StrainSpace<dim>::size, fe.n_dofs_per_cell())
    , stiffness(fe.n_dofs_per_cell(), fe.n_dofs_per_cell())
  {
  }
  AssemblyScratch(const AssemblyScratch &other)
    : AssemblyScratch(other.fe_values.get_mapping(), other.fe_values.get_fe(), other.fe_values.get_quadrature())
  {
  }

  dealii::FEValues<dim> fe_values;
  dealii::FEFaceValues<dim> face_values;
  std::vector<dealii::SymmetricTensor<2, dim>> strain_increments;
  std::vector<Vector6> material_increments;
  std::vector<double> eroded_fraction;
  std::vector<const material::MaterialState *> start;
  std::vector<material::MaterialState *> end;
  std::vector<Matrix6> tangents;
  std::vector<material::IntegrationStatus> point_status;
  /// The strains of the shape functions as the columns of B: the cell matrix is the sum over the
  /// points of Bᵀ (D JxW) B, one matrix product each (81 × 6 × 81 for Q2 in 3D), which Eigen
  /// vectorises; a double loop over the dof pairs was the larger part of a 3D assembly.
  Eigen::Matrix<double, StrainSpace<dim>::size, Eigen::Dynamic> shape_strain, tangent_shape_strain;
  Eigen::MatrixXd stiffness;
};

/// What a cell hands to the global system.
struct AssemblyCopy
{
  explicit AssemblyCopy(unsigned int dofs_per_cell)
    : cell_matrix(dofs_per_cell, dofs_per_cell), cell_rhs(dofs_per_cell), dof_indices(dofs_per_cell)
  {
  }
  dealii::FullMatrix<double> cell_matrix;
  dealii::Vector<double> cell_rhs;
  std::vector<dealii::types::global_dof_index> dof_indices;
  bool assembled = false;       ///< false: skipped, or a point refused its increment
  double material_seconds = 0;  ///< in the cell's law updates
};
}  // namespace

template <int dim>
bool Equilibrium<dim>::assemble(const StepRequest &request, const Vector &increment, bool tangent)
{
  const auto start_time = std::chrono::steady_clock::now();
  double material_time = 0;
  increment_ghosted_ = increment;
  system_rhs_ = 0;
  if (tangent)
    system_matrix_ = 0;

  const dealii::FEValuesExtractors::Vector displacement(0);
  const unsigned int dofs_per_cell = fe_.n_dofs_per_cell(), n_points = quadrature_.size();
  std::vector<unsigned int> shape_component(dofs_per_cell);
  for (unsigned int i = 0; i < dofs_per_cell; ++i)
    shape_component[i] = fe_.system_to_component_index(i).first;
  const dealii::Tensor<1, dim> gravity = body_force_direction();
  using Strain = StrainSpace<dim>;

  // The cells are shared among the rank's threads (WorkStream), one cell per chunk: the laws'
  // updates, most of the work, balance dynamically between them, which a partition between
  // ranks cannot do as the costly points move; chunks of deal.II's default eight cells put the
  // toe's few costly cells on one thread. The copier adds the cells in their order and each
  // cell's values are computed afresh (mapping_), so the sums, and every answer, are the same
  // for any number of threads. Once a point refuses its increment the assembly is void, and the
  // cells after it skip their laws.
  std::atomic<bool> refused{false};
  const auto assemble_cell = [&](const typename dealii::DoFHandler<dim>::active_cell_iterator &cell,
                                 AssemblyScratch<dim> &scratch, AssemblyCopy &copy) {
    copy.assembled = false;
    copy.material_seconds = 0;
    if (refused.load(std::memory_order_relaxed))
      return;
    scratch.fe_values.reinit(cell);
    scratch.fe_values[displacement].get_function_symmetric_gradients(increment_ghosted_, scratch.strain_increments);
    const auto data = point_data_.get_data(cell);
    for (unsigned int q = 0; q < n_points; ++q)
    {
      scratch.material_increments[q] = material_strain(scratch.strain_increments[q]);
      scratch.start[q] = data[q]->converged.get();
      scratch.end[q] = data[q]->trial.get();
      scratch.eroded_fraction[q] = data[q]->eroded_fraction;
    }
    const auto material_start = std::chrono::steady_clock::now();
    // One point at a time, shared among the threads: near a limit state a few points of one
    // cell take most of an assembly's law time, and a cell's points in a row kept the other
    // threads waiting for that cell. The laws' batches share no work between their points, so a
    // batch of one costs what a point of a larger batch does.
    const material::MaterialLaw &law = request.materials->law(cell->material_id());
    dealii::parallel::apply_to_subranges(
      0u, n_points,
      [&](const unsigned int begin, const unsigned int end) {
        for (unsigned int q = begin; q < end; ++q)
          scratch.point_status[q] =
            law
              .integrate({1, &scratch.start[q], &scratch.material_increments[q], &scratch.eroded_fraction[q],
                          &scratch.end[q], tangent ? &scratch.tangents[q] : nullptr})
              .status;
      },
      1);
    copy.material_seconds = seconds_since(material_start);
    if (std::any_of(scratch.point_status.begin(), scratch.point_status.end(),
                    [](const material::IntegrationStatus status) { return status != material::IntegrationStatus::ok; }))
    {
      refused = true;
      return;
    }

    scratch.stiffness.setZero();
    copy.cell_rhs = 0;
    const std::vector<material::MaterialState *> &end = scratch.end;
    for (unsigned int q = 0; q < n_points; ++q)
    {
      const double JxW = scratch.fe_values.JxW(q);
      // Total stress σ' + u_w I (compression positive), u_w = λ hydrostatic − suction.
      Vector6 total_stress = end[q]->stress();
      for (unsigned int d = 0; d < 3; ++d)
        total_stress[d] += request.gravity_factor * data[q]->hydrostatic_pressure - data[q]->suction;
      const typename Strain::Vector stress = Strain::restrict(total_stress);
      const double unit_weight = request.gravity_factor * data[q]->unit_weight;
      for (unsigned int i = 0; i < dofs_per_cell; ++i)
        scratch.shape_strain.col(i) = Strain::shape_strain(shape_component[i], scratch.fe_values.shape_grad(i, q));
      for (unsigned int i = 0; i < dofs_per_cell; ++i)
      {
        // Unbalanced force F_ext − F_int. In the laws' convention the internal work is
        // σ_m · ε_m(φ_i): both signs flip, so it equals deal.II's σ : ε(φ_i).
        copy.cell_rhs(i) += (scratch.fe_values.shape_value(i, q) * unit_weight * gravity[shape_component[i]] -
                             scratch.shape_strain.col(i).dot(stress)) * JxW;
      }
      if (tangent)
      {
        scratch.tangent_shape_strain.noalias() = (JxW * Strain::restrict(scratch.tangents[q])) * scratch.shape_strain;
        scratch.stiffness.noalias() += scratch.shape_strain.transpose() * scratch.tangent_shape_strain;
      }
    }
    if (tangent)
      for (unsigned int i = 0; i < dofs_per_cell; ++i)
        for (unsigned int j = 0; j < dofs_per_cell; ++j)
          copy.cell_matrix(i, j) = scratch.stiffness(i, j);
    add_surface_loads(cell, request.gravity_factor, scratch.face_values, copy.cell_rhs);
    cell->get_dof_indices(copy.dof_indices);
    copy.assembled = true;
  };
  const auto add_cell = [&](const AssemblyCopy &copy) {
    material_time += copy.material_seconds;
    if (!copy.assembled)
      return;
    if (tangent)
      constraints_.distribute_local_to_global(copy.cell_matrix, copy.cell_rhs, copy.dof_indices, system_matrix_,
                                              system_rhs_);
    else
      constraints_.distribute_local_to_global(copy.cell_rhs, copy.dof_indices, system_rhs_);
  };
  using OwnedCell = dealii::FilteredIterator<typename dealii::DoFHandler<dim>::active_cell_iterator>;
  dealii::WorkStream::run(OwnedCell(dealii::IteratorFilters::LocallyOwnedCell(), dof_handler_.begin_active()),
                          OwnedCell(dealii::IteratorFilters::LocallyOwnedCell(), dof_handler_.end()), assemble_cell,
                          add_cell, AssemblyScratch<dim>(mapping_, fe_, quadrature_), AssemblyCopy(dofs_per_cell),
                          2 * dealii::MultithreadInfo::n_threads(), 1);
  system_rhs_.compress(dealii::VectorOperation::add);
  if (tangent)
    system_matrix_.compress(dealii::VectorOperation::add);
  // Wall-clock shares: the laws' thread time spread over the threads that ran it.
  material_time /= dealii::MultithreadInfo::n_threads();
  timings_.material_updates += material_time;
  timings_.assembly += seconds_since(start_time) - material_time;
  return dealii::Utilities::MPI::min(refused ? 0 : 1, communicator_) == 1;
}

template <int dim>
void Equilibrium<dim>::add_surface_loads(const typename dealii::DoFHandler<dim>::active_cell_iterator &cell,
                                         double gravity_factor, dealii::FEFaceValues<dim> &face_values,
                                         dealii::Vector<double> &cell_rhs) const
{
  const auto &reservoir = scene_.pore_pressure.reservoir_boundaries;
  const auto &surface_pressure = scene_.boundaries.surface_pressure;
  if (reservoir.empty() && surface_pressure.empty())
    return;
  for (const unsigned int f : cell->face_indices())
  {
    if (!cell->face(f)->at_boundary())
      continue;
    const dealii::types::boundary_id id = cell->face(f)->boundary_id();
    const bool under_water = std::find(reservoir.begin(), reservoir.end(), id) != reservoir.end();
    const auto surcharge = surface_pressure.find(id);
    if (!under_water && surcharge == surface_pressure.end())
      continue;
    face_values.reinit(cell, f);
    for (unsigned int q = 0; q < face_values.n_quadrature_points; ++q)
    {
      // A pressure pushes on the face: the traction is −p n (n the outward normal). Free water's
      // grows with depth; a surcharge's is uniform.
      double pressure = surcharge != surface_pressure.end() ? surcharge->second : 0.0;
      if (under_water)
        pressure += pore_pressure_.hydrostatic(face_values.quadrature_point(q));
      pressure *= gravity_factor;
      for (unsigned int i = 0; i < fe_.n_dofs_per_cell(); ++i)
      {
        const unsigned int component = fe_.system_to_component_index(i).first;
        cell_rhs(i) -= pressure * face_values.normal_vector(q)[component] * face_values.shape_value(i, q) *
                       face_values.JxW(q);
      }
    }
  }
}

template <int dim>
void Equilibrium<dim>::solve_linear(const Vector &right_hand_side, Vector &correction, bool factorise)
{
  const auto start_time = std::chrono::steady_clock::now();
  correction = 0;
  if (linear_solver_ == LinearSolver::direct)
  {
    // Epetra's interfaces take non-const pointers; the matrix and the right-hand side are only read.
    if (!direct_solver_)
    {
      linear_problem_ = std::make_unique<Epetra_LinearProblem>();
      linear_problem_->SetOperator(const_cast<Epetra_CrsMatrix *>(&system_matrix_.trilinos_matrix()));
      Amesos factory;
      direct_solver_.reset(factory.Create("Amesos_Mumps", *linear_problem_));
      if (!direct_solver_)
        throw std::runtime_error("Trilinos Amesos has no MUMPS");
      // MUMPS on this many ranks (the matrix is gathered onto them), by default on all.
      Teuchos::ParameterList parameters;
      const int ranks = static_cast<int>(scene_.solver.direct_solver_ranks);
      parameters.set("MaxProcs", ranks > 0 ? ranks : -3);  // Amesos: −3 = every process
      direct_solver_->SetParameters(parameters);
      if (direct_solver_->SymbolicFactorization() != 0)
        throw std::runtime_error("MUMPS: the symbolic factorisation failed");
    }
    linear_problem_->SetLHS(&correction.trilinos_vector());
    linear_problem_->SetRHS(const_cast<Epetra_MultiVector *>(
      static_cast<const Epetra_MultiVector *>(&right_hand_side.trilinos_vector())));
    if ((factorise && direct_solver_->NumericFactorization() != 0) || direct_solver_->Solve() != 0)
      throw std::runtime_error("MUMPS: the tangent is singular");
  }
  else
  {
    // The tangent of non-associated plasticity is not symmetric: GMRES, with ML's smoothed
    // aggregation on the rigid-body modes as near-null space.
    if (!preconditioner_ || new_step_ || last_linear_iterations_ > 2 * preconditioner_first_iterations_)
    {
      dealii::TrilinosWrappers::PreconditionAMG::AdditionalData data;
      data.elliptic = true;
      data.higher_order_elements = fe_.degree > 1;
      data.smoother_sweeps = 2;
      data.aggregation_threshold = 0.02;
      Teuchos::ParameterList parameters;
      std::unique_ptr<Epetra_MultiVector> translations;
      data.set_parameters(parameters, translations, system_matrix_);
      if (!rigid_body_modes_)
        rigid_body_modes_ = rigid_body_modes(dof_handler_, locally_owned_, system_matrix_.trilinos_matrix().RowMap());
      parameters.set("null space: type", "pre-computed");
      parameters.set("null space: dimension", rigid_body_modes_->NumVectors());
      parameters.set("null space: vectors", rigid_body_modes_->Values());
      preconditioner_ = std::make_unique<dealii::TrilinosWrappers::PreconditionAMG>();
      preconditioner_->initialize(system_matrix_, parameters);
      preconditioner_first_iterations_ = 0;
      new_step_ = false;
    }
    dealii::SolverControl control(2000, 1e-10 * right_hand_side.l2_norm());
    dealii::SolverGMRES<Vector> solver(control, dealii::SolverGMRES<Vector>::AdditionalData(200));
    solver.solve(system_matrix_, correction, right_hand_side, *preconditioner_);
    last_linear_iterations_ = control.last_step();
    if (preconditioner_first_iterations_ == 0)
      preconditioner_first_iterations_ = std::max(last_linear_iterations_, 1u);
    linear_iterations_total_ += last_linear_iterations_;
  }
  constraints_.distribute(correction);
  timings_.linear_solve += seconds_since(start_time);
}

namespace
{
/// Why Newton gives up on a step, asked before each iteration that has not converged: the
/// iteration ceiling, `Stall iterations` in a row without a new smallest residual, divergence.
class NewtonWatch
{
public:
  NewtonWatch(const SolverParameters &solver, double first_residual)
    : solver_(solver), smallest_residual_(first_residual)
  {
  }
  /// Empty while the iteration may go on.
  std::string reason_to_stop(unsigned int iteration, double residual)
  {
    if (iteration == solver_.maximum_iterations)
      return "no convergence in " + std::to_string(iteration) + " iterations";
    if (residual < smallest_residual_)
    {
      smallest_residual_ = residual;
      iterations_without_progress_ = 0;
    }
    else if (iteration > 0 && ++iterations_without_progress_ == solver_.stall_iterations)
      return "no progress in " + std::to_string(iterations_without_progress_) + " iterations";
    if (!std::isfinite(residual) || residual > 1e6)
      return "divergence";
    return {};
  }

private:
  const SolverParameters &solver_;
  double smallest_residual_;
  unsigned int iterations_without_progress_ = 0;
};
}  // namespace

template <int dim>
bool Equilibrium<dim>::assemble_first_iterate(const StepRequest &request, double extrapolation)
{
  new_step_ = true;
  increment_ = 0;
  if (extrapolation > 0)
  {
    increment_.add(extrapolation, last_accepted_increment_);
    if (assemble(request, increment_, true))
      return true;
    increment_ = 0;
  }
  return assemble(request, increment_, true);
}

template <int dim>
double Equilibrium<dim>::line_search(const Vector &correction, double &residual, Vector &trial,
                                     const std::function<bool(double, const Vector &)> &assemble_at)
{
  // Halve the correction while the residual grows or a point rejects it; the last halving is
  // taken whatever its residual.
  double damping = 1;
  for (unsigned int search = 0; search <= scene_.solver.line_search_steps; ++search, damping *= 0.5)
  {
    trial = increment_;
    trial.add(damping, correction);
    if (!assemble_at(damping, trial))
      continue;
    const double trial_residual = system_rhs_.l2_norm() / load_scale_;
    if (trial_residual < residual || search == scene_.solver.line_search_steps)
    {
      residual = trial_residual;
      return damping;
    }
  }
  return 0;
}

template <int dim>
StepOutcome Equilibrium<dim>::solve_step(const StepRequest &request, double extrapolation)
{
  StepOutcome outcome;
  if (!assemble_first_iterate(request, extrapolation))
  {
    outcome.reason = "a material point rejected the start of the step";
    return outcome;
  }
  Vector correction(locally_owned_, communicator_), trial(locally_owned_, communicator_);
  double residual = system_rhs_.l2_norm() / load_scale_;
  outcome.residuals.push_back(residual);
  NewtonWatch watch(scene_.solver, residual);
  for (unsigned int iteration = 0;; ++iteration)
  {
    if (residual <= scene_.solver.residual_tolerance)
    {
      outcome.converged = true;
      break;
    }
    outcome.reason = watch.reason_to_stop(iteration, residual);
    if (!outcome.reason.empty())
      break;
    try
    {
      solve_linear(system_rhs_, correction);
    }
    catch (const std::exception &)
    {
      outcome.reason = "the linear solver failed (singular tangent)";
      break;
    }
    ++outcome.iterations;
    if (line_search(correction, residual, trial,
                    [&](double, const Vector &iterate) { return assemble(request, iterate, true); }) == 0)
    {
      outcome.reason = "every line-search step was rejected by a material point";
      break;
    }
    increment_ = trial;
    outcome.residuals.push_back(residual);
  }
  newton_iterations_total_ += outcome.iterations;
  return outcome;
}

template <int dim>
StepOutcome Equilibrium<dim>::solve_controlled_step(ControlledStep &step, double extrapolation)
{
  StepOutcome outcome;
  double parameter = step.parameter;
  if (!(parameter >= step.lowest && parameter <= step.highest))
  {
    outcome.reason = "the predicted parameter lies outside its range";
    return outcome;
  }
  if (!assemble_first_iterate(step.request_at(parameter), extrapolation))
  {
    outcome.reason = "a material point rejected the start of the step";
    return outcome;
  }
  const double work_start = work();
  // The work is linear in u: a full Newton correction meets it exactly, a damped one leaves the
  // rest of the gap, which is measured against the step's own work.
  const double work_step = std::max(std::abs(step.work - work_start), 1e-300);
  const auto work_gap = [&] { return step.work - work_start - (external_load_ * increment_); };
  Vector residual_vector(locally_owned_, communicator_), derivative(locally_owned_, communicator_),
    load_part(locally_owned_, communicator_), parameter_part(locally_owned_, communicator_),
    correction(locally_owned_, communicator_), trial(locally_owned_, communicator_);
  double residual = system_rhs_.l2_norm() / load_scale_;
  outcome.residuals.push_back(residual);
  NewtonWatch watch(scene_.solver, residual);
  for (unsigned int iteration = 0;; ++iteration)
  {
    if (residual <= scene_.solver.residual_tolerance && std::abs(work_gap()) <= 1e-8 * work_step)
    {
      outcome.converged = true;
      break;
    }
    outcome.reason = watch.reason_to_stop(iteration, residual);
    if (!outcome.reason.empty())
      break;
    // ∂R/∂p by a forward difference at the iterate; the tangent assembled with R stays in place.
    // A point whose integration is refused on one side (its sub-stepping decides near a kink)
    // takes the other side's difference.
    residual_vector = system_rhs_;
    if (!std::isfinite(parameter))
    {
      outcome.reason = "the parameter is not finite";
      break;
    }
    double difference = 0;
    for (const double side : {1.0, -1.0})
    {
      const double perturbed = parameter + side * step.perturbation;
      if (perturbed >= step.lowest && perturbed <= step.highest &&
          assemble(step.request_at(perturbed), increment_, false))
      {
        difference = side * step.perturbation;
        break;
      }
    }
    if (difference == 0)
    {
      outcome.reason = "a material point rejected the perturbed parameter on both sides";
      break;
    }
    derivative = system_rhs_;
    derivative -= residual_vector;
    derivative /= difference;
    try
    {
      solve_linear(residual_vector, load_part, true);
      solve_linear(derivative, parameter_part, false);
    }
    catch (const std::exception &)
    {
      outcome.reason = "the linear solver failed (singular tangent)";
      break;
    }
    // K δu = R + (∂R/∂p) δp and f·δu = the work gap: δu = a + δp b.
    const double work_per_parameter = external_load_ * parameter_part;
    if (!(std::abs(work_per_parameter) > 1e-300) || !std::isfinite(work_per_parameter))
    {
      outcome.reason = "the parameter does not move the work";
      break;
    }
    const double parameter_correction = (work_gap() - external_load_ * load_part) / work_per_parameter;
    correction = load_part;
    correction.add(parameter_correction, parameter_part);
    ++outcome.iterations;
    const double damping = line_search(correction, residual, trial, [&](double fraction, const Vector &iterate) {
      const double trial_parameter = parameter + fraction * parameter_correction;
      return trial_parameter >= step.lowest && trial_parameter <= step.highest &&
             assemble(step.request_at(trial_parameter), iterate, true);
    });
    if (damping == 0)
    {
      outcome.reason = "every line-search step was rejected by a material point";
      break;
    }
    increment_ = trial;
    parameter += damping * parameter_correction;
    outcome.residuals.push_back(residual);
  }
  step.parameter = parameter;
  newton_iterations_total_ += outcome.iterations;
  return outcome;
}

template <int dim>
double Equilibrium<dim>::work() const
{
  return external_load_ * displacement_;
}

template <int dim>
double Equilibrium<dim>::work_of_last_step() const
{
  return external_load_ * last_accepted_increment_;
}

template <int dim>
void Equilibrium<dim>::accept_step()
{
  for_each_point(*this, [](QuadraturePointData &point) { point.converged->assign(*point.trial); });
  displacement_ += increment_;
  displacement_ghosted_ = displacement_;
  last_accepted_increment_ = increment_;
  increment_ = 0;
}

template <int dim>
void Equilibrium<dim>::reset_displacement()
{
  displacement_ = 0;
  displacement_ghosted_ = displacement_;
}

template <int dim>
template <typename Self, typename PointAction>
void Equilibrium<dim>::for_each_point(Self &self, const PointAction &action)
{
  for (const auto &cell : self.triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &data : self.point_data_.get_data(cell))
        action(*data);
}

template <int dim>
typename Equilibrium<dim>::Snapshot Equilibrium<dim>::take_snapshot() const
{
  Snapshot snapshot;
  for_each_point(*this, [&snapshot](const QuadraturePointData &point) { snapshot.states.push_back(point.converged->clone()); });
  snapshot.displacement = displacement_;
  snapshot.last_accepted_increment = last_accepted_increment_;
  return snapshot;
}

template <int dim>
void Equilibrium<dim>::resume_from(const Snapshot &snapshot)
{
  std::size_t index = 0;
  for_each_point(*this, [&](QuadraturePointData &point) {
    point.converged->assign(*snapshot.states.at(index));
    point.trial->assign(*snapshot.states.at(index));
    ++index;
  });
  displacement_ = snapshot.displacement;
  displacement_ghosted_ = displacement_;
  last_accepted_increment_ = snapshot.last_accepted_increment;
  increment_ = 0;
}

template <int dim>
void Equilibrium<dim>::remember_reference()
{
  for_each_point(*this, [](QuadraturePointData &point) { point.reference->assign(*point.converged); });
  reference_displacement_ = displacement_;
}

template <int dim>
void Equilibrium<dim>::return_to_reference()
{
  go_back_to(&QuadraturePointData::reference, reference_displacement_);
}

template <int dim>
void Equilibrium<dim>::save()
{
  for_each_point(*this, [](QuadraturePointData &point) { point.saved->assign(*point.converged); });
  saved_displacement_ = displacement_;
  saved_increment_ = last_accepted_increment_;
}

template <int dim>
void Equilibrium<dim>::restore()
{
  go_back_to(&QuadraturePointData::saved, saved_displacement_);
  last_accepted_increment_ = saved_increment_;
}

template <int dim>
void Equilibrium<dim>::go_back_to(std::unique_ptr<material::MaterialState> QuadraturePointData::*copy,
                                  const Vector &displacement)
{
  for_each_point(*this, [copy](QuadraturePointData &point) {
    point.converged->assign(*(point.*copy));
    point.trial->assign(*(point.*copy));
  });
  displacement_ = displacement;
  displacement_ghosted_ = displacement_;
  increment_ = 0;
}

template <int dim>
dealii::Tensor<1, dim> Equilibrium<dim>::monitor_displacement(bool with_increment) const
{
  dealii::Tensor<1, dim> local;
  for (const auto &[component, dof] : monitor_dofs_)
    local[component] = displacement_[dof] + (with_increment ? increment_[dof] : 0.0);
  return dealii::Utilities::MPI::sum(local, communicator_);
}

template class Equilibrium<2>;
template class Equilibrium<3>;
}  // namespace suffusion::fe
