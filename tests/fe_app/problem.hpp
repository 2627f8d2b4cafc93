#pragma once
// A scene with its mesh, laws and fields, ready to solve: what the FE tests build first.

#include "suffusion/fe/equilibrium.hpp"
#include "suffusion/fe/fields.hpp"
#include "suffusion/fe/geometry.hpp"
#include "suffusion/fe/material_bridge.hpp"
#include "suffusion/fe/scene.hpp"

#include <memory>
#include <string>

namespace suffusion::fe
{
template <int dim>
struct Problem
{
  explicit Problem(Scene read_scene)
    : scene(std::move(read_scene))
    , materials(scene)
    , pore_pressure(scene)
    , eroded_fraction(scene)
    , triangulation(MPI_COMM_WORLD)
  {
    create_mesh(scene, triangulation);
    equilibrium = std::make_unique<Equilibrium<dim>>(scene, triangulation, materials, pore_pressure);
  }
  /// The scene of a file, with its linear solver replaced unless "auto".
  explicit Problem(const std::string &file, LinearSolver linear_solver = LinearSolver::automatic)
    : Problem(with_linear_solver(Scene::read(file), linear_solver))
  {}
  static Scene with_linear_solver(Scene scene, LinearSolver linear_solver)
  {
    scene.solver.linear_solver = linear_solver;
    return scene;
  }

  // The equilibrium refers to all of these: a Problem is built in place and never moved.
  Problem(const Problem &) = delete;
  Problem &operator=(const Problem &) = delete;

  Scene scene;
  MaterialSet materials;
  PorePressureField<dim> pore_pressure;
  ErodedFractionField<dim> eroded_fraction;
  dealii::parallel::distributed::Triangulation<dim> triangulation;
  std::unique_ptr<Equilibrium<dim>> equilibrium;
};
}  // namespace suffusion::fe
