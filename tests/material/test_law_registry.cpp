// The law registry (law_registry.hpp): every registered law goes through the same checks, from
// its declared card keys alone, so that a new law is tested by registering it.

#include "suffusion/material/card.hpp"
#include "suffusion/material/law_registry.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

using namespace suffusion::material;

namespace
{
/// The shipped card of each registered law (a law without one fails the test below).
std::string shipped_card(const std::string &model)
{
  if (model == "chang-hicher")
    return SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json";
  if (model == "mohr-coulomb")
    return SUFFUSION_SOURCE_DIR "/material/cards/griffiths_lane_ex1.json";
  if (model == "linear-elastic")
    return SUFFUSION_SOURCE_DIR "/material/cards/elastic_column.json";
  return "";
}

nlohmann::json json_of(const std::string &path)
{
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

/// The message of the CardError that parsing `card` throws ("" if none).
std::string rejection(const nlohmann::json &card)
{
  try
  {
    parse_card(card, "card.json");
  }
  catch (const CardError &error)
  {
    return error.what();
  }
  return "";
}

/// Whether `card` satisfies a key's condition (only_with), so that the key belongs to it.
bool key_belongs(const CardKey &key, const nlohmann::json &card)
{
  return key.only_with_key.empty() ||
         (card.contains(key.only_with_key) && card[key.only_with_key] == key.only_with_value);
}
}  // namespace

TEST(LawRegistry, ModelsAndKeysAreUniqueAndDocumented)
{
  std::set<std::string> models;
  for (const LawRegistration &law : registered_laws())
  {
    EXPECT_TRUE(models.insert(law.model).second) << law.model;
    EXPECT_FALSE(law.description.empty()) << law.model;
    std::set<std::string> names;
    for (const CardKey &key : law.keys)
    {
      EXPECT_TRUE(names.insert(key.name).second) << law.model << ": " << key.name;
      EXPECT_FALSE(key.meaning.empty()) << law.model << ": " << key.name;
      EXPECT_TRUE(key.required || !key.default_text.empty()) << law.model << ": " << key.name;
      if (key.is_number)
        EXPECT_LT(key.range.low, key.range.high) << law.model << ": " << key.name;
      else
        EXPECT_FALSE(key.choices.empty()) << law.model << ": " << key.name;
    }
    EXPECT_EQ(find_law(law.model), &law);
  }
  EXPECT_EQ(find_law("no-such-law"), nullptr);
}

TEST(LawRegistry, EveryLawReadsWritesAndIntegratesItsShippedCard)
{
  for (const LawRegistration &law : registered_laws())
  {
    const std::string path = shipped_card(law.model);
    ASSERT_FALSE(path.empty()) << law.model << " has no shipped card in this test";
    const MaterialCard card = read_card(path);
    EXPECT_EQ(card.model, law.model);
    // The card written back reads to the same card.
    const nlohmann::json written = to_json(card);
    EXPECT_EQ(to_json(parse_card(written, "round trip")), written) << law.model;
    for (const CardKey &key : law.keys)
      if (key.required && key_belongs(key, written))
        EXPECT_TRUE(written.contains(key.name)) << law.model << ": " << key.name;

    const std::unique_ptr<MaterialLaw> made = make_law(card);
    EXPECT_EQ(made->model(), law.model);
    // A small compression from an isotropic start, through the batch interface.
    const std::unique_ptr<MaterialState> start = made->create_state((Vector6() << 1e5, 1e5, 1e5, 0, 0, 0).finished());
    const std::unique_ptr<MaterialState> end = start->clone();
    const Vector6 increment = (Vector6() << 1e-5, 0, 0, 0, 0, 0).finished();
    const double fe = 0;
    Matrix6 tangent;
    const MaterialState *starts[] = {start.get()};
    MaterialState *ends[] = {end.get()};
    const BatchReport report = made->integrate(PointBatch{1, starts, &increment, &fe, ends, &tangent});
    ASSERT_EQ(report.status, IntegrationStatus::ok) << law.model;
    EXPECT_TRUE(end->stress().allFinite() && tangent.allFinite()) << law.model;
    EXPECT_GT(end->stress()[0], start->stress()[0]) << law.model << ": compression raises the axial stress";
    // Its internal variables, named and finite.
    const std::vector<std::string> names = made->internal_variable_names();
    std::vector<double> values(names.size(), NAN);
    made->internal_variables(*end, values.data());
    for (std::size_t v = 0; v < names.size(); ++v)
    {
      EXPECT_FALSE(names[v].empty()) << law.model;
      EXPECT_TRUE(std::isfinite(values[v])) << law.model << ": " << names[v];
    }
    EXPECT_EQ(made->with_strength_reduced(1.5)->model(), law.model);
  }
}

TEST(LawRegistry, EveryDeclaredKeyIsCheckedByTheReader)
{
  for (const LawRegistration &law : registered_laws())
  {
    const nlohmann::json card = json_of(shipped_card(law.model));
    for (const CardKey &key : law.keys)
    {
      if (!key_belongs(key, card))
        continue;
      nlohmann::json bad = card;
      if (key.required)
      {
        bad.erase(key.name);
        EXPECT_NE(rejection(bad).find("'" + key.name + "': missing"), std::string::npos) << law.model << ": " << key.name;
      }
      bad = card;
      bad[key.name] = key.is_number ? nlohmann::json(key.range.high * 2 + 1) : nlohmann::json("no-such-choice");
      EXPECT_NE(rejection(bad).find("'" + key.name + "'"), std::string::npos) << law.model << ": " << key.name;
      bad[key.name] = nlohmann::json::array();
      EXPECT_NE(rejection(bad).find("'" + key.name + "': must be a"), std::string::npos) << law.model << ": " << key.name;
    }
    nlohmann::json unknown = card;
    unknown["no_such_key"] = 1;
    EXPECT_NE(rejection(unknown).find("'no_such_key': unknown key for model '" + law.model + "'"), std::string::npos);
  }
}
