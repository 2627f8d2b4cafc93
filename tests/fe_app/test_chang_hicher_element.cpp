// One element under homogeneous triaxial loading with the Chang–Hicher law, driven through the
// FE side of the material interface (a displacement field on a deal.II element, its strain at the
// quadrature points, the bridge's sign and Voigt conversion, the law from its card), against the
// material-point driver's drained triaxial (suffusion-point's library).

#include "suffusion/fe/material_bridge.hpp"

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/vector_tools.h>

#include <gtest/gtest.h>

#include <load_tests.hpp>
#include <suffusion/material/card.hpp>
#include <suffusion/material/chang_hicher_parameters.hpp>

using namespace suffusion;

namespace
{
/// The displacement u = −ε x of a homogeneous strain ε (laws' convention: compression positive).
class HomogeneousDisplacement : public dealii::Function<3>
{
public:
  explicit HomogeneousDisplacement(const material::Vector6 &strain)
    : dealii::Function<3>(3), strain_(material::strain_tensor(strain))
  {}
  double value(const dealii::Point<3> &x, unsigned int component) const override
  {
    double u = 0;
    for (unsigned int j = 0; j < 3; ++j)
      u -= strain_(component, j) * x[j];
    return u;
  }

private:
  material::Matrix3 strain_;
};
}  // namespace

TEST(ChangHicherElement, TriaxialThroughTheInterfaceMatchesThePointDriver)
{
  const material::MaterialCard card = material::read_card(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json");
  const material::ChangHicherIntegrator point_law(card.parameters_as<material::ChangHicherParameters>());
  material::LoadTestOptions options;
  options.axial_strain = 0.03;  // through the peak (≈ 0.65 %) into softening
  options.steps = 150;
  const material::LoadTestResult reference = material::run_load_test(point_law, "drained-triaxial", options);
  ASSERT_FALSE(reference.failed);
  ASSERT_GT(reference.records.size(), 100u);

  dealii::Triangulation<3> triangulation;
  dealii::GridGenerator::hyper_cube(triangulation, 0, 1);
  const dealii::FESystem<3> fe(dealii::FE_Q<3>(2), 3);
  dealii::DoFHandler<3> dof_handler(triangulation);
  dof_handler.distribute_dofs(fe);
  const dealii::QGauss<3> quadrature(3);
  dealii::FEValues<3> fe_values(fe, quadrature, dealii::update_gradients);
  fe_values.reinit(dof_handler.begin_active());
  const dealii::FEValuesExtractors::Vector displacement(0);

  const std::unique_ptr<material::MaterialLaw> law = material::make_law(card);
  const unsigned int n = quadrature.size();
  std::vector<std::unique_ptr<material::MaterialState>> start, end;
  for (unsigned int q = 0; q < n; ++q)
  {
    start.push_back(law->create_state(reference.records.front().stress));
    end.push_back(start.back()->clone());
  }
  std::vector<const material::MaterialState *> start_pointers;
  std::vector<material::MaterialState *> end_pointers;
  for (unsigned int q = 0; q < n; ++q)
  {
    start_pointers.push_back(start[q].get());
    end_pointers.push_back(end[q].get());
  }
  std::vector<material::Vector6> increments(n);
  std::vector<double> eroded_fraction(n, 0.0);
  std::vector<dealii::SymmetricTensor<2, 3>> gradients(n);
  dealii::Vector<double> field(dof_handler.n_dofs());

  double worst = 0;
  for (std::size_t k = 1; k < reference.records.size(); ++k)
  {
    const material::Vector6 step = reference.records[k].strain - reference.records[k - 1].strain;
    dealii::VectorTools::interpolate(dof_handler, HomogeneousDisplacement(step), field);
    fe_values[displacement].get_function_symmetric_gradients(field, gradients);
    for (unsigned int q = 0; q < n; ++q)
      increments[q] = fe::material_strain(gradients[q]);
    const material::BatchReport report =
      law->integrate({n, start_pointers.data(), increments.data(), eroded_fraction.data(), end_pointers.data(), nullptr});
    ASSERT_EQ(report.status, material::IntegrationStatus::ok) << "step " << k;
    for (unsigned int q = 0; q < n; ++q)
    {
      worst = std::max(worst, (end[q]->stress() - reference.records[k].stress).cwiseAbs().maxCoeff() / options.p0);
      start[q]->assign(*end[q]);
    }
  }
  // The peak and the softening branch are on the path: the comparison covers the plastic response.
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(material::stress_ratio(reference.records.back().stress), 0.5);
}
