// What the online protocol (SPEC 10) drives: a coprocessor that chooses stimulation from the
// world state and learns from the real episodes it takes part in.
#pragma once

namespace copac {

class StimulationPolicy {
 public:
  virtual ~StimulationPolicy() = default;
  // Writes the stimulation for observation `obs`. `training`: a real online episode (a
  // collection policy may explore); otherwise an evaluation episode (deterministic).
  virtual void Act(const double* obs, bool training, double* stim) = 0;
  // One real step of an online episode: the observation it started from, the stimulation the
  // brain received (after the safety envelope) and the world action the brain produced.
  virtual void Observe(const double* obs, const double* applied_stim, const double* world_action) = 0;
  // After each online episode.
  virtual void EndEpisode() = 0;
  virtual int obs_dim() const = 0;
  virtual int stim_dim() const = 0;
};

// No stimulation: the healthy and injured reference lines.
class ZeroStimulation : public StimulationPolicy {
 public:
  ZeroStimulation(int obs_dim, int stim_dim) : obs_dim_(obs_dim), stim_dim_(stim_dim) {}
  void Act(const double*, bool, double* stim) override {
    for (int k = 0; k < stim_dim_; ++k) stim[k] = 0.0;
  }
  void Observe(const double*, const double*, const double*) override {}
  void EndEpisode() override {}
  int obs_dim() const override { return obs_dim_; }
  int stim_dim() const override { return stim_dim_; }

 private:
  int obs_dim_, stim_dim_;
};

}  // namespace copac
