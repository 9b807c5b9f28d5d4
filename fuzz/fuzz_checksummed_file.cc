// The file container every loader reads first: magic, version, payload size, payload, CRC-32.
// The first byte picks which magic the reader expects; the rest is the file's content.
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "nn/binary_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char kMagics[4][9] = {"COPACMLP", "COPACRNN", "COPACSAC", "COPACLRN"};
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  const char(&magic)[9] = kMagics[data[0] % 4];
  uint32_t version = 0;
  std::string payload;
  const bool ok = copac::fuzz::LoadOrRefuse(
      [&] { payload = copac::nn::ParseChecksummedBytes(bytes, "fuzz.bin", magic, 1, &version); }, "fuzz.bin");
  if (ok) {
    COPAC_FUZZ_REQUIRE(version == 1, "accepted a version other than 1");
    COPAC_FUZZ_REQUIRE(payload.size() + 24 == bytes.size(), "payload size disagrees with the file's size");
  }
  return 0;
}
