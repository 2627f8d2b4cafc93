#include "suffusion/material/card.hpp"

#include "suffusion/material/plane_rule.hpp"
#include "suffusion/tools/physical_range.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

namespace suffusion::material
{
namespace
{
using json = nlohmann::json;
using tools::closed;
using tools::open;
using tools::open_low;

/// Reads the keys of one model, remembering which it used so that the rest can be rejected.
class KeyReader
{
public:
  KeyReader(const json &card, const std::string &source) : card_(card), source_(source) {}

  [[noreturn]] void fail(const std::string &key, const std::string &reason) const
  {
    throw CardError(source_ + ": key '" + key + "': " + reason);
  }

  /// A number in `range`; required unless a default is given.
  void number(const std::string &key, double &value, const tools::PhysicalRange &range, bool required)
  {
    const json *entry = find(key, required);
    if (!entry)
      return;
    if (!entry->is_number())
      fail(key, "must be a number, got " + std::string(entry->type_name()));
    const double v = entry->get<double>();
    const std::string violation = range.violation(v);
    if (!violation.empty())
      fail(key, violation);
    value = v;
  }

  void text(const std::string &key, std::string &value, bool required)
  {
    const json *it = find(key, required);
    if (!it)
      return;
    if (!it->is_string())
      fail(key, "must be a string, got " + std::string(it->type_name()));
    value = it->get<std::string>();
  }

  /// The entry of `key` (remembered as used), null when absent and optional.
  const json *find(const std::string &key, bool required)
  {
    used_.insert(key);
    const auto it = card_.find(key);
    if (it != card_.end())
      return &*it;
    if (required)
      fail(key, "missing");
    return nullptr;
  }

  void reject_unknown() const
  {
    for (auto it = card_.begin(); it != card_.end(); ++it)
      if (!used_.count(it.key()))
        fail(it.key(), "unknown key for model '" + card_.at("model").get<std::string>() + "'");
  }

private:
  const json &card_;
  std::string source_;
  std::set<std::string> used_;
};

ChangHicherParameters parse_chang_hicher(KeyReader &keys)
{
  ChangHicherParameters p;
  keys.text("planes", p.planes, false);
  PlaneRule rule;
  if (!make_plane_rule(p.planes, rule))
  {
    std::string names;
    for (const auto &name : plane_rule_names())
      names += (names.empty() ? "" : ", ") + name;
    keys.fail("planes", "unknown rule '" + p.planes + "' (known: " + names + ")");
  }
  keys.number("e0", p.e0, closed(0.1, 5), true);
  keys.number("contact_density", p.contact_density, closed(0.01, 100), true);
  keys.number("branch_length", p.branch_length, closed(1e-6, 1, "m"), true);
  keys.text("contact_elasticity", p.contact_elasticity, false);
  const bool hertz_mindlin = p.contact_elasticity == "hertz-mindlin";
  if (!hertz_mindlin && p.contact_elasticity != "linear")
    keys.fail("contact_elasticity", "unknown value '" + p.contact_elasticity + "' (known: linear, hertz-mindlin)");
  if (hertz_mindlin)
  {
    keys.number("grain_shear_modulus", p.grain_shear_modulus, closed(1e6, 1e12, "Pa"), true);
    keys.number("hertz_exponent", p.hertz_exponent, closed(0, 0.9), false);
  }
  else
    for (const char *key : {"grain_shear_modulus", "hertz_exponent"})
      if (keys.find(key, false))
        keys.fail(key, "only used with \"contact_elasticity\": \"hertz-mindlin\"");
  keys.number("kn_over_d", p.kn_over_d, closed(1e3, 1e12, "Pa"), true);
  keys.number("kt_over_kn", p.kt_over_kn, open_low(0, 10), true);
  keys.number("kp_over_kn", p.kp_over_kn, closed(1e-6, 1e3), true);
  keys.number("e_ref", p.e_ref, closed(0.1, 5), true);
  keys.number("p_ref", p.p_ref, closed(1, 1e9, "Pa"), true);
  keys.number("lambda", p.lambda, closed(0, 1), true);
  keys.number("phi_mu_deg", p.phi_mu_deg, open_low(0, 89, "deg"), true);
  keys.number("phi_0_deg", p.phi_0_deg, closed(0, 89, "deg"), true);
  keys.number("m", p.m, closed(0, 20), true);
  keys.number("p_floor", p.p_floor, open_low(0, 1e6, "Pa"), false);
  keys.number("tolerance", p.tolerance, closed(1e-12, 0.1), false);
  return p;
}

MohrCoulombParameters parse_mohr_coulomb(KeyReader &keys)
{
  MohrCoulombParameters p;
  keys.number("young", p.young, closed(1e3, 1e12, "Pa"), true);
  keys.number("poisson", p.poisson, open(-1, 0.5), true);
  keys.number("cohesion", p.cohesion, closed(0, 1e9, "Pa"), true);
  keys.number("phi_deg", p.phi_deg, closed(0, 89, "deg"), true);
  keys.number("psi_deg", p.psi_deg, closed(0, 89, "deg"), true);
  if (p.psi_deg > p.phi_deg)
    keys.fail("psi_deg", "dilatancy angle larger than the friction angle");
  if (p.cohesion == 0 && p.phi_deg == 0)
    keys.fail("phi_deg", "zero together with the cohesion: the material would have no strength");
  keys.number("tension_cutoff", p.tension_cutoff, closed(0, 1e9, "Pa"), false);
  return p;
}

LinearElasticParameters parse_linear_elastic(KeyReader &keys)
{
  LinearElasticParameters p;
  keys.number("young", p.young, closed(1e3, 1e12, "Pa"), true);
  keys.number("poisson", p.poisson, open(-1, 0.5), true);
  return p;
}
}  // namespace

MaterialCard parse_card(const json &card, const std::string &source)
{
  if (!card.is_object())
    throw CardError(source + ": a card must be a JSON object");
  KeyReader keys(card, source);
  MaterialCard result;
  result.source = source;
  keys.text("model", result.model, true);
  if (result.model == "chang-hicher")
    result.parameters = parse_chang_hicher(keys);
  else if (result.model == "mohr-coulomb")
    result.parameters = parse_mohr_coulomb(keys);
  else if (result.model == "linear-elastic")
    result.parameters = parse_linear_elastic(keys);
  else
    keys.fail("model", "unknown model '" + result.model +
                           "' (known: chang-hicher, mohr-coulomb, linear-elastic)");
  keys.reject_unknown();
  return result;
}

MaterialCard read_card(const std::string &path)
{
  std::ifstream in(path);
  if (!in)
    throw CardError(path + ": cannot open the card file");
  json card;
  try
  {
    card = json::parse(in);
  }
  catch (const json::parse_error &error)
  {
    throw CardError(path + ": not valid JSON: " + error.what());
  }
  return parse_card(card, path);
}

nlohmann::json to_json(const ChangHicherParameters &p)
{
  nlohmann::json card = {{"model", "chang-hicher"},     {"planes", p.planes},
          {"contact_elasticity", p.contact_elasticity},
          {"e0", p.e0},                  {"contact_density", p.contact_density},
          {"branch_length", p.branch_length}, {"kn_over_d", p.kn_over_d},
          {"kt_over_kn", p.kt_over_kn},  {"kp_over_kn", p.kp_over_kn},
          {"e_ref", p.e_ref},            {"p_ref", p.p_ref},
          {"lambda", p.lambda},          {"phi_mu_deg", p.phi_mu_deg},
          {"phi_0_deg", p.phi_0_deg},    {"m", p.m},
          {"p_floor", p.p_floor},        {"tolerance", p.tolerance}};
  if (p.contact_elasticity == "hertz-mindlin")
  {
    card["grain_shear_modulus"] = p.grain_shear_modulus;
    card["hertz_exponent"] = p.hertz_exponent;
  }
  return card;
}
}  // namespace suffusion::material
