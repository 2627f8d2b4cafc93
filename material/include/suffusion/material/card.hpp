#pragma once
// Material cards: JSON files that name a model and give its parameters (SI units, angles in
// degrees). Each law declares its keys once (law_registry.hpp); parsing checks every key against
// them: unknown, missing, mistyped and out-of-range values are rejected with a CardError whose
// message names the file and the key.

#include "suffusion/material/card_schema.hpp"

#include <nlohmann/json_fwd.hpp>

#include <any>
#include <string>

namespace suffusion::material
{
struct MaterialCard
{
  std::string model;   ///< a registered model name: "chang-hicher", "mohr-coulomb", "linear-elastic"
  std::string source;  ///< the file it came from, for messages
  std::any parameters;  ///< the law's parameter struct (ChangHicherParameters, ...)

  /// The parameters as the struct of the law the caller expects; CardError naming the model when
  /// the card is of another law.
  template <class Parameters>
  const Parameters &parameters_as() const
  {
    if (const Parameters *parameters = std::any_cast<Parameters>(&this->parameters))
      return *parameters;
    throw CardError(source + ": key 'model': a card of another model was expected, got '" + model + "'");
  }
};

/// Reads and validates a card file. Throws CardError.
MaterialCard read_card(const std::string &path);

/// Validates a parsed JSON card; `source` names it in messages. Throws CardError.
MaterialCard parse_card(const nlohmann::json &json, const std::string &source);

/// The card as JSON (every key, the defaulted ones included), for summaries and round trips.
nlohmann::json to_json(const MaterialCard &card);
}  // namespace suffusion::material
