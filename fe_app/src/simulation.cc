#include "simulation.h"

#include "equilibrium.h"
#include "geometry.h"
#include "material_bridge.h"
#include "output.h"
#include "stages.h"

#include <deal.II/base/conditional_ostream.h>

#include <chrono>
#include <filesystem>

namespace suffusion::fe
{
namespace
{
template <int dim>
nlohmann::json run(const Scene &scene, const std::string &output_directory, MPI_Comm communicator)
{
  const auto start_time = std::chrono::steady_clock::now();
  const bool root = dealii::Utilities::MPI::this_mpi_process(communicator) == 0;
  dealii::ConditionalOStream log(std::cout, root);

  // Everything a bad scene can be blamed for is checked before the first output is written.
  const MaterialSet materials(scene);
  dealii::parallel::distributed::Triangulation<dim> triangulation(communicator);
  create_mesh(scene, triangulation);
  for (const dealii::types::material_id id : material_ids(triangulation))
    if (!materials.has(id))
      throw SceneError(scene.file + ": Materials/Cards: no card for material id " + std::to_string(id) +
                       " of the mesh");
  if (root)
    std::filesystem::create_directories(output_directory);

  Equilibrium<dim> equilibrium(scene, triangulation, materials);
  log << "Scene " << scene.file << ": " << dim << "D, " << triangulation.n_global_active_cells() << " cells, "
      << equilibrium.n_dofs() << " dofs (Q" << scene.element_degree << "), "
      << dealii::Utilities::MPI::n_mpi_processes(communicator) << " rank(s); materials " << materials.description()
      << std::endl;

  nlohmann::json summary;
  summary["scene"] = scene.file;
  summary["dimension"] = dim;
  summary["cells"] = triangulation.n_global_active_cells();
  summary["dofs"] = equilibrium.n_dofs();
  summary["element_degree"] = scene.element_degree;
  summary["ranks"] = dealii::Utilities::MPI::n_mpi_processes(communicator);
  summary["fos_initial"] = nullptr;
  summary["fos_at"] = nlohmann::json::array();
  summary["failed"] = false;
  summary["fe_at_failure"] = nullptr;
  summary["t_at_failure"] = nullptr;

  log << "Stage: gravity loading" << std::endl;
  const auto gravity_motion = apply_gravity(scene, equilibrium, log);
  unsigned int counter = 0;
  std::optional<dealii::TrilinosWrappers::MPI::Vector> mechanism;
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
    if (scene.strength_reduction.enabled)
    {
      log << "Stage: strength reduction" << std::endl;
      const StrengthReductionResult reduction = reduce_strength(scene, equilibrium, gravity_motion->norm(), log);
      const double fos = reduction.factor_of_safety();
      log << "Factor of safety " << fos << " (bracket [" << reduction.lower << ", "
          << (reduction.upper ? std::to_string(*reduction.upper) : std::string("none")) << "])" << std::endl;
      summary["fos_initial"] = fos;
      summary["fos_at"].push_back({{"t", 0.0}, {"fe_max", 0.0}, {"fos", fos}});
      summary["fos_bracket"] = {reduction.lower, reduction.upper ? nlohmann::json(*reduction.upper) : nlohmann::json()};
      nlohmann::json trials = nlohmann::json::array();
      for (const StrengthReductionTrial &trial : reduction.trials)
        trials.push_back({{"factor", trial.factor}, {"held", trial.held}, {"reached", trial.reached},
                          {"iterations", trial.iterations}, {"monitor_motion", trial.monitor_motion},
                          {"reason", trial.reason}});
      summary["strength_reduction_trials"] = trials;
      mechanism = reduction.mechanism;
      if (mechanism)
        write_mechanism(equilibrium, *mechanism, output_directory,
                        "mechanism of the failed trial F = " + std::to_string(*reduction.upper) + " (" +
                          std::filesystem::path(scene.file).filename().string() + ")",
                        scene.output.mechanism_picture);
    }
    if (scene.output.write_vtu && mechanism)
      write_solution(equilibrium, output_directory, counter++, mechanism);
  }

  Timings timings = equilibrium.timings();
  summary["newton_iterations_total"] = equilibrium.newton_iterations_total();
  summary["linear_solver"] = equilibrium.linear_solver();
  summary["linear_iterations_total"] = equilibrium.linear_iterations_total();
  summary["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  summary["timings"] = {{"material_updates", timings.material_updates}, {"assembly", timings.assembly},
                        {"linear_solve", timings.linear_solve}, {"output", timings.output}};
  if (root)
    write_file_atomically(output_directory + "/summary.json", summary.dump(2) + "\n");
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
