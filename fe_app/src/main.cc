// suffusion-fe SCENE.prm [--output DIR]: the embankment application (fe_app/README.md).
// Thin: arguments, MPI, the scene, the run, exit codes (0 done, 2 bad usage or scene, 1 other).

#include "scene.h"
#include "simulation.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

int main(int argc, char **argv)
{
  // One thread per rank: under mpirun on few cores, BLAS or TBB threads would fight the ranks.
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;

  CLI::App app{"suffusion-fe: gravity loading, erosion stages and the factor of safety of an embankment "
               "(deal.II). Runs under mpirun -np N."};
  std::string scene_file, output_directory;
  bool print_parameters = false;
  app.add_option("scene", scene_file, "The scene: a deal.II parameter file (fe_app/scenes/)");
  app.add_option("--output", output_directory, "Output folder (default: output/<scene name>)");
  app.add_flag("--print-parameters", print_parameters, "Print every scene entry with its default and documentation");
  app.set_version_flag("--version", std::string("suffusion-fe ") + SUFFUSION_VERSION);
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError &error)
  {
    const int code = app.exit(error, root ? std::cout : std::cerr, std::cerr);
    return code == 0 ? 0 : 2;
  }

  if (print_parameters)
  {
    dealii::ParameterHandler prm;
    suffusion::fe::Scene::declare(prm);
    if (root)
      prm.print_parameters(std::cout, dealii::ParameterHandler::PRM);
    return 0;
  }
  if (scene_file.empty())
  {
    if (root)
      std::cerr << "suffusion-fe: no scene given (see --help)\n";
    return 2;
  }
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
    return 1;
  }
}
