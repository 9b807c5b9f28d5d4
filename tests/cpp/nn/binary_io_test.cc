#include "nn/binary_io.h"

#include <cstdio>
#include <fstream>
#include <vector>

#include <Eigen/Core>

#include <gtest/gtest.h>

namespace copac::nn {
namespace {

constexpr char kMagic[9] = "TESTFILE";

TEST(BinaryIo, Crc32KnownValue) {
  // the standard check value of CRC-32/ISO-HDLC
  EXPECT_EQ(Crc32("123456789", 9), 0xCBF43926u);
}

TEST(BinaryIo, RoundTripAndRejections) {
  const std::string path = ::testing::TempDir() + "/binary_io_test.bin";
  BinaryWriter out;
  out.WriteU32(7);
  out.WriteString("hello");
  out.WriteF64(2.5);
  WriteChecksummedFile(path, kMagic, 2, out.bytes());

  uint32_t version = 0;
  BinaryReader in(ReadChecksummedFile(path, kMagic, 2, &version), "test");
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(in.ReadU32(), 7u);
  EXPECT_EQ(in.ReadString(), "hello");
  EXPECT_EQ(in.ReadF64(), 2.5);
  EXPECT_TRUE(in.AtEnd());
  EXPECT_THROW(in.ReadU32(), std::runtime_error);

  // a newer version than this build reads, and the wrong magic
  EXPECT_THROW(ReadChecksummedFile(path, kMagic, 1, nullptr), std::runtime_error);
  constexpr char kOther[9] = "OTHERFMT";
  EXPECT_THROW(ReadChecksummedFile(path, kOther, 2, nullptr), std::runtime_error);
  // an empty file
  std::ofstream(path, std::ios::trunc).close();
  EXPECT_THROW(ReadChecksummedFile(path, kMagic, 2, nullptr), std::runtime_error);
  std::remove(path.c_str());
}

TEST(BinaryIo, EmptyArraysRoundTrip) {
  // empty vectors' data() is null: writing and reading zero values must not hand that to memcpy
  // (undefined behaviour, which the UBSan build of this test stops at)
  const std::vector<float> none;
  const Eigen::VectorXd empty;
  ASSERT_EQ(none.data(), nullptr);
  ASSERT_EQ(empty.data(), nullptr);
  BinaryWriter out;
  out.WriteFloatVector(none);
  out.WriteDoubles(empty.data(), 0);
  out.WriteFloats(none.data(), 0);
  out.WriteString("");
  BinaryReader in(out.bytes(), "test");
  std::vector<float> values;
  in.ReadFloatVector(values, "values");
  EXPECT_TRUE(values.empty());
  Eigen::VectorXd back;
  in.ReadDoubles(back.data(), 0);
  in.ReadFloats(values.data(), 0);
  EXPECT_EQ(in.ReadString(), "");
  EXPECT_TRUE(in.AtEnd());
}

TEST(BinaryIo, CountersAreBoundedBy2To53) {
  BinaryWriter out;
  out.WriteU64(uint64_t{1} << 53);
  out.WriteU64((uint64_t{1} << 53) + 1);
  out.WriteU64(~uint64_t{0});  // -1 as a long
  BinaryReader in(out.bytes(), "state");
  EXPECT_EQ(in.ReadCounter("the step count"), 1L << 53);
  for (const char* got : {"got 9007199254740993", "got 18446744073709551615"}) {
    try {
      in.ReadCounter("the step count");
      FAIL() << "accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("state: the step count should be in [0, 2^53], ") + got),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace copac::nn
