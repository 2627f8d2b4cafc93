#include "suffusion/material/plane_rule.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <utility>

namespace suffusion::material
{
namespace
{
// One orbit of the octahedral group: every signed permutation of `generator` is a normal of the
// rule, all carrying `weight`. Generators need not be unit vectors; they are normalised here so
// that the 12-digit published direction cosines do not leave normals of length 1 ± 1e-13.
struct Orbit
{
  std::array<double, 3> generator;
  double weight;
};

struct RuleTable
{
  const char *name;
  int degree;
  std::vector<Orbit> orbits;
};

// The hemisphere keeps one plane of each ± pair: the representative whose first non-zero
// component is positive.
Eigen::Vector3d canonical_plane(const Eigen::Vector3d &normal)
{
  for (int component = 0; component < 3; ++component)
  {
    if (normal[component] > 0.0)
      return normal;
    if (normal[component] < 0.0)
      return -normal;
  }
  return normal;
}

void append_orbit(const Orbit &orbit, PlaneRule &rule)
{
  Eigen::Vector3d generator(orbit.generator[0], orbit.generator[1], orbit.generator[2]);
  generator.normalize();

  // Sorted so that std::next_permutation visits every distinct permutation exactly once.
  std::array<double, 3> sorted = {generator[0], generator[1], generator[2]};
  std::sort(sorted.begin(), sorted.end());

  std::vector<Eigen::Vector3d> planes;
  do
  {
    for (int signs = 0; signs < 8; ++signs)
    {
      Eigen::Vector3d normal(sorted[0], sorted[1], sorted[2]);
      for (int component = 0; component < 3; ++component)
        if (signs & (1 << component))
          normal[component] = -normal[component];
      normal = canonical_plane(normal);

      // Zero components and repeated values make many signed permutations coincide.
      const bool seen = std::any_of(planes.begin(), planes.end(), [&](const Eigen::Vector3d &plane) {
        return (plane - normal).norm() < 1e-12;
      });
      if (!seen)
        planes.push_back(normal);
    }
  } while (std::next_permutation(sorted.begin(), sorted.end()));

  for (const Eigen::Vector3d &plane : planes)
  {
    rule.normals.push_back(plane);
    rule.weights.push_back(orbit.weight);
  }
}

// Bažant & Oh (1986), ZAMM 66, Table 1. Weights are per plane (twice the full-sphere weight of
// each of its two points), so each table sums to 1 up to the rounding of the published digits.
// All three were checked against the moment equations: solving them in double precision from
// these values reproduces every digit, the rules integrate all even polynomials up to the stated
// degree and fail at the next even degree.
const std::vector<RuleTable> &rule_tables()
{
  static const std::vector<RuleTable> tables = {
      {"bazant-oh-21",
       9,
       {
           {{1.0, 0.0, 0.0}, 2.0 * 0.0265214244093},
           {{1.0, 1.0, 0.0}, 2.0 * 0.0199301476312},
           {{0.387907304067, 0.387907304067, 0.836095596749}, 2.0 * 0.0250712367487},
       }},
      {"bazant-oh-33",
       11,
       {
           {{1.0, 0.0, 0.0}, 2.0 * 0.00985353993433},
           {{1.0, 1.0, 0.0}, 2.0 * 0.0162969685886},
           {{0.933898956394, 0.357537045978, 0.0}, 2.0 * 0.0134788844008},
           {{0.437263676092, 0.437263676092, 0.785875915868}, 2.0 * 0.0175759129880},
       }},
      {"bazant-oh-37",
       11,
       {
           {{1.0, 0.0, 0.0}, 0.0214477714606},
           {{1.0, 1.0, 0.0}, 0.0422832190396},
           {{1.0, 1.0, 1.0}, 0.0376964619016},
           {{0.308951267775, 0.951077869651, 0.0}, 0.0107101118167},
           {{0.335154591939, 0.335154591939, 0.880535518309}, 0.0335541818312},
       }},
  };
  return tables;
}
}  // namespace

bool make_plane_rule(const std::string &name, PlaneRule &rule)
{
  const std::vector<RuleTable> &tables = rule_tables();
  const auto table = std::find_if(tables.begin(), tables.end(),
                                  [&](const RuleTable &candidate) { return name == candidate.name; });
  if (table == tables.end())
    return false;

  // Built aside so that `rule` is only assigned once the table is known.
  PlaneRule built;
  built.name = table->name;
  built.degree = table->degree;
  for (const Orbit &orbit : table->orbits)
    append_orbit(orbit, built);

  // The published digits sum to 1 only within ~1e-12; rescaling makes a constant field average
  // to itself exactly, a relative change below the tables' own precision.
  const double weight_sum = std::accumulate(built.weights.begin(), built.weights.end(), 0.0);
  for (double &weight : built.weights)
    weight /= weight_sum;

  rule = std::move(built);
  return true;
}

std::vector<std::string> plane_rule_names()
{
  std::vector<std::string> names;
  for (const RuleTable &table : rule_tables())
    names.emplace_back(table.name);
  return names;
}
}  // namespace suffusion::material
