#include "copac/gradient_search.h"
#include "base/field_check.h"

#include <stdexcept>
#include <string>

namespace copac {

void GradientSearchSettings::Validate() const {
  const FieldCheck check("GradientSearchSettings");
  check.Require(screen >= 1, "screen", ">= 1", screen);
  check.Require(starts >= 1 && starts <= screen, "starts", "in [1, screen = " + std::to_string(screen) + "]", starts);
  check.Require(iterations >= 0, "iterations", ">= 0", iterations);
  check.Require(std::isfinite(step) && step > 0, "step", "positive and finite", step);
}

namespace {

// StimObjective with its networks bound, the objective ScreenedAscent expects.
class BoundObjective {
 public:
  BoundObjective(StimObjective& objective, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2)
      : objective_(objective), f_hat_(f_hat), q1_(q1), q2_(q2) {}
  void Evaluate(const nn::Matrix& c, bool gradient) { objective_.Evaluate(c, f_hat_, q1_, q2_, gradient); }
  const nn::Vector& value() const { return objective_.value(); }
  const nn::Matrix& gradient() const { return objective_.gradient(); }

 private:
  StimObjective& objective_;
  const nn::Mlp &f_hat_, &q1_, &q2_;
};

}  // namespace

nn::Matrix ScreeningPoints(int screen, int stim_dim, double amplitude, uint64_t seed) {
  nn::Matrix points(screen, stim_dim);
  FillScreenPoints(seed, amplitude, points);
  return points;
}

GradientSearch::GradientSearch(int obs_dim, int stim_dim, double amplitude, GradientSearchSettings settings)
    : amplitude_(amplitude),
      settings_((settings.Validate(), settings)),
      screen_(obs_dim, stim_dim, settings.screen),
      climb_(obs_dim, stim_dim, settings.starts) {
  if (!(amplitude > 0)) throw std::invalid_argument("GradientSearch needs amplitude > 0");
  // point 0 is no stimulation; the others are fixed uniform points, the same for every decision
  screen_points_.resize(settings_.screen, stim_dim);
  FillScreenPoints(settings_.seed, amplitude, screen_points_);
  scratch_.Resize(settings_, stim_dim);
}

double GradientSearch::Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2,
                              double* stim) {
  screen_.CheckNetworks(f_hat, q1, q2);
  screen_.SetState(obs, f_hat);
  climb_.SetState(obs, f_hat);
  BoundObjective screen(screen_, f_hat, q1, q2), climb(climb_, f_hat, q1, q2);
  return ScreenedAscent(settings_, amplitude_, screen_points_, screen, climb, scratch_, stim);
}

}  // namespace copac
