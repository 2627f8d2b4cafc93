// suffusion-fe SCENE.prm [--output DIR]: the embankment application (fe_app/README.md; how it works: fe_app/docs/design.md).
// Thin: arguments, MPI, the scene, the run, exit codes (0 done, 2 bad usage or scene, 1 other).

#include "suffusion/fe/material_bridge.hpp"
#include "suffusion/fe/scene.hpp"
#include "suffusion/fe/simulation.hpp"

#include "suffusion/tools/command_line_error.hpp"
#include "suffusion/tools/interruption.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char **argv)
{
  // Before MPI's set-up, which takes seconds on a loaded machine, and again after it, so that these
  // handlers, not any the MPI library installs, see SIGINT and SIGTERM.
  suffusion::tools::exit_cleanly_on_interruption();
  // The cores of the node shared among its ranks (deal.II's rule; DEAL_II_NUM_THREADS caps it):
  // each rank's threads share its cells' law updates. One rank on two cores has two threads, two
  // ranks one each, so threads never fight the ranks. mpirun must not bind a rank to one core
  // (make run passes --bind-to none), or its threads take turns there.
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  suffusion::tools::exit_cleanly_on_interruption();
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;

  CLI::App app{"suffusion-fe: gravity loading, erosion stages and the factor of safety of an embankment "
               "(deal.II). Runs under mpirun -np N."};
  std::vector<std::string> scene_files;
  std::string output_directory;
  bool print_parameters = false, check_only = false;
  app.add_option("scene", scene_files, "The scene: a deal.II parameter file (fe_app/scenes/); several with --check");
  app.add_option("--output", output_directory, "Output folder (default: output/<scene name>)");
  app.add_flag("--print-parameters", print_parameters, "Print every scene entry with its default and documentation");
  app.add_flag("--check", check_only,
               "Read each scene and its material cards and run nothing: one line per scene on stdout, 'FILE: valid' "
               "or the refusal; exit 2 if any is refused");
  app.set_version_flag("--version", std::string("suffusion-fe ") + SUFFUSION_VERSION);
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError &error)
  {
    return suffusion::tools::command_line_exit(app, error, "suffusion-fe", root);
  }

  if (print_parameters)
  {
    dealii::ParameterHandler prm;
    suffusion::fe::Scene::declare(prm);
    if (root)
      prm.print_parameters(std::cout, dealii::ParameterHandler::PRM);
    return 0;
  }
  if (scene_files.empty())
  {
    if (root)
      std::cerr << "suffusion-fe: no scene given (see --help)\n";
    return 2;
  }
  if (check_only)
  {
    // Scripts that prepare hundreds of scenes check them in one process before queueing the runs.
    int status = 0;
    for (const std::string &file : scene_files)
    {
      try
      {
        const suffusion::fe::MaterialSet materials(suffusion::fe::Scene::read(file));
        if (root)
          std::cout << file << ": valid\n";
      }
      catch (const suffusion::fe::SceneError &error)
      {
        if (root)
          std::cout << "suffusion-fe: " << error.what() << "\n";
        status = 2;
      }
    }
    return status;
  }
  if (scene_files.size() > 1)
  {
    if (root)
      std::cerr << "suffusion-fe: one scene per run (several only with --check)\n";
    return 2;
  }
  const std::string &scene_file = scene_files.front();
  if (output_directory.empty())
    output_directory = "output/" + std::filesystem::path(scene_file).stem().string();

  try
  {
    const suffusion::fe::Scene scene = suffusion::fe::Scene::read(scene_file);
    suffusion::fe::run_scene(scene, output_directory, MPI_COMM_WORLD);
    if (root)
      std::cout << "Outputs in " << output_directory << "/\n";
    return 0;
  }
  catch (const suffusion::fe::SceneError &error)
  {
    if (root)
      std::cerr << "suffusion-fe: " << error.what() << "\n";
    return 2;
  }
  catch (const std::exception &error)
  {
    std::cerr << "suffusion-fe: " << error.what() << "\n";
    // An error that one rank alone met would leave the others waiting in a collective call.
    if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}
