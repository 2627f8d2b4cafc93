#include "suffusion/material/card.hpp"

#include "suffusion/material/law_registry.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

namespace suffusion::material
{
MaterialCard parse_card(const nlohmann::json &card, const std::string &source)
{
  if (!card.is_object())
    throw CardError(source + ": a card must be a JSON object");
  KeyReader keys(card, source);
  MaterialCard result;
  result.source = source;
  const nlohmann::json *model = keys.find("model", true);
  if (!model->is_string())
    keys.fail("model", "must be a string, got " + std::string(model->type_name()));
  result.model = model->get<std::string>();
  const LawRegistration *law = find_law(result.model);
  if (!law)
  {
    std::string names;
    for (const LawRegistration &registered : registered_laws())
      names += (names.empty() ? "" : ", ") + registered.model;
    keys.fail("model", "unknown model '" + result.model + "' (known: " + names + ")");
  }
  result.parameters = law->read(keys);
  keys.reject_unknown(result.model);
  return result;
}

MaterialCard read_card(const std::string &path)
{
  std::ifstream in(path);
  if (!in)
    throw CardError(path + ": cannot open the card file");
  nlohmann::json card;
  try
  {
    card = nlohmann::json::parse(in);
  }
  catch (const nlohmann::json::parse_error &error)
  {
    throw CardError(path + ": not valid JSON: " + error.what());
  }
  return parse_card(card, path);
}

nlohmann::json to_json(const MaterialCard &card)
{
  return find_law(card.model)->write(card.parameters);
}
}  // namespace suffusion::material
