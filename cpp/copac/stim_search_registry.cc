// The registry behind MakeStimSearch (copac/stim_search.h): the built-in searches, one line each.
#include <stdexcept>
#include <utility>

#include "copac/cem_search.h"
#include "copac/gradient_search.h"
#include "copac/grid_search.h"
#include "copac/lbfgs_search.h"
#include "copac/stim_search.h"

namespace copac {
namespace {

template <typename Search>
std::unique_ptr<StimSearch> Make(int obs_dim, int stim_dim, double amplitude, int) {
  return std::make_unique<Search>(obs_dim, stim_dim, amplitude);
}

std::unique_ptr<StimSearch> MakeGrid(int obs_dim, int stim_dim, double amplitude, int grid_points) {
  return std::make_unique<GridSearch>(obs_dim, stim_dim, grid_points, amplitude);
}

// RegisterStimSearch appends.
std::vector<std::pair<std::string, StimSearchFactory>>& Factories() {
  static std::vector<std::pair<std::string, StimSearchFactory>> factories = {
      {"grid", MakeGrid},
      {"gradient", Make<GradientSearch>},
      {"cem", Make<CemSearch>},
      {"lbfgs", Make<LbfgsSearch>},
  };
  return factories;
}

const StimSearchFactory* Find(const std::string& name) {
  for (const auto& [known, factory] : Factories()) {
    if (known == name) return &factory;
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<StimSearch> MakeStimSearch(const std::string& name, int obs_dim, int stim_dim, double amplitude,
                                           int grid_points) {
  if (const StimSearchFactory* factory = Find(name)) return (*factory)(obs_dim, stim_dim, amplitude, grid_points);
  std::string known;
  for (const auto& [n, factory] : Factories()) known += (known.empty() ? "'" : ", '") + n + "'";
  throw std::invalid_argument("stimulation search should be one of " + known + ", got '" + name + "'");
}

std::vector<std::string> StimSearchNames() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : Factories()) names.push_back(name);
  return names;
}

void RegisterStimSearch(const std::string& name, StimSearchFactory factory) {
  if (name.empty()) throw std::invalid_argument("RegisterStimSearch: the search name is empty");
  if (!factory) throw std::invalid_argument("RegisterStimSearch('" + name + "'): the factory is empty");
  if (Find(name)) throw std::invalid_argument("RegisterStimSearch: search '" + name + "' is already registered");
  Factories().emplace_back(name, std::move(factory));
}

}  // namespace copac
