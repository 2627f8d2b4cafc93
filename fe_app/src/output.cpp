#include "suffusion/fe/output.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <deal.II/base/mpi.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

namespace suffusion::fe
{
namespace
{
std::string numbered(const std::string &stem, unsigned int counter, int digits)
{
  std::ostringstream name;
  name << stem << std::setw(digits) << std::setfill('0') << counter;
  return name.str();
}

const char *const stress_names[6] = {"effective_stress_xx", "effective_stress_yy", "effective_stress_zz",
                                     "effective_stress_xy", "effective_stress_xz", "effective_stress_yz"};
}  // namespace

template <int dim>
std::string write_solution(Equilibrium<dim> &equilibrium, const std::string &directory, unsigned int counter,
                           const std::optional<dealii::TrilinosWrappers::MPI::Vector> &mechanism)
{
  const auto start_time = std::chrono::steady_clock::now();
  const MPI_Comm communicator = equilibrium.communicator();
  const auto &dof_handler = equilibrium.dof_handler();
  const unsigned int n_cells = dof_handler.get_triangulation().n_active_cells();

  // Cell averages of the quadrature-point fields (stresses are discontinuous between cells).
  std::vector<dealii::Vector<double>> stress(6, dealii::Vector<double>(n_cells));
  dealii::Vector<double> mean_stress(n_cells), deviatoric_stress(n_cells), stress_ratio(n_cells),
    plastic_measure(n_cells), void_ratio(n_cells), eroded_fraction(n_cells), pore_pressure(n_cells),
    material_id(n_cells), rank(n_cells);
  // The laws' own internal variables, by name: a cell whose law has no such variable holds 0.
  const MaterialSet &materials = equilibrium.materials();
  const std::vector<std::string> variable_names = materials.internal_variable_names();
  std::vector<dealii::Vector<double>> variables(variable_names.size(), dealii::Vector<double>(n_cells));
  // Which output field each of a cell's law's variables goes to, looked up once per law.
  std::map<const material::MaterialLaw *, std::vector<std::size_t>> fields_of_law;
  std::vector<double> point_values, sums;
  const double this_rank = dealii::Utilities::MPI::this_mpi_process(communicator);
  for (const auto &cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const unsigned int index = cell->active_cell_index();
      const auto data = equilibrium.point_data(cell);
      Vector6 average = Vector6::Zero();
      double plastic = 0, voids = 0, eroded = 0, water = 0;
      for (const auto &point : data)
      {
        average += point->converged->stress();
        plastic += point->converged->plastic_measure();
        voids += point->converged->void_ratio();
        eroded += point->eroded_fraction;
        water += point->hydrostatic_pressure - point->suction;
      }
      average /= data.size();
      const dealii::SymmetricTensor<2, 3> continuum = continuum_stress(average);
      for (unsigned int a = 0; a < 6; ++a)
        stress[a][index] = continuum[material::voigt_row[a]][material::voigt_column[a]];
      mean_stress[index] = material::mean_stress(average);
      deviatoric_stress[index] = material::deviatoric_stress(average);
      stress_ratio[index] = mean_stress[index] > 0 ? deviatoric_stress[index] / mean_stress[index] : 0.0;
      plastic_measure[index] = plastic / data.size();
      void_ratio[index] = voids / data.size();
      eroded_fraction[index] = eroded / data.size();
      pore_pressure[index] = water / data.size();
      material_id[index] = cell->material_id();
      rank[index] = this_rank;
      const material::MaterialLaw &law = materials.law(cell->material_id());
      auto [entry, added] = fields_of_law.try_emplace(&law);
      if (added)
        for (const std::string &name : law.internal_variable_names())
          entry->second.push_back(std::find(variable_names.begin(), variable_names.end(), name) -
                                  variable_names.begin());
      const std::vector<std::size_t> &fields = entry->second;
      point_values.resize(fields.size());
      sums.assign(fields.size(), 0.0);
      for (const auto &point : data)
      {
        law.internal_variables(*point->converged, point_values.data());
        for (std::size_t v = 0; v < fields.size(); ++v)
          sums[v] += point_values[v];
      }
      for (std::size_t v = 0; v < fields.size(); ++v)
        variables[fields[v]][index] = sums[v] / data.size();
    }

  dealii::DataOut<dim> data_out;
  data_out.attach_dof_handler(dof_handler);
  const std::vector<dealii::DataComponentInterpretation::DataComponentInterpretation> vector_field(
    dim, dealii::DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(equilibrium.displacement(), std::vector<std::string>(dim, "displacement"),
                           dealii::DataOut<dim>::type_dof_data, vector_field);
  dealii::TrilinosWrappers::MPI::Vector mechanism_ghosted;
  if (mechanism)
  {
    mechanism_ghosted.reinit(equilibrium.locally_owned_dofs(), equilibrium.locally_relevant_dofs(),
                             communicator);
    mechanism_ghosted = *mechanism;
    data_out.add_data_vector(mechanism_ghosted, std::vector<std::string>(dim, "mechanism"),
                             dealii::DataOut<dim>::type_dof_data, vector_field);
  }
  for (unsigned int a = 0; a < 6; ++a)
    data_out.add_data_vector(stress[a], stress_names[a], dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(mean_stress, "mean_effective_stress", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(deviatoric_stress, "deviatoric_stress", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(stress_ratio, "stress_ratio", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(plastic_measure, "plastic_measure", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(void_ratio, "void_ratio", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(eroded_fraction, "eroded_fraction", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(pore_pressure, "pore_pressure", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(material_id, "material_id", dealii::DataOut<dim>::type_cell_data);
  data_out.add_data_vector(rank, "rank", dealii::DataOut<dim>::type_cell_data);
  for (std::size_t v = 0; v < variable_names.size(); ++v)
    data_out.add_data_vector(variables[v], variable_names[v], dealii::DataOut<dim>::type_cell_data);
  data_out.build_patches(equilibrium.finite_element().degree);

  const std::string stem = numbered("solution-", counter, 4);
  const unsigned int n_ranks = dealii::Utilities::MPI::n_mpi_processes(communicator);
  {
    std::ostringstream piece;
    data_out.write_vtu(piece);
    write_file_atomically(directory + "/" + numbered(stem + ".", this_rank, 4) + ".vtu", piece.str());
  }
  const std::string record = stem + ".pvtu";
  if (this_rank == 0)
  {
    std::vector<std::string> pieces;
    for (unsigned int r = 0; r < n_ranks; ++r)
      pieces.push_back(numbered(stem + ".", r, 4) + ".vtu");
    std::ostringstream text;
    data_out.write_pvtu_record(text, pieces);
    write_file_atomically(directory + "/" + record, text.str());
  }
  equilibrium.timings().output += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return record;
}

namespace
{
/// Runs one of fe_app/scripts with the system Python (Debian's matplotlib); warns if it fails.
/// posix_spawn, not std::system: system() ignores SIGINT while it waits, so an interruption during
/// the drawing would be lost.
bool run_plot_script(const std::string &script, const std::string &input, const std::string &output)
{
  const std::string python = "/usr/bin/python3", path = SUFFUSION_SOURCE_DIR "/fe_app/scripts/" + script;
  const std::string command = python + " " + path + " '" + input + "' '" + output + "'";
  std::vector<char *> arguments = {const_cast<char *>(python.c_str()), const_cast<char *>(path.c_str()),
                                   const_cast<char *>(input.c_str()), const_cast<char *>(output.c_str()), nullptr};
  pid_t child = 0;
  int status = -1;
  const bool drawn = posix_spawn(&child, python.c_str(), nullptr, nullptr, arguments.data(), environ) == 0 &&
                     waitpid(child, &status, 0) == child && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!drawn)
    std::cerr << "warning: " << output << " not drawn (" << command << " failed); " << input << " has the data\n";
  return drawn;
}
}  // namespace

bool draw_stability(const std::string &directory)
{
  return run_plot_script("plot_stability.py", directory + "/stability.csv", directory + "/stability.png");
}

bool draw_limit_paths(const std::string &directory)
{
  return run_plot_script("plot_limit_paths.py", directory + "/summary.json", directory + "/limit_paths.png");
}

template <int dim>
bool write_mechanism(const Equilibrium<dim> &equilibrium, const dealii::TrilinosWrappers::MPI::Vector &motion,
                     const std::string &directory, const std::string &title, bool picture)
{
  const MPI_Comm communicator = equilibrium.communicator();
  const auto &dof_handler = equilibrium.dof_handler();
  dealii::TrilinosWrappers::MPI::Vector ghosted(equilibrium.locally_owned_dofs(),
                                                equilibrium.locally_relevant_dofs(),
                                                communicator);
  ghosted = motion;
  // The cell's vertices counter-clockwise (deal.II numbers them lexicographically). In 3D the
  // picture is the section z = z_m through the monitor (where a pocket's mechanism is): the faces
  // of the cells that start at z_m (their vertices 0-3), or at the far end of the mesh those of
  // the cells that end there (4-7), in-plane motion only.
  const double section_z = dim == 3 ? equilibrium.monitor_vertex()[dim - 1] : 0.0;
  double far_end = 0;
  if (dim == 3)
  {
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        far_end = std::max(far_end, cell->vertex(7)[dim - 1]);
    far_end = dealii::Utilities::MPI::max(far_end, communicator);
  }
  std::ostringstream rows;
  rows << std::setprecision(9);
  for (const auto &cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      std::array<unsigned int, 4> face{0u, 1u, 3u, 2u};
      if (dim == 3)
      {
        const double tolerance = 1e-6 * cell->diameter();
        const bool starts_at_section = std::abs(cell->vertex(0)[dim - 1] - section_z) < tolerance;
        const bool ends_at_far_section = std::abs(section_z - far_end) < tolerance &&
                                         std::abs(cell->vertex(7)[dim - 1] - section_z) < tolerance;
        if (!starts_at_section && !ends_at_far_section)
          continue;
        if (!starts_at_section)
          face = {4u, 5u, 7u, 6u};
      }
      for (const unsigned int v : face)
      {
        rows << cell->active_cell_index() << ',' << cell->vertex(v)[0] << ',' << cell->vertex(v)[1];
        for (unsigned int d = 0; d < 2; ++d)
          rows << ',' << ghosted[cell->vertex_dof_index(v, d)];
        rows << '\n';
      }
    }
  const std::vector<std::string> parts = dealii::Utilities::MPI::gather(communicator, rows.str(), 0);
  int drawn = 1;
  if (dealii::Utilities::MPI::this_mpi_process(communicator) == 0)
  {
    std::string text = "# " + title + "\ncell,x,y,ux,uy\n";
    for (const std::string &part : parts)
      text += part;
    const std::string csv = directory + "/mechanism.csv";
    write_file_atomically(csv, text);
    if (picture)
      drawn = run_plot_script("plot_mechanism.py", csv, directory + "/mechanism.png") ? 1 : 0;
  }
  return dealii::Utilities::MPI::broadcast(communicator, drawn, 0) == 1;
}

template std::string write_solution(Equilibrium<2> &, const std::string &, unsigned int,
                                    const std::optional<dealii::TrilinosWrappers::MPI::Vector> &);
template std::string write_solution(Equilibrium<3> &, const std::string &, unsigned int,
                                    const std::optional<dealii::TrilinosWrappers::MPI::Vector> &);
template bool write_mechanism(const Equilibrium<2> &, const dealii::TrilinosWrappers::MPI::Vector &,
                              const std::string &, const std::string &, bool);
template bool write_mechanism(const Equilibrium<3> &, const dealii::TrilinosWrappers::MPI::Vector &,
                              const std::string &, const std::string &, bool);
}  // namespace suffusion::fe
