#pragma once
// The laws of the library, each registered once with its model name, its card keys and how to
// make it (ASPECT's ASPECT_REGISTER_MATERIAL_MODEL is the model). The card reader, the law
// factory, `suffusion-point --print-card-keys`, the card tables of material/README.md and the
// fuzz battery all read this list; adding a law is a file pair and one entry in law_registry.cpp
// (material/README.md, "Adding a law").

#include "suffusion/material/card_schema.hpp"
#include "suffusion/material/law.hpp"

#include <any>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace suffusion::material
{
struct LawRegistration
{
  std::string model;        ///< the card's "model"
  std::string description;  ///< one line for the documentation
  std::vector<CardKey> keys;
  std::function<std::any(KeyReader &)> read;                             ///< the parameters of a card
  std::function<nlohmann::json(const std::any &)> write;                 ///< and back
  std::function<std::unique_ptr<MaterialLaw>(const std::any &)> create;  ///< the law of parameters
};

/// The registration of a law class `Law` with a nested `Parameters` struct, a constructor from
/// it and a static `card_schema()`.
template <class Law>
LawRegistration make_registration(const std::string &model, const std::string &description)
{
  using Parameters = typename Law::Parameters;
  const CardSchema<Parameters> &schema = Law::card_schema();
  return {model,
          description,
          schema.keys(),
          [&schema](KeyReader &reader) { return std::any(schema.read(reader)); },
          [&schema, model](const std::any &parameters) {
            nlohmann::json card = schema.write(std::any_cast<const Parameters &>(parameters));
            card["model"] = model;
            return card;
          },
          [](const std::any &parameters) -> std::unique_ptr<MaterialLaw> {
            return std::make_unique<Law>(std::any_cast<const Parameters &>(parameters));
          }};
}

/// Every registered law, in the order of the documentation.
const std::vector<LawRegistration> &registered_laws();
/// The law of a model name; null when none is registered under it.
const LawRegistration *find_law(const std::string &model);

/// The card tables of every law as Markdown (material/README.md, "Card reference") and as JSON
/// ({model: [{name, number, required, low, high, low_open, high_open, unit, choices, default,
/// meaning, only_with}]}, for the fuzz battery).
std::string card_keys_markdown();
nlohmann::json card_keys_json();
}  // namespace suffusion::material
