#include "fit_keys.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "input_error.hpp"
#include "suffusion/tools/number_text.hpp"

namespace suffusion::calibration {
namespace {

using material::ChangHicherParameters;

/// "KEY=VALUE" split at the first '='; throws InputError naming the option otherwise.
std::pair<std::string, std::string> key_and_value(const std::string& entry, const std::string& option) {
  const auto equals = entry.find('=');
  if (equals == std::string::npos || equals == 0 || equals + 1 == entry.size())
    throw InputError(option + " '" + entry + "': expected KEY=VALUE");
  return {entry.substr(0, equals), entry.substr(equals + 1)};
}

std::string known_names() {
  std::string names;
  for (const FittedKey& key : fittable_keys()) names += (names.empty() ? "" : ", ") + key.name;
  return names;
}

}  // namespace

const std::vector<FittedKey>& fittable_keys() {
  // Bounds wide enough for any granular soil yet inside the card's valid ranges, so that the
  // optimizer never builds a law the card would reject.
  static const std::vector<FittedKey> keys = {
      {"e_ref", &ChangHicherParameters::e_ref, 0.2, 3.0},
      {"lambda", &ChangHicherParameters::lambda, 1e-4, 0.5},
      {"phi_mu_deg", &ChangHicherParameters::phi_mu_deg, 1.0, 60.0},
      {"phi_0_deg", &ChangHicherParameters::phi_0_deg, 0.0, 60.0},
      {"m", &ChangHicherParameters::m, 0.0, 15.0},
      {"kp_over_kn", &ChangHicherParameters::kp_over_kn, 1e-4, 100.0},
      {"kt_over_kn", &ChangHicherParameters::kt_over_kn, 0.01, 5.0},
      {"kn_over_d", &ChangHicherParameters::kn_over_d, 1e5, 1e11},
      {"contact_density", &ChangHicherParameters::contact_density, 0.05, 50.0},
  };
  return keys;
}

std::vector<std::string> default_fitted_keys() { return {"e_ref", "lambda", "phi_mu_deg", "m", "kp_over_kn"}; }

std::vector<std::string> default_tied_keys() { return {"phi_0_deg=phi_mu_deg"}; }

std::vector<TiedKey> select_tied_keys(const std::vector<std::string>& ties, const std::vector<FittedKey>& fitted,
                                      const std::vector<std::string>& fixed_names) {
  std::vector<TiedKey> selected;
  for (const std::string& entry : ties) {
    const auto [name, follows] = key_and_value(entry, "--tie");
    const auto& keys = fittable_keys();
    const auto key = std::find_if(keys.begin(), keys.end(), [&](const FittedKey& k) { return k.name == name; });
    if (key == keys.end()) throw InputError("--tie: unknown key '" + name + "' (fittable: " + known_names() + ")");
    const auto is_named = [&](const FittedKey& k) { return k.name == name; };
    if (std::any_of(fitted.begin(), fitted.end(), is_named) || std::count(fixed_names.begin(), fixed_names.end(), name) ||
        std::any_of(selected.begin(), selected.end(), [&](const TiedKey& t) { return t.name == name; }))
      throw InputError("--tie: key '" + name + "' is also fitted, fixed or tied");
    const auto source =
        std::find_if(fitted.begin(), fitted.end(), [&](const FittedKey& k) { return k.name == follows; });
    if (source == fitted.end()) throw InputError("--tie " + entry + ": key '" + follows + "' is not fitted");
    selected.push_back({name, follows, key->member, static_cast<std::size_t>(source - fitted.begin())});
  }
  return selected;
}

std::string degeneracy_warning(const std::vector<FittedKey>& fitted, const std::vector<TiedKey>& tied) {
  const auto has = [&](const char* name) {
    return std::any_of(fitted.begin(), fitted.end(), [&](const FittedKey& k) { return k.name == name; });
  };
  const bool phi_0_follows_phi_mu = std::any_of(tied.begin(), tied.end(), [](const TiedKey& t) {
    return t.name == "phi_0_deg" && t.follows == "phi_mu_deg";
  });
  if (has("e_ref") && has("lambda") && has("phi_mu_deg") && !phi_0_follows_phi_mu)
    return "e_ref, lambda and phi_mu_deg are all fitted with phi_0_deg not tied to phi_mu_deg: the law sees them only "
           "through (e_c/e)^m tan(phi_mu), so a whole family of cards gives the same curves (--tie "
           "phi_0_deg=phi_mu_deg picks its one card with phi_0 = phi_mu, or fix one of the three)";
  return "";
}

std::vector<FittedKey> select_fitted_keys(const std::vector<std::string>& fit, const std::vector<std::string>& bounds,
                                          const ChangHicherParameters& start) {
  if (fit.empty()) throw InputError("--fit: no key left to fit");
  std::vector<FittedKey> selected;
  for (const std::string& name : fit) {
    const auto& keys = fittable_keys();
    const auto key = std::find_if(keys.begin(), keys.end(), [&](const FittedKey& k) { return k.name == name; });
    if (key == keys.end()) throw InputError("--fit: unknown key '" + name + "' (fittable: " + known_names() + ")");
    if (std::any_of(selected.begin(), selected.end(), [&](const FittedKey& k) { return k.name == name; }))
      throw InputError("--fit: key '" + name + "' given twice");
    selected.push_back(*key);
  }
  for (const std::string& entry : bounds) {
    const auto [name, range] = key_and_value(entry, "--bound");
    const auto key =
        std::find_if(selected.begin(), selected.end(), [&](const FittedKey& k) { return k.name == name; });
    if (key == selected.end()) throw InputError("--bound: key '" + name + "' is not fitted");
    const auto colon = range.find(':');
    if (colon == std::string::npos || !tools::parse_finite_number(range.substr(0, colon), key->lower) ||
        !tools::parse_finite_number(range.substr(colon + 1), key->upper) || !(key->lower < key->upper))
      throw InputError("--bound '" + entry + "': expected KEY=LOW:HIGH with LOW < HIGH");
  }
  for (const FittedKey& key : selected) {
    const double value = start.*key.member;
    if (!(value >= key.lower && value <= key.upper)) {
      std::ostringstream message;
      message << "key '" << key.name << "': bounds [" << key.lower << ", " << key.upper
              << "] exclude the start value " << value;
      throw InputError(message.str());
    }
  }
  return selected;
}

ChangHicherParameters with_fitted_values(const ChangHicherParameters& card, const std::vector<FittedKey>& keys,
                                         const std::vector<TiedKey>& tied, const double* x) {
  ChangHicherParameters p = card;
  for (std::size_t k = 0; k < keys.size(); ++k) p.*keys[k].member = x[k];
  for (const TiedKey& tie : tied) p.*tie.member = x[tie.source];
  return p;
}

std::vector<std::string> fixed_key_names(const std::vector<std::string>& fixes) {
  std::vector<std::string> names;
  for (const std::string& entry : fixes) names.push_back(key_and_value(entry, "--fix").first);
  return names;
}

ChangHicherParameters apply_fixed_keys(const ChangHicherParameters& start, const std::vector<std::string>& fixes,
                                       const std::vector<std::string>& fitted_names) {
  nlohmann::json card = material::to_json(start);
  std::set<std::string> seen;
  for (const std::string& entry : fixes) {
    const auto [name, text] = key_and_value(entry, "--fix");
    if (name == "model" || !card.contains(name))
      throw InputError("--fix: unknown key '" + name + "' for a chang-hicher card");
    if (std::count(fitted_names.begin(), fitted_names.end(), name))
      throw InputError("--fix: key '" + name + "' is also in --fit");
    if (!seen.insert(name).second) throw InputError("--fix: key '" + name + "' given twice");
    double value = 0;
    if (card[name].is_string())
      card[name] = text;
    else if (tools::parse_finite_number(text, value))
      card[name] = value;
    else
      throw InputError("--fix: key '" + name + "': '" + text + "' is not a finite number");
  }
  return material::parse_card(card, "--fix").parameters_as<ChangHicherParameters>();
}

}  // namespace suffusion::calibration
