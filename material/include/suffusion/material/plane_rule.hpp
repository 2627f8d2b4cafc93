#pragma once
// Contact-plane integration rules on the hemisphere: a set of unit normals n^α with weights w^α
// (Σ w = 1); n and −n are one plane. The Chang–Hicher law averages its contact-plane responses
// with such a rule, so the rule's quality bounds the law's directional accuracy.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace suffusion::material
{
struct PlaneRule
{
  std::string name;                      ///< "bazant-oh-21", "bazant-oh-33", "bazant-oh-37"
  std::vector<Eigen::Vector3d> normals;  ///< unit vectors, one per plane
  std::vector<double> weights;           ///< Σ weights = 1
  int degree = 0;                        ///< highest degree of even polynomials integrated exactly
};

/// The Bažant–Oh (1986) rule with 2×21, 2×33 or 2×37 points over the sphere.
/// `name` is one of "bazant-oh-21", "bazant-oh-33", "bazant-oh-37".
/// Returns false (and leaves `rule` untouched) for an unknown name.
bool make_plane_rule(const std::string &name, PlaneRule &rule);

/// The names make_plane_rule accepts, for error messages and --help.
std::vector<std::string> plane_rule_names();
}  // namespace suffusion::material
