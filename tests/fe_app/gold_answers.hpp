#pragma once
// The committed answers of the coarse erosion scenes (tests/fe_app/gold/<scene>.json, written by
// gold_answers.py), against which the tests that run those scenes check theirs.

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

namespace suffusion::fe::gold_files
{
/// t and fe at failure or at the erosion's stop may move by this much (relative) on another
/// machine's round-off; a factor of safety by one bisection bracket (the caller's tolerance).
constexpr double gold_relative_tolerance = 0.02;

inline nlohmann::json gold_answers(const std::string &scene)
{
  std::ifstream in(SUFFUSION_TEST_GOLD "/" + scene + ".json");
  EXPECT_TRUE(in) << "no gold file for " << scene;
  return in ? nlohmann::json::parse(in) : nlohmann::json();
}

inline void expect_near_gold(const nlohmann::json &value, const nlohmann::json &gold, double absolute,
                             double relative, const std::string &what)
{
  if (gold.is_null() || value.is_null())
  {
    EXPECT_EQ(value.is_null(), gold.is_null()) << what << ": " << value << ", gold " << gold;
    return;
  }
  const double a = value.get<double>(), b = gold.get<double>();
  EXPECT_LE(std::abs(a - b), absolute + relative * std::abs(b)) << what << ": " << a << ", gold " << b;
}

/// A run's summary.json against the scene's gold answers: each factor of safety within
/// `fos_tolerance` (one bisection bracket), the verdict the same, t and fe within 2 %.
inline void expect_gold_answers(const nlohmann::json &summary, const std::string &scene, double fos_tolerance)
{
  const nlohmann::json gold = gold_answers(scene);
  SCOPED_TRACE(scene + " against tests/fe_app/gold/" + scene + ".json");
  expect_near_gold(summary["fos_initial"], gold["fos_initial"], fos_tolerance, 0, "fos_initial");
  ASSERT_EQ(summary["fos_at"].size(), gold["fos_at"].size());
  for (std::size_t i = 0; i < gold["fos_at"].size(); ++i)
  {
    expect_near_gold(summary["fos_at"][i]["t"], gold["fos_at"][i]["t"], 0, gold_relative_tolerance, "t of a FoS");
    expect_near_gold(summary["fos_at"][i]["fos"], gold["fos_at"][i]["fos"], fos_tolerance, 0, "FoS");
  }
  EXPECT_EQ(summary["failed"], gold["failed"]);
  for (const char *key : {"fe_at_failure", "t_at_failure"})
    expect_near_gold(summary[key], gold[key], 0, gold_relative_tolerance, key);
  ASSERT_EQ(summary.contains("erosion"), !gold["erosion"].is_null());
  if (gold["erosion"].is_null())
    return;
  EXPECT_EQ(summary["erosion"]["completed"], gold["erosion"]["completed"]);
  for (const char *key : {"t_reached", "fe_max_reached"})
    expect_near_gold(summary["erosion"][key], gold["erosion"][key], 0, gold_relative_tolerance,
                     std::string("erosion ") + key);
}
}  // namespace suffusion::fe::gold_files
