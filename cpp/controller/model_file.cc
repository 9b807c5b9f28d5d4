#include "controller/model_file.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>
#include <vector>

namespace copac::controller {
namespace {

constexpr char kMagic[9] = "COPACMLP";
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 8 + 4 + 8;  // magic, version, payload size
constexpr size_t kCrcBytes = 4;
// the largest well-formed file: header, layer list, activations, count, parameters, CRC
constexpr size_t kMaxFileBytes =
    kHeaderBytes + 4 + 4 * kMaxFileLayers + 8 + 8 + 4 * static_cast<size_t>(kMaxFileParameters) + kCrcBytes;

uint32_t Crc32(const unsigned char* data, size_t size) {
  // bitwise CRC-32 (IEEE, reflected), the checksum nn::WriteChecksummedFile writes; a table would
  // be faster, but a file is read once, at start-up
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc & 1) ? 0xEDB88320u ^ (crc >> 1) : crc >> 1;
  }
  return crc ^ 0xFFFFFFFFu;
}

// A bounds-checked little-endian cursor over the payload.
class Cursor {
 public:
  Cursor(const unsigned char* data, size_t size) : data_(data), size_(size) {}
  bool Read(void* out, size_t bytes) {
    if (bytes > size_ - pos_) return false;
    std::memcpy(out, data_ + pos_, bytes);
    pos_ += bytes;
    return true;
  }
  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }
  const unsigned char* here() const { return data_ + pos_; }

 private:
  const unsigned char* data_;
  size_t size_, pos_ = 0;
};

Status Fail(Status status, std::string* error, const std::string& message) {
  if (error) *error = message;
  return status;
}

}  // namespace

Status LoadMlpFile(const std::string& path, FixedMlp* net, std::string* error) {
  const std::string what = "MLP file '" + path + "'";
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return Fail(Status::kFileUnreadable, error, "cannot open " + what);
  struct stat info;
  if (fstat(fileno(file), &info) != 0 || !S_ISREG(info.st_mode)) {
    std::fclose(file);
    return Fail(Status::kFileUnreadable, error, "cannot read " + what + ": not a regular file");
  }
  long size = -1;
  if (std::fseek(file, 0, SEEK_END) == 0) size = std::ftell(file);
  if (size < 0 || std::fseek(file, 0, SEEK_SET) != 0) {
    std::fclose(file);
    return Fail(Status::kFileUnreadable, error, "cannot read " + what + ": cannot seek");
  }
  // the size decides the one allocation: check it first
  if (static_cast<size_t>(size) < kHeaderBytes + kCrcBytes || static_cast<size_t>(size) > kMaxFileBytes) {
    std::fclose(file);
    return Fail(Status::kFileCorrupt, error,
                what + ": file size " + std::to_string(size) + " bytes is outside [" +
                    std::to_string(kHeaderBytes + kCrcBytes) + ", " + std::to_string(kMaxFileBytes) + "]");
  }
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  const size_t got = std::fread(bytes.data(), 1, bytes.size(), file);
  std::fclose(file);
  if (got != bytes.size()) {
    return Fail(
        Status::kFileUnreadable, error,
        "cannot read " + what + " (read " + std::to_string(got) + " of " + std::to_string(bytes.size()) + " bytes)");
  }

  if (std::memcmp(bytes.data(), kMagic, 8) != 0) {
    return Fail(Status::kFileCorrupt, error, what + ": magic: not a COPACMLP file");
  }
  uint32_t version = 0;
  uint64_t payload_size = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&payload_size, bytes.data() + 12, 8);
  if (version != kVersion) {
    return Fail(Status::kFileCorrupt, error,
                what + ": version: " + std::to_string(version) + ", this build reads version 1");
  }
  const size_t present = bytes.size() - kHeaderBytes - kCrcBytes;
  if (payload_size != present) {
    return Fail(Status::kFileCorrupt, error,
                what + ": payload size: header says " + std::to_string(payload_size) + " bytes, the file holds " +
                    std::to_string(present));
  }
  const unsigned char* payload = bytes.data() + kHeaderBytes;
  uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, payload + present, 4);
  if (Crc32(payload, present) != stored_crc) {
    return Fail(Status::kFileCorrupt, error, what + ": checksum: CRC-32 mismatch (corrupt file)");
  }

  Cursor in(payload, present);
  uint32_t count = 0;
  if (!in.Read(&count, 4)) return Fail(Status::kFileCorrupt, error, what + ": layer count: truncated");
  if (count < 2 || count > static_cast<uint32_t>(kMaxFileLayers) + 1) {
    return Fail(Status::kFileCorrupt, error,
                what + ": layer count: " + std::to_string(count) + " widths, expected 2.." +
                    std::to_string(kMaxFileLayers + 1));
  }
  FixedMlpShape shape;
  shape.sizes.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    int32_t width = 0;
    if (!in.Read(&width, 4)) return Fail(Status::kFileCorrupt, error, what + ": sizes: truncated");
    if (width < 1 || width > kMaxFileWidth) {
      return Fail(Status::kFileCorrupt, error,
                  what + ": sizes[" + std::to_string(i) + "]: " + std::to_string(width) + ", expected 1.." +
                      std::to_string(kMaxFileWidth));
    }
    shape.sizes[i] = width;
  }
  const char* act_fields[2] = {"hidden activation", "output activation"};
  Act acts[2];
  for (int i = 0; i < 2; ++i) {
    int32_t code = -1;
    if (!in.Read(&code, 4)) return Fail(Status::kFileCorrupt, error, what + ": " + act_fields[i] + ": truncated");
    if (code < 0 || code > static_cast<int32_t>(Act::kSilu)) {
      return Fail(Status::kFileCorrupt, error,
                  what + ": " + act_fields[i] + ": unknown code " + std::to_string(code) + ", expected 0..3");
    }
    acts[i] = static_cast<Act>(code);
  }
  shape.hidden = acts[0];
  shape.output = acts[1];
  const long long needed = shape.ParameterCount();
  if (needed > kMaxFileParameters) {
    return Fail(Status::kFileCorrupt, error,
                what + ": sizes: describe " + std::to_string(needed) + " parameters, more than the " +
                    std::to_string(kMaxFileParameters) + " allowed");
  }
  uint64_t stored = 0;
  if (!in.Read(&stored, 8)) return Fail(Status::kFileCorrupt, error, what + ": parameter count: truncated");
  if (stored != static_cast<uint64_t>(needed)) {
    return Fail(Status::kFileCorrupt, error,
                what + ": parameter count: " + std::to_string(stored) + ", the sizes need " + std::to_string(needed));
  }
  if (in.remaining() != static_cast<size_t>(needed) * sizeof(float)) {
    return Fail(Status::kFileCorrupt, error,
                what + ": parameters: " + std::to_string(needed) + " floats need " +
                    std::to_string(needed * sizeof(float)) + " bytes, " + std::to_string(in.remaining()) + " remain");
  }
  std::vector<float> params(static_cast<size_t>(needed));
  in.Read(params.data(), params.size() * sizeof(float));
  for (size_t i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) {
      return Fail(Status::kFileCorrupt, error, what + ": parameters[" + std::to_string(i) + "]: not finite");
    }
  }
  net->Assign(std::move(shape), std::move(params));
  return Status::kOk;
}

}  // namespace copac::controller
