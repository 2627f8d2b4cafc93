#include "suffusion/fe/simulation.hpp"

#include "suffusion/fe/equilibrium.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/fields.hpp"
#include "suffusion/fe/geometry.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/material_bridge.hpp"
#include "suffusion/fe/output.hpp"
#include "suffusion/fe/stability_table.hpp"
#include "suffusion/fe/strength_reduction.hpp"
#include "suffusion/fe/summary.hpp"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/multithread_info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

namespace suffusion::fe
{
namespace
{
std::string fixed(double value, int digits)
{
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

/// Every material id of the mesh has a card.
template <int dim>
void check_materials_cover_mesh(const Scene &scene, const MaterialSet &materials,
                                const dealii::parallel::distributed::Triangulation<dim> &triangulation)
{
  for (const dealii::types::material_id id : material_ids(triangulation))
    if (!materials.has(id))
      throw SceneError(scene.file + ": Materials/Cards: no card for material id " + std::to_string(id) +
                       " of the mesh");
}

/// fe stays in [0, 1) everywhere: checked at the quadrature points over the whole history.
template <int dim>
void check_eroded_fraction_range(const Scene &scene, Equilibrium<dim> &equilibrium,
                                 const ErodedFractionField<dim> &eroded_fraction)
{
  if (!eroded_fraction.active())
    return;
  constexpr int samples = 50;
  for (int k = 0; k <= samples; ++k)
  {
    const double time = scene.erosion.end_time * k / samples;
    if (!equilibrium.set_eroded_fraction(eroded_fraction, time).second)
      throw SceneError(scene.file + ": Erosion/Eroded fraction: fe leaves [0, 1) at t = " + std::to_string(time));
  }
  equilibrium.set_eroded_fraction(eroded_fraction, 0.0);
}

/// p4est shares the cells evenly between the ranks; this shares the work instead. A cell weighs
/// its quadrature points' assembly plus their laws' updates (MaterialLaw::relative_update_cost):
/// a Chang–Hicher cell weighs 13 elastic ones, so a zone of it in an elastic domain is not left
/// to one rank. Returns each rank's cells and weight (summary.json: partition).
template <int dim>
nlohmann::json balance_partition(const Scene &scene, const MaterialSet &materials,
                                 dealii::parallel::distributed::Triangulation<dim> &triangulation)
{
  const double points = std::pow(scene.element_degree + 1, dim);
  const auto weight = [&materials, points](const typename dealii::Triangulation<dim>::cell_iterator &cell) {
    return static_cast<unsigned int>(
      std::lround(points * (1 + materials.law(cell->material_id()).relative_update_cost())));
  };
  const MPI_Comm communicator = triangulation.get_communicator();
  if (dealii::Utilities::MPI::n_mpi_processes(communicator) > 1)
  {
    triangulation.signals.weight.connect(
      [weight](const typename dealii::Triangulation<dim>::cell_iterator &cell,
               const typename dealii::Triangulation<dim>::CellStatus) { return weight(cell); });
    triangulation.repartition();
  }
  unsigned long cells = 0, work = 0;
  for (const auto &cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      ++cells;
      work += weight(cell);
    }
  return {{"cells_per_rank", dealii::Utilities::MPI::all_gather(communicator, cells)},
          {"weight_per_rank", dealii::Utilities::MPI::all_gather(communicator, work)}};
}

/// The stages of one run over a built equilibrium, and what they share: the stability table, the
/// strength reductions' trial history, the mechanism to draw, the output files' counter.
template <int dim>
class SceneRun
{
public:
  SceneRun(const Scene &scene, Equilibrium<dim> &equilibrium, const ErodedFractionField<dim> &eroded_fraction,
           const std::string &output_directory, dealii::ConditionalOStream &log, RunSummary &summary)
    : scene_(scene), equilibrium_(equilibrium), eroded_fraction_(eroded_fraction), directory_(output_directory),
      log_(log), summary_(summary), trial_history_(scene.strength_reduction.reuse_trials)
  {}

  /// Gravity loading from the intact soil (erosion begins after it); false when it fails.
  bool load_by_gravity()
  {
    log_ << "Stage: gravity loading" << std::endl;
    gravity_motion_ = apply_gravity(scene_, equilibrium_, log_, &run_steps_.gravity);
    if (!gravity_motion_)
    {
      summary_.failed = true;
      summary_.failure_stage = "gravity";
      return false;
    }
    summary_.monitor_displacement_gravity = std::vector<double>(gravity_motion_->begin_raw(), gravity_motion_->end_raw());
    write_solution_file();
    stability_.add(ErosionRecord{});
    return true;
  }

  /// The factor of safety of the state after gravity, when the scene asks for one.
  void assess_initial_state()
  {
    if (!scene_.strength_reduction.enabled)
      return;
    const double fos = factor_of_safety(0.0, 0.0, eroded_fraction_.active() ? "before erosion" : "after gravity");
    summary_.initial_reduction = summary_.factors_of_safety.size() - 1;
    stability_.set_factor_of_safety(fos);
  }

  /// The erosion to the end time with the reductions at the scene's times and, where it stops
  /// short, the verdict.
  void erode_to_the_end()
  {
    if (!eroded_fraction_.active())
      return;
    log_ << "Stage: erosion to t = " << scene_.erosion.end_time << std::endl;
    unsigned int accepted = 0;
    const ErosionResult erosion = erode(
      scene_, equilibrium_, eroded_fraction_, log_,
      [&](const ErosionRecord &record) {
        stability_.add(record);
        run_steps_.erosion = std::min(run_steps_.erosion, record.step);
        if (++accepted % scene_.erosion.output_every == 0)
          write_solution_file();
      },
      [&](double time) {
        if (scene_.strength_reduction.enabled)
          stability_.set_factor_of_safety(factor_of_safety(time, stability_.last_fe_max(), "t = " + fixed(time, 4)));
      });
    summary_.erosion = ErosionSummary{erosion, dim, std::nullopt};
    if (accepted % scene_.erosion.output_every != 0)
      write_solution_file();
    if (!erosion.completed)
      judge_the_stop(erosion);
  }

  /// The mechanism of the run (a reduction's last failed trial, or the erosion failure) as a
  /// picture and a VTU field.
  void write_mechanism_files()
  {
    if (!mechanism_)
      return;
    write_mechanism(equilibrium_, *mechanism_, directory_,
                    std::filesystem::path(scene_.file).filename().string() + ": " + mechanism_caption_,
                    scene_.output.mechanism_picture);
    write_solution_file(mechanism_);
  }

  const StabilityTable &stability() const { return stability_; }

private:
  /// A strength reduction of the current state: logged, summarised, its mechanism kept.
  double factor_of_safety(double time, double fe_max, const std::string &label,
                          std::optional<double> first_increment = std::nullopt)
  {
    log_ << "Stage: strength reduction (" << label << "; "
         << (scene_.limit_point.method == StabilityMethod::continuation
               ? "the limit of lambda along a work-controlled path from the current state"
               : rebuilds_for_strength_reduction(scene_, equilibrium_) ? "each trial rebuilt from the initial state"
                                                                       : "F ramped from the current state")
         << ")" << std::endl;
    const ReductionContext<dim> context{scene_,
                                        equilibrium_,
                                        log_,
                                        gravity_motion_->norm(),
                                        eroded_fraction_.active() ? &eroded_fraction_ : nullptr,
                                        &trial_history_,
                                        &run_steps_};
    const StrengthReductionResult reduction = reduce_strength(context, time, first_increment);
    const double fos = reduction.factor_of_safety();
    if (reduction.path)
    {
      const LimitVerdict &verdict = reduction.path->verdict;
      log_ << "Factor of safety " << fixed(fos, 4) << ", " << label << " ("
           << (verdict.reached ? "limit point: " + verdict.how : "no limit reached: " + verdict.how + "; the largest lambda")
           << ")" << std::endl;
      if (reduction.mechanism)
      {
        mechanism_ = reduction.mechanism;
        mechanism_caption_ = "displacement increment at the end of the path, lambda = " + fixed(fos, 4) +
                             (verdict.reached ? "" : " (no limit reached)") +
                             (time > 0 ? ", t = " + fixed(time, 4) : std::string());
      }
    }
    else
      log_ << "Factor of safety " << fixed(fos, 4) << " (bracket [" << fixed(reduction.lower, 4) << ", "
           << (reduction.upper ? fixed(*reduction.upper, 4) : std::string("none")) << "]), " << label << std::endl;
    if (!reduction.path && reduction.mechanism)
    {
      mechanism_ = reduction.mechanism;
      mechanism_caption_ = "displacement increment of the last converged step, F = " + fixed(reduction.lower, 4) +
                           " (F = " + fixed(*reduction.upper, 4) + " fails)" +
                           (time > 0 ? ", t = " + fixed(time, 4) : std::string());
    }
    summary_.factors_of_safety.push_back({time, fe_max, label, reduction});
    return fos;
  }

  /// The erosion found no equilibrium at its minimum step. That is the dike failing when the
  /// monitor ran away, or when no margin is left: the factor of safety of the last converged state
  /// within the consistency bound. A brittle law (the eroded Chang-Hicher points fail at their
  /// material-point limit, with no softening branch to shed load) loses equilibrium without a
  /// runaway precursor, so the second test is the one that decides there.
  void judge_the_stop(const ErosionResult &erosion)
  {
    if (scene_.limit_point.method == StabilityMethod::continuation)
    {
      follow_the_erosion_to_its_limit(erosion);
      return;
    }
    const auto erosion_mechanism = equilibrium_.last_accepted_increment();
    std::optional<double> fos;
    if (scene_.strength_reduction.enabled)
    {
      // The question is whether FoS <= Failure factor of safety, and a stop that is a failure has
      // its FoS between 1 (the run itself) and that: the first trial halves this interval.
      fos = factor_of_safety(erosion.time, erosion.fe_max, "just before failure",
                             std::max(0.5 * (scene_.erosion.failure_factor_of_safety - 1),
                                      2 * scene_.strength_reduction.tolerance));
      summary_.fos_before_failure = *fos;
      stability_.set_factor_of_safety(*fos);
    }
    const bool no_margin = fos && *fos <= scene_.erosion.failure_factor_of_safety;
    summary_.failed = erosion.runaway || no_margin;
    if (!summary_.failed)
    {
      log_ << "Erosion stopped: " << erosion.reason
           << (fos ? ", factor of safety " + fixed(*fos, 4) + " there: not a failure of the dike" : std::string())
           << std::endl;
      return;
    }
    summary_.fe_at_failure = erosion.fe_max;
    summary_.t_at_failure = erosion.time;
    summary_.failure_evidence =
      erosion.runaway ? "runaway monitor" : "no margin left: factor of safety " + fixed(*fos, 3);
    log_ << "Failure by erosion at t = " << fixed(erosion.time, 5) << ", fe max " << fixed(erosion.fe_max, 5) << " ("
         << (erosion.runaway ? "the monitor ran away" : "no equilibrium, factor of safety " + fixed(*fos, 4)) << ")"
         << std::endl;
    // The motion of the last converged step before the failure: the mechanism forming.
    mechanism_ = erosion_mechanism;
    mechanism_caption_ = "displacement increment of the last converged erosion step, t = " + fixed(erosion.time, 4) +
                         ", fe max " + fixed(erosion.fe_max, 4);
  }

  /// Past the last erosion step that converged, the erosion goes on with the work prescribed and
  /// t solved for: a peak of t(ω) is the failure, at its t and fe. The factor of safety just
  /// before it is that of the state where the erosion's steps stopped converging.
  void follow_the_erosion_to_its_limit(const ErosionResult &erosion)
  {
    log_ << "Stage: erosion past t = " << fixed(erosion.time, 5) << " with the work of the loads prescribed" << std::endl;
    std::optional<typename Equilibrium<dim>::Snapshot> before;
    if (scene_.strength_reduction.enabled)
      before = equilibrium_.take_snapshot();
    ErosionLimit limit = erode_to_limit(scene_, equilibrium_, eroded_fraction_, erosion, log_);
    const LimitVerdict &verdict = limit.path.verdict;
    summary_.failed = verdict.reached;
    if (verdict.reached)
    {
      summary_.fe_at_failure = limit.fe_max;
      summary_.t_at_failure = verdict.limit;
      summary_.failure_evidence = "limit point of t along the work-controlled path (" + verdict.how + ")";
      log_ << "Failure by erosion at t = " << fixed(verdict.limit, 5) << ", fe max " << fixed(limit.fe_max, 5)
           << " (the " << verdict.how << " of t along the path)" << std::endl;
      if (limit.path.mechanism)
      {
        mechanism_ = limit.path.mechanism;
        mechanism_caption_ = "displacement increment at the erosion's limit point, t = " + fixed(verdict.limit, 4) +
                             ", fe max " + fixed(limit.fe_max, 4);
      }
    }
    else
      log_ << "Erosion stopped without a limit point: " << verdict.how << ", at t = "
           << fixed(limit.path.points.back().parameter, 5) << std::endl;
    summary_.erosion->limit = std::move(limit);
    if (scene_.strength_reduction.enabled)
    {
      equilibrium_.resume_from(*before);
      equilibrium_.set_eroded_fraction(eroded_fraction_, erosion.time);
      const double fos = factor_of_safety(erosion.time, erosion.fe_max, "just before failure");
      summary_.fos_before_failure = fos;
      stability_.set_factor_of_safety(fos);
    }
  }

  void write_solution_file(const std::optional<dealii::TrilinosWrappers::MPI::Vector> &mechanism = std::nullopt)
  {
    if (scene_.output.write_vtu)
      write_solution(equilibrium_, directory_, counter_++, mechanism);
  }

  const Scene &scene_;
  Equilibrium<dim> &equilibrium_;
  const ErodedFractionField<dim> &eroded_fraction_;
  const std::string directory_;
  dealii::ConditionalOStream &log_;
  RunSummary &summary_;
  std::optional<dealii::Tensor<1, dim>> gravity_motion_;
  /// The smallest steps taken so far: a rebuilt trial may take steps as small.
  SmallestSteps run_steps_;
  TrialHistory<dim> trial_history_;
  StabilityTable stability_;
  std::optional<dealii::TrilinosWrappers::MPI::Vector> mechanism_;
  std::string mechanism_caption_;
  unsigned int counter_ = 0;
};

template <int dim>
RunSummary run(const Scene &scene, const std::string &output_directory, MPI_Comm communicator)
{
  const auto start_time = std::chrono::steady_clock::now();
  const bool root = dealii::Utilities::MPI::this_mpi_process(communicator) == 0;
  dealii::ConditionalOStream log(std::cout, root);

  // The scene: everything a bad one can be blamed for is checked before the first output.
  const MaterialSet materials(scene);
  const PorePressureField<dim> pore_pressure(scene);
  const ErodedFractionField<dim> eroded_fraction(scene);
  dealii::parallel::distributed::Triangulation<dim> triangulation(communicator);
  create_mesh(scene, triangulation);
  check_materials_cover_mesh(scene, materials, triangulation);
  RunSummary summary;
  summary.partition = balance_partition(scene, materials, triangulation);
  Equilibrium<dim> equilibrium(scene, triangulation, materials, pore_pressure);
  check_eroded_fraction_range(scene, equilibrium, eroded_fraction);
  if (root)
    std::filesystem::create_directories(output_directory);

  summary.scene = scene.file;
  summary.dimension = dim;
  summary.cells = triangulation.n_global_active_cells();
  summary.dofs = equilibrium.n_dofs();
  summary.element_degree = scene.element_degree;
  summary.ranks = dealii::Utilities::MPI::n_mpi_processes(communicator);
  summary.threads_per_rank = dealii::MultithreadInfo::n_threads();
  log << "Scene " << scene.file << ": " << dim << "D, " << summary.cells << " cells, " << summary.dofs << " dofs (Q"
      << scene.element_degree << "), " << summary.ranks << " rank(s) × " << summary.threads_per_rank
      << " thread(s); materials " << materials.description() << std::endl;

  // The stages: gravity, the factor of safety before erosion, the erosion with its reductions and
  // its verdict, the mechanism.
  SceneRun<dim> stages(scene, equilibrium, eroded_fraction, output_directory, log, summary);
  if (stages.load_by_gravity())
  {
    stages.assess_initial_state();
    stages.erode_to_the_end();
    stages.write_mechanism_files();
  }

  // The outputs: stability.csv, summary.json, and last the picture whose title is the verdict.
  if (root && eroded_fraction.active())
    write_file_atomically(output_directory + "/stability.csv", stages.stability().text());
  summary.newton_iterations_total = equilibrium.newton_iterations_total();
  summary.linear_solver = to_string(equilibrium.linear_solver());
  summary.linear_iterations_total = equilibrium.linear_iterations_total();
  summary.timings = equilibrium.timings();
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  if (root)
  {
    write_file_atomically(output_directory + "/summary.json", summary.to_json().dump(2) + "\n");
    if (eroded_fraction.active() && scene.output.mechanism_picture)
      draw_stability(output_directory);
    if (summary.followed_a_path() && scene.output.mechanism_picture)
      draw_limit_paths(output_directory);
  }
  return summary;
}
}  // namespace

nlohmann::json run_scene(const Scene &scene, const std::string &output_directory, MPI_Comm communicator)
{
  if (scene.dimension == 2)
    return run<2>(scene, output_directory, communicator).to_json();
  return run<3>(scene, output_directory, communicator).to_json();
}
}  // namespace suffusion::fe
