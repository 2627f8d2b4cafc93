// The prescribed fields at the quadrature points: u_w from a phreatic surface with suction above
// it, dry and saturated unit weights, fe from an expression; the effective stress they give in an
// elastic column; the zone helpers; and a 3D dike section extruded from its plane mesh, with a
// pocket that does not span it.

#include "problem.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <deal.II/base/conditional_ostream.h>

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace suffusion::fe;

TEST(Fields, PhreaticSurfaceSuctionAndErodedFractionAtTheQuadraturePoints)
{
  Problem<2> problem(SUFFUSION_TEST_SCENES "/column_fields.prm");
  Equilibrium<2> &equilibrium = *problem.equilibrium;
  const auto [largest, admissible] = equilibrium.set_eroded_fraction(problem.eroded_fraction, 0.5);
  EXPECT_TRUE(admissible);

  double expected_largest = 0;
  unsigned int above = 0, below = 0;
  for (const auto &cell : equilibrium.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &point : equilibrium.point_data(cell))
      {
        const double x = point->position[0], y = point->position[1];
        if (y < 6)
        {
          ++below;
          EXPECT_NEAR(point->hydrostatic_pressure, 9810 * (6 - y), 1e-9);
          EXPECT_EQ(point->suction, 0);
          EXPECT_EQ(point->unit_weight, 21e3);
        }
        else
        {
          ++above;
          EXPECT_EQ(point->hydrostatic_pressure, 0);
          EXPECT_NEAR(point->suction, std::min(9810 * (y - 6), 5e3), 1e-9);
          EXPECT_EQ(point->unit_weight, 18e3);
          // The skeleton starts confined by the suction (compression positive).
          EXPECT_NEAR(point->converged->stress()[0], point->suction, 1e-9);
        }
        const double fe = 0.01 * 0.5 * y * (1 + x);
        EXPECT_NEAR(point->eroded_fraction, fe, 1e-14);
        expected_largest = std::max(expected_largest, fe);
      }
  EXPECT_GT(above, 0u);
  EXPECT_GT(below, 0u);
  EXPECT_NEAR(largest, expected_largest, 1e-14);
}

TEST(Fields, EffectiveVerticalStressOfAWetColumnIsTheBuoyantWeight)
{
  // Below the phreatic surface σ'_v = γ_dry (10 − 6) + (γ_sat − γ_w)(6 − y); above it
  // σ'_v = γ_dry (10 − y) + suction (the total stress vanishes at the surface).
  Scene scene = Scene::read(SUFFUSION_TEST_SCENES "/column_fields.prm");
  scene.erosion.enabled = false;
  Problem<2> problem(scene);
  Equilibrium<2> &equilibrium = *problem.equilibrium;
  dealii::ConditionalOStream quiet(std::cout, false);
  ASSERT_TRUE(apply_gravity(problem.scene, equilibrium, quiet));
  for (const auto &cell : equilibrium.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &point : equilibrium.point_data(cell))
      {
        const double y = point->position[1];
        // The suction reaches its cap at y = 6.51, inside the cell [6, 7]: there the strain has a
        // kink that Q2 cannot follow. Elsewhere the fields are polynomials of y and Q2 exact.
        if (y > 6 && y < 7)
          continue;
        const double effective = y < 6 ? 18e3 * 4 + (21e3 - 9810) * (6 - y) : 18e3 * (10 - y) + point->suction;
        EXPECT_NEAR(point->converged->stress()[1], effective, 1e-8 * 18e3 * 10) << "y = " << y;
      }
}

TEST(Fields, ZonePolygonAndPairs)
{
  const std::vector<std::pair<double, double>> square = {{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  EXPECT_TRUE(inside_polygon(square, 1, 0.5));
  EXPECT_FALSE(inside_polygon(square, 3, 0.5));
  EXPECT_FALSE(inside_polygon(square, 1, 1.5));
  const auto pairs = parse_pairs("0, 0; 1, 0.1 ;2,0.2", "scene.prm", "Erosion/Zone history");
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[2].second, 0.2);
  EXPECT_THROW(parse_pairs("0, 0; 1", "scene.prm", "Erosion/Zone history"), SceneError);
  EXPECT_THROW(parse_pairs("0, 0; 1, x", "scene.prm", "Erosion/Zone history"), SceneError);
}

TEST(Fields, ExtrudedDikeSectionKeepsItsIdsAndItsPocketDoesNotSpanIt)
{
  // dike_3d.prm: the plane dike mesh (159 cells) extruded 16 m along z in 8 layers.
  const Scene scene = Scene::read(SUFFUSION_SOURCE_DIR "/fe_app/scenes/dike_3d.prm");
  dealii::parallel::distributed::Triangulation<3> triangulation(MPI_COMM_WORLD);
  create_mesh(scene, triangulation);
  EXPECT_EQ(triangulation.n_global_active_cells(), 159u * 8u);
  EXPECT_EQ(material_ids(triangulation), (std::set<dealii::types::material_id>{1, 2}));
  std::set<dealii::types::boundary_id> side_ids;
  unsigned int front = 0, back = 0;
  for (const auto &cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &face : cell->face_iterators())
        if (face->at_boundary())
        {
          const double z = face->center()[2];
          if (face->boundary_id() == 5)
          {
            EXPECT_NEAR(z, 0, 1e-12);
            ++front;
          }
          else if (face->boundary_id() == 6)
          {
            EXPECT_NEAR(z, 16, 1e-12);
            ++back;
          }
          else
          {
            EXPECT_GT(z, 0);
            EXPECT_LT(z, 16);
            side_ids.insert(face->boundary_id());
          }
        }
  EXPECT_EQ(front, 159u);
  EXPECT_EQ(back, 159u);
  EXPECT_EQ(side_ids, (std::set<dealii::types::boundary_id>{1, 2, 3, 4}));

  // The pocket: the toe zone's fe inside z = 5..11, none beside it.
  const ErodedFractionField<3> field(scene);
  EXPECT_NEAR(field.value(dealii::Point<3>(50, 1, 8), 1, 1.0), 0.15, 1e-12);
  EXPECT_EQ(field.value(dealii::Point<3>(50, 1, 3), 1, 1.0), 0.0);
  EXPECT_EQ(field.value(dealii::Point<3>(50, 1, 13), 1, 1.0), 0.0);
}
