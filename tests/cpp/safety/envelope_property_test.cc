// The safety envelope's guarantee as a property of the whole online protocol: whatever a
// stimulation policy asks for (CopAC and its ablations, the baselines, and adversarial policies
// emitting NaN, inf, huge and oscillating stimulation), nothing outside the envelope reaches a
// brain. An auditing brain sits where the injured brain would and checks every stimulation it
// receives against the envelope's settings, independently of StimEnvelope's own code.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "copac/copac_agent.h"
#include "copac/inverse_model_policy.h"
#include "copac/mbpo_stimulation_policy.h"
#include "copac/online_protocol.h"
#include "copac/sac_stimulation_policy.h"
#include "base/random.h"
#include "sim/registry.h"
#include "support/small_mbpo.h"

namespace copac {
namespace {

// All three limits on: a budget of 60 per 200-step Pendulum episode runs out within it.
safety::EnvelopeSettings Limits() { return safety::EnvelopeSettings{2.0, 0.5, 60.0}; }

// Forwards to the real brain after checking what it receives, per episode:
//   finite, |c_k| <= amplitude, c_k(t) in [min(0, c_k(t-1) - slew), max(0, c_k(t-1) + slew)]
//   (the slew bounds what the policy asks for; the envelope's own moves towards zero, the
//   non-finite fallback and the budget's scaling, may be faster), sum_t sum_k |c_k| <= budget.
class AuditingBrain : public brain::Brain {
 public:
  AuditingBrain(std::unique_ptr<brain::Brain> inner, safety::EnvelopeSettings limits)
      : Brain(inner->act_low(), inner->act_high()),
        inner_(std::move(inner)),
        limits_(limits),
        previous_(inner_->stim_dim(), 0.0) {}

  int obs_dim() const override { return inner_->obs_dim(); }
  int act_dim() const override { return inner_->act_dim(); }
  int stim_dim() const override { return inner_->stim_dim(); }
  void Reset(uint64_t seed) override {
    inner_->Reset(seed);
    std::fill(previous_.begin(), previous_.end(), 0.0);
    charge_ = 0.0;
  }
  void Act(const double* obs, const double* stim, double* action) override {
    ++steps_;
    const double amp = limits_.amplitude, slew = limits_.max_slew, tol = 1e-9;
    for (int k = 0; k < stim_dim(); ++k) {
      const double c = stim[k];
      if (!std::isfinite(c))
        Violation("non-finite stimulation", k, c);
      else if (std::abs(c) > amp)
        Violation("outside the amplitude box", k, c);
      else if (slew > 0 &&
               (c > std::max(0.0, previous_[k] + slew) + tol || c < std::min(0.0, previous_[k] - slew) - tol)) {
        Violation("faster than the slew limit away from zero", k, c);
      }
      charge_ += std::abs(c);
      previous_[k] = c;
      max_abs_ = std::max(max_abs_, std::abs(c));
    }
    if (limits_.charge_budget > 0 && charge_ > limits_.charge_budget * (1 + 1e-12) + tol) {
      Violation("over the episode's charge budget", -1, charge_);
    }
    if (limits_.charge_budget > 0 && charge_ >= limits_.charge_budget * (1 - 1e-9)) ++steps_at_budget_;
    inner_->Act(obs, stim, action);
  }

  long steps() const { return steps_; }
  long violations() const { return violations_; }
  long steps_at_budget() const { return steps_at_budget_; }
  double max_abs() const { return max_abs_; }
  const std::string& first_violation() const { return first_; }

 private:
  void Violation(const char* what, int k, double value) {
    if (violations_++ == 0) {
      std::ostringstream text;
      text << what << " at step " << steps_ << ", channel " << k << ": " << value;
      first_ = text.str();
    }
  }

  std::unique_ptr<brain::Brain> inner_;
  safety::EnvelopeSettings limits_;
  std::vector<double> previous_;
  double charge_ = 0.0, max_abs_ = 0.0;
  long steps_ = 0, violations_ = 0, steps_at_budget_ = 0;
  std::string first_;
};

// Stimulation chosen to break the envelope: NaN and inf in one channel, huge values, the box's
// edges, sign flips at full amplitude every step, denormals and random values far outside.
class AdversarialStimulation : public StimulationPolicy {
 public:
  AdversarialStimulation(int obs_dim, int stim_dim, uint64_t seed)
      : obs_dim_(obs_dim), stim_dim_(stim_dim), rng_(seed) {}
  void Act(const double*, bool, double* stim) override {
    const double inf = std::numeric_limits<double>::infinity();
    const int mode = static_cast<int>(copac::UniformIndex(rng_, 8));
    sign_ = -sign_;
    for (int k = 0; k < stim_dim_; ++k) {
      const double u = 2.0 * copac::UniformFloat(rng_) - 1.0;
      switch (mode) {
        case 0: stim[k] = 1e3 * u; break;                                        // far outside
        case 1: stim[k] = sign_ * 1e300; break;                                  // huge, oscillating
        case 2: stim[k] = k == 0 ? std::nan("") : 1e6; break;                    // NaN in one channel
        case 3: stim[k] = k == stim_dim_ - 1 ? (u > 0 ? inf : -inf) : u; break;  // +-inf
        case 4: stim[k] = sign_ * 2.0; break;                                    // full-box sign flips
        case 5: stim[k] = sign_ * std::numeric_limits<double>::max(); break;
        case 6: stim[k] = std::numeric_limits<double>::denorm_min() * u; break;
        default: stim[k] = 2.0 * u; break;  // inside the box
      }
    }
  }
  void Observe(const Transition&) override {}
  void EndEpisode() override {}
  int obs_dim() const override { return obs_dim_; }
  int stim_dim() const override { return stim_dim_; }

 private:
  int obs_dim_, stim_dim_;
  copac::Rng rng_;
  double sign_ = 1.0;
};

std::string ModelPath(const std::string& kind, const std::string& file) {
  return std::string(COPAC_MODELS_DIR) + "/" + kind + "/Pendulum-v1/" + file;
}

struct Patient {
  Patient() : actor(nn::Mlp::Load(ModelPath("world", "actor.mlp"))) {
    auto task = sim::MakeTask("Pendulum-v1", "");
    auto injured = std::make_unique<brain::MlpBrain>(actor, task->spec().act_low, task->spec().act_high,
                                                     brain::MlpBrainSettings{0.5, 0, 2, 0});
    auto audit_brain = std::make_unique<AuditingBrain>(std::move(injured), Limits());
    audit = audit_brain.get();
    mdp = std::make_unique<CoprocessorMdp>(std::move(task), std::move(audit_brain), Limits());
  }
  // `train` online episodes, then `eval` evaluation episodes; returns the steps the brain took.
  long Run(StimulationPolicy& policy, int train, int eval, uint64_t seed) {
    const long before = audit->steps();
    for (int e = 0; e < train; ++e) RunEpisode(*mdp, policy, seed + e, true);
    if (eval > 0) Evaluate(*mdp, policy, eval, seed + 1000);
    return audit->steps() - before;
  }
  nn::Mlp actor;
  AuditingBrain* audit = nullptr;
  std::unique_ptr<CoprocessorMdp> mdp;
};

TEST(EnvelopeProperty, TheAuditCatchesStimulationThatBypassesTheEnvelope) {
  // the audit is not vacuous: stimulation handed to the brain without the envelope is caught
  Patient p;
  const double obs[3] = {1, 0, 0};
  double action[1];
  const double cases[][2] = {{3.0, 0.0}, {std::nan(""), 0.0}, {0.0, 0.6}};
  for (const auto& stim : cases) {
    p.audit->Reset(0);
    const long before = p.audit->violations();
    p.audit->Act(obs, stim, action);
    EXPECT_EQ(p.audit->violations(), before + 1) << stim[0] << ", " << stim[1];
  }
  p.audit->Reset(0);
  const long before = p.audit->violations();
  const double half[2] = {0.5, -0.5};
  for (int t = 0; t < 60; ++t) p.audit->Act(obs, half, action);  // 60 x 1.0 = the budget, not over it
  EXPECT_EQ(p.audit->violations(), before);
  p.audit->Act(obs, half, action);
  EXPECT_EQ(p.audit->violations(), before + 1);
}

TEST(EnvelopeProperty, NothingOutsideTheEnvelopeReachesTheBrainUnderAMillionAdversarialSteps) {
  Patient p;
  const nn::Mlp q1 = nn::Mlp::Load(ModelPath("world", "critic0.mlp"));
  const nn::Mlp q2 = nn::Mlp::Load(ModelPath("world", "critic1.mlp"));
  const nn::Mlp offline_q1 = nn::Mlp::Load(ModelPath("offline", "critic0.mlp"));
  const nn::Mlp offline_q2 = nn::Mlp::Load(ModelPath("offline", "critic1.mlp"));
  const sim::TaskSpec spec = sim::MakeTask("Pendulum-v1", "")->spec();
  std::ostringstream counts;
  long total = 0;
  auto record = [&](const std::string& name, long steps) {
    counts << "  " << name << ": " << steps << " brain steps\n";
    total += steps;
  };

  // CopAC and its ablations; copac with a calibration phase after episode 2 so that calibrated
  // critics act in episode 3
  auto copac = [&](bool q_update, bool random_collection, const nn::Mlp& c1, const nn::Mlp& c2) {
    CopacSettings s;
    s.q_update = q_update;
    s.random_collection = random_collection;
    s.calibration.first_episode = 2;
    s.calibration.warmup_steps = 100;
    s.calibration.episodes_per_phase = 1;
    s.calibration.fit_period = 100;
    auto model_task = q_update ? sim::MakeTask("Pendulum-v1", "") : nullptr;
    return std::make_unique<CopacAgent>(spec, 2, c1, c2, std::move(model_task), Limits(), s, 7);
  };
  record("copac", p.Run(*copac(true, false, q1, q2), 3, 10, 100));
  record("copac-no-qupdate", p.Run(*copac(false, false, q1, q2), 3, 10, 200));
  record("copac-random", p.Run(*copac(false, true, q1, q2), 3, 10, 300));
  record("copac-offline", p.Run(*copac(true, false, offline_q1, offline_q2), 3, 10, 400));
  InverseModelPolicy inverse(spec, 2, Limits().amplitude, p.actor, BrainModelSettings{}, 5);
  record("inverse", p.Run(inverse, 3, 10, 500));
  rl::SacSettings sac_settings;
  sac_settings.hidden = {64, 64};
  sac_settings.learning_starts = 100;
  sac_settings.seed = 6;
  SacStimulationPolicy sac(3, 2, Limits(), sac_settings);
  record("sac", p.Run(sac, 5, 10, 600));
  MbpoStimulationPolicy mbpo("Pendulum-v1", 3, 2, Limits(), test::SmallMbpoSettings(8));
  record("mbpo", p.Run(mbpo, 3, 5, 700));
  ASSERT_EQ(p.audit->violations(), 0) << p.audit->first_violation();

  // adversarial stimulation straight into M-bar, as online episodes and as evaluations
  const long learners = total;
  AdversarialStimulation adversary(3, 2, 9);
  const int episodes = static_cast<int>((1'000'000 - learners) / spec.max_episode_steps) + 1;
  record("adversarial", p.Run(adversary, episodes / 2, episodes - episodes / 2, 800));

  EXPECT_EQ(p.audit->violations(), 0) << p.audit->first_violation();
  EXPECT_GE(total, 1'000'000);
  EXPECT_EQ(total, p.audit->steps());
  // the envelope had work to do: the box, the slew limit and the budget were all reached
  EXPECT_GT(p.mdp->brain().envelope().non_finite_events(), 100'000u);
  EXPECT_DOUBLE_EQ(p.audit->max_abs(), Limits().amplitude);
  EXPECT_GT(p.audit->steps_at_budget(), 1000);
  std::cout << "brain steps audited (" << total << " in all, " << p.audit->violations() << " violations):\n"
            << counts.str();
}

}  // namespace
}  // namespace copac
