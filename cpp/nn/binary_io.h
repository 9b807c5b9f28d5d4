// Versioned, checksummed binary files, written atomically.
//
// File layout (little endian): 8-byte magic, uint32 format version, uint64 payload size,
// payload bytes, uint32 CRC-32 of the payload. Readers reject a wrong magic, an unknown
// version, a truncated file and a checksum mismatch with std::runtime_error naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace copac::nn {

uint32_t Crc32(const void* data, size_t size);

// Appends plain values to a byte buffer.
class BinaryWriter {
 public:
  void WriteU32(uint32_t value) { WriteRaw(&value, sizeof value); }
  void WriteU64(uint64_t value) { WriteRaw(&value, sizeof value); }
  void WriteI32(int32_t value) { WriteRaw(&value, sizeof value); }
  void WriteF64(double value) { WriteRaw(&value, sizeof value); }
  void WriteString(const std::string& value);
  void WriteFloats(const float* data, size_t count);
  void WriteDoubles(const double* data, size_t count);
  // A count, then the values: what ReadFloatVector reads back.
  void WriteFloatVector(const std::vector<float>& values);
  void WriteRaw(const void* data, size_t size);
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Reads plain values back; every read checks the remaining size and throws
// std::runtime_error("<context>: truncated ...") instead of reading past the end.
class BinaryReader {
 public:
  BinaryReader(std::string bytes, std::string context);
  uint32_t ReadU32() { return ReadPlain<uint32_t>(); }
  uint64_t ReadU64() { return ReadPlain<uint64_t>(); }
  int32_t ReadI32() { return ReadPlain<int32_t>(); }
  double ReadF64() { return ReadPlain<double>(); }
  std::string ReadString();
  void ReadFloats(float* data, size_t count);
  void ReadDoubles(double* data, size_t count);
  // A count of items of item_size bytes each, checked against the bytes left before anyone
  // allocates for it: throws std::runtime_error("<context>: <what> ...") if they cannot be there.
  uint64_t ReadCount(size_t item_size, const char* what);
  // A counter of events a run has done (steps, updates, episodes, fits), written with WriteU64:
  // throws std::runtime_error("<context>: <what> should be in [0, 2^53], got ...") beyond that
  // (far more than any run takes, exact as a double, and a long that can still count up).
  long ReadCounter(const char* what);
  // What WriteFloatVector wrote; the count is checked (ReadCount) before resizing `values`.
  void ReadFloatVector(std::vector<float>& values, const char* what);
  void ReadRaw(void* data, size_t size);
  bool AtEnd() const { return pos_ == bytes_.size(); }
  // Bytes not read yet: what a size read from the data may be checked against before allocating.
  size_t remaining() const { return bytes_.size() - pos_; }
  // Throws unless every byte was consumed (trailing garbage means a format mismatch).
  void ExpectEnd() const;
  const std::string& context() const { return context_; }

 private:
  // One value as BinaryWriter's WriteRaw(&value, sizeof value) wrote it.
  template <typename T>
  T ReadPlain() {
    T value;
    ReadRaw(&value, sizeof value);
    return value;
  }

  std::string bytes_;
  std::string context_;
  size_t pos_ = 0;
};

// Writes magic + version + payload + CRC to `path` through a temporary file and a rename,
// so a crash never leaves a half-written file under the final name.
void WriteChecksummedFile(const std::string& path, const char (&magic)[9], uint32_t version,
                          const std::string& payload);

// Reads a file written by WriteChecksummedFile; checks magic, version <= max_version,
// size and checksum. Returns the payload and stores the file's version in *version.
std::string ReadChecksummedFile(const std::string& path, const char (&magic)[9], uint32_t max_version,
                                uint32_t* version);

// The checks of ReadChecksummedFile on bytes already in memory (`path` names them in errors).
std::string ParseChecksummedBytes(const std::string& bytes, const std::string& path, const char (&magic)[9],
                                  uint32_t max_version, uint32_t* version);

}  // namespace copac::nn
