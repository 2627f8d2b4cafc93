#include "suffusion/material/law_registry.hpp"

#include <sstream>

namespace suffusion::material
{
// Every law of the library, each defined beside its law (chang_hicher_law.cpp, ...). A new law
// adds its declaration here and its entry to the list below.
LawRegistration chang_hicher_registration();
LawRegistration mohr_coulomb_registration();
LawRegistration linear_elastic_registration();

const std::vector<LawRegistration> &registered_laws()
{
  static const std::vector<LawRegistration> laws{chang_hicher_registration(), mohr_coulomb_registration(),
                                                 linear_elastic_registration()};
  return laws;
}

const LawRegistration *find_law(const std::string &model)
{
  for (const LawRegistration &law : registered_laws())
    if (law.model == model)
      return &law;
  return nullptr;
}

std::unique_ptr<MaterialLaw> make_law(const MaterialCard &card)
{
  const LawRegistration *law = find_law(card.model);
  if (!law)
    throw CardError(card.source + ": key 'model': unknown model '" + card.model + "'");
  try
  {
    return law->create(card.parameters);
  }
  catch (const std::invalid_argument &error)
  {
    // A card that parsed but that a law's constructor refuses (the schema checks ranges only).
    throw CardError(card.source + ": " + error.what());
  }
}

std::string card_keys_markdown()
{
  std::ostringstream text;
  for (const LawRegistration &law : registered_laws())
  {
    text << "#### `" << law.model << "`: " << law.description << "\n\n"
         << "| key | default | range | meaning |\n|---|---|---|---|\n"
         << "| `model` | required | | `\"" << law.model << "\"` |\n";
    for (const CardKey &key : law.keys)
    {
      std::string meaning = key.meaning;
      if (!key.choices.empty())
      {
        meaning += " (";
        for (std::size_t i = 0; i < key.choices.size(); ++i)
          meaning += (i ? ", `" : "`") + key.choices[i] + "`";
        meaning += ")";
      }
      if (!key.only_with_key.empty() && !key.required)
        meaning += "; only with `" + key.only_with_key + "` `\"" + key.only_with_value + "\"`";
      text << "| `" << key.name << "` | " << (key.required && key.only_with_key.empty() ? "required" : key.default_text)
           << " | " << (key.is_number ? key.range.text() : "") << " | " << meaning << " |\n";
    }
    text << '\n';
  }
  return text.str();
}

nlohmann::json card_keys_json()
{
  nlohmann::json laws = nlohmann::json::object();
  for (const LawRegistration &law : registered_laws())
  {
    nlohmann::json keys = nlohmann::json::array();
    for (const CardKey &key : law.keys)
    {
      nlohmann::json entry = {{"name", key.name},           {"number", key.is_number},
                              {"required", key.required},   {"default", key.default_text},
                              {"meaning", key.meaning},     {"choices", key.choices},
                              {"only_with", nullptr}};
      if (key.is_number)
        entry.update({{"low", key.range.low},
                      {"high", key.range.high},
                      {"low_open", key.range.low_open},
                      {"high_open", key.range.high_open},
                      {"unit", key.range.unit}});
      if (!key.only_with_key.empty())
        entry["only_with"] = {{key.only_with_key, key.only_with_value}};
      keys.push_back(entry);
    }
    laws[law.model] = {{"description", law.description}, {"keys", keys}};
  }
  return laws;
}
}  // namespace suffusion::material
