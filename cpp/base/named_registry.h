// A list of named factories: the built-in ones in a fixed order, then those a program adds at
// start-up. Tasks (sim/registry.h), brains (brain/brain_registry.h) and stimulation searches
// (copac/stim_search.h) are each one of these, so adding one is one line. Header-only and
// standard-library-only. Not thread-safe: add before use.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace copac {

template <class Factory>
class NamedRegistry {
 public:
  // `what` names an entry in errors ("task id", "brain", "stimulation search").
  NamedRegistry(std::string what, std::vector<std::pair<std::string, Factory>> builtin)
      : what_(std::move(what)), entries_(std::move(builtin)) {}

  // The factory registered as `name`; throws std::invalid_argument("unknown <what> '<name>'
  // (known: a, b, ...)") otherwise.
  const Factory& Get(const std::string& name) const {
    for (const auto& [known, factory] : entries_) {
      if (known == name) return factory;
    }
    throw std::invalid_argument("unknown " + what_ + " '" + name + "' (known: " + NameList() + ")");
  }

  bool Has(const std::string& name) const {
    for (const auto& entry : entries_) {
      if (entry.first == name) return true;
    }
    return false;
  }

  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& entry : entries_) names.push_back(entry.first);
    return names;
  }

  // "a, b, c", in registration order.
  std::string NameList() const {
    std::string list;
    for (const auto& entry : entries_) list += (list.empty() ? "" : ", ") + entry.first;
    return list;
  }

  // Throws std::invalid_argument, prefixed with `caller` (the public function that registers), for
  // an empty name, an empty factory or a name already known.
  void Add(const std::string& caller, const std::string& name, Factory factory) {
    if (name.empty()) throw std::invalid_argument(caller + ": the " + what_ + "'s name is empty");
    if (!factory) throw std::invalid_argument(caller + "('" + name + "'): the factory is empty");
    if (Has(name)) throw std::invalid_argument(caller + ": " + what_ + " '" + name + "' is already registered");
    entries_.emplace_back(name, std::move(factory));
  }

 private:
  std::string what_;
  std::vector<std::pair<std::string, Factory>> entries_;
};

}  // namespace copac
