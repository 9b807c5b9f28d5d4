#include "copac/stim_search.h"

#include <stdexcept>

#include "copac/cem_search.h"
#include "copac/gradient_search.h"
#include "copac/grid_search.h"
#include "copac/lbfgs_search.h"

namespace copac {

StimSearchKind ParseStimSearchKind(const std::string& name) {
  if (name == "grid") return StimSearchKind::kGrid;
  if (name == "gradient") return StimSearchKind::kGradient;
  if (name == "cem") return StimSearchKind::kCem;
  if (name == "lbfgs") return StimSearchKind::kLbfgs;
  throw std::invalid_argument("stimulation search should be one of 'grid', 'gradient', 'cem', 'lbfgs', got '" + name +
                              "'");
}

const char* StimSearchName(StimSearchKind kind) {
  switch (kind) {
    case StimSearchKind::kGrid: return "grid";
    case StimSearchKind::kGradient: return "gradient";
    case StimSearchKind::kCem: return "cem";
    case StimSearchKind::kLbfgs: return "lbfgs";
  }
  return "?";
}

std::unique_ptr<StimSearch> MakeStimSearch(StimSearchKind kind, int obs_dim, int stim_dim, double amplitude,
                                           int grid_points) {
  switch (kind) {
    case StimSearchKind::kGrid: return std::make_unique<GridSearch>(obs_dim, stim_dim, grid_points, amplitude);
    case StimSearchKind::kGradient: return std::make_unique<GradientSearch>(obs_dim, stim_dim, amplitude);
    case StimSearchKind::kCem: return std::make_unique<CemSearch>(obs_dim, stim_dim, amplitude);
    case StimSearchKind::kLbfgs: return std::make_unique<LbfgsSearch>(obs_dim, stim_dim, amplitude);
  }
  throw std::invalid_argument("unknown stimulation search kind");
}

}  // namespace copac
