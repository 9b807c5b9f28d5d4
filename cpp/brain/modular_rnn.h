// The modular RNN of Michaels et al. 2020 (docs/spec.md §3.2): modules M1, F5, AIP of n units each
// (index order M1 [0, n), F5 [n, 2n), AIP [2n, 3n)), dense within modules, sparse AIP<->F5 and
// F5<->M1 connections and none between AIP and M1. Rectified tanh rates, Euler step alpha:
//   x <- x + alpha (-x + (J .* mask) r + I u + b + s);  x <- m .* x;  r = max(0, tanh x)
// with input u routed to one module, lesion mask m (after s, so a silenced unit cannot be
// stimulated), and an actor head on the M1 rates: M1 -> 256 -> 256 -> act_dim, tanh output.
// The topology mask is applied in every step and to every gradient, so J keeps the anatomy.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "nn/adam.h"
#include "nn/binary_io.h"
#include "nn/mlp.h"

namespace copac::brain {

enum class Module { kM1 = 0, kF5 = 1, kAip = 2 };
Module ParseModule(const std::string& name);  // "M1", "F5" or "AIP"

struct ModularRnnSettings {
  int units_per_module = 100;          // n
  double alpha = 0.1;                  // dt / tau
  double inter_density = 0.1;          // fraction of each AIP<->F5 and F5<->M1 block present
  Module input_module = Module::kAip;  // where the observation enters
  std::vector<int> head_hidden = {256, 256};
  uint64_t seed = 0;  // topology and initial weights
  void Validate() const;
};

class ModularRnn {
 public:
  ModularRnn(int obs_dim, int act_dim, ModularRnnSettings settings);

  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  int units() const { return n_total_; }
  int units_per_module() const { return settings_.units_per_module; }
  const ModularRnnSettings& settings() const { return settings_; }

  // --- one step for acting (B = 1), allocation-free -----------------------------------------
  // x <- initial state (x0 .* m); r = f(x).
  void ResetState(Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> r) const;
  // One Euler step with input u (obs_dim) and stimulation current s_m1 into the M1 units
  // (units_per_module entries); then writes the head's action in [-1, 1] (act_dim).
  void Step(Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> r, const double* u,
            const Eigen::Ref<const Eigen::VectorXf>& s_m1, double* action);

  // --- lesions (docs/spec.md §3.2) -------------------------------------------------------------------
  // Silences floor(p * n) units of `module`, chosen with `seed` (nested across p for a seed).
  void SilenceFraction(Module module, double p, uint64_t seed);
  // Silences units [begin, end) of `module` (module-relative indices).
  void SilenceRange(Module module, int begin, int end);
  // Removes every F5 -> M1 and M1 -> F5 connection.
  void CutF5M1();
  // Zeroes floor(p * k) of the k connections of the block from -> to, chosen with `seed`.
  void LesionBlock(Module from, Module to, double p, uint64_t seed);

  // --- imitation training by backpropagation through time ----------------------------------
  // obs: B x (T * obs_dim), targets: B x (T * act_dim) in [-1, 1], row b holding sequence b's
  // steps one after another. Runs the network from its initial state over the T steps,
  // computes the mean squared error of the head's actions, and (if adam is true) takes one
  // Adam step on J, I, b and the head. Returns the loss before the step.
  double TrainSequences(const Eigen::Ref<const nn::Matrix>& obs, const Eigen::Ref<const nn::Matrix>& targets, int steps,
                        bool adam = true);
  // Gradients of the last TrainSequences (J, I, b flattened, then the head's), for checks.
  nn::Vector Gradients() const;
  nn::Vector Parameters() const;
  void SetParameters(const Eigen::Ref<const nn::Vector>& values);
  void SetLearningRate(float lr);

  // --- inspection ----------------------------------------------------------------------------
  // J (units x units, row = target unit), zero off the topology
  Eigen::Map<const nn::Matrix> recurrent() const { return {theta_.data(), n_total_, n_total_}; }
  Eigen::Map<const nn::Matrix> input_weights() const { return {theta_.data() + i_offset_, n_total_, obs_dim_}; }
  Eigen::Map<const Eigen::VectorXf> bias() const { return {theta_.data() + b_offset_, n_total_}; }
  const nn::Matrix& topology() const { return topology_; }         // 1 where a connection may exist
  const nn::Matrix& connection_mask() const { return mask_; }      // topology minus lesioned weights
  const Eigen::VectorXf& unit_mask() const { return unit_mask_; }  // m: 0 for silenced units
  nn::Mlp& head() { return head_; }
  const nn::Mlp& head() const { return head_; }

  void Serialize(nn::BinaryWriter& out) const;
  static ModularRnn Deserialize(nn::BinaryReader& in);
  void Save(const std::string& path) const;  // magic "COPACRNN", version 1
  static ModularRnn Load(const std::string& path);

 private:
  int ModuleBegin(Module m) const { return static_cast<int>(m) * settings_.units_per_module; }
  Eigen::Map<nn::Matrix> J() { return {theta_.data(), n_total_, n_total_}; }
  Eigen::Map<nn::Matrix> I() { return {theta_.data() + i_offset_, n_total_, obs_dim_}; }
  Eigen::Map<Eigen::VectorXf> b() { return {theta_.data() + b_offset_, n_total_}; }
  void RefreshEffective();  // j_eff_ = J .* mask_

  int obs_dim_, act_dim_, n_total_;
  ModularRnnSettings settings_;
  int i_offset_, b_offset_;
  nn::Vector theta_;  // [J row-major, I row-major, b]
  nn::Matrix topology_, mask_, j_eff_, input_mask_;
  Eigen::VectorXf x0_, unit_mask_;
  nn::Mlp head_;
  // training state
  nn::Adam adam_rnn_, adam_head_;
  nn::Vector grad_rnn_;  // [dJ, dI, db]
  std::vector<nn::Matrix> xs_, rs_;
  nn::Matrix m1_rates_, head_grad_, dz_, carry_r_, carry_x_, scratch_j_, scratch_i_, scratch_in_;
  nn::MlpWorkspace head_ws_;
  // acting scratch
  Eigen::VectorXf u_, pre_;
  nn::MlpWorkspace act_ws_;
  nn::Matrix m1_row_;
};

}  // namespace copac::brain
