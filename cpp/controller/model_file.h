// Reads an MLP file (nn::Mlp::Save's format: magic "COPACMLP", version 1, payload size, payload,
// CRC-32) into a FixedMlp, treating the file as untrusted: every size is checked against fixed
// bounds and against the bytes actually present before anything is allocated from it, and every
// failure is a status with a message naming the file and the field. No exceptions.
#pragma once

#include <string>

#include "controller/fixed_mlp.h"
#include "controller/status.h"

namespace copac::controller {

// Bounds a controller accepts; far above any packaged network (the hand's 256-256 critic has
// about 97 thousand parameters), far below what would exhaust a small target's memory.
constexpr int kMaxFileLayers = 64;
constexpr int kMaxFileWidth = 1 << 16;
constexpr long long kMaxFileParameters = 1LL << 24;  // 64 MiB of floats

// On kOk, *net holds the file's network; otherwise *net is unchanged and *error says why.
Status LoadMlpFile(const std::string& path, FixedMlp* net, std::string* error);

}  // namespace copac::controller
