#include "suffusion/fe/geometry.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <cmath>
#include <fstream>

namespace suffusion::fe
{
namespace
{
/// The built-in box: base at y = 0, ids as documented in Geometry/Source.
template <int dim>
void create_box(const GeometryParameters &geometry, dealii::Triangulation<dim> &triangulation)
{
  dealii::Point<dim> corner;
  std::vector<unsigned int> cells(dim);
  for (unsigned int d = 0; d < dim; ++d)
  {
    corner[d] = geometry.box_size[d];
    cells[d] = geometry.box_cells[d];
  }
  // colorize numbers the faces 2d (low) and 2d+1 (high) along direction d.
  dealii::GridGenerator::subdivided_hyper_rectangle(triangulation, cells, dealii::Point<dim>(), corner, true);
  for (const auto &cell : triangulation.active_cell_iterators())
  {
    cell->set_material_id(1);
    for (const auto &face : cell->face_iterators())
      if (face->at_boundary())
      {
        // colorize: 0 left, 1 right, 2 bottom, 3 top, 4 front, 5 back.
        constexpr dealii::types::boundary_id by_colour[6] = {2, 3, 1, 4, 5, 6};
        face->set_boundary_id(by_colour[face->boundary_id()]);
      }
  }
}

/// Reads the scene's gmsh file into `triangulation`; a SceneError names the file when it cannot.
template <int dim>
void read_gmsh(const Scene &scene, dealii::Triangulation<dim> &triangulation)
{
  std::ifstream in(scene.geometry.mesh_file);
  if (!in)
    throw SceneError(scene.file + ": Geometry/Mesh file: cannot open '" + scene.geometry.mesh_file + "'");
  dealii::GridIn<dim> reader;
  reader.attach_triangulation(triangulation);
  try
  {
    reader.read_msh(in);
  }
  catch (const dealii::ExceptionBase &error)
  {
    throw SceneError(scene.file + ": Geometry/Mesh file: '" + scene.geometry.mesh_file +
                     "' is not a readable MSH 2.2 mesh of dimension " + std::to_string(dim) + " (" +
                     error.get_exc_name() + ")");
  }
}

/// The scene's plane gmsh section extruded along z (Geometry/Extrusion length), its end faces
/// given boundary ids 5 (z = 0) and 6 (z = length).
void extrude_section(const Scene &scene, dealii::Triangulation<3> &triangulation)
{
  dealii::Triangulation<2> section;
  read_gmsh(scene, section);
  for (const auto &face : section.active_face_iterators())
    if (face->at_boundary() && (face->boundary_id() == 5 || face->boundary_id() == 6))
      throw SceneError(scene.file + ": Geometry/Extrusion length: the section '" + scene.geometry.mesh_file +
                       "' uses boundary id " + std::to_string(face->boundary_id()) +
                       ", which the extrusion gives to its end faces");
  const double length = scene.geometry.extrusion_length;
  // deal.II counts the planes of vertices: one more than the layers of cells.
  dealii::GridGenerator::extrude_triangulation(section, scene.geometry.extrusion_layers + 1, length, triangulation);
  for (const auto &face : triangulation.active_face_iterators())
    if (face->at_boundary())
    {
      const double z = face->center()[2];
      if (std::abs(z) < 1e-9 * length)
        face->set_boundary_id(5);
      else if (std::abs(z - length) < 1e-9 * length)
        face->set_boundary_id(6);
    }
}
}  // namespace

template <int dim>
void create_mesh(const Scene &scene, dealii::parallel::distributed::Triangulation<dim> &triangulation)
{
  if (scene.geometry.source == MeshSource::gmsh && scene.geometry.extrusion_length > 0)
  {
    if constexpr (dim == 3)
    {
      dealii::Triangulation<3> extruded;
      extrude_section(scene, extruded);
      triangulation.copy_triangulation(extruded);
    }
  }
  else if (scene.geometry.source == MeshSource::gmsh)
    read_gmsh(scene, triangulation);
  else
    create_box(scene.geometry, triangulation);

  if (scene.boundaries.periodic_x.size() == 2)
  {
    std::vector<dealii::GridTools::PeriodicFacePair<
      typename dealii::parallel::distributed::Triangulation<dim>::cell_iterator>>
      pairs;
    dealii::GridTools::collect_periodic_faces(triangulation, scene.boundaries.periodic_x[0],
                                              scene.boundaries.periodic_x[1], 0, pairs);
    if (pairs.empty())
      throw SceneError(scene.file + ": Boundary conditions/Periodic x: no matching faces");
    triangulation.add_periodicity(pairs);
  }
  triangulation.refine_global(scene.geometry.global_refinement);
}

template <int dim>
std::set<dealii::types::material_id>
material_ids(const dealii::parallel::distributed::Triangulation<dim> &triangulation)
{
  std::vector<unsigned int> local;
  for (const auto &cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
      local.push_back(cell->material_id());
  std::set<dealii::types::material_id> ids;
  for (const auto &part : dealii::Utilities::MPI::all_gather(triangulation.get_communicator(), local))
    ids.insert(part.begin(), part.end());
  return ids;
}

template void create_mesh(const Scene &, dealii::parallel::distributed::Triangulation<2> &);
template void create_mesh(const Scene &, dealii::parallel::distributed::Triangulation<3> &);
template std::set<dealii::types::material_id> material_ids(const dealii::parallel::distributed::Triangulation<2> &);
template std::set<dealii::types::material_id> material_ids(const dealii::parallel::distributed::Triangulation<3> &);
}  // namespace suffusion::fe
