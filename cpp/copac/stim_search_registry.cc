// The registry behind MakeStimSearch (copac/stim_search.h): the built-in searches, one line each.
#include <stdexcept>
#include <utility>

#include "base/named_registry.h"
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
NamedRegistry<StimSearchFactory>& Factories() {
  static NamedRegistry<StimSearchFactory> factories("stimulation search",  // in errors
                                                    {
                                                        {"grid", MakeGrid},
                                                        {"gradient", Make<GradientSearch>},
                                                        {"cem", Make<CemSearch>},
                                                        {"lbfgs", Make<LbfgsSearch>},
                                                    });
  return factories;
}

}  // namespace

std::unique_ptr<StimSearch> MakeStimSearch(const std::string& name, int obs_dim, int stim_dim, double amplitude,
                                           int grid_points) {
  return Factories().Get(name)(obs_dim, stim_dim, amplitude, grid_points);
}

bool IsStimSearch(const std::string& name) { return Factories().Has(name); }

std::vector<std::string> StimSearchNames() { return Factories().Names(); }

std::string StimSearchNameList() { return Factories().NameList(); }

void RegisterStimSearch(const std::string& name, StimSearchFactory factory) {
  Factories().Add("RegisterStimSearch", name, std::move(factory));
}

}  // namespace copac
