#pragma once
// The keys of one law's card, declared once (MOOSE's validParams(), ASPECT's declare_parameters):
// name, type, range or choices, default and meaning. The same declaration reads and checks a
// card, writes one back, and documents it (`suffusion-point --print-card-keys`, the card tables
// of material/README.md, the fuzz battery's ranges).

#include "suffusion/tools/number_text.hpp"
#include "suffusion/tools/physical_range.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace suffusion::material
{
/// A bad card: the message names the file, the key and the reason.
class CardError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// One key as the documentation and the fuzz battery see it.
struct CardKey
{
  std::string name;
  bool is_number = true;
  bool required = false;
  tools::PhysicalRange range;        ///< numbers only
  std::vector<std::string> choices;  ///< text only: the values it takes
  std::string default_text;          ///< how the default reads ("" when required)
  std::string meaning;
  /// A key that belongs to the card only where another (text) key has a value, e.g. the grain
  /// shear modulus with Hertz–Mindlin contacts; elsewhere it is rejected, since it would be ignored.
  std::string only_with_key, only_with_value;
};

/// Reads the keys of one card, remembering which it used so that the rest can be rejected.
class KeyReader
{
public:
  KeyReader(const nlohmann::json &card, const std::string &source) : card_(card), source_(source) {}

  [[noreturn]] void fail(const std::string &key, const std::string &reason) const
  {
    throw CardError(source_ + ": key '" + key + "': " + reason);
  }

  /// The entry of `key` (remembered as used), null when absent and optional.
  const nlohmann::json *find(const std::string &key, bool required)
  {
    used_.insert(key);
    const auto it = card_.find(key);
    if (it != card_.end())
      return &*it;
    if (required)
      fail(key, "missing");
    return nullptr;
  }

  void reject_unknown(const std::string &model) const
  {
    for (auto it = card_.begin(); it != card_.end(); ++it)
      if (!used_.count(it.key()))
        fail(it.key(), "unknown key for model '" + model + "'");
  }

private:
  const nlohmann::json &card_;
  std::string source_;
  std::set<std::string> used_;
};

/// The keys of a law whose parameters are the struct `Parameters`, each bound to its member.
/// Keys are read in the order they are declared, so a card's first bad key is the one named.
template <class Parameters>
class CardSchema
{
public:
  /// A number in `range`; `required`, or optional with the struct's default (`default_text`
  /// overrides how the documentation writes it).
  CardSchema &number(const std::string &name, double Parameters::*member, const tools::PhysicalRange &range,
                     bool required, const std::string &meaning, const std::string &default_text = "")
  {
    CardKey key{name, true, required, range, {}, default_text, meaning, "", ""};
    if (!required && default_text.empty())
    {
      const double value = Parameters{}.*member;
      key.default_text = std::isfinite(value) ? tools::engineering(value) + (range.unit.empty() ? "" : " " + range.unit)
                                              : "none";
    }
    entries_.push_back({key, member, nullptr});
    return *this;
  }

  /// An optional text that takes one of `choices`, with the struct's default.
  CardSchema &text(const std::string &name, std::string Parameters::*member, const std::vector<std::string> &choices,
                   const std::string &meaning)
  {
    CardKey key{name, false, false, {}, choices, "\"" + Parameters{}.*member + "\"", meaning, "", ""};
    entries_.push_back({key, nullptr, member});
    return *this;
  }

  /// The key declared last belongs to the card only where the text key `key` is `value`.
  CardSchema &only_with(const std::string &key, const std::string &value)
  {
    CardKey &last = entries_.back().key;
    last.only_with_key = key;
    last.only_with_value = value;
    if (last.required)
      last.default_text = "required with " + key + " \"" + value + "\"";
    return *this;
  }

  /// A check across keys, after all of them are read: it calls `fail(key, reason)` on a violation.
  using Check = std::function<void(const Parameters &, const KeyReader &)>;
  CardSchema &check(Check check)
  {
    checks_.push_back(std::move(check));
    return *this;
  }

  std::vector<CardKey> keys() const
  {
    std::vector<CardKey> keys;
    for (const Entry &entry : entries_)
      keys.push_back(entry.key);
    return keys;
  }

  Parameters read(KeyReader &reader) const
  {
    Parameters parameters;
    for (const Entry &entry : entries_)
    {
      const CardKey &key = entry.key;
      if (!key.only_with_key.empty() && parameters.*text_member(key.only_with_key) != key.only_with_value)
      {
        if (reader.find(key.name, false))
          reader.fail(key.name, "only used with \"" + key.only_with_key + "\": \"" + key.only_with_value + "\"");
        continue;
      }
      const nlohmann::json *value = reader.find(key.name, key.required);
      if (!value)
        continue;
      if (key.is_number)
      {
        if (!value->is_number())
          reader.fail(key.name, "must be a number, got " + std::string(value->type_name()));
        const double number = value->get<double>();
        const std::string violation = key.range.violation(number);
        if (!violation.empty())
          reader.fail(key.name, violation);
        parameters.*entry.number = number;
      }
      else
      {
        if (!value->is_string())
          reader.fail(key.name, "must be a string, got " + std::string(value->type_name()));
        const std::string text = value->get<std::string>();
        bool known = false;
        std::string names;
        for (const std::string &choice : key.choices)
        {
          known = known || choice == text;
          names += (names.empty() ? "" : ", ") + choice;
        }
        if (!known)
          reader.fail(key.name, "unknown value '" + text + "' (known: " + names + ")");
        parameters.*entry.text = text;
      }
    }
    for (const Check &check : checks_)
      check(parameters, reader);
    return parameters;
  }

  /// Every key that belongs to the card, defaulted ones included (for summaries and round trips).
  nlohmann::json write(const Parameters &parameters) const
  {
    nlohmann::json card;
    for (const Entry &entry : entries_)
    {
      const CardKey &key = entry.key;
      if (!key.only_with_key.empty() && parameters.*text_member(key.only_with_key) != key.only_with_value)
        continue;
      if (key.is_number)
      {
        // An optional key at an infinite default ("none") is absent from the card.
        if (std::isfinite(parameters.*entry.number))
          card[key.name] = parameters.*entry.number;
      }
      else
        card[key.name] = parameters.*entry.text;
    }
    return card;
  }

private:
  struct Entry
  {
    CardKey key;
    double Parameters::*number;
    std::string Parameters::*text;
  };

  std::string Parameters::*text_member(const std::string &name) const
  {
    for (const Entry &entry : entries_)
      if (entry.key.name == name && entry.text)
        return entry.text;
    throw std::logic_error("card schema: no text key '" + name + "' declared before its use");
  }

  std::vector<Entry> entries_;
  std::vector<Check> checks_;
};
}  // namespace suffusion::material
