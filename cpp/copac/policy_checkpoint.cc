#include "copac/policy_checkpoint.h"

#include <stdexcept>

namespace copac {
namespace {
constexpr char kPolicyMagic[9] = "COPACPOL";
constexpr uint32_t kPolicyVersion = 1;
}  // namespace

void WritePolicyState(const StimulationPolicy& policy, nn::BinaryWriter& out) {
  out.WriteI32(policy.obs_dim());
  out.WriteI32(policy.stim_dim());
  policy.SaveState(out);
}

void ReadPolicyState(StimulationPolicy& policy, nn::BinaryReader& in) {
  const int obs_dim = in.ReadI32(), stim_dim = in.ReadI32();
  if (obs_dim != policy.obs_dim() || stim_dim != policy.stim_dim()) {
    throw std::runtime_error(in.context() + ": saved for obs_dim " + std::to_string(obs_dim) + " and stim_dim " +
                             std::to_string(stim_dim) + ", this policy has " + std::to_string(policy.obs_dim()) +
                             " and " + std::to_string(policy.stim_dim()));
  }
  policy.LoadState(in);
  in.ExpectEnd();
}

void SavePolicyState(const StimulationPolicy& policy, const std::string& path) {
  nn::BinaryWriter out;
  WritePolicyState(policy, out);
  nn::WriteChecksummedFile(path, kPolicyMagic, kPolicyVersion, out.bytes());
}

void LoadPolicyState(StimulationPolicy& policy, const std::string& path) {
  uint32_t version = 0;
  nn::BinaryReader in(nn::ReadChecksummedFile(path, kPolicyMagic, kPolicyVersion, &version),
                      "policy state file '" + path + "'");
  ReadPolicyState(policy, in);
}

}  // namespace copac
