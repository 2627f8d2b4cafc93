#pragma once
// The mesh of a scene: read from gmsh (meshes/) or built as a box, with its material and boundary
// ids; periodic faces identified; globally refined for convergence studies.

#include "suffusion/fe/scene.hpp"

#include <deal.II/distributed/tria.h>

#include <set>

namespace suffusion::fe
{
template <int dim>
void create_mesh(const Scene &scene, dealii::parallel::distributed::Triangulation<dim> &triangulation);

/// The material ids present on any rank (collective).
template <int dim>
std::set<dealii::types::material_id>
material_ids(const dealii::parallel::distributed::Triangulation<dim> &triangulation);
}  // namespace suffusion::fe
