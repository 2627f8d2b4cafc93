#include "simulation.h"

#include "equilibrium.h"
#include "fields.h"
#include "geometry.h"
#include "material_bridge.h"
#include "output.h"
#include "stages.h"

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
std::string mechanism_title(const Scene &scene, const std::string &what)
{
  return std::filesystem::path(scene.file).filename().string() + ": " + what;
}

std::string fixed(double value, int digits)
{
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

/// The rows of stability.csv, one per accepted erosion step (and the state after gravity).
class StabilityTable
{
public:
  void add(const ErosionRecord &record)
  {
    rows_.push_back({record, std::nullopt});
  }
  double last_fe_max() const { return rows_.back().first.fe_max; }
  /// The factor of safety of the state of the last row.
  void set_factor_of_safety(double fos) { rows_.back().second = fos; }
  std::string text() const
  {
    std::ostringstream out;
    out << "step,t,fe_max,crest_settlement,crest_horizontal,newton_iterations,fos\n" << std::setprecision(10);
    for (std::size_t i = 0; i < rows_.size(); ++i)
    {
      const ErosionRecord &r = rows_[i].first;
      out << i << ',' << r.time << ',' << r.fe_max << ',' << -r.monitor[1] << ',' << r.monitor[0] << ','
          << r.iterations << ',';
      if (rows_[i].second)
        out << *rows_[i].second;
      out << '\n';
    }
    return out.str();
  }

private:
  std::vector<std::pair<ErosionRecord, std::optional<double>>> rows_;
};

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

template <int dim>
nlohmann::json run(const Scene &scene, const std::string &output_directory, MPI_Comm communicator)
{
  const auto start_time = std::chrono::steady_clock::now();
  const bool root = dealii::Utilities::MPI::this_mpi_process(communicator) == 0;
  dealii::ConditionalOStream log(std::cout, root);

  // Everything a bad scene can be blamed for is checked before the first output is written.
  const MaterialSet materials(scene);
  const PorePressureField<dim> pore_pressure(scene);
  const ErodedFractionField<dim> eroded_fraction(scene);
  dealii::parallel::distributed::Triangulation<dim> triangulation(communicator);
  create_mesh(scene, triangulation);
  for (const dealii::types::material_id id : material_ids(triangulation))
    if (!materials.has(id))
      throw SceneError(scene.file + ": Materials/Cards: no card for material id " + std::to_string(id) +
                       " of the mesh");
  const nlohmann::json partition = balance_partition(scene, materials, triangulation);
  Equilibrium<dim> equilibrium(scene, triangulation, materials, pore_pressure);
  if (eroded_fraction.active())
  {
    // fe must stay in [0, 1) everywhere: checked at the quadrature points over the whole history.
    constexpr int samples = 50;
    for (int k = 0; k <= samples; ++k)
    {
      const double time = scene.erosion.end_time * k / samples;
      if (!equilibrium.set_eroded_fraction(eroded_fraction, time).second)
        throw SceneError(scene.file + ": Erosion/Eroded fraction: fe leaves [0, 1) at t = " + std::to_string(time));
    }
    equilibrium.set_eroded_fraction(eroded_fraction, 0.0);
  }
  if (root)
    std::filesystem::create_directories(output_directory);

  log << "Scene " << scene.file << ": " << dim << "D, " << triangulation.n_global_active_cells() << " cells, "
      << equilibrium.n_dofs() << " dofs (Q" << scene.element_degree << "), "
      << dealii::Utilities::MPI::n_mpi_processes(communicator) << " rank(s) × " << dealii::MultithreadInfo::n_threads()
      << " thread(s); materials " << materials.description() << std::endl;

  nlohmann::json summary;
  summary["scene"] = scene.file;
  summary["dimension"] = dim;
  summary["cells"] = triangulation.n_global_active_cells();
  summary["dofs"] = equilibrium.n_dofs();
  summary["element_degree"] = scene.element_degree;
  summary["ranks"] = dealii::Utilities::MPI::n_mpi_processes(communicator);
  summary["threads_per_rank"] = dealii::MultithreadInfo::n_threads();
  summary["partition"] = partition;
  summary["fos_initial"] = nullptr;
  summary["fos_at"] = nlohmann::json::array();
  summary["failed"] = false;
  summary["fe_at_failure"] = nullptr;
  summary["t_at_failure"] = nullptr;

  // Gravity loading starts from the intact soil: erosion begins after it.
  log << "Stage: gravity loading" << std::endl;
  // A rebuilt trial may take steps as small as the run took to the state it assesses.
  SmallestSteps run_steps;
  const auto gravity_motion = apply_gravity(scene, equilibrium, log, &run_steps.gravity);
  unsigned int counter = 0;
  std::optional<dealii::TrilinosWrappers::MPI::Vector> mechanism;
  std::string mechanism_caption;
  StabilityTable stability;
  TrialHistory<dim> trial_history(scene.strength_reduction.reuse_trials);

  // A strength reduction of the current state: logged, summarised, its mechanism kept.
  const auto factor_of_safety = [&](double time, double fe_max, const std::string &label,
                                    std::optional<double> first_increment = std::nullopt) {
    log << "Stage: strength reduction (" << label << "; "
        << (rebuilds_for_strength_reduction(scene, equilibrium) ? "each trial rebuilt from the initial state"
                                                                : "F ramped from the current state")
        << ")" << std::endl;
    const StrengthReductionResult reduction = reduce_strength(
      scene, equilibrium, gravity_motion->norm(), log, eroded_fraction.active() ? &eroded_fraction : nullptr, time,
      first_increment, &trial_history, run_steps);
    const double fos = reduction.factor_of_safety();
    log << "Factor of safety " << fixed(fos, 4) << " (bracket [" << fixed(reduction.lower, 4) << ", "
        << (reduction.upper ? fixed(*reduction.upper, 4) : std::string("none")) << "]), " << label << std::endl;
    nlohmann::json trials = nlohmann::json::array();
    for (const StrengthReductionTrial &trial : reduction.trials)
      trials.push_back({{"factor", trial.factor}, {"held", trial.held}, {"reached", trial.reached},
                        {"iterations", trial.iterations}, {"monitor_motion", trial.monitor_motion},
                        {"reason", trial.reason}, {"failed_before", trial.failed_before},
                        {"continued_from", trial.continued_from ? nlohmann::json(*trial.continued_from)
                                                                : nlohmann::json()},
                        {"time_reached", trial.time_reached ? nlohmann::json(*trial.time_reached) : nlohmann::json()},
                        {"outlasted_by", trial.outlasted_by ? nlohmann::json(*trial.outlasted_by) : nlohmann::json()}});
    summary["fos_at"].push_back(
      {{"t", time}, {"fe_max", fe_max}, {"fos", fos}, {"label", label},
       {"bracket", {reduction.lower, reduction.upper ? nlohmann::json(*reduction.upper) : nlohmann::json()}},
       {"trials", trials}});
    if (reduction.mechanism)
    {
      mechanism = reduction.mechanism;
      mechanism_caption = "displacement increment of the last converged step, F = " + fixed(reduction.lower, 4) +
                          " (F = " + fixed(*reduction.upper, 4) + " fails)" +
                          (time > 0 ? ", t = " + fixed(time, 4) : std::string());
    }
    return fos;
  };

  if (!gravity_motion)
  {
    summary["failed"] = true;
    summary["failure_stage"] = "gravity";
  }
  else
  {
    summary["monitor_displacement_gravity"] = std::vector<double>(gravity_motion->begin_raw(), gravity_motion->end_raw());
    if (scene.output.write_vtu)
      write_solution(equilibrium, output_directory, counter++, std::nullopt);
    stability.add(ErosionRecord{});
    if (scene.strength_reduction.enabled)
    {
      const double fos = factor_of_safety(0.0, 0.0, eroded_fraction.active() ? "before erosion" : "after gravity");
      summary["fos_initial"] = fos;
      summary["fos_bracket"] = summary["fos_at"].back()["bracket"];
      stability.set_factor_of_safety(fos);
    }

    if (eroded_fraction.active())
    {
      log << "Stage: erosion to t = " << scene.erosion.end_time << std::endl;
      unsigned int accepted = 0;
      const ErosionResult erosion = erode(
        scene, equilibrium, eroded_fraction, log,
        [&](const ErosionRecord &record) {
          stability.add(record);
          run_steps.erosion = std::min(run_steps.erosion, record.step);
          if (scene.output.write_vtu && ++accepted % scene.erosion.output_every == 0)
            write_solution(equilibrium, output_directory, counter++, std::nullopt);
        },
        [&](double time) {
          if (scene.strength_reduction.enabled)
            stability.set_factor_of_safety(factor_of_safety(time, stability.last_fe_max(), "t = " + fixed(time, 4)));
        });
      summary["erosion"] = {{"completed", erosion.completed}, {"reason", erosion.reason},
                            {"t_reached", erosion.time}, {"fe_max_reached", erosion.fe_max},
                            {"steps", erosion.records.size()}};
      if (!erosion.records.empty())
        summary["erosion"]["monitor_displacement"] =
          std::vector<double>(erosion.records.back().monitor.begin(), erosion.records.back().monitor.begin() + dim);
      if (scene.output.write_vtu && accepted % scene.erosion.output_every != 0)
        write_solution(equilibrium, output_directory, counter++, std::nullopt);
      if (!erosion.completed)
      {
        // The erosion found no equilibrium at its minimum step. That is the dike failing when the
        // monitor ran away, or when no margin is left: the factor of safety of the last converged
        // state within the consistency bound. A brittle law (the eroded Chang-Hicher points fail
        // at their material-point limit, with no softening branch to shed load) loses equilibrium
        // without a runaway precursor, so the second test is the one that decides there.
        const auto erosion_mechanism = equilibrium.last_accepted_increment();
        std::optional<double> fos;
        if (scene.strength_reduction.enabled)
        {
          // The question here is whether FoS <= Failure factor of safety, and a stop that is a
          // failure has its FoS between 1 (the run itself) and that: the first trial halves this
          // interval. Where it fails the answer is yes and the bracket is half as wide at once
          // (a first trial at the interval's top had answered only the question); where it holds,
          // the next one lies above the interval.
          fos = factor_of_safety(erosion.time, erosion.fe_max, "just before failure",
                                 std::max(0.5 * (scene.erosion.failure_factor_of_safety - 1),
                                          2 * scene.strength_reduction.tolerance));
          summary["fos_before_failure"] = *fos;
          stability.set_factor_of_safety(*fos);
        }
        const bool no_margin = fos && *fos <= scene.erosion.failure_factor_of_safety;
        const bool failed = erosion.runaway || no_margin;
        summary["failed"] = failed;
        summary["erosion"]["monitor_rate_ratio"] = erosion.rate_ratio;
        summary["erosion"]["runaway"] = erosion.runaway;
        if (failed)
        {
          summary["fe_at_failure"] = erosion.fe_max;
          summary["t_at_failure"] = erosion.time;
          summary["failure_evidence"] = erosion.runaway ? "runaway monitor" : "no margin left: factor of safety " + fixed(*fos, 3);
          log << "Failure by erosion at t = " << fixed(erosion.time, 5) << ", fe max " << fixed(erosion.fe_max, 5)
              << " (" << (erosion.runaway ? "the monitor ran away" : "no equilibrium, factor of safety " + fixed(*fos, 4))
              << ")" << std::endl;
          // The motion of the last converged step before the failure: the mechanism forming.
          mechanism = erosion_mechanism;
          mechanism_caption = "displacement increment of the last converged erosion step, t = " +
                              fixed(erosion.time, 4) + ", fe max " + fixed(erosion.fe_max, 4);
        }
        else
          log << "Erosion stopped: " << erosion.reason
              << (fos ? ", factor of safety " + fixed(*fos, 4) + " there: not a failure of the dike" : std::string())
              << std::endl;
      }
    }
    if (mechanism)
    {
      write_mechanism(equilibrium, *mechanism, output_directory, mechanism_title(scene, mechanism_caption),
                      scene.output.mechanism_picture);
      if (scene.output.write_vtu)
        write_solution(equilibrium, output_directory, counter++, mechanism);
    }
  }

  if (root && eroded_fraction.active())
    write_file_atomically(output_directory + "/stability.csv", stability.text());
  Timings timings = equilibrium.timings();
  summary["newton_iterations_total"] = equilibrium.newton_iterations_total();
  summary["linear_solver"] = equilibrium.linear_solver();
  summary["linear_iterations_total"] = equilibrium.linear_iterations_total();
  summary["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  summary["timings"] = {{"material_updates", timings.material_updates}, {"assembly", timings.assembly},
                        {"linear_solve", timings.linear_solve}, {"output", timings.output}};
  if (root)
  {
    write_file_atomically(output_directory + "/summary.json", summary.dump(2) + "\n");
    // Drawn last: its title is the verdict of summary.json.
    if (eroded_fraction.active() && scene.output.mechanism_picture)
      draw_stability(output_directory);
  }
  return summary;
}
}  // namespace

nlohmann::json run_scene(const Scene &scene, const std::string &output_directory, MPI_Comm communicator)
{
  if (scene.dimension == 2)
    return run<2>(scene, output_directory, communicator);
  return run<3>(scene, output_directory, communicator);
}
}  // namespace suffusion::fe
