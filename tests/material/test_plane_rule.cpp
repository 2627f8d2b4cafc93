#include "suffusion/material/plane_rule.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

namespace
{
using suffusion::material::make_plane_rule;
using suffusion::material::plane_rule_names;
using suffusion::material::PlaneRule;

// The published tables carry 12 significant digits, so moments are exact only to ~1e-13.
constexpr double table_tolerance = 1e-12;

struct ExpectedRule
{
  std::string name;
  std::size_t plane_count;
  int degree;
};

// Failure messages name the rule instead of dumping its bytes.
void PrintTo(const ExpectedRule &expected, std::ostream *stream) { *stream << expected.name; }

const std::vector<ExpectedRule> expected_rules = {
    {"bazant-oh-21", 21, 9},
    {"bazant-oh-33", 33, 11},
    {"bazant-oh-37", 37, 11},
};

double double_factorial(int n)
{
  double result = 1.0;
  for (; n > 1; n -= 2)
    result *= n;
  return result;
}

// Mean of x^i y^j z^k over the unit sphere: zero if any exponent is odd, otherwise
// (i−1)!!(j−1)!!(k−1)!!/(i+j+k+1)!! (the Beta-function formula).
double sphere_mean(int i, int j, int k)
{
  if (i % 2 != 0 || j % 2 != 0 || k % 2 != 0)
    return 0.0;
  return double_factorial(i - 1) * double_factorial(j - 1) * double_factorial(k - 1) /
         double_factorial(i + j + k + 1);
}

// Valid for polynomials of even total degree only: those take the same value on n and −n, so
// one plane of each pair stands for both points.
double rule_mean(const PlaneRule &rule, int i, int j, int k)
{
  double sum = 0.0;
  for (std::size_t plane = 0; plane < rule.normals.size(); ++plane)
  {
    const Eigen::Vector3d &n = rule.normals[plane];
    sum += rule.weights[plane] * std::pow(n.x(), i) * std::pow(n.y(), j) * std::pow(n.z(), k);
  }
  return sum;
}

// Largest error over all monomials x^i y^j z^k of total degree exactly `degree`.
double worst_monomial_error(const PlaneRule &rule, int degree)
{
  double worst = 0.0;
  for (int i = 0; i <= degree; ++i)
    for (int j = 0; i + j <= degree; ++j)
    {
      const int k = degree - i - j;
      worst = std::max(worst, std::abs(rule_mean(rule, i, j, k) - sphere_mean(i, j, k)));
    }
  return worst;
}

class PlaneRuleTest : public ::testing::TestWithParam<ExpectedRule>
{
protected:
  void SetUp() override { ASSERT_TRUE(make_plane_rule(GetParam().name, rule)); }

  PlaneRule rule;
};

TEST_P(PlaneRuleTest, NameCountAndDegree)
{
  EXPECT_EQ(rule.name, GetParam().name);
  EXPECT_EQ(rule.normals.size(), GetParam().plane_count);
  EXPECT_EQ(rule.weights.size(), GetParam().plane_count);
  EXPECT_EQ(rule.degree, GetParam().degree);
}

TEST_P(PlaneRuleTest, NormalsAreUnitVectors)
{
  for (const Eigen::Vector3d &normal : rule.normals)
    EXPECT_NEAR(normal.norm(), 1.0, 1e-14);
}

// A repeated plane, or both n and −n, would double-count a direction.
TEST_P(PlaneRuleTest, PlanesAreDistinct)
{
  for (std::size_t first = 0; first < rule.normals.size(); ++first)
    for (std::size_t second = first + 1; second < rule.normals.size(); ++second)
    {
      EXPECT_GT((rule.normals[first] - rule.normals[second]).norm(), 1e-6) << first << " " << second;
      EXPECT_GT((rule.normals[first] + rule.normals[second]).norm(), 1e-6) << first << " " << second;
    }
}

TEST_P(PlaneRuleTest, WeightsArePositiveAndSumToOne)
{
  double sum = 0.0;
  for (double weight : rule.weights)
  {
    EXPECT_GT(weight, 0.0);
    sum += weight;
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

// Isotropy of the second moment is what lets the averaged contact law recover isotropic elasticity.
TEST_P(PlaneRuleTest, SecondMomentIsIsotropic)
{
  Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
  for (std::size_t plane = 0; plane < rule.normals.size(); ++plane)
    moment += rule.weights[plane] * rule.normals[plane] * rule.normals[plane].transpose();
  const Eigen::Matrix3d error = moment - Eigen::Matrix3d::Identity() / 3.0;
  EXPECT_LT(error.cwiseAbs().maxCoeff(), 1e-12) << moment;
}

TEST_P(PlaneRuleTest, ExactForDegreeFour)
{
  EXPECT_NEAR(rule_mean(rule, 4, 0, 0), 1.0 / 5.0, table_tolerance);
  EXPECT_NEAR(rule_mean(rule, 0, 0, 4), 1.0 / 5.0, table_tolerance);
  EXPECT_NEAR(rule_mean(rule, 2, 2, 0), 1.0 / 15.0, table_tolerance);
  EXPECT_NEAR(rule_mean(rule, 0, 2, 2), 1.0 / 15.0, table_tolerance);
  EXPECT_NEAR(rule_mean(rule, 3, 1, 0), 0.0, table_tolerance);
}

// Every even degree up to the claimed one, all monomials (including those with odd exponents,
// whose mean vanishes): checks the full symmetry of the orbits, not only the table's moments.
TEST_P(PlaneRuleTest, ExactForAllEvenMonomialsUpToDegree)
{
  for (int degree = 0; degree <= rule.degree; degree += 2)
    EXPECT_LT(worst_monomial_error(rule, degree), table_tolerance) << "degree " << degree;
}

TEST(PlaneRuleDegreeTen, ExactForTheDegreeElevenRules)
{
  for (const std::string name : {"bazant-oh-33", "bazant-oh-37"})
  {
    PlaneRule rule;
    ASSERT_TRUE(make_plane_rule(name, rule)) << name;
    EXPECT_GE(rule.degree, 10) << name;
    EXPECT_NEAR(rule_mean(rule, 10, 0, 0), 1.0 / 11.0, table_tolerance) << name;
    EXPECT_NEAR(rule_mean(rule, 0, 10, 0), 1.0 / 11.0, table_tolerance) << name;
    // 3!! 3!! 1!! / 11!! = 9/10395 = 1/1155.
    EXPECT_NEAR(rule_mean(rule, 4, 4, 2), 1.0 / 1155.0, table_tolerance) << name;
    EXPECT_NEAR(rule_mean(rule, 2, 4, 4), 1.0 / 1155.0, table_tolerance) << name;
  }
}

// The claim is tight: at the next even degree some monomial is integrated with an error far
// above the tables' rounding (observed 6e-4 for 21 planes, 1e-4 for 33, 7e-5 for 37).
TEST_P(PlaneRuleTest, NotExactOneEvenDegreeAbove)
{
  const int next_even_degree = rule.degree % 2 == 0 ? rule.degree + 2 : rule.degree + 1;
  EXPECT_GT(worst_monomial_error(rule, next_even_degree), 1e-6) << "degree " << next_even_degree;
}

INSTANTIATE_TEST_SUITE_P(BazantOh, PlaneRuleTest, ::testing::ValuesIn(expected_rules),
                         [](const ::testing::TestParamInfo<ExpectedRule> &param_info) {
                           std::string name = param_info.param.name;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(PlaneRuleNames, ListsTheThreeRulesAndEachIsAccepted)
{
  const std::vector<std::string> names = plane_rule_names();
  ASSERT_EQ(names.size(), expected_rules.size());
  for (const ExpectedRule &expected : expected_rules)
  {
    EXPECT_NE(std::find(names.begin(), names.end(), expected.name), names.end()) << expected.name;
    PlaneRule rule;
    EXPECT_TRUE(make_plane_rule(expected.name, rule)) << expected.name;
  }
}

TEST(PlaneRuleNames, UnknownNameReturnsFalseAndLeavesRuleUntouched)
{
  PlaneRule rule;
  rule.name = "sentinel";
  rule.degree = -7;
  rule.weights = {0.5};
  EXPECT_FALSE(make_plane_rule("bazant-oh-61", rule));
  EXPECT_FALSE(make_plane_rule("", rule));
  EXPECT_FALSE(make_plane_rule("Bazant-Oh-21", rule));
  EXPECT_EQ(rule.name, "sentinel");
  EXPECT_EQ(rule.degree, -7);
  EXPECT_TRUE(rule.normals.empty());
  ASSERT_EQ(rule.weights.size(), 1u);
  EXPECT_EQ(rule.weights[0], 0.5);
}
}  // namespace
