#include "nn/binary_io.h"

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace copac::nn {
namespace {

std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

constexpr size_t kHeaderSize = 8 + 4 + 8;

}  // namespace

uint32_t Crc32(const void* data, size_t size) {
  static const std::array<uint32_t, 256> table = MakeCrcTable();
  const auto* bytes = static_cast<const unsigned char*>(data);
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ bytes[i]) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

void BinaryWriter::WriteRaw(const void* data, size_t size) {
  // an empty vector's data() may be null, which append (and memcpy) must not be given
  if (size == 0) return;
  bytes_.append(static_cast<const char*>(data), size);
}

void BinaryWriter::WriteString(const std::string& value) {
  WriteU64(value.size());
  WriteRaw(value.data(), value.size());
}

void BinaryWriter::WriteFloats(const float* data, size_t count) { WriteRaw(data, count * sizeof(float)); }

void BinaryWriter::WriteDoubles(const double* data, size_t count) { WriteRaw(data, count * sizeof(double)); }

void BinaryWriter::WriteFloatVector(const std::vector<float>& values) {
  WriteU64(values.size());
  WriteFloats(values.data(), values.size());
}

BinaryReader::BinaryReader(std::string bytes, std::string context)
    : bytes_(std::move(bytes)), context_(std::move(context)) {}

void BinaryReader::ReadRaw(void* data, size_t size) {
  if (size > bytes_.size() - pos_) {
    throw std::runtime_error(context_ + ": truncated data (needed " + std::to_string(size) + " more bytes at offset " +
                             std::to_string(pos_) + ", " + std::to_string(bytes_.size() - pos_) + " left)");
  }
  // an empty vector's data() may be null: memcpy with a null pointer is undefined even for 0
  // bytes (UBSan stops there; found by fuzz_mbar_state on a stateless brain's empty state)
  if (size == 0) return;
  std::memcpy(data, bytes_.data() + pos_, size);
  pos_ += size;
}

std::string BinaryReader::ReadString() {
  const uint64_t size = ReadU64();
  if (size > bytes_.size() - pos_) {
    throw std::runtime_error(context_ + ": truncated string of " + std::to_string(size) + " bytes");
  }
  std::string value(bytes_.data() + pos_, size);
  pos_ += size;
  return value;
}

void BinaryReader::ReadFloats(float* data, size_t count) { ReadRaw(data, count * sizeof(float)); }
void BinaryReader::ReadDoubles(double* data, size_t count) { ReadRaw(data, count * sizeof(double)); }

uint64_t BinaryReader::ReadCount(size_t item_size, const char* what) {
  const uint64_t count = ReadU64();
  if (item_size > 0 && count > remaining() / item_size) {
    throw std::runtime_error(context_ + ": " + what + " claims " + std::to_string(count) + " items of " +
                             std::to_string(item_size) + " bytes, only " + std::to_string(remaining()) +
                             " bytes remain");
  }
  return count;
}

long BinaryReader::ReadCounter(const char* what) {
  const uint64_t count = ReadU64();
  if (count > (uint64_t{1} << 53)) {
    throw std::runtime_error(context_ + ": " + what + " should be in [0, 2^53], got " + std::to_string(count));
  }
  return static_cast<long>(count);
}

void BinaryReader::ReadFloatVector(std::vector<float>& values, const char* what) {
  const uint64_t count = ReadCount(sizeof(float), what);
  values.resize(count);
  ReadFloats(values.data(), count);
}

void BinaryReader::ExpectEnd() const {
  if (!AtEnd()) {
    throw std::runtime_error(context_ + ": " + std::to_string(bytes_.size() - pos_) + " unexpected trailing bytes");
  }
}

void WriteChecksummedFile(const std::string& path, const char (&magic)[9], uint32_t version,
                          const std::string& payload) {
  BinaryWriter out;
  out.WriteRaw(magic, 8);
  out.WriteU32(version);
  out.WriteU64(payload.size());
  out.WriteRaw(payload.data(), payload.size());
  out.WriteU32(Crc32(payload.data(), payload.size()));

  const std::string tmp = path + ".tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error("cannot open '" + tmp + "' for writing");
    file.write(out.bytes().data(), static_cast<std::streamsize>(out.bytes().size()));
    file.flush();
    if (!file) throw std::runtime_error("failed writing '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
  }
}

std::string ReadChecksummedFile(const std::string& path, const char (&magic)[9], uint32_t max_version,
                                uint32_t* version) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw std::runtime_error("cannot read '" + path + "': it is a directory, not a file");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot open '" + path + "': no such file or unreadable");
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  return ParseChecksummedBytes(bytes, path, magic, max_version, version);
}

std::string ParseChecksummedBytes(const std::string& bytes, const std::string& path, const char (&magic)[9],
                                  uint32_t max_version, uint32_t* version) {
  const std::string what = "file '" + path + "'";
  if (bytes.size() < kHeaderSize + 4) {
    throw std::runtime_error(what + " is truncated (" + std::to_string(bytes.size()) +
                             " bytes, shorter than the header)");
  }
  if (std::memcmp(bytes.data(), magic, 8) != 0) {
    throw std::runtime_error(what + " is not a '" + std::string(magic, 8) + "' file (wrong magic bytes)");
  }
  uint32_t file_version;
  uint64_t size;
  std::memcpy(&file_version, bytes.data() + 8, 4);
  std::memcpy(&size, bytes.data() + 12, 8);
  if (file_version == 0 || file_version > max_version) {
    throw std::runtime_error(what + " has format version " + std::to_string(file_version) +
                             ", this build reads versions 1.." + std::to_string(max_version));
  }
  if (bytes.size() - kHeaderSize - 4 != size) {
    throw std::runtime_error(what + " is truncated or padded: header says " + std::to_string(size) +
                             " payload bytes, file holds " + std::to_string(bytes.size() - kHeaderSize - 4));
  }
  uint32_t stored_crc;
  std::memcpy(&stored_crc, bytes.data() + kHeaderSize + size, 4);
  if (Crc32(bytes.data() + kHeaderSize, size) != stored_crc) {
    throw std::runtime_error(what + " is corrupt (checksum mismatch)");
  }
  if (version) *version = file_version;
  return bytes.substr(kHeaderSize, size);
}

}  // namespace copac::nn
