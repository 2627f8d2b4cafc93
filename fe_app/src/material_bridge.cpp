#include "suffusion/fe/material_bridge.hpp"

#include <algorithm>

#include <suffusion/material/card.hpp>

#include <sstream>

namespace suffusion::fe
{
MaterialSet::MaterialSet(const Scene &scene)
{
  for (const auto &[id, path] : scene.materials.cards)
  {
    try
    {
      laws_[id] = material::make_law(material::read_card(path));
    }
    catch (const material::CardError &error)
    {
      throw SceneError(scene.file + ": Materials/Cards (id " + std::to_string(id) + "): " + error.what());
    }
  }
}

MaterialSet MaterialSet::with_strength_reduced(double factor) const
{
  MaterialSet reduced;
  for (const auto &[id, law] : laws_)
    reduced.laws_[id] = law->with_strength_reduced(factor);
  return reduced;
}

bool MaterialSet::any_hardens_to_asymptote() const
{
  return std::any_of(laws_.begin(), laws_.end(), [](const auto &entry) { return entry.second->hardens_to_asymptote(); });
}

std::vector<std::string> MaterialSet::internal_variable_names() const
{
  std::vector<std::string> names;
  for (const auto &entry : laws_)
    for (const std::string &name : entry.second->internal_variable_names())
      if (std::find(names.begin(), names.end(), name) == names.end())
        names.push_back(name);
  return names;
}

std::string MaterialSet::description() const
{
  std::ostringstream text;
  for (const auto &[id, law] : laws_)
    text << (text.tellp() > 0 ? ", " : "") << static_cast<unsigned int>(id) << ": " << law->model();
  return text.str();
}

template <int dim>
Vector6 material_strain(const dealii::SymmetricTensor<2, dim> &strain)
{
  Vector6 voigt = Vector6::Zero();
  for (unsigned int a = 0; a < 6; ++a)
  {
    const unsigned int i = material::voigt_row[a], j = material::voigt_column[a];
    if (i < dim && j < dim)
      voigt[a] = -(i == j ? 1.0 : 2.0) * strain[i][j];
  }
  return voigt;
}

dealii::SymmetricTensor<2, 3> continuum_stress(const Vector6 &stress)
{
  dealii::SymmetricTensor<2, 3> tensor;
  for (unsigned int a = 0; a < 6; ++a)
    tensor[material::voigt_row[a]][material::voigt_column[a]] = -stress[a];
  return tensor;
}

template Vector6 material_strain(const dealii::SymmetricTensor<2, 2> &);
template Vector6 material_strain(const dealii::SymmetricTensor<2, 3> &);
}  // namespace suffusion::fe
