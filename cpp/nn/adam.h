// Adam with PyTorch's semantics (torch.optim.Adam, amsgrad off).
#pragma once

#include "nn/binary_io.h"
#include "nn/types.h"

namespace copac::nn {

struct AdamSettings {
  float lr = 3e-4f;           // learning rate
  float beta1 = 0.9f;         // first-moment decay
  float beta2 = 0.999f;       // second-moment decay
  float eps = 1e-8f;          // added to sqrt(v_hat)
  float weight_decay = 0.0f;  // L2 penalty added to the gradient (not decoupled AdamW)
  void Validate() const;
};

// One optimiser state per parameter vector. Step t = 1, 2, ...:
//   g += wd * p;  m = b1 m + (1-b1) g;  v = b2 v + (1-b2) g^2
//   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
class Adam {
 public:
  Adam(AdamSettings settings, Eigen::Index num_params);

  // Updates `params` in place from `grads`; both must have num_params entries.
  void Step(Eigen::Ref<Vector> params, const Eigen::Ref<const Vector>& grads);
  // Forgets the moments and the step count (a "fresh optimiser" with the same settings).
  void Reset();

  const AdamSettings& settings() const { return settings_; }
  void set_lr(float lr);
  long step_count() const { return t_; }
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }

  void Serialize(BinaryWriter& out) const;
  // Restores moments and step count; throws if the stored size differs from num_params.
  void Deserialize(BinaryReader& in);

 private:
  AdamSettings settings_;
  Vector m_;
  Vector v_;
  long t_ = 0;
};

}  // namespace copac::nn
