// Material cards: the seed card parses; every kind of bad input is rejected with the key named.

#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_parameters.hpp"
#include "suffusion/material/mohr_coulomb.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

using namespace suffusion::material;
using nlohmann::json;

namespace
{
json seed_card()
{
  std::ifstream in(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json");
  return json::parse(in);
}

/// The message of the CardError that parsing `card` throws ("" if none).
std::string rejection(const json &card)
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
}  // namespace

TEST(Card, SeedCardHasTheSeedValues)
{
  const MaterialCard card = read_card(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json");
  ASSERT_EQ(card.model, "chang-hicher");
  const auto &p = card.parameters_as<ChangHicherParameters>();
  EXPECT_EQ(p.planes, "bazant-oh-37");
  EXPECT_DOUBLE_EQ(p.e0, 0.631);
  EXPECT_DOUBLE_EQ(p.contact_density, 3.14);
  EXPECT_DOUBLE_EQ(p.e_ref, 0.78);
  EXPECT_DOUBLE_EQ(p.p_ref, 1e4);
  EXPECT_DOUBLE_EQ(p.lambda, 0.05);
  EXPECT_DOUBLE_EQ(p.phi_mu_deg, 19);
  EXPECT_DOUBLE_EQ(p.m, 3);
  EXPECT_DOUBLE_EQ(p.tolerance, 1e-6);  // defaulted
}

TEST(Card, RoundTripKeepsEveryValue)
{
  const auto p = parse_card(seed_card(), "seed").parameters_as<ChangHicherParameters>();
  const auto q = parse_card(to_json(p), "round trip").parameters_as<ChangHicherParameters>();
  EXPECT_EQ(to_json(p), to_json(q));
}

TEST(Card, UnknownKeyIsNamed)
{
  json card = seed_card();
  card["frictoin"] = 3;
  const std::string message = rejection(card);
  EXPECT_NE(message.find("card.json"), std::string::npos) << message;
  EXPECT_NE(message.find("'frictoin'"), std::string::npos) << message;
}

TEST(Card, MissingKeyIsNamed)
{
  json card = seed_card();
  card.erase("lambda");
  EXPECT_NE(rejection(card).find("'lambda': missing"), std::string::npos);
}

TEST(Card, WrongTypeIsNamed)
{
  json card = seed_card();
  card["m"] = "three";
  EXPECT_NE(rejection(card).find("'m': must be a number"), std::string::npos);
}

TEST(Card, OutOfRangeValuesAreNamed)
{
  for (const auto &[key, value] : std::vector<std::pair<std::string, double>>{
         {"e0", -0.1}, {"contact_density", 0}, {"kn_over_d", -5}, {"phi_mu_deg", 95},
         {"lambda", 2}, {"tolerance", 0.5}, {"p_ref", 0}})
  {
    json card = seed_card();
    card[key] = value;
    const std::string message = rejection(card);
    EXPECT_NE(message.find("'" + key + "'"), std::string::npos) << key << ": " << message;
    EXPECT_NE(message.find("out of range"), std::string::npos) << key << ": " << message;
  }
}

TEST(Card, UnknownModelAndRuleAreNamed)
{
  json card = seed_card();
  card["model"] = "cam-clay";
  EXPECT_NE(rejection(card).find("'model'"), std::string::npos);
  card = seed_card();
  card["planes"] = "bazant-oh-99";
  EXPECT_NE(rejection(card).find("'planes'"), std::string::npos);
}

TEST(Card, OtherModelsParse)
{
  const json mohr_coulomb = {{"model", "mohr-coulomb"}, {"young", 1e8}, {"poisson", 0.3},
                             {"cohesion", 1e4}, {"phi_deg", 20}, {"psi_deg", 0}};
  EXPECT_EQ(parse_card(mohr_coulomb, "mc").model, "mohr-coulomb");
  json bad = mohr_coulomb;
  bad["psi_deg"] = 30;
  EXPECT_NE(rejection(bad).find("'psi_deg'"), std::string::npos);
  const json elastic = {{"model", "linear-elastic"}, {"young", 1e8}, {"poisson", 0.6}};
  EXPECT_NE(rejection(elastic).find("'poisson'"), std::string::npos);
}

TEST(Card, UnreadableFilesAreNamed)
{
  EXPECT_THROW(read_card("/nonexistent/card.json"), CardError);
  const std::string path = testing::TempDir() + "broken_card.json";
  std::ofstream(path) << "{\"model\": \"chang-hicher\", ";
  try
  {
    read_card(path);
    FAIL() << "a truncated file was accepted";
  }
  catch (const CardError &error)
  {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos);
  }
}

TEST(Card, HertzMindlinContactsAreAnOption)
{
  json card = seed_card();
  card["contact_elasticity"] = "hertz-mindlin";
  card["grain_shear_modulus"] = 29e9;
  const auto p = parse_card(card, "hm").parameters_as<ChangHicherParameters>();
  EXPECT_EQ(p.contact_elasticity, "hertz-mindlin");
  EXPECT_DOUBLE_EQ(p.hertz_exponent, 1.0 / 3.0);  // defaulted
  const auto q = parse_card(to_json(p), "round trip").parameters_as<ChangHicherParameters>();
  EXPECT_EQ(to_json(p), to_json(q));

  json missing = card;
  missing.erase("grain_shear_modulus");
  EXPECT_NE(rejection(missing).find("'grain_shear_modulus': missing"), std::string::npos) << rejection(missing);
  json exponent = card;
  exponent["hertz_exponent"] = 1.0;
  EXPECT_NE(rejection(exponent).find("'hertz_exponent'"), std::string::npos);
  json unknown = card;
  unknown["contact_elasticity"] = "hertz";
  EXPECT_NE(rejection(unknown).find("'contact_elasticity': unknown value 'hertz'"), std::string::npos) << rejection(unknown);
  // A Hertz–Mindlin key on a linear card would be silently ignored: it is rejected instead.
  json linear = seed_card();
  linear["grain_shear_modulus"] = 29e9;
  EXPECT_NE(rejection(linear).find("'grain_shear_modulus': only used with"), std::string::npos) << rejection(linear);
}

TEST(Card, MohrCoulombTensionCutoffIsOptional)
{
  const json base = {{"model", "mohr-coulomb"}, {"young", 1e7}, {"poisson", 0.3},
                     {"cohesion", 0}, {"phi_deg", 30}, {"psi_deg", 30}};
  // A cohesionless card is valid (the infinite slope); without the key there is no cut-off.
  const auto absent = parse_card(base, "mc").parameters_as<MohrCoulombParameters>();
  EXPECT_EQ(absent.cohesion, 0.0);
  EXPECT_EQ(absent.tension_cutoff, HUGE_VAL);
  json card = base;
  card["tension_cutoff"] = 0;
  EXPECT_EQ(parse_card(card, "mc").parameters_as<MohrCoulombParameters>().tension_cutoff, 0.0);
  card["tension_cutoff"] = 2e3;
  EXPECT_EQ(parse_card(card, "mc").parameters_as<MohrCoulombParameters>().tension_cutoff, 2e3);

  card["tension_cutoff"] = -1;
  EXPECT_NE(rejection(card).find("'tension_cutoff': value -1 is out of range"), std::string::npos) << rejection(card);
  card["tension_cutoff"] = "none";
  EXPECT_NE(rejection(card).find("'tension_cutoff': must be a number"), std::string::npos) << rejection(card);
  json elastic = {{"model", "linear-elastic"}, {"young", 1e7}, {"poisson", 0.3}, {"tension_cutoff", 1e3}};
  EXPECT_NE(rejection(elastic).find("'tension_cutoff': unknown key for model 'linear-elastic'"), std::string::npos)
      << rejection(elastic);
  json typo = base;
  typo["tension_cut_off"] = 1e3;
  EXPECT_NE(rejection(typo).find("'tension_cut_off': unknown key"), std::string::npos) << rejection(typo);
  json strengthless = base;
  strengthless["phi_deg"] = 0;
  strengthless["psi_deg"] = 0;
  EXPECT_NE(rejection(strengthless).find("'phi_deg': zero together with the cohesion"), std::string::npos)
      << rejection(strengthless);
}
