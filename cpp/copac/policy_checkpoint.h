// A stimulation policy's learner state in a file (StimulationPolicy::SaveState / LoadState),
// for runs that resume after a kill. The file is nn/binary_io's checksummed format (magic
// "COPACPOL", version 1, written through a temporary file and a rename); its payload is the
// policy's obs_dim and stim_dim, then the policy's own state, which starts with its kind.
#pragma once

#include <string>

#include "copac/stimulation_policy.h"
#include "nn/binary_io.h"

namespace copac {

void SavePolicyState(const StimulationPolicy& policy, const std::string& path);
// Restores a file SavePolicyState wrote into `policy` (built with the checkpoint's arguments).
// A file is untrusted: a wrong magic, version, size or checksum, other dimensions, another
// policy kind, other network sizes or trailing bytes throw std::runtime_error naming the file
// and what differs. After a throw the policy may be partly overwritten: discard it.
void LoadPolicyState(StimulationPolicy& policy, const std::string& path);

// The payload alone (what follows the file's header), for states kept in memory and for the
// fuzzer: WritePolicyState appends the dimensions and the policy's state; ReadPolicyState checks
// and restores them and expects the end of `in`, with LoadPolicyState's errors (in.context()
// names the source).
void WritePolicyState(const StimulationPolicy& policy, nn::BinaryWriter& out);
void ReadPolicyState(StimulationPolicy& policy, nn::BinaryReader& in);

}  // namespace copac
